"""Obstacles, the IR sensors and avoidance (ours; docs/spec.md section 14): the sensor's
curve and its traps, the rays against placed obstacles, the seeded placement, collisions
counted for links and body but not feet, and the avoidance reflex in the core: C and
reference bit for bit, its turn, its stop and its hysteresis."""

import math

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from hexapod import Params, reference
from hexapod.params import FLAG_AVOID, FLAG_STALL, NAV_ARRIVED, NLEGS, PMAX
from hexapod.sim import SimRobot, Terrain, ir
from hexapod.sim.terrain import OBSTACLE_CLEAR, Obstacle
from hexapod.walks import Walk
from tests.builds import _core

P = Params()
LOAD = P.leg_load
AVOID = P.replace(pose=True, nav=True, avoid=True)
ROUTE = ((0.0, 1.5), (1.5, 1.5), (1.5, 3.0))


def post(x, y, r=0.03):
    return Obstacle("post", x, y, r, r, 0.3, 0.0)


# --- the sensor ------------------------------------------------------------------------
def test_the_curve_meets_the_datasheet_and_folds_back_below_4_cm():
    assert ir.volts(0.05) == pytest.approx(2.3, abs=0.02)
    assert ir.volts(0.30) == pytest.approx(0.4, abs=0.01)
    assert ir.volts(0.02) < ir.volts(0.04) > ir.volts(0.05)  # the peak at 4 cm
    # the trap: 2 cm reads as about 8 cm
    assert 70 <= ir.reading_mm(0.02) <= 90


@pytest.mark.parametrize("d", np.linspace(0.04, 0.30, 27))
def test_in_range_a_reading_is_the_distance_within_the_adcs_step(d):
    step_mm = 10 * ir.FIT_A * (ir.ADC_REF / ir.ADC_MAX) / ir.volts(d) ** 2  # dd/dV x 1 LSB
    assert abs(ir.reading_mm(d) - 1000 * d) <= step_mm / 2 + 0.5


@pytest.mark.parametrize("d", [0.32, 0.4, math.inf])
def test_beyond_the_range_it_reads_nothing(d):
    assert ir.reading_mm(d) == ir.NOTHING
    assert np.isnan(ir.metres([ir.reading_mm(d)])[0])


# --- the rays ----------------------------------------------------------------------------
def ir_true(terrain, params=P):
    with SimRobot(params, terrain) as robot:
        s = robot.read_sensors()
        return s.extra["ir_true"], s.ir


@pytest.mark.parametrize(
    "where, leg",
    [((0.35, 0.0), 1), ((-0.35, 0.0), 4), ((0.3, 0.35), 0), ((-0.3, 0.35), 3), ((0.3, -0.35), 2)],
    ids=["right", "left", "right-front", "left-front", "right-hind"],
)
def test_a_post_is_seen_by_its_legs_sensor_alone_at_its_distance(where, leg):
    true, seen = ir_true(Terrain(placed=(post(*where),)))
    hip = np.array([0.07 if leg < 3 else -0.07, 0.15 * (1 - leg % 3), 0.0])
    d = ir.directions([1, 1, 1, -1, -1, -1])[leg]
    # the ray meets the post's circle: |hip + t d - c| = r, nearest t
    c = np.array([*where, 0.0]) - hip
    b = d @ c
    expect = b - math.sqrt(b * b - (c @ c - 0.03**2))
    assert true[leg] == pytest.approx(expect, abs=2e-3)  # the body sits lower than built
    others = np.delete(np.arange(NLEGS), leg)
    assert np.isinf(true[others]).all() and np.isnan(seen[others]).all()
    # within 4 sigma of the noise and one ADC step, in metres at this distance
    dd_dv = (100 * true[leg] + ir.FIT_B) ** 2 / ir.FIT_A / 100
    assert abs(seen[leg] - true[leg]) <= (4 * ir.NOISE_V + ir.ADC_REF / ir.ADC_MAX) * dd_dv


def test_on_flat_ground_without_obstacles_nothing_is_seen_not_even_the_robot():
    true, seen = ir_true(Terrain(), AVOID)
    assert np.isinf(true).all() and np.isnan(seen).all()


