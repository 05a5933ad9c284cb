"""Outdoor ground made of regions (ours; docs/simulation.md, "Outdoor terrains"): the
paper's surfaces (section 4.3: granite pavement, gravel, long grass, a slope, tiles) one
at a time, and its course as one seeded terrain.

A region is a rectangle of one surface. Its base is level or rises linearly along y (a
ramp); seeded bumps, uniform in 0..the surface's bump height, stand at the points of its
grid, linear in between (a triangle mesh in ODE, as `smooth` is). Bumps are zero on a
region's edges, so neighbouring regions meet without a step, and on the flat patch
around the start."""

import math
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np


@dataclass(frozen=True)
class Surface:
    """How a surface feels to a foot. stiffness None: ODE's stiff contact (the
    simulator's contact_erp and contact_cfm); else a spring (N/m) and damper (N s/m) per
    contact point. drag: a viscous force (N s/m) on a foot's horizontal velocity while the
    foot is below drag_height over the ground (grass blades)."""

    mu: float
    cell: float  # m, grid spacing of its mesh
    bump: float = 0.0  # m, the bumps' greatest height
    stiffness: float | None = None
    damping: float = 0.0
    drag: float = 0.0
    drag_height: float = 0.0
    colour: tuple = (0.8, 0.78, 0.72)  # RGB 0..1, as plots and videos draw it

    def soft(self, h):
        """(erp, cfm) of its spring and damper for a physics step h (ODE's manual,
        "Soft contact"), or None when it is stiff."""
        if self.stiffness is None:
            return None
        hk = h * self.stiffness
        return hk / (hk + self.damping), 1.0 / (hk + self.damping)


# docs/spec.md section 15's suggested numbers (ours: the paper gives none)
SURFACES = {
    "granite": Surface(mu=0.9, cell=0.05, bump=0.005, colour=(0.66, 0.63, 0.63)),
    "gravel": Surface(
        mu=0.6, cell=0.02, bump=0.02, stiffness=2e4, damping=100.0, colour=(0.58, 0.54, 0.46)
    ),
    "grass": Surface(
        mu=0.7,
        cell=0.10,
        stiffness=5e3,
        damping=50.0,
        drag=3.0,
        drag_height=0.08,
        colour=(0.47, 0.66, 0.36),
    ),
    "tile": Surface(mu=0.4, cell=0.10, colour=(0.88, 0.83, 0.74)),
    "ramp": Surface(mu=0.9, cell=0.10, colour=(0.72, 0.60, 0.47)),  # the slope: firm, even
}
# the paper's hand choice per surface (its section 4.3): the ramp's up and down in the
# wave gait (p = 9, the slow one: it is the wave gait the paper's slope was climbed in)
PAPER_GAITS = {"granite": 4, "gravel": 6, "grass": 5, "ramp": 9, "tile": 4}
# the ground the auto gait senses (hexapod.params.TERRAIN_NAMES) that each segment is:
# granite, tile, the plateau and the slope terrain's level ends are firm, the ramps a
# slope
SENSED = {
    "granite": "firm",
    "tile": "firm",
    "plateau": "firm",
    "level": "firm",
    "gravel": "gravel",
    "grass": "grass",
    "ramp up": "slope",
    "ramp down": "slope",
}
GROUND = "ground"  # flat, rough and smooth: the simulator's own mu and contact

SLOPE_RUN_IN, RAMP, PLATEAU = 0.5, 1.5, 1.0  # m, along y (docs/spec.md section 15)
SLOPE_Y = (-0.6, 9.0)  # the slope's length: 4.5 m of run-in and ramps, 4.5 m beyond
SLOPE_END = SLOPE_RUN_IN + 2 * RAMP + PLATEAU  # the ramp down's foot
# the course: lane A (the way out, x < LANE) and lane B (the way back) side by side
COURSE_X, COURSE_Y = (-0.6, 1.8), (-0.6, 9.0)
LANE = 0.6  # m: lane A's centre is x = 0 (the start), lane B's 1.2
COURSE_RAMP = (6.0, 7.5)  # m: the ramp's foot and top; the plateau beyond, to the end
COURSE_SEGMENTS = (("granite", 2.0), ("gravel", 4.0), ("grass", 6.0))  # lane A, to y
COURSE_BACK = (("granite", 4.0), ("tile", 6.0))  # lane B, to y


class Region(NamedTuple):
    """A rectangle [x0, x1) x [y0, y1) of one surface; base heights z0 at y0 and z1 at
    y1, linear between."""

    surface: str
    x0: float
    x1: float
    y0: float
    y1: float
    z0: float = 0.0
    z1: float = 0.0


