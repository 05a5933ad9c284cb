"""The outdoor terrains (docs/spec.md section 15; docs/simulation.md, "Outdoor terrains"):
granite, gravel, grass, tile, a slope and the paper's course, each a seeded set of
regions with its own surface; the surfaces' friction, softness and the grass's drag as
ODE feels them."""

import math
from itertools import groupby

import numpy as np
import pytest

from hexapod import Params
from hexapod.experiments.config import walk_from_config
from hexapod.sim import SimRobot, Terrain
from hexapod.sim.regions import COURSE_RAMP, LANE, RAMP, SURFACES, course_route
from hexapod.sim.robot import RobotModel
from hexapod.sim.terrain import OUTDOOR
from hexapod.walks import Walk, run_walk

from .test_terrain import CARRIED, stand

P = Params()


@pytest.mark.parametrize("kind", OUTDOOR)
def test_heights_are_the_mesh_and_bumps_as_stated(kind):
    """Terrain.heights is the plane of the mesh triangle under each point; the regions
    meet without a step (bumps are zero on their edges); bumps stay within the
    surface's height, zero on the start patch; the ramps rise by RAMP tan(angle)."""
    t = Terrain(kind, 5)
    v, tri = t.mesh()
    rng = np.random.default_rng(1)
    k = rng.integers(len(tri), size=400)
    pts = np.einsum("ij,ijk->ik", rng.dirichlet([1, 1, 1], size=400), v[tri[k]])
    assert np.allclose(t.heights(pts[:, 0], pts[:, 1]), pts[:, 2], atol=1e-12)
    normals = np.cross(v[tri[:, 1]] - v[tri[:, 0]], v[tri[:, 2]] - v[tri[:, 0]])
    assert (normals[:, 2] > 0).all()
    for r in t.regions():  # along each region's edges, its neighbours' heights agree
        ys = np.linspace(r.y0, r.y1, 39)[1:-1]
        for x in (r.x0, r.x1):
            left, right = t.heights(np.full(37, x - 1e-9), ys), t.heights(np.full(37, x + 1e-9), ys)
            inside = (x - 1e-9 > t.x_range[0]) & (x + 1e-9 < t.x_range[1])
            assert not inside or np.allclose(left, right, atol=1e-6)
        base = r.z0 + (ys - r.y0) / (r.y1 - r.y0) * (r.z1 - r.z0)
        mid = t.heights(np.full(37, (r.x0 + r.x1) / 2), ys) - base
        assert (mid >= -1e-12).all() and (mid <= SURFACES[r.surface].bump + 1e-12).all()
    assert t.height(0.0, 0.0) == 0.0 and t.height(0.2, 0.1) == 0.0
    if kind in ("slope", "course"):
        assert t.top() == pytest.approx(RAMP * math.tan(math.radians(15.0)))
        assert Terrain(kind, 5, slope_deg=25).top() == pytest.approx(
            RAMP * math.tan(math.radians(25))
        )


def test_bumps_are_seeded():
    for kind, most in (("granite", 0.005), ("gravel", 0.02)):
        a, b, c = (Terrain(kind, s).mesh()[0][:, 2] for s in (3, 3, 4))
        assert np.array_equal(a, b) and not np.array_equal(a, c)
        assert most * 0.9 < a.max() <= most and a.std() > most / 5
    assert Terrain("tile", 3).top() == 0.0 and Terrain("grass", 3).top() == 0.0


def test_the_course_is_the_papers_sequence_with_room_to_turn():
    """Lane A (out): granite, gravel, grass, the ramp up; lane B (back): the ramp down,
    then tiles; the route's turn on a plateau of at least 0.8 m square."""
    t = Terrain("course", 0)
    a, turn, end = course_route()

    def surfaces(x, y0, y1, dy):
        ys = np.arange(y0, y1, dy)
        return [s for s, _ in groupby(t.surface_at(np.full(len(ys), x), ys))]

    assert surfaces(0.0, 0.05, a[1], 0.1) == ["granite", "gravel", "grass", "ramp"]
    assert surfaces(turn[0], turn[1], end[1], -0.1) == ["ramp", "tile"]
    assert turn[0] == pytest.approx(2 * LANE) and t.x_range[1] - turn[0] >= 0.4
    assert t.y_range[1] - COURSE_RAMP[1] >= 0.8 and turn[0] - t.x_range[0] >= 0.8
    assert t.height(0.0, turn[1]) == t.height(turn[0], turn[1]) == pytest.approx(t.top())
    assert t.surface_at(*end) == "tile" and t.height(*end) == 0.0


