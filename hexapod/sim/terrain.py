"""Terrain (docs/spec.md section 12): flat ground; `rough`, square blocks of seeded random
heights (vertical edges, where feet catch); `smooth`, the same kind of seeded heights at
the points of a grid, linear in between (a triangle mesh in ODE). Both leave a flat patch
where the robot starts. The outdoor kinds (granite, gravel, grass, tile, slope and the
paper's course, docs/spec.md section 15) are regions of surfaces (regions.py). Any of them
may carry seeded obstacles along the robot's route (ours, docs/spec.md section 14)."""

import math
from dataclasses import dataclass, replace
from functools import lru_cache
from typing import NamedTuple

import numpy as np

from . import regions as rg

OUTDOOR = ("granite", "gravel", "grass", "tile", "slope", "course")
KINDS = ("flat", "rough", "smooth", *OUTDOOR)
WALL = (0.05, 0.25)  # m: the wall's thickness and height
MAX_OBSTACLES = 64
OBSTACLE_CLEAR = 0.3  # m: no obstacle's edge nearer the start or a waypoint
OBSTACLE_SPREAD = 0.35  # m: centres at most this far to either side of the route
BOX_SIDES, BOX_HEIGHTS = (0.05, 0.20), (0.05, 0.30)  # m, uniform
POST_RADII, POST_HEIGHT = (0.02, 0.05), 0.30  # m
ROUTE_MARGIN = 0.6  # m of blocks or surface kept beyond a route's every point


class Obstacle(NamedTuple):
    """A box (sides sx, sy, turned by yaw about z) or a post (a cylinder of radius sx =
    sy), standing on z = 0 with height h."""

    kind: str  # "box" or "post"
    x: float
    y: float
    sx: float
    sy: float
    h: float
    yaw: float

    @property
    def radius(self):
        """Of the circle around its footprint, m."""
        return math.hypot(self.sx, self.sy) / 2 if self.kind == "box" else self.sx

    def outline(self):
        """Four points on its footprint's edge, world frame (m): a box's corners, or a
        post's circle a quarter turn apart; what a map gives the avoidance of it."""
        if self.kind == "box":
            c, s = math.cos(self.yaw), math.sin(self.yaw)
            half = ((1, 1), (-1, 1), (-1, -1), (1, -1))
            return [
                (
                    self.x + (c * a * self.sx - s * b * self.sy) / 2,
                    self.y + (s * a * self.sx + c * b * self.sy) / 2,
                )
                for a, b in half
            ]
        return [
            (self.x + self.sx * a, self.y + self.sx * b)
            for a, b in ((1, 0), (0, 1), (-1, 0), (0, -1))
        ]