def test_without_obstacles_or_avoidance_the_robot_has_no_ir():
    with SimRobot(P, Terrain()) as robot:
        s = robot.read_sensors()
        assert s.ir is None and "ir_true" not in s.extra and "collision" not in s.extra


# --- placement ---------------------------------------------------------------------------
@pytest.mark.parametrize("seed", range(5))
def test_obstacles_are_seeded_and_keep_clear_of_the_start_and_the_waypoints(seed):
    t = Terrain("rough", seed, obstacles=8, along=ROUTE)
    obs = t.obstacle_list()
    assert len(obs) == 8 and obs == Terrain("rough", seed, obstacles=8, along=ROUTE).obstacle_list()
    for o in obs:
        for x, y in ((0.0, 0.0), *ROUTE):
            assert math.hypot(o.x - x, o.y - y) - o.radius >= OBSTACLE_CLEAR
    # the ground of the seed is the ground without them
    assert np.array_equal(t.cells(), Terrain("rough", seed).cells())


def test_an_outline_is_a_boxs_corners_or_four_points_round_a_post():
    box = Obstacle("box", 1.0, 2.0, 0.2, 0.1, 0.1, math.pi / 2)  # turned: 0.1 across, 0.2 along y
    xs, ys = np.array(box.outline()).T
    assert np.allclose(sorted(xs), [0.95, 0.95, 1.05, 1.05])
    assert np.allclose(sorted(ys), [1.9, 1.9, 2.1, 2.1])
    assert np.allclose(np.hypot(*(np.array(post(1.0, 2.0, 0.04).outline()) - (1.0, 2.0)).T), 0.04)


def test_a_repeated_waypoint_places_obstacles_like_none():
    twice = Terrain(obstacles=4, along=((0.0, 1.5), (0.0, 1.5), (1.5, 1.5)))
    once = Terrain(obstacles=4, along=((0.0, 1.5), (1.5, 1.5)))
    assert twice.obstacle_list() == once.obstacle_list()


def test_too_many_obstacles_or_too_short_a_route_is_refused():
    with pytest.raises(ValueError, match="0..64"):
        Terrain(obstacles=65)
    with pytest.raises(ValueError, match="too short"):
        Terrain(obstacles=1, along=((0.0, 0.3),)).obstacle_list()


def test_a_walk_lines_its_route_with_the_obstacles():
    w = Walk(terrain=Terrain(obstacles=3), route=ROUTE)
    assert w.terrain.along == ROUTE


def test_with_the_map_it_walks_round_a_box_under_its_sensors_it_walks_over_without(walked):
    """A 6 cm box on the way, under the rays (at the hips, 11 cm): no sensor sees it.
    Without the map the body passes over it; with the terrain's obstacles given as a
    map it goes round, the body kept avoid_radius off the box, and arrives."""
    box = Obstacle("box", 0.0, 0.7, 0.16, 0.16, 0.06, 0.0)
    par = AVOID.replace(avoid_memory=True, avoid_plan=True)
    least = {}
    for known in (False, True):
        w = Walk(
            period=4,
            seconds=30,
            terrain=Terrain(placed=(box,)),
            params=par,
            route=((0.0, 1.4),),
            pose_fix_s=1.0,
            known_obstacles=known,
            end_with_route=True,
        )
        log, m = walked(w)
        assert m["route_reached"] and not np.isfinite(log["ir"]).any()
        least[known] = np.hypot(log["body"][:, 0] - box.x, log["body"][:, 1] - box.y).min()
    assert least[False] < 0.05 and least[True] > par.avoid_radius


def test_a_map_of_the_obstacles_needs_the_memory_fits_in_32_points_and_is_whole_mm_on_the_m3():
    par = AVOID.replace(avoid_memory=True)
    with pytest.raises(ValueError, match="needs avoid_memory"):
        Walk(params=AVOID, route=ROUTE, terrain=Terrain(obstacles=2), known_obstacles=True)
    with pytest.raises(ValueError, match="8 obstacles at most"):
        Walk(params=par, route=ROUTE, terrain=Terrain(obstacles=9), known_obstacles=True)
    w = Walk(params=par, route=ROUTE, terrain=Terrain(obstacles=8), known_obstacles=True)
    assert len(w.obstacle_map()) == 32
    fw = Walk(
        params=par, route=ROUTE, terrain=w.terrain, known_obstacles=True, controller="firmware"
    )
    mm = np.array(fw.obstacle_map()) * 1000.0
    assert np.array_equal(mm, np.round(mm)) and np.allclose(
        mm / 1000.0, w.obstacle_map(), atol=5e-4
    )