def test_soft_surfaces_give_way_and_carry_the_robot():
    """A spring of k N/m and a damper per foot (ODE's soft ERP and CFM from them, shared
    by the foot's contact points): the robot stands lower on grass by its weight over six
    springs, the stiff surfaces as on flat ground; the foot springs carry its weight on
    every one (measured 99.0-99.7 % on the meshes, 100.1 % on flat ground)."""
    g = SURFACES["gravel"]
    erp, cfm = g.soft(0.005)
    assert erp == pytest.approx(0.005 * 2e4 / (0.005 * 2e4 + 100)) and cfm == pytest.approx(0.005)
    assert SURFACES["tile"].soft(0.005) is None
    z_flat, _ = stand(Terrain(), 300)  # 6 s: settled on the soft ones
    heights = {}
    for kind in ("tile", "granite", "grass", "gravel"):
        z, f = stand(Terrain(kind, 1), 300)
        heights[kind] = z
        assert f.sum() == pytest.approx(CARRIED, rel=0.015)
    assert abs(heights["tile"] - z_flat) < 3e-4 and abs(heights["granite"] - z_flat) < 4e-4
    sink = CARRIED / 6 / SURFACES["grass"].stiffness  # 0.84 mm; 0.83 measured
    assert z_flat - heights["grass"] == pytest.approx(sink, rel=0.1)
    assert 0 < z_flat - heights["gravel"] < sink / 2  # 0.21 mm expected, 0.18 measured


def test_grass_drags_a_foot_below_its_height_and_nothing_else():
    """The blades' drag: -c v on the foot's horizontal velocity, on grass only."""
    for kind, c in (("grass", SURFACES["grass"].drag), ("tile", 0.0)):
        with SimRobot(P, Terrain(kind, 0)) as r:
            foot = r.model.legs[0].bodies[3]
            r.L.dBodySetLinearVel(foot, 0.1, -0.05, 0.02)
            r._grass_drag()
            f = r.L.dBodyGetForce(foot)
            assert (f[0], f[1], f[2]) == pytest.approx((-0.1 * c, 0.05 * c, 0.0))


def test_slippery_tiles_slip_more_than_granite():
    """Friction as ODE feels it: mu 0.4 against 0.9, the same walk."""
    slip = {
        k: run_walk(Walk(period=5, seconds=10.0, terrain=Terrain(k, 1)))[1]["stance_slip_mm_s"]
        for k in ("tile", "granite")
    }
    assert slip["tile"] > 1.3 * slip["granite"]


@pytest.mark.parametrize("kind", ["granite", "gravel", "grass", "tile"])
def test_a_walk_on_each_surface(kind):
    """Tetrapod, 10 s: no fall, on its way, no foot deeper in the ground than a soft
    surface's give and the mesh's few mm (smooth: 3.2 mm measured)."""
    w = Walk(period=5, seconds=10.0, terrain=Terrain(kind, 2))
    log, m = run_walk(w)
    feet = log["feet"]
    sink = w.terrain.heights(feet[..., 0], feet[..., 1]) + RobotModel.FOOT_RADIUS - feet[..., 2]
    assert not m["fell"] and m["forward_distance_m"] > 0.6
    assert sink.max() < (0.008 if SURFACES[kind].stiffness else 0.005)


def test_sweeps_name_the_outdoor_terrains():
    w = walk_from_config({"terrain": "slope", "seed": 3, "slope_deg": 22.5, "period": 8})
    assert w.terrain == Terrain("slope", 3, slope_deg=22.5)
    with pytest.raises(ValueError, match="slope_deg"):
        Terrain("slope", 0, slope_deg=60)


@pytest.mark.slow
def test_the_auto_gaits_fall_on_the_ramp_was_odes_solver_and_is_gone():
    """Course seed 7011, the auto gait: at 125.6 s ODE's Dantzig solver gave up on a step
    ("LCP internal error"), the right hind foot sank 9 cm through the ramp and the robot
    tipped over (pitch 45 deg at 125.9 s: the one fall of the course experiment). With
    the step redone (world.py) it walks on up the ramp."""
    from hexapod.experiments.course import config

    _, m = run_walk(walk_from_config(config("auto", 7011, seconds=130.0)))
    assert m["solver_steps_redone"] >= 1
    assert not m["fell"]
