"""Static stability (the NESM), the cost of transport, the slope's metrics and the
outdoor course as a task (docs/spec.md section 15)."""

import ctypes
import json
import math

import numpy as np
import pytest

from hexapod import Params
from hexapod.cli import main
from hexapod.experiments.config import walk_from_config
from hexapod.experiments.course import VARIANTS, config
from hexapod.gaits import gait_period
from hexapod.params import TERRAIN_FIRM, TERRAIN_GRAVEL
from hexapod.sim import SimConfig, SimRobot, Terrain, ode
from hexapod.sim.metrics import ROUTE_TOLERANCE, sensing_metrics
from hexapod.sim.regions import PAPER_GAITS, SLOPE_RUN_IN
from hexapod.sim.stability import centre_of_mass, nesm, slope_metrics
from hexapod.walks import Walk, run_walk

P = Params()
SQUARE = np.array([[-0.1, -0.1, 0.0], [0.1, -0.1, 0.0], [0.1, 0.1, 0.0], [-0.1, 0.1, 0.0]])


def test_nesm_of_a_square_on_flat_ground():
    """Over a square of side 2d, the centre of mass h up at its middle rises
    sqrt(d^2 + h^2) - h when tipped over any edge; moved towards one edge, the least is
    that edge's; beyond it, negative; three feet in a line or two feet: undefined."""
    d, h = 0.1, 0.12
    assert nesm(SQUARE, np.array([0.0, 0.0, h])) == pytest.approx(math.hypot(d, h) - h)
    near = 0.06  # 4 cm from the +x edge
    assert nesm(SQUARE, np.array([near, 0.0, h])) == pytest.approx(math.hypot(d - near, h) - h)
    assert nesm(SQUARE, np.array([0.13, 0.0, h])) == pytest.approx(-(math.hypot(0.03, h) - h))
    assert nesm(SQUARE[:3], np.array([0.05, -0.05, h])) > 0  # a triangle holds it too
    assert math.isnan(nesm(SQUARE[:2], np.array([0.0, 0.0, h])))
    line = np.array([[0.0, 0.0, 0.0], [0.1, 0.0, 0.0], [0.2, 0.0, 0.0]])
    assert math.isnan(nesm(line, np.array([0.1, 0.05, h])))


def test_nesm_falls_as_the_ground_tilts():
    """The same square and body tilted uphill by a: the margin about the downhill edge
    shrinks with a (the static stability margin, seen from above, would not change as
    fast); at atan(d / h) the centre of mass is over that edge."""
    d, h = 0.1, 0.12

    def tilted(a):
        c, s = math.cos(a), math.sin(a)
        R = np.array([[1, 0, 0], [0, c, -s], [0, s, c]])  # about x: +y rises
        return nesm(SQUARE @ R.T, R @ np.array([0.0, 0.0, h]))

    margins = [tilted(math.radians(a)) for a in (0, 10, 20, 30)]
    assert margins == sorted(margins, reverse=True) and margins[-1] > 0
    assert tilted(math.atan(d / h)) == pytest.approx(0.0, abs=1e-12)
    assert tilted(math.atan(d / h) + 0.05) < 0


def test_the_centre_of_mass_is_odes():
    """From the logged skeleton and halves, the model's masses: ODE's own mass-weighted
    body positions, standing and mid-stride, within 2 mm (the links' capsules are
    modelled between the joint anchors)."""
    log, _ = run_walk(Walk(period=4, seconds=2.0))
    with SimRobot(P) as r:
        s = r.read_sensors()
        got = centre_of_mass(s.extra["skeleton"][None], s.extra["halves"][None], P)[0]
        bodies = [b for leg in r.model.legs for b in leg.bodies] + list(r.model.halves)
        masses = []
        for b in bodies:
            mass = ode.Mass()
            r.L.dBodyGetMass(b, ctypes.byref(mass))
            masses.append(mass.mass)
        assert sum(masses) == pytest.approx(P.total_mass)
        want = sum(m * np.array(r.L.dBodyGetPosition(b)[:3]) for m, b in zip(masses, bodies))
        assert got == pytest.approx(want / sum(masses), abs=0.002)
    com = centre_of_mass(log["skeleton"], log["halves"], P)
    assert np.abs(com[:, :2] - log["body"][:, :2]).max() < 0.02  # near the body centre