def test_avoidance_without_a_route_is_refused():
    with pytest.raises(ValueError, match="needs a route"):
        Walk(params=AVOID)


def test_over_the_bus_the_ir_readings_are_the_simulations(walked):
    """The node carries each sensor's reading in whole mm: what the controller gets over
    the bus is what the simulation's sensor read, to the bit, wherever a read arrived."""
    near = Terrain(placed=(post(0.3, 0.35), post(-0.35, 0.1), post(0.33, 0.6)))
    w = Walk(period=5, seconds=6, terrain=near, route=ROUTE, controller="bus")
    log, m = walked(w)
    assert "collisions" in m
    seen, sim = log["ir"], log["ir_sim"]
    assert np.isfinite(sim).sum() > 20  # it saw something
    assert np.array_equal(seen, sim, equal_nan=True)


# --- collisions --------------------------------------------------------------------------
def test_a_post_in_the_path_is_a_collision_and_a_low_board_under_the_feet_is_not(walked):
    """Straight ahead (no route): a post in front of the body is hit; a 1 cm board that
    the feet walk onto touches nothing but the feet."""
    hit = Walk(period=4, seconds=6, terrain=Terrain(placed=(post(0.0, 0.45, 0.04),)))
    _, m = walked(hit)
    assert m["collisions"] >= 1 and m["collision_s"] > 0.5
    board = Obstacle("box", 0.0, 0.5, 0.6, 0.4, 0.01, 0.0)
    _, m = walked(Walk(period=4, seconds=6, terrain=Terrain(placed=(board,))))
    assert m["collisions"] == 0


# --- avoidance in the core ---------------------------------------------------------------
def navigate(ctl, steps, ir_rows, held=False, points=None):
    """The route 5 m ahead with these IR rows; held: the fix says every step that the
    robot has neither moved nor turned (taken at a step before the route begins);
    points: a map given as the route begins."""
    load = [LOAD] * 6
    for _ in range(600):
        ctl.step(load, 0, 0, math.nan)
    ctl.set_pose_fix(0.0, 0.0, 0.0)
    if held:
        ctl.step(load, 0, 0, math.nan)
    ctl.set_route([(0.0, 5.0)])
    if points is not None:
        ctl.set_obstacles(points)
    out = []
    for k in range(steps):
        if held:
            ctl.set_pose_fix(0.0, 0.0, 0.0)
        out.append(ctl.step(load, 0, 0, math.nan, ir=ir_rows[k]))
    return out


reading = st.one_of(
    st.floats(0.0, 0.5), st.just(math.nan), st.just(math.inf), st.just(-1.0), st.just(0.0)
)


@pytest.mark.needs_c
@settings(max_examples=15, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.integers(0, 2**32 - 1), st.integers(1, PMAX), st.booleans(), st.integers(0, 2))
def test_avoidance_c_equals_reference(seed, period, crab, memory):
    """memory: 0 the reflex alone, 1 with the memory, 2 and the plan."""
    rng = np.random.default_rng(seed)
    rows = rng.uniform(0.0, 0.4, (300, NLEGS))
    rows[rng.random(rows.shape) < 0.5] = np.nan
    rows[rng.random(rows.shape) < 0.05] = -1.0
    par = AVOID.replace(nav_crab=crab, avoid_memory=memory > 0, avoid_plan=memory == 2)
    a = navigate(_core.Controller(par, period), 300, rows)
    b = navigate(reference.Controller(par, period), 300, rows)
    assert a == b