@dataclass(frozen=True)
class Terrain:
    """The ground: flat, seeded blocks (`rough`) or a seeded piecewise-linear surface
    (`smooth`), heights uniform in 0..max_height; or an outdoor kind (OUTDOOR), whose
    surfaces set their own bumps (regions.SURFACES). The course and the slope have their
    own ranges."""

    kind: str = "flat"  # one of KINDS
    seed: int = 0
    cell: float = 0.10  # m: side of one block (rough), grid spacing (smooth)
    max_height: float = 0.035  # m, heights uniform in [0, max_height]
    x_range: tuple = (-1.0, 1.0)
    y_range: tuple = (-0.6, 6.0)
    start_patch: float = 0.35  # m, radius of the flat patch around the start
    # a wall across the whole width at this y (m), WALL high: a robot that cannot pass
    # (ours: the navigator's stall test, docs/spec.md section 14); None: no wall
    wall_y: float | None = None
    obstacles: int = 0  # seeded boxes and posts along `along` (ours)
    # the route the obstacles line: waypoints ((x, y), ...) from the start at the origin;
    # () = straight ahead to 1 m short of the far edge (a Walk gives its route)
    along: tuple = ()
    placed: tuple = ()  # obstacles (Obstacle) put by hand, besides the seeded ones
    slope_deg: float = 15.0  # the ramps' angle: slope and course

    def __post_init__(self):
        if self.kind not in KINDS:
            raise ValueError(f"terrain must be one of {', '.join(KINDS)}, got {self.kind!r}")
        if not 0 <= self.slope_deg <= 40:
            raise ValueError(f"slope_deg must be within 0..40, got {self.slope_deg!r}")
        if self.kind == "course":
            object.__setattr__(self, "x_range", rg.COURSE_X)
            object.__setattr__(self, "y_range", rg.COURSE_Y)
        if self.kind == "slope":  # room beyond the ramp down to walk off it
            object.__setattr__(self, "y_range", rg.SLOPE_Y)
        if not (self.cell > 0 and self.max_height >= 0):
            raise ValueError("terrain cell must be > 0 and max_height >= 0")
        if self.wall_y is not None and not self.start_patch < self.wall_y <= self.y_range[1]:
            raise ValueError(f"wall_y must lie beyond the start patch, within {self.y_range}")
        if not (isinstance(self.obstacles, int) and 0 <= self.obstacles <= MAX_OBSTACLES):
            raise ValueError(f"obstacles must be a whole number 0..{MAX_OBSTACLES}")
        # one spelling (and hashable) however given: a saved log's JSON gives lists
        object.__setattr__(self, "along", tuple((float(x), float(y)) for x, y in self.along))
        object.__setattr__(self, "placed", tuple(Obstacle(*o) for o in self.placed))

    def covering(self, route):
        """This terrain, its blocks or surface grown (whole cells) to reach ROUTE_MARGIN
        beyond every waypoint of `route` and the start: the default 2 m width would leave
        a route's far side on the bare plane (and the smooth surface's edge a drop of 5
        cm or more). Grown, the seed draws other heights; a terrain that covers the route
        already, and any other kind, is returned as it is."""
        if self.kind not in ("rough", "smooth"):
            return self
        pts = [(0.0, 0.0), *route]
        m, c = ROUTE_MARGIN, self.cell

        def edge(v, grow):  # outwards to a whole number of cells from 0
            return round(grow(v / c) * c, 9)

        lo_x = min(x for x, _ in pts) - m
        hi_x = max(x for x, _ in pts) + m
        lo_y = min(y for _, y in pts) - m
        hi_y = max(y for _, y in pts) + m
        (x0, x1), (y0, y1) = self.x_range, self.y_range
        xr = (min(x0, edge(lo_x, math.floor)), max(x1, edge(hi_x, math.ceil)))
        yr = (min(y0, edge(lo_y, math.floor)), max(y1, edge(hi_y, math.ceil)))
        if (xr, yr) == ((x0, x1), (y0, y1)):
            return self
        return replace(self, x_range=xr, y_range=yr)

    def obstacle_list(self):
        """The obstacles (Obstacle): those placed by hand, then the seed's (docs/spec.md
        section 14)."""
        return self.placed + _obstacles(self)

    def cells(self):
        """(x centre, y centre, height) of every raised block; empty unless rough."""
        return _cells(self)

    def grid(self):
        """(xs, ys, heights[len(xs), len(ys)]) of the smooth surface's points."""
        return _grid(self)

    @property
    def meshed(self):
        """Whether its ground is a triangle mesh (smooth and the outdoor kinds)."""
        return self.kind == "smooth" or self.kind in OUTDOOR

    def regions(self):
        """The outdoor kinds' regions (regions.Region); () for the others."""
        if self.kind not in OUTDOOR:
            return ()
        return rg.layout(self.kind, self.x_range, self.y_range, self.slope_deg)

    def meshes(self):
        """(surface name, vertices [n, 3], triangles [m, 3]) per mesh of the ground: the
        smooth surface's one ("ground"), or one per region."""
        return _meshes(self)

    def mesh(self):
        """(vertices [n, 3], triangles [m, 3] of vertex indices, counter-clockwise seen
        from above) of the whole meshed ground: each grid square split along the
        diagonal from its lowest corner (x, y) to (x + cell, y + cell)."""
        return _whole_mesh(self)

    def top(self):
        """The highest ground, m (max_height for the blocks and the smooth surface)."""
        if self.kind not in OUTDOOR:
            return self.max_height
        return float(max(h.max() for _, _, h in _region_grids(self)))

    def region_at(self, x, y):
        """The region (regions.Region) under one point; None off them."""
        for r in self.regions():
            if r.x0 <= x < r.x1 and r.y0 <= y < r.y1:
                return r
        return None

    def segment_at(self, x, y):
        """The segment under a point, as regions.segment names it; None off them."""
        r = self.region_at(x, y)
        return rg.segment(r, x, self.kind == "course") if r is not None else None

    def surface_at(self, x, y):
        """The surface's name under each of the points (regions.GROUND but outdoors)."""
        x, y = np.asarray(x, float), np.asarray(y, float)
        out = np.full(np.broadcast(x, y).shape, rg.GROUND, dtype=object)
        for r in self.regions():
            out[(x >= r.x0) & (x < r.x1) & (y >= r.y0) & (y < r.y1)] = r.surface
        return out

    def height(self, x, y):
        """Ground height under (x, y)."""
        return float(self.heights(np.array([x]), np.array([y]))[0])

    def heights(self, x, y):
        """Ground heights under arrays of points."""
        x, y = np.asarray(x, float), np.asarray(y, float)
        if self.kind == "flat":
            return np.zeros(np.broadcast(x, y).shape)
        if self.kind == "rough":  # the highest block whose square holds the point
            xs, ys, h = _blocks(self)
            i = np.floor((x - xs[0]) / self.cell + 0.5).astype(int)
            j = np.floor((y - ys[0]) / self.cell + 0.5).astype(int)
            out = np.zeros(np.broadcast(x, y).shape)
            for di in (-1, 0, 1):  # a point on an edge is in both squares
                for dj in (-1, 0, 1):
                    a, b = i + di, j + dj
                    ok = (a >= 0) & (a < len(xs)) & (b >= 0) & (b < len(ys))
                    a, b = np.where(ok, a, 0), np.where(ok, b, 0)
                    ok &= (np.abs(xs[a] - x) <= self.cell / 2) & (
                        np.abs(ys[b] - y) <= self.cell / 2
                    )
                    out = np.maximum(out, np.where(ok, h[a, b], 0.0))
            return out
        if self.kind == "smooth":
            xs, ys, h = self.grid()
            return rg.interpolate(xs, ys, h, x, y, self.cell, self.cell)
        out = np.zeros(np.broadcast(x, y).shape)
        for r, (xs, ys, h) in zip(self.regions(), _region_grids(self)):
            inside = (x >= r.x0) & (x <= r.x1) & (y >= r.y0) & (y <= r.y1)
            if inside.any():
                z = rg.interpolate(xs, ys, h, x, y, xs[1] - xs[0], ys[1] - ys[0])
                out = np.where(inside, z, out)
        return out