def test_the_joints_work_at_least_lifts_the_robot_up_the_ramp():
    """Positive work of the 19 joints (ODE's joint feedback x joint speed): rising as the
    walk goes on, more than the potential energy the robot gains on the ramp; without
    energy=True neither the work nor the cost of transport is logged."""
    w = Walk(
        period=4,
        seconds=12.0,
        terrain=Terrain("slope", 0, slope_deg=15),
        config=SimConfig(energy=True),
    )
    log, m = run_walk(w)
    work = log["work_j"]
    assert (np.diff(work) >= 0).all() and work[-1] > 0
    rise = log["body"][-1, 2] - log["body"][0, 2]
    assert rise > 0.1  # it is on the ramp by then
    assert m["energy_j"] > P.total_mass * P.gravity * rise
    assert 0.5 < m["specific_resistance"] < 10
    plain, m2 = run_walk(Walk(period=4, seconds=2.0))
    assert "work_j" not in plain and "specific_resistance" not in m2


def test_slope_metrics_of_a_made_up_walk():
    """Crossed when the body is clear past the ramp down; slid back by how far it fell
    below its furthest point on the ramps; the NESM only there."""
    y = np.concatenate(
        [np.linspace(0, 2.0, 100), np.linspace(2.0, 1.9, 10), np.linspace(1.9, 5.2, 100)]
    )
    log = {"body": np.stack([np.zeros_like(y), y, np.zeros_like(y)], axis=1)}
    nesm_all = np.where(y < SLOPE_RUN_IN, -1.0, 0.01)
    m = slope_metrics(log, nesm_all, 0.02)
    assert m["slope_crossed"] and m["slide_back_m"] == pytest.approx(0.1)
    assert m["slope_nesm_min_m"] == 0.01 and m["slope_nesm_unstable"] == 0.0
    assert m["slope_time_s"] == pytest.approx(
        (np.flatnonzero(y > 4.9)[0] - np.flatnonzero(y >= 0.5)[0]) * 0.02
    )
    stuck = slope_metrics({"body": log["body"][:100]}, nesm_all[:100], 0.02)
    assert not stuck["slope_crossed"] and stuck["slope_time_s"] is None


def test_the_oracle_sets_the_gait_where_the_ground_changes():
    """The paper's hand schedule on the course: tripod on the granite, the transition
    gait from the step the body is over the gravel; only on outdoor ground, host walks."""
    w = Walk(
        period=4,
        seconds=26.0,
        terrain=Terrain("course", 1),
        ground_gaits=tuple(PAPER_GAITS.items()),
    )
    log, _ = run_walk(w)
    y, p = log["body"][:, 1], log["period"]
    on_gravel = np.flatnonzero(y >= 2.0)
    assert len(on_gravel) and (p[: on_gravel[0]] == 4).all()
    assert (p[on_gravel[0] + 1 :] == 6).all()
    for bad in (
        dict(terrain=Terrain("rough", 1)),
        dict(terrain=Terrain("course", 1), controller="bus"),
    ):
        with pytest.raises(ValueError, match="ground_gaits"):
            Walk(ground_gaits=tuple(PAPER_GAITS.items()), **bad)
    with pytest.raises(ValueError, match="missing: grass, gravel, ramp, tile"):
        Walk(terrain=Terrain("course", 1), ground_gaits=(("granite", 4),))