@pytest.mark.needs_c
@settings(max_examples=15, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.integers(0, 2**32 - 1), st.integers(1, PMAX), st.booleans(), st.integers(0, 32))
def test_a_map_c_equals_reference(seed, period, crab, n):
    """The plan and the memory over a map of n points on and beside the way, and what
    the IR sees besides."""
    rng = np.random.default_rng(seed)
    rows = rng.uniform(0.0, 0.4, (300, NLEGS))
    rows[rng.random(rows.shape) < 0.7] = np.nan
    points = np.column_stack([rng.uniform(-1.0, 1.0, n), rng.uniform(0.0, 3.0, n)])
    par = AVOID.replace(nav_crab=crab, avoid_memory=True, avoid_plan=True)
    a = navigate(_core.Controller(par, period), 300, rows, points=points)
    b = navigate(reference.Controller(par, period), 300, rows, points=points)
    assert a == b


@pytest.mark.needs_c
@pytest.mark.parametrize("crab", [False, True])
@pytest.mark.parametrize("ahead", [0.6, 0.9])
def test_round_a_post_dead_ahead_c_equals_reference(ahead, crab):
    """A post's outline on the way: the two sides tie, then each turns the better by a
    step or two as the robot moves (where the plan's hysteresis decides)."""
    points = [(0.03, ahead), (0.0, ahead + 0.03), (-0.03, ahead), (0.0, ahead - 0.03)]
    par = AVOID.replace(nav_crab=crab, avoid_memory=True, avoid_plan=True)
    nothing = np.full((900, NLEGS), np.nan)
    a = navigate(_core.Controller(par, 5), 900, nothing, points=points)
    b = navigate(reference.Controller(par, 5), 900, nothing, points=points)
    assert a == b


def test_a_map_is_refused_without_the_memory_or_past_its_size_and_changes_nothing(core):
    par = AVOID.replace(avoid_memory=True, avoid_plan=True)
    with pytest.raises(ValueError, match="avoid_memory"):
        core.Controller(AVOID, 5).set_obstacles([(0.0, 1.0)])
    ctl = core.Controller(par, 5)
    for bad, why in (
        ([(0.0, 1.0)] * 33, "0 to 32"),
        ([(math.nan, 1.0)], "finite"),
        ([(0.0, 2e6)], "finite"),
        ([(0.0, 1.0, 2.0)], r"\(x, y\)"),
        ("a", "points in metres"),
    ):
        with pytest.raises(ValueError, match=why):
            ctl.set_obstacles(bad)
    rows = np.full((200, NLEGS), np.nan)
    assert navigate(ctl, 200, rows) == navigate(core.Controller(par, 5), 200, rows)


def test_with_a_map_it_turns_round_a_post_it_has_not_seen_and_forgets_it_on_an_empty_one(core):
    """A post's outline 1 m ahead, the IR seeing nothing: it detours (HX_FLAG_AVOID, to
    the left, the first side); given [] after the map, it walks as with none."""
    par = AVOID.replace(avoid_memory=True, avoid_plan=True)
    outline = [(0.03, 1.0), (0.0, 1.03), (-0.03, 1.0), (0.0, 0.97)]
    nothing = np.full((400, NLEGS), np.nan)
    out = navigate(core.Controller(par, 5), 400, nothing, points=outline)
    assert all(o.flags & FLAG_AVOID for o in out[100:]) and out[-1].pose[2] > 0.1
    ctl = core.Controller(par, 5)
    ctl.set_obstacles(outline)
    assert navigate(ctl, 400, nothing, points=[]) == navigate(core.Controller(par, 5), 400, nothing)


def test_the_map_is_kept_beside_the_ring_never_written_over():
    """The reference's state: hits at every sensor, more than the ring holds; the map
    is as it was given (C: test_a_map_c_equals_reference)."""
    from hexapod.reference import hx_nav

    ctl = reference.Controller(AVOID.replace(avoid_memory=True, avoid_plan=True), 5)
    outline = [(0.03, 1.0), (0.0, 1.03), (-0.03, 1.0), (0.0, 0.97)]
    hits = np.random.default_rng(1).uniform(0.05, 0.25, (200, NLEGS))
    navigate(ctl, 200, hits, points=outline)
    s = ctl._st
    assert len(s.obst) == hx_nav.OBST_MAX and s.map == outline


