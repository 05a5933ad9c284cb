"""The smooth terrain (docs/spec.md section 12): a seeded piecewise-linear surface as an
ODE triangle mesh. The robot stands on it as on flat ground, its feet carry its weight,
and in a walk no foot sinks into it (ODE's heightfield let feet sink up to 52 mm)."""

import numpy as np
import pytest

from hexapod import Params
from hexapod.sim import SimRobot, Terrain
from hexapod.sim.robot import RobotModel
from hexapod.walks import Walk, run_walk

P = Params()
CARRIED = (P.total_mass - 6 * P.foot_mass) * P.gravity  # what the foot springs hold


def stand(terrain, steps=100):
    with SimRobot(P, terrain) as r:
        for _ in range(steps):
            r.write_targets(r.offset)
            r.advance()
        return r.body_position()[2], r.read_sensors().forces


def test_heights_are_the_mesh():
    """Terrain.heights is the plane of the mesh triangle under each point."""
    t = Terrain("smooth", 7)
    v, tri = t.mesh()
    rng = np.random.default_rng(0)
    k = rng.integers(len(tri), size=300)
    w = rng.dirichlet([1, 1, 1], size=300)  # random points inside random triangles
    pts = np.einsum("ij,ijk->ik", w, v[tri[k]])
    assert np.allclose(t.heights(pts[:, 0], pts[:, 1]), pts[:, 2], atol=1e-12)
    normals = np.cross(v[tri[:, 1]] - v[tri[:, 0]], v[tri[:, 2]] - v[tri[:, 0]])
    assert (normals[:, 2] > 0).all()  # counter-clockwise from above: faces up
    assert t.heights(np.array([0.0, 5.0]), np.array([0.0, 10.0])).tolist() == [0.0, 0.0]
    h = t.grid()[2]
    assert 0.0 <= h.min() and h.max() <= t.max_height and h.std() > 0.008


def test_robot_stands_on_it_as_on_flat_ground():
    z_flat, f_flat = stand(Terrain())
    z, f = stand(Terrain("smooth", 1))
    assert abs(z - z_flat) < 0.001
    for forces in (f, f_flat):
        assert forces.sum() == pytest.approx(CARRIED, rel=0.01)


def test_no_foot_sinks_in_a_walk():
    w = Walk(period=4, seconds=20.0, terrain=Terrain("smooth", 2))
    log, m = run_walk(w)
    feet = log["feet"]
    surface = w.terrain.heights(feet[..., 0], feet[..., 1])
    assert (feet[..., 2] >= surface - 0.003).all()  # no foot centre 3 mm below the surface
    sink = surface + RobotModel.FOOT_RADIUS - feet[..., 2]
    assert sink.max() < 0.005 and not m["fell"]  # the sphere itself: 3.2 mm measured
    assert m["forward_distance_m"] > 2.0


ROUTE = ((0.0, 1.5), (1.5, 1.5), (1.5, 3.0))


@pytest.mark.parametrize("kind", ["rough", "smooth"])
def test_a_routes_terrain_covers_the_route(kind):
    """The default ranges are 2 m wide: a route to x = 1.5 m would walk its far side on the
    bare plane (and, off the smooth surface, 5 cm or more below it). A route's walk grows
    the terrain to ROUTE_MARGIN beyond every waypoint, in whole cells; a straight walk
    keeps it (the golden walks' ground)."""
    from hexapod.sim.terrain import ROUTE_MARGIN

    t = Walk(period=5, seconds=5, terrain=Terrain(kind, 3), route=ROUTE).terrain
    assert t.x_range[0] == -1.0 and t.x_range[1] >= 1.5 + ROUTE_MARGIN
    assert t.y_range == Terrain(kind, 3).y_range  # long enough already
    span = (t.x_range[1] - t.x_range[0]) / t.cell
    assert abs(span - round(span)) < 1e-9
    raised = t.cells()[:, 0] if kind == "rough" else t.grid()[0][t.grid()[2].max(axis=1) > 0]
    assert raised.max() > 1.5 + ROUTE_MARGIN - 2 * t.cell  # ground under the last leg
    assert Walk(period=5, seconds=5, terrain=Terrain(kind, 3)).terrain == Terrain(kind, 3)
    assert t.covering(ROUTE) is t and Terrain("flat").covering(ROUTE) == Terrain("flat")