def test_course_configs_name_every_way_of_choosing_the_gait():
    w = walk_from_config(config("paper", 7, heading_hold=True))
    assert w.terrain.kind == "course" and w.route is not None and w.ground_gaits
    assert w.params.heading_hold and w.pose_fix_s == 1.0 and w.config.energy
    assert w.params.nav_arrive < ROUTE_TOLERANCE  # it arrives inside what it is judged by
    assert walk_from_config(config("wave-slow", 7)).period == 9 and len(VARIANTS) == 7
    assert walk_from_config(config("auto", 7)).params.auto_gait
    with pytest.raises(ValueError, match="gait choice"):
        config("hopping", 1)


def test_hexapod_course_reports_the_course(tmp_path, capsys):
    """A short course walk as a user runs it: the report, its timeline, the JSON."""
    out = tmp_path / "c"
    assert (
        main(["course", "--seconds", "12", "--seed", "2", "--gait", "paper", "--out", str(out)])
        == 0
    )
    text = capsys.readouterr().out
    assert "then the gait by the ground" in text and "course  " in text and "not completed" in text
    assert (out / "course.png").stat().st_size > 0 and (out / "path.png").exists()
    assert main(["course", "--seconds", "12", "--gait", "tetrapod", "--out", "", "--json"]) == 0
    m = json.loads(capsys.readouterr().out)["results"]
    assert m["course_completed"] is False and m["segment_time_s"]["granite"] > 9
    with pytest.raises(SystemExit, match="2"):
        main(["course", "--gait", "hop"])


def test_a_walk_can_end_with_its_route():
    """end_with_route: a second after the navigator arrives the walk is over; the
    metrics are those of the steps walked."""
    w = Walk(period=4, seconds=60.0, route=((0.0, 0.6),), end_with_route=True, pose_fix_s=0.5)
    log, m = run_walk(w)
    arrived = m["route_time_s"]
    assert m["route_reached"] and arrived is not None
    assert log["t"][-1] == pytest.approx(arrived + 1.0, abs=0.021) and len(log["t"]) < 3000
    assert np.isfinite(log["t"]).all() and m["window_s"][1] == log["t"][-1]
    with pytest.raises(ValueError, match="end_with_route"):
        Walk(end_with_route=True)


def test_sensing_metrics_of_a_made_up_walk():
    """Across the course's granite onto its gravel (at y = 2 m): cycles sensed firm, then
    gravel one cycle late; the period changes to the gravel's 1.5 tripod cycles after the
    body reached it."""
    L = gait_period(4)
    n = 10 * L
    y = np.linspace(1.5, 2.5, n)
    body = np.stack([np.zeros(n), y, np.zeros(n)], axis=1)
    onto = int(np.flatnonzero(y >= 2.0)[0])
    feat = np.zeros((n, 3))
    terrain = np.zeros(n, np.int8)
    for c in range(1, 10):  # a cycle ends every L steps: its features and class from then
        k = c * L
        feat[k:] = c
        terrain[k:] = TERRAIN_GRAVEL if k > onto + L else TERRAIN_FIRM
    period = np.where(np.arange(n) >= onto + int(1.5 * L), P.gait_gravel, 4)
    log = {"body": body, "terrain_features": feat, "terrain": terrain, "period": period}
    course = Terrain("course", 0)
    m = sensing_metrics(log, [course.segment_at(x, y) for x, y in body[:, :2]], P)
    ends = [c * L for c in range(1, 10)]
    wrong = sum(1 for k in ends if onto <= k <= onto + L)  # gravel under it, firm sensed
    assert m["classification_accuracy"] == pytest.approx(1 - wrong / len(ends))
    assert m["switch_latency_cycles"] == pytest.approx(int(1.5 * L) / L)
    assert m["switches_missed"] == 0 and sum(m["confusion"]["gravel"].values()) > 0
    # switched a cycle before the body got there: on time, 0 (such entries were left out)
    log["period"] = np.where(np.arange(n) >= onto - L, P.gait_gravel, 4)
    early = sensing_metrics(log, [course.segment_at(x, y) for x, y in body[:, :2]], P)
    assert early["switch_latency_cycles"] == 0.0