def rows_of(*readings):
    """One row per reading: (right, left) nearest distances (m; None: nothing)."""
    out = np.full((len(readings), NLEGS), np.nan)
    for k, (r, left) in enumerate(readings):
        if r is not None:
            out[k, 0] = r
        if left is not None:
            out[k, 4] = left
    return out


def test_it_turns_away_from_the_near_side_and_stops_close(core):
    n = 200
    out = navigate(core.Controller(AVOID, 5), n, rows_of(*[(0.15, None)] * n))
    assert all(o.flags & FLAG_AVOID for o in out)
    assert out[-1].command[2] > 0  # obstacle on the right: turn left
    out = navigate(core.Controller(AVOID, 5), n, rows_of(*[(None, 0.15)] * n))
    assert out[-1].command[2] < 0
    # both near: away from the nearer (the left); below avoid_stop no forward speed
    out = navigate(core.Controller(AVOID, 5), n, rows_of(*[(0.2, 0.05)] * n))
    assert out[-1].command[2] < 0 and out[-1].command[1] == 0.0
    # in between, part of the speed: less than with nothing seen
    clear = navigate(core.Controller(AVOID, 5), n, rows_of(*[(None, None)] * n))
    half = navigate(core.Controller(AVOID, 5), n, rows_of(*[(0.14, None)] * n))
    assert 0.0 < half[-1].command[1] < clear[-1].command[1]


def test_crabbing_it_steps_aside_keeping_its_heading(core):
    """Walking forwards (the route ahead), a post seen by the right front sensor: no
    turn, the speed into it turned to the left; posts seen by the middle sensors (across
    the way) change next to nothing; one touching the left front (at avoid_stop): all of
    the speed into it turned along it, ahead and to the right."""
    par = AVOID.replace(nav_crab=True)
    n = 200
    clear = navigate(core.Controller(par, 5), n, np.full((n, NLEGS), np.nan))[-1].command
    rows = np.full((n, NLEGS), np.nan)
    rows[:, 0] = 0.15
    out = navigate(core.Controller(par, 5), n, rows)
    c = out[-1].command
    assert all(o.flags & FLAG_AVOID for o in out) and abs(c[2]) < 0.01  # turning: 0.18
    assert c[0] < -0.01 and 0.0 < c[1] < clear[1]  # aside to the left, slower ahead
    rows = np.full((n, NLEGS), np.nan)
    rows[:, 1] = rows[:, 4] = 0.15
    assert navigate(core.Controller(par, 5), n, rows)[-1].command == pytest.approx(clear, abs=1e-4)
    rows = np.full((n, NLEGS), np.nan)
    rows[:, 3] = par.avoid_stop  # left front, touching: along it, ahead and right
    c = navigate(core.Controller(par, 5), n, rows)[-1].command
    assert c[0] > 0.01 and c[0] == pytest.approx(c[1])


def test_hysteresis_enters_below_near_and_leaves_beyond_clear(core):
    seq = [(0.19, None), (0.24, None), (0.25, None), (0.27, None), (0.22, None)]
    out = navigate(core.Controller(AVOID, 5), len(seq), rows_of(*seq))
    avoiding = [bool(o.flags & FLAG_AVOID) for o in out]
    assert avoiding == [True, True, True, False, False]


def test_off_it_ignores_the_ir(core):
    rows = rows_of(*[(0.05, 0.05)] * 50)
    par = AVOID.replace(avoid=False)
    a = navigate(core.Controller(par, 5), 50, rows)
    b = navigate(core.Controller(par, 5), 50, np.full((50, NLEGS), np.nan))
    assert a == b and not any(o.flags & FLAG_AVOID for o in a)