def _random_heights(t, gx, gy):
    h = np.random.default_rng(t.seed).uniform(0.0, t.max_height, gx.shape)
    h[np.hypot(gx, gy) < t.start_patch] = 0.0
    return h


@lru_cache(maxsize=64)
def _blocks(t):
    """(block centres x, y, heights[x, y], 0 where not raised) of a rough terrain."""
    xs = np.arange(t.x_range[0] + t.cell / 2, t.x_range[1], t.cell)
    ys = np.arange(t.y_range[0] + t.cell / 2, t.y_range[1], t.cell)
    gx, gy = np.meshgrid(xs, ys, indexing="ij")
    h = _random_heights(t, gx, gy)
    for a in (xs, ys, h):
        a.setflags(write=False)
    return xs, ys, h


@lru_cache(maxsize=64)
def _cells(t):
    """Terrain.cells, computed once per terrain (read-only array)."""
    if t.kind != "rough":
        out = np.zeros((0, 3))
    else:
        xs, ys, h = _blocks(t)
        gx, gy = np.meshgrid(xs, ys, indexing="ij")
        keep = h > 0
        out = np.stack([gx[keep], gy[keep], h[keep]], axis=1)
    out.setflags(write=False)
    return out


@lru_cache(maxsize=64)
def _grid(t):
    """Terrain.grid, once per terrain (read-only arrays)."""
    if t.kind != "smooth":
        raise ValueError(f"a {t.kind} terrain has no grid")
    n = int(round((t.x_range[1] - t.x_range[0]) / t.cell)) + 1
    m = int(round((t.y_range[1] - t.y_range[0]) / t.cell)) + 1
    xs = t.x_range[0] + t.cell * np.arange(n)
    ys = t.y_range[0] + t.cell * np.arange(m)
    gx, gy = np.meshgrid(xs, ys, indexing="ij")
    h = _random_heights(t, gx, gy)
    for a in (xs, ys, h):
        a.setflags(write=False)
    return xs, ys, h