def layout(kind, x_range, y_range, slope_deg):
    """The regions of an outdoor terrain kind."""
    (x0, x1), (y0, y1) = x_range, y_range
    if kind in SURFACES:
        return (Region(kind, x0, x1, y0, y1),)
    rise = RAMP * math.tan(math.radians(slope_deg))
    if kind == "slope":  # run-in, ramp up, plateau, ramp down, flat
        a = SLOPE_RUN_IN
        b, c, d = a + RAMP, a + RAMP + PLATEAU, SLOPE_END
        return (
            Region("ramp", x0, x1, y0, a),
            Region("ramp", x0, x1, a, b, 0.0, rise),
            Region("ramp", x0, x1, b, c, rise, rise),
            Region("ramp", x0, x1, c, d, rise, 0.0),
            Region("ramp", x0, x1, d, y1),
        )
    if kind == "course":
        out, lo = [], y0
        for surface, hi in COURSE_SEGMENTS:
            out.append(Region(surface, x0, LANE, lo, hi))
            lo = hi
        lo = y0
        for surface, hi in COURSE_BACK:
            out.append(Region(surface, LANE, x1, lo, hi))
            lo = hi
        foot, top = COURSE_RAMP
        out += [
            Region("ramp", x0, x1, foot, top, 0.0, rise),
            Region("ramp", x0, x1, top, y1, rise, rise),
        ]
        return tuple(out)
    raise ValueError(f"{kind!r} is not an outdoor terrain")


def segment(region, x, lanes):
    """A region's name as a walk meets it at x: its surface; a ramp's, "ramp up" or
    "ramp down" (with the course's two lanes: up in lane A, down in lane B); the ramp
    surface's level ones, "plateau" raised and "level" on the ground."""
    if region.surface != "ramp":
        return region.surface
    if region.z0 == region.z1 == 0.0:
        return "level"
    if region.z0 == region.z1:
        return "plateau"
    return "ramp up" if (x < LANE if lanes else region.z1 > region.z0) else "ramp down"


def course_route():
    """The course's waypoints: out along lane A and up the ramp, across the plateau (the
    turn), down the ramp in lane B and along the tiles."""
    top = COURSE_RAMP[1] + 0.7
    back = 2 * LANE
    return ((0.0, top), (back, top), (back, COURSE_BACK[0][1] + 0.2))


def grid(region, seed, index, start_patch):
    """(xs, ys, heights[len(xs), len(ys)]) of a region's mesh points."""
    s = SURFACES[region.surface]
    nx = max(1, int(round((region.x1 - region.x0) / s.cell)))
    ny = max(1, int(round((region.y1 - region.y0) / s.cell)))
    xs = np.linspace(region.x0, region.x1, nx + 1)
    ys = np.linspace(region.y0, region.y1, ny + 1)
    gx, gy = np.meshgrid(xs, ys, indexing="ij")
    base = region.z0 + (gy - region.y0) / (region.y1 - region.y0) * (region.z1 - region.z0)
    bumps = np.random.default_rng([seed, 23, index]).uniform(0.0, s.bump, gx.shape)
    bumps[[0, -1], :] = bumps[:, [0, -1]] = 0.0
    bumps[np.hypot(gx, gy) < start_patch] = 0.0
    h = base + bumps
    for a in (xs, ys, h):
        a.setflags(write=False)
    return xs, ys, h


def triangles(nx, ny):
    """The triangles (counter-clockwise seen from above) of an nx x ny point grid whose
    vertices are numbered x-major: each square split from its lowest corner."""
    i, j = np.meshgrid(np.arange(nx - 1), np.arange(ny - 1), indexing="ij")
    v00 = (i * ny + j).ravel()
    v10, v01, v11 = v00 + ny, v00 + 1, v00 + ny + 1
    t = np.concatenate([np.stack([v00, v10, v11], axis=1), np.stack([v00, v11, v01], axis=1)])
    return t.astype(np.uint32)


def interpolate(xs, ys, h, x, y, dx, dy):
    """Heights of the grid's surface (split as `triangles` splits it, spacing dx, dy)
    under points; 0 outside the grid."""
    fx, fy = (x - xs[0]) / dx, (y - ys[0]) / dy
    i = np.clip(np.floor(fx).astype(int), 0, len(xs) - 2)
    j = np.clip(np.floor(fy).astype(int), 0, len(ys) - 2)
    u, v = fx - i, fy - j
    h00, h10, h01, h11 = h[i, j], h[i + 1, j], h[i, j + 1], h[i + 1, j + 1]
    z = np.where(
        u >= v, h00 + u * (h10 - h00) + v * (h11 - h10), h00 + v * (h01 - h00) + u * (h11 - h01)
    )
    outside = (fx < 0) | (fy < 0) | (fx > len(xs) - 1) | (fy > len(ys) - 1)
    return np.where(outside, 0.0, z)
