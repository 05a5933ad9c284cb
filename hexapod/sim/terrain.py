"""Terrain of docs/spec.md section 8: flat ground, or rough ground of square cells with
random heights
(seeded), leaving a flat patch where the robot starts."""
from dataclasses import dataclass

from functools import lru_cache

import numpy as np


@dataclass(frozen=True)
class Terrain:
    """The ground: flat, or seeded rough cells (heights uniform in 0..max_height)."""
    kind: str = "flat"          # "flat" or "rough"
    seed: int = 0
    cell: float = 0.10          # m, side of one cell
    max_height: float = 0.035   # m, heights uniform in [0, max_height]
    x_range: tuple = (-1.0, 1.0)
    y_range: tuple = (-0.6, 6.0)
    start_patch: float = 0.35   # m, radius of the flat patch around the start

    def cells(self):
        """(x centre, y centre, height) of every raised cell; empty for flat ground."""
        return _cells(self)

    def height(self, x, y):
        """Ground height under (x, y)."""
        if self.kind == "flat":
            return 0.0
        c = self.cells()
        i = np.flatnonzero((np.abs(c[:, 0] - x) <= self.cell / 2)
                           & (np.abs(c[:, 1] - y) <= self.cell / 2))
        return float(c[i, 2].max()) if len(i) else 0.0


@lru_cache(maxsize=64)
def _cells(t):
    """Terrain.cells, computed once per terrain (read-only array)."""
    if t.kind == "flat":
        out = np.zeros((0, 3))
        out.setflags(write=False)
        return out
    if t.kind != "rough":
        raise ValueError(f"terrain must be 'flat' or 'rough', got {t.kind!r}")
    rng = np.random.default_rng(t.seed)
    xs = np.arange(t.x_range[0] + t.cell / 2, t.x_range[1], t.cell)
    ys = np.arange(t.y_range[0] + t.cell / 2, t.y_range[1], t.cell)
    gx, gy = np.meshgrid(xs, ys, indexing="ij")
    h = rng.uniform(0.0, t.max_height, gx.shape)
    h[np.hypot(gx, gy) < t.start_patch] = 0.0
    keep = h > 0
    out = np.stack([gx[keep], gy[keep], h[keep]], axis=1)
    out.setflags(write=False)
    return out