def _mesh(xs, ys, h):
    gx, gy = np.meshgrid(xs, ys, indexing="ij")
    vertices = np.stack([gx.ravel(), gy.ravel(), h.ravel()], axis=1)
    triangles = rg.triangles(len(xs), len(ys))
    for a in (vertices, triangles):
        a.setflags(write=False)  # shared by every caller (the cache's)
    return vertices, triangles


@lru_cache(maxsize=64)
def _meshes(t):
    """Terrain.meshes, once per terrain (drawing asks for them each time the view moves)."""
    if t.kind == "smooth":
        return ((rg.GROUND, *_mesh(*t.grid())),)
    return tuple((r.surface, *_mesh(*g)) for r, g in zip(t.regions(), _region_grids(t)))


@lru_cache(maxsize=64)
def _whole_mesh(t):
    """Terrain.mesh, once per terrain."""
    parts = _meshes(t)
    offsets = np.cumsum([0] + [len(v) for _, v, _ in parts])
    vertices = np.concatenate([v for _, v, _ in parts])
    tris = np.concatenate([tr + np.uint32(o) for (_, _, tr), o in zip(parts, offsets)])
    for a in (vertices, tris):
        a.setflags(write=False)
    return vertices, tris


@lru_cache(maxsize=64)
def _region_grids(t):
    """Each region's grid (regions.grid), once per terrain."""
    return tuple(rg.grid(r, t.seed, i, t.start_patch) for i, r in enumerate(t.regions()))


@lru_cache(maxsize=64)
def _obstacles(t):
    """Centres uniform along the route's polyline (the start first) and up to
    OBSTACLE_SPREAD to either side; half boxes, half posts on average; redrawn while
    within OBSTACLE_CLEAR of the start or a waypoint or touching another obstacle. Its own
    random stream: the ground of the same seed does not change."""
    if not t.obstacles:
        return ()
    path = [(0.0, 0.0), *(t.along or [(0.0, t.y_range[1] - 1.0)])]
    a, b = np.array(path[:-1]), np.array(path[1:])
    lengths = np.hypot(*(b - a).T)
    a, b, lengths = a[lengths > 0], b[lengths > 0], lengths[lengths > 0]  # a repeated point
    if not lengths.sum() > 2 * OBSTACLE_CLEAR:
        raise ValueError("the route is too short to place obstacles along")
    ends = np.cumsum(lengths)
    rng = np.random.default_rng([t.seed, 14])
    out: list[Obstacle] = []
    for _ in range(1000 * t.obstacles):
        if len(out) == t.obstacles:
            return tuple(out)
        s = rng.uniform(0.0, ends[-1])
        i = min(int(np.searchsorted(ends, s)), len(ends) - 1)
        u = (s - ends[i] + lengths[i]) / lengths[i]
        d = (b[i] - a[i]) / lengths[i]
        cx, cy = (
            a[i]
            + u * (b[i] - a[i])
            + rng.uniform(-1, 1) * OBSTACLE_SPREAD * np.array([d[1], -d[0]])
        )
        cx, cy = float(cx), float(cy)
        if rng.uniform() < 0.5:
            sx, sy = (float(v) for v in rng.uniform(*BOX_SIDES, 2))
            h, yaw = float(rng.uniform(*BOX_HEIGHTS)), float(rng.uniform(0, math.pi))
            o = Obstacle("box", cx, cy, sx, sy, h, yaw)
        else:
            r = float(rng.uniform(*POST_RADII))
            o = Obstacle("post", cx, cy, r, r, POST_HEIGHT, 0.0)
        clear = all(math.hypot(o.x - x, o.y - y) - o.radius >= OBSTACLE_CLEAR for x, y in path)
        if clear and all(
            math.hypot(o.x - q.x, o.y - q.y) > o.radius + q.radius + 0.05 for q in out
        ):
            out.append(o)
    raise ValueError(f"cannot place {t.obstacles} obstacles along this route")
