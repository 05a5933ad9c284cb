"""Terrain of SPEC 8: flat ground, or rough ground of square cells with random heights
(seeded), leaving a flat patch where the robot starts."""
from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class Terrain:
    kind: str = "flat"          # "flat" or "rough"
    seed: int = 0
    cell: float = 0.10          # m, side of one cell
    max_height: float = 0.035   # m, heights uniform in [0, max_height]
    x_range: tuple = (-1.0, 1.0)
    y_range: tuple = (-0.6, 6.0)
    start_patch: float = 0.35   # m, radius of the flat patch around the start

    def cells(self):
        """(x centre, y centre, height) of every raised cell; empty for flat ground."""
        if self.kind == "flat":
            return np.zeros((0, 3))
        if self.kind != "rough":
            raise ValueError(f"terrain must be 'flat' or 'rough', got {self.kind!r}")
        rng = np.random.default_rng(self.seed)
        xs = np.arange(self.x_range[0] + self.cell / 2, self.x_range[1], self.cell)
        ys = np.arange(self.y_range[0] + self.cell / 2, self.y_range[1], self.cell)
        gx, gy = np.meshgrid(xs, ys, indexing="ij")
        h = rng.uniform(0.0, self.max_height, gx.shape)
        h[np.hypot(gx, gy) < self.start_patch] = 0.0
        keep = h > 0
        return np.stack([gx[keep], gy[keep], h[keep]], axis=1)

    def height(self, x, y):
        """Ground height under (x, y)."""
        if self.kind == "flat":
            return 0.0
        c = self.cells()
        i = np.flatnonzero((np.abs(c[:, 0] - x) <= self.cell / 2)
                           & (np.abs(c[:, 1] - y) <= self.cell / 2))
        return float(c[i, 2].max()) if len(i) else 0.0