def test_with_memory_it_walks_round_a_post_after_the_sensors_lose_it(core):
    """The right front sensor sees a post at 0.2 m for 20 steps, then nothing: the reflex
    alone lets go as the reading does and walks straight on into it; with the memory it
    keeps away from the remembered point (a detour to the left, HX_FLAG_AVOID) and walks
    the route's way again only once the point is behind it."""
    n = 120
    rows = np.full((n, NLEGS), np.nan)
    rows[:20, 0] = 0.2
    reflex = navigate(core.Controller(AVOID, 5), n, rows)
    memory = navigate(core.Controller(AVOID.replace(avoid_memory=True), 5), n, rows)
    assert not any(o.flags & FLAG_AVOID for o in reflex[30:])
    assert abs(reflex[40].command[2]) < 1e-3
    assert all(o.flags & FLAG_AVOID for o in memory[:40]) and memory[40].command[2] > 0.05
    ctl = core.Controller(AVOID.replace(avoid_memory=True), 5)
    out = navigate(ctl, 2000, np.vstack([rows, np.full((1880, NLEGS), np.nan)]))
    assert not out[-1].flags & FLAG_AVOID  # past it: the route's way
    assert abs(out[-1].pose[0]) < 0.3 and out[-1].pose[1] > 1.0  # and back on the route


def test_with_memory_a_robot_stopped_by_what_it_sees_and_held_is_a_stall(core):
    """Both sides nearer than avoid_stop: no speed asked, a turn away; held where it is
    (the fix says every step that it has neither moved nor turned). While it avoids, a
    window is stall_window long whatever speed it asks (a detour is judged by the way
    walked or turned), so the first window's end is a stall, not never."""
    par = AVOID.replace(avoid_memory=True)
    out = navigate(core.Controller(par, 5), 400, rows_of(*[(0.05, 0.06)] * 400), held=True)
    assert out[100].flags & FLAG_AVOID and out[100].command[1] == 0.0
    stalls = [k for k, o in enumerate(out) if o.flags & FLAG_STALL]
    assert stalls and stalls[0] == round(par.stall_window / par.dt) - 1


def walk_to_a_cup(core, plan, steps=6000):
    """The navigator, on its own estimate, to (0, 2.5) past a cup given as a map across
    its way (its bottom 1.2 m ahead, 1.2 m wide, its sides 0.7 m long, open towards the
    robot), the IR seeing nothing: (arrived, least distance to a point)."""
    ctl = core.Controller(AVOID.replace(avoid_memory=True, avoid_plan=plan), 5)
    for _ in range(600):
        ctl.step([LOAD] * 6, 0, 0, math.nan)
    ctl.set_pose_fix(0.0, 0.0, 0.0)
    ctl.set_route([(0.0, 2.5)])
    cup = [(x / 10, 1.2) for x in range(-6, 7)]
    cup += [(sx * 0.6, y / 10) for sx in (-1, 1) for y in range(5, 12)]
    ctl.set_obstacles(cup)
    pts, least = np.array(cup), math.inf
    for _ in range(steps):
        o = ctl.step([LOAD] * 6, 0, 0, math.nan, ir=[math.nan] * 6)
        least = min(least, float(np.min(np.hypot(*(pts - o.pose[:2]).T))))
        if o.nav_state == NAV_ARRIVED:
            return True, least
    return False, least


def test_with_the_plan_it_walks_round_a_cup_the_memory_walks_through(core):
    """The memory's ways turn at most 90 deg, and inside the cup none is free: it takes
    the one blocked furthest ahead, through the points (at 0.03 m of one, 2026-12-25).
    The plan goes round the cup's side and keeps avoid_radius off every point but for the
    grid's coarseness (0.34 m)."""
    arrived, least = walk_to_a_cup(core, plan=True)
    assert arrived and least > AVOID.avoid_radius - 0.05
    arrived, least = walk_to_a_cup(core, plan=False)
    assert least < 0.1


def test_the_plan_counts_king_moves_to_the_waypoint_round_its_walls():
    """The reference's search, the robot 2 m before its waypoint and a kept point half
    way: each cell's steps are the king's-move distance to the waypoint's cell, the cells
    whose centre lies within 0.30 m of the point (avoid_radius 0.32 m in whole quarter
    cells) are walls, and a cell right behind them, seen from the waypoint, takes the
    step round."""
    from hexapod.reference import hx_nav

    ctl = reference.Controller(AVOID.replace(avoid_memory=True, avoid_plan=True), 5)
    s = ctl._st
    s.pose, s.route, s.route_i = [0.05, 0.05, 0.0], [0.05, 2.05], 0
    s.obst = [(0.0, 1.0)]  # a cell's corner
    hx_nav._plan(s)
    n = hx_nav.PLAN_N
    d = np.array(s.plan_d).reshape(n, n)  # [y, x]

    def cell(v, axis):
        return hx_nav._quarters(v) // 4 - s.plan_o[axis]

    gx, gy, ry = cell(0.05, 0), cell(2.05, 1), cell(0.05, 1)
    assert s.plan_ok and gy - ry == 20 and d[gy, gx] == 0
    assert (d == hx_nav._PLAN_WALL).sum() == 32
    assert d[ry, gx] == 20 and d[0, 0] == max(gx, gy)  # round the wall, or free
    wall = cell(1.0, 1)
    assert d[wall - 4, gx] == gy - (wall - 4) + 1  # just behind it: one step more


@pytest.mark.parametrize("right_steps, side", [(39, 1), (38, 1), (37, -1)])
def test_the_plan_takes_the_other_side_only_if_it_is_two_steps_better(right_steps, side):
    """The reference's choice between the two ways square to the look-ahead's, the last
    detour to the left: the left way's end 40 steps from the waypoint, the right's
    right_steps, every other cell 60. The right is taken only at PLAN_SWITCH (2) fewer
    steps, so that two near ties do not make it dither from side to side."""
    from hexapod.reference import hx_nav

    ctl = reference.Controller(AVOID.replace(avoid_memory=True, avoid_plan=True), 5)
    s = ctl._st
    s.pose, s.obst_side = [0.05, 0.05, 0.0], 1
    n = hx_nav.PLAN_N
    s.plan_o = [hx_nav._quarters(0.05) // 4 - n // 2] * 2
    s.plan_d = [60] * (n * n)

    def put(x, y, steps):
        cx = hx_nav._quarters(x) // 4 - s.plan_o[0]
        cy = hx_nav._quarters(y) // 4 - s.plan_o[1]
        s.plan_d[cy * n + cx] = steps

    look = AVOID.avoid_look
    put(0.05 - look, 0.05, 40)  # ahead is +y: the left way ends at -x
    put(0.05 + look, 0.05, right_steps)
    j, ok = hx_nav._planned(s, [], 0.0, 1.0, look, 0.0, 1.0)
    assert ok and j == 6 * side and s.obst_side == side


def test_the_memory_keeps_its_last_hits_and_merges_near_ones():
    """The reference's ring: HX_OBST_MAX points at most, the oldest written over;
    a hit within 4 cm of a kept one is not kept again."""
    from hexapod.reference import hx_nav

    ctl = reference.Controller(AVOID.replace(avoid_memory=True), 5)
    s = ctl._st  # the state itself: the ring is not an output
    for k in range(hx_nav.OBST_MAX + 5):
        s.pose = [0.1 * k, 0.0, 0.0]
        hx_nav._remember(s, [0.2, math.nan, math.nan, math.nan, math.nan, math.nan])
    assert len(s.obst) == hx_nav.OBST_MAX and s.obst_next == 5
    assert s.obst[0][0] == pytest.approx(0.1 * hx_nav.OBST_MAX + 0.07 + 0.2 * math.sqrt(0.5))
    s.pose[0] += 0.02
    hx_nav._remember(s, [0.2, math.nan, math.nan, math.nan, math.nan, math.nan])
    assert s.obst_next == 5


def test_avoidance_needs_the_navigator():
    with pytest.raises(ValueError, match="needs nav"):
        P.replace(avoid=True).validate()
    with pytest.raises(ValueError, match="avoid_stop < avoid_near <= avoid_clear"):
        AVOID.replace(avoid_near=0.3, avoid_clear=0.25).validate()
    with pytest.raises(ValueError, match="needs avoid"):
        P.replace(pose=True, nav=True, avoid_memory=True).validate()
    with pytest.raises(ValueError, match="needs avoid_memory"):
        AVOID.replace(avoid_plan=True).validate()
    with pytest.raises(ValueError, match="avoid_radius"):
        AVOID.replace(avoid_radius=-0.1).validate()
