"""The pose estimate (ours; docs/spec.md section 14): C and reference bit for bit under
random forces, IMU readings, commands, gait switches and outside fixes; bad fixes
refused with nothing changed; off, it is all zeros; on static loads it inverts the
stride the controller commands; in the simulation, its drift per metre walked."""

import math

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from hexapod import Params, reference
from hexapod.params import (
    FLAG_STALL,
    FLAG_WAYPOINT,
    NAV_ARRIVED,
    NAV_BACKING,
    NAV_GAVE_UP,
    NAV_GOING,
    NAV_OFF,
    NAV_WAVE,
    NLEGS,
    PMAX,
)
from hexapod.sim import Terrain
from hexapod.sim.metrics import body_velocity, stride_fit
from hexapod.walks import Walk
from tests.builds import _core

P = Params()
LOAD = P.leg_load
STEPS = 300
value = st.floats(allow_nan=True, allow_infinity=True)


@st.composite
def case(draw):
    """Params with the estimate on (and the body feedback at random), a start period,
    per step: forces (some missing or light), an IMU row (some readings bad), maybe a
    command, a gait switch, a fix (some out of range)."""
    par = P.replace(
        pose=True,
        heading_hold=draw(st.booleans()),
        level=draw(st.booleans()),
        feedback=draw(st.booleans()),
        pose_stride_x=draw(st.floats(0.5, 1.5)),
        pose_stride_y=draw(st.floats(0.5, 1.5)),
    )
    rng = np.random.default_rng(draw(st.integers(0, 2**32 - 1)))
    forces = rng.uniform(0.0, 2.5 * LOAD, (STEPS, NLEGS))
    forces[rng.random(forces.shape) < 0.2] = 0.1 * LOAD  # light: not down
    forces[rng.random(forces.shape) < 0.03] = np.nan
    t = np.arange(STEPS) * P.dt
    imu = np.stack([0.05 * np.sin(3 * t), 0.04 * np.cos(2 * t), 3.1 * np.sin(0.4 * t)], axis=1)
    imu[rng.random(STEPS) < 0.05, 2] = np.nan
    events = draw(
        st.dictionaries(
            st.integers(0, STEPS - 1),
            st.one_of(
                st.tuples(st.just("fix"), value, value, value),
                st.tuples(st.just("fix"), st.floats(-50, 50), st.floats(-50, 50), st.floats(-7, 7)),
                st.tuples(st.just("period"), st.integers(1, PMAX)),
                st.tuples(
                    st.just("command"),
                    st.floats(-0.3, 0.3),
                    st.floats(-0.3, 0.3),
                    st.floats(-2.0, 2.0),
                ),
            ),
            max_size=8,
        )
    )
    return par, draw(st.integers(1, PMAX)), forces, imu, events


def walk_through(ctl, forces, imu, events):
    """Step by step with the events applied; [StepOutput], [whether each fix was taken]."""
    outs, taken = [], []
    for k in range(len(forces)):
        e = events.get(k)
        if e and e[0] == "fix":
            try:
                ctl.set_pose_fix(*e[1:])
                taken.append(True)
            except ValueError:
                taken.append(False)
        elif e and e[0] == "period":
            ctl.set_period(e[1])
        elif e:
            ctl.set_command(*e[1:])
        outs.append(ctl.step(forces[k], *imu[k]))
    return outs, taken


@pytest.mark.needs_c
@settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(case())
def test_c_equals_reference_under_random_input_and_fixes(c):
    par, p0, forces, imu, events = c
    a, fixes_a = walk_through(_core.Controller(par, p0), forces, imu, events)
    b, fixes_b = walk_through(reference.Controller(par, p0), forces, imu, events)
    assert fixes_a == fixes_b
    for k, (x, y) in enumerate(zip(a, b)):
        assert np.array_equal(np.array(x.pose).view(np.int64), np.array(y.pose).view(np.int64)), k
        assert x == y, k
    pose = np.array([o.pose for o in a])
    assert np.isfinite(pose).all() and (np.abs(pose[:, 2]) <= math.pi).all()


@pytest.mark.parametrize(
    "fix",
    [(math.nan, 0, 0), (0, math.inf, 0), (1.1e6, 0, 0), (0, 0, 7.0), (0, 0, -math.inf)],
    ids=["nan-x", "inf-y", "far", "yaw-7", "yaw-inf"],
)
def test_a_bad_fix_is_refused_and_changes_nothing(core, fix):
    par = P.replace(pose=True)
    a, b = core.Controller(par, 5), core.Controller(par, 5)
    for _ in range(20):
        a.step([LOAD] * 6, 0, 0, 0.1)
        b.step([LOAD] * 6, 0, 0, 0.1)
    with pytest.raises(ValueError, match="pose fix"):
        a.set_pose_fix(*fix)
    for _ in range(20):
        assert a.step([LOAD] * 6, 0, 0, 0.1) == b.step([LOAD] * 6, 0, 0, 0.1)


def test_off_it_is_zeros(core):
    run = core.Controller(P, 5).run(np.full((200, NLEGS), LOAD), imu=np.full((200, 3), 0.3))
    assert not run["pose"].any()


POSE = P.replace(pose=True)


def static_run(core, command, imu=None, steps=1500, period=5, par=POSE):
    """The estimate on static loads (every stance foot down) with one command (None: the
    paper's stride), with `par`."""
    cmds = None
    if command is not None:
        cmds = np.full((steps, 3), np.nan)
        cmds[0] = command
    imu = np.full((steps, 3), np.nan) if imu is None else imu
    ctl = core.Controller(par, period)
    return ctl.run(np.full((steps, NLEGS), LOAD), None, cmds, imu)


@pytest.mark.parametrize("period", [4, 5, 9])
def test_on_static_loads_it_inverts_the_stride(core, period):
    """Feet that never slip: the estimate moves as the command (in effect) says, here in
    the odometry's own heading (no IMU): a turn to the left while walking forward and to
    the right."""
    run = static_run(core, (0.02, 0.04, 0.15), period=period)
    pose, v = run["pose"][500:], run["command"][500:]
    dt = P.dt
    yaw_rate = np.diff(np.unwrap(pose[:, 2])).mean() / dt
    assert yaw_rate == pytest.approx(v[:, 2].mean(), rel=0.05)
    assert body_steps(pose).mean(axis=0) / dt == pytest.approx(v[:, :2].mean(axis=0), rel=0.05)


def body_steps(pose):
    """Each step's motion of an estimate in the body frame it was taken in."""
    return body_velocity(pose, pose[:, 2], 1.0)[:, :2]


def test_the_calibration_scales_the_stride_counted_on_each_axis(core):
    """pose_stride_x, _y: the estimate counts that share of the commanded stride
    sideways and forwards, its heading untouched; the default 1 counts it all, to the
    bit (the paper's walks and the golden records do not move)."""
    command, imu = (0.02, 0.04, 0.15), np.zeros((1500, 3))
    imu[:, 2] = np.linspace(0.0, 2.0, 1500)
    base = static_run(core, command, imu)
    same = static_run(core, command, imu, par=POSE.replace(pose_stride_x=1.0))
    assert np.array_equal(base["pose"], same["pose"])
    part = static_run(core, command, imu, par=POSE.replace(pose_stride_x=0.9, pose_stride_y=0.8))
    assert np.array_equal(part["pose"][:, 2], base["pose"][:, 2])
    ratio = body_steps(part["pose"][500:]).sum(axis=0) / body_steps(base["pose"][500:]).sum(axis=0)
    assert ratio == pytest.approx([0.9, 0.8], rel=1e-9)


def test_the_calibration_is_fitted_back_from_the_truth():
    """stride_fit on an estimate whose truth took (0.9, 0.8) of each step's body-frame
    motion: those shares, whatever stride the estimate was made with."""
    t = np.arange(2000) * P.dt
    yaw = 0.7 * np.sin(0.3 * t)
    vel = np.stack([0.03 * np.cos(0.2 * t), 0.05 + 0.0 * t], axis=1) * P.dt  # body frame

    def world(v):
        c, s = np.cos(yaw), np.sin(yaw)
        step = np.stack([c * v[:, 0] - s * v[:, 1], s * v[:, 0] + c * v[:, 1]], axis=1)
        return np.vstack([[0.0, 0.0], np.cumsum(step[:-1], axis=0)])

    pose = np.column_stack([world(vel), yaw])
    truth = world(vel * [0.9, 0.8]) + [4.0, -2.0]  # the body's true start is anywhere
    log = {"pose": pose, "body": np.column_stack([truth, np.zeros(2000)])}
    assert stride_fit([log]) == pytest.approx((0.9, 0.8), rel=1e-9)
    assert stride_fit([log], stride=(0.5, 2.0)) == pytest.approx((0.45, 1.6), rel=1e-9)


@pytest.mark.parametrize("stride", [(0.0, 1.0), (1.0, 2.5), (math.nan, 1.0), (1.0, -0.5)])
def test_a_bad_calibration_is_refused(core, stride):
    from hexapod.reference.hx_ctrl import hx_params_check

    par = P.replace(pose=True, pose_stride_x=stride[0], pose_stride_y=stride[1])
    with pytest.raises(ValueError, match="pose_stride"):
        core.Controller(par, 5)
    assert not hx_params_check(par)  # the core's own check, behind Params.validate


def test_the_heading_is_the_imus_from_its_first_reading(core):
    """Until the IMU's first valid yaw the odometry's own heading (straight ahead on the
    paper's stride once the gait has settled: 270 steps at p = 5), then the IMU's,
    continued from there."""
    steps = 900
    imu = np.zeros((steps, 3))
    imu[:, 2] = 1.0 + np.linspace(0.0, 0.8, steps)  # facing 1 rad at the start
    imu[:700, 2] = np.nan
    run = static_run(core, None, imu, steps)
    assert np.ptp(run["pose"][500:700, 2]) < 1e-9
    offset = run["pose"][700, 2] - imu[700, 2]
    assert offset == pytest.approx(run["pose"][699, 2] - imu[700, 2], abs=1e-12)
    assert np.allclose(run["pose"][700:, 2], imu[700:, 2] + offset, atol=1e-12)


def test_a_fix_replaces_the_estimate_and_the_imu_follows_it(core):
    ctl = core.Controller(P.replace(pose=True), 5)
    for _ in range(30):
        ctl.step([LOAD] * 6, 0, 0, 0.2)
    ctl.set_pose_fix(3.0, -2.0, 1.0)
    assert ctl.step([LOAD] * 6, 0, 0, 0.2).pose == (3.0, -2.0, 1.0)
    assert ctl.step([LOAD] * 6, 0, 0, 0.3).pose[2] == pytest.approx(1.1, abs=1e-12)


@pytest.mark.parametrize("terrain", ["flat", "smooth"])
def test_in_the_simulation_it_drifts_by_the_feet_slip(walked, terrain):
    """Tetrapod, 10 s: the estimate's end error per metre walked (measured 0.10 on flat,
    0.13 on smooth over 20 s; slipping feet make it overshoot: docs/spec.md section 14),
    and the IMU's heading exactly."""
    par = P.replace(pose=True)
    log, m = walked(Walk(period=5, seconds=10, terrain=Terrain(terrain, 11), params=par))
    assert m["pose_error_m_per_m"] < 0.2 and abs(m["pose_yaw_error_deg"]) < 1e-6
    assert log["pose"][-1, 1] > 0.5  # it did walk, and the estimate saw it


# --- the navigator ---------------------------------------------------------------------
NAV = P.replace(pose=True, nav=True)


def navigate(ctl, route, steps, forces=None):
    """Settle 600 steps on static loads, fix the pose at the origin, set the route, walk
    `steps` more; the StepOutputs of those."""
    load = [LOAD] * 6
    for _ in range(600):
        ctl.step(load, 0, 0, math.nan)
    ctl.set_pose_fix(0.0, 0.0, 0.0)
    ctl.step(load, 0, 0, math.nan)  # the fix is taken at a step: before the route starts
    ctl.set_route(route)
    f = np.full((steps, NLEGS), LOAD) if forces is None else forces
    return [ctl.step(f[k], 0, 0, math.nan) for k in range(steps)]


@pytest.mark.needs_c
@settings(max_examples=15, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(
    st.lists(st.tuples(st.floats(-3, 3), st.floats(-3, 3)), min_size=1, max_size=16),
    st.integers(1, PMAX),
    st.booleans(),
    st.booleans(),
    st.integers(0, 2**32 - 1),
)
def test_the_navigator_c_equals_reference(route, period, hold, crab, seed):
    par = NAV.replace(heading_hold=hold, nav_crab=crab)
    forces = np.random.default_rng(seed).uniform(0.0, 2.5 * LOAD, (400, NLEGS))
    a = navigate(_core.Controller(par, period), route, 400, forces)
    b = navigate(reference.Controller(par, period), route, 400, forces)
    assert a == b


def test_on_static_loads_the_route_is_walked_and_the_robot_stands(core):
    """Feet that never slip: every waypoint reached by the estimate, each flagged once,
    then a zero command (in effect once the rate limit has brought the stride down)."""
    route = [(0.0, 0.6), (0.6, 0.6), (0.6, 0.0)]
    out = navigate(core.Controller(NAV, 5), route, 2500)
    reached = [k for k, o in enumerate(out) if o.flags & FLAG_WAYPOINT]
    assert len(reached) == 3 and out[-1].nav_state == NAV_ARRIVED and out[-1].waypoint == 3
    for k, (x, y) in zip(reached, route):
        assert math.hypot(out[k].pose[0] - x, out[k].pose[1] - y) <= NAV.nav_arrive
    assert out[-1].command == (0.0, 0.0, 0.0)
    assert all(o.nav_state == NAV_GOING for o in out[: reached[-1]])


def test_crabbing_the_route_is_walked_without_turning(core):
    """nav_crab: every waypoint reached with the heading the route began with, the way
    to each walked sideways or backwards as much as forwards (without it the robot turns
    at each waypoint, and in the same 60 s reaches two of the three)."""
    route = [(0.5, 0.0), (0.5, -0.5), (0.0, 0.0)]
    out = navigate(core.Controller(NAV.replace(nav_crab=True), 5), route, 3000)
    reached = [k for k, o in enumerate(out) if o.flags & FLAG_WAYPOINT]
    assert len(reached) == 3 and out[-1].nav_state == NAV_ARRIVED
    # the stride's turn from one way to the next rotates the estimate a little: held
    assert max(abs(o.pose[2]) for o in out) < math.radians(1.0)
    assert max(abs(o.command[2]) for o in out) < 0.02  # rad/s; the turn's limit: 0.18
    first = out[reached[0] // 2].command  # halfway to (0.5, 0): to the right
    # mostly that way: the pursuit still corrects the curve the rate limit made at the corner
    assert first[0] > 0.05 and abs(first[1]) < 0.5 * first[0]
    second = out[(reached[0] + reached[1]) // 2].command  # to (0.5, -0.5): backwards
    assert second[1] < -0.05 and abs(second[0]) < 0.5 * -second[1]


def test_crabbing_needs_a_route():
    with pytest.raises(ValueError, match="needs a route"):
        Walk(period=5, seconds=2, params=P.replace(nav_crab=True))


def test_crabbing_the_recovery_backs_off_against_the_way_it_walked(core):
    """Stalled walking to the right: backing off goes left, and aside (forwards and
    backwards by turns); the C core and the reference alike."""
    par = NAV.replace(nav_crab=True)
    out = held_in_place(core.Controller(par, 5), 3000, [(2.0, 0.0)])
    backing = [o.command for o in out if o.nav_state == NAV_BACKING]
    assert all(c[0] < 0 for c in backing[60:140])  # once the rate limit has turned it
    assert {np.sign(c[1]) for c in backing} >= {1.0, -1.0}


@pytest.mark.parametrize(
    "route, says",
    [
        ([], "1 to 16"),
        ([(0, 1)] * 17, "1 to 16"),
        ([(0, math.nan)], "finite"),
        ([(2e6, 0)], "finite"),
        ([(0, 1, 2)], "waypoints"),
        ("north", "sequence"),
    ],
    ids=["empty", "17", "nan", "far", "3-d", "text"],
)
def test_a_bad_route_is_refused_and_changes_nothing(core, route, says):
    ctl = core.Controller(NAV, 5)
    with pytest.raises(ValueError, match=says):
        ctl.set_route(route)
    assert ctl.step([LOAD] * 6).nav_state == NAV_OFF
    with pytest.raises(ValueError, match="nav=True"):
        core.Controller(P, 5).set_route([(0, 1)])


def test_the_navigator_needs_the_pose_estimate():
    with pytest.raises(ValueError, match="pose"):
        P.replace(nav=True).validate()


def test_a_route_walked_in_the_simulation_with_an_outside_fix(walked):
    """Smooth ground, tetrapod, a fix from the simulation's truth every second (motion
    capture): both waypoints reached by the truth, the navigator's arrival flagged."""
    w = Walk(
        period=5,
        seconds=40,
        terrain=Terrain("smooth", 11),
        route=((0.0, 1.0), (0.8, 1.0)),
        pose_fix_s=1.0,
    )
    log, m = walked(w)
    assert m["route_reached"] and m["route_time_s"] is not None and not m["fell"]
    assert m["route_end_error_m"] < 0.2 and 1.0 < m["path_length_ratio"] < 1.5


# --- stalls ---------------------------------------------------------------------------
def held_in_place(ctl, steps, route):
    """The navigator with an outside fix that says, every step, that the robot has not
    moved (a robot against a wall, seen by motion capture); its StepOutputs."""
    load = [LOAD] * 6
    for _ in range(600):
        ctl.step(load, 0, 0, math.nan)
    ctl.set_pose_fix(0.0, 0.0, 0.0)
    ctl.step(load, 0, 0, math.nan)  # the fix is taken at a step: before the route starts
    ctl.set_route(route)
    out = []
    for _ in range(steps):
        ctl.set_pose_fix(0.0, 0.0, 0.0)
        out.append(ctl.step(load, 0, 0, math.nan))
    return out


@pytest.mark.needs_c
@pytest.mark.parametrize("crab", [False, True], ids=["turning", "crab"])
@pytest.mark.parametrize("route", [[(0.0, 2.0)], [(1.0, 0.0), (1.0, 1.0)]], ids=["ahead", "aside"])
def test_stall_recovery_c_equals_reference(route, crab):
    par = NAV.replace(nav_crab=crab)
    a = held_in_place(_core.Controller(par, 5), 3000, route)
    b = held_in_place(reference.Controller(par, 5), 3000, route)
    assert a == b
    assert {o.nav_state for o in a} >= {NAV_GOING, NAV_BACKING, NAV_WAVE}


def test_a_stall_is_recovered_from_three_times_then_given_up(core):
    """No progress for a window: flagged, backed off (backwards and aside), two cycles of
    p = 8, the gait again; the fourth stall gives up and the robot stands."""
    out = held_in_place(core.Controller(NAV, 5), 3000, [(0.0, 2.0)])
    stalls = [k for k, o in enumerate(out) if o.flags & FLAG_STALL]
    assert len(stalls) == NAV.stall_tries + 1
    assert stalls[0] == round(NAV.stall_window / NAV.dt) - 1  # the first window's end
    states = [o.nav_state for o in out]
    for k in stalls[:-1]:
        assert states[k] == NAV_BACKING and out[k + 1].command[1] <= out[k - 1].command[1]
        wave = states.index(NAV_WAVE, k)
        assert out[wave + 10].period == 8 and out[states.index(NAV_GOING, wave)].period == 5
    assert states[stalls[-1] :] == [NAV_GAVE_UP] * (len(out) - stalls[-1])
    assert out[-1].command == (0.0, 0.0, 0.0)


def test_a_turn_held_at_its_limit_is_a_stall_after_stall_turn_s(core):
    """A robot held while it turns on the spot to a waypoint at its right: the turn is at
    its limit throughout, no speed is asked (so no progress window ends), the heading
    does not move, and stall_turn_s (6 s) later that is a stall. Before the fix each
    window's end restarted the turn's count, and it never was."""
    out = held_in_place(core.Controller(NAV, 5), 1000, [(1.0, 0.0), (1.0, 1.0)])
    stalls = [k for k, o in enumerate(out) if o.flags & FLAG_STALL]
    assert stalls and stalls[0] == round(NAV.stall_turn_s / NAV.dt) - 1
    # turning, not walking, once the rate limit has brought the standing walk's stride down
    assert all(o.command[1] == 0.0 and o.command[2] < 0.0 for o in out[100 : stalls[0]])


def test_a_turn_at_its_limit_that_turns_is_no_stall(core):
    """The same turn with the robot free (feet that never slip): 90 deg at the limit take
    longer than stall_turn_s, but the heading turns as asked, so no stall."""
    out = navigate(core.Controller(NAV, 5), [(0.0, 0.6), (0.6, 0.6)], 1500)
    assert not any(o.flags & FLAG_STALL for o in out)
    assert out[-1].nav_state == NAV_ARRIVED


def test_a_robot_slowed_as_told_is_judged_over_a_longer_window(core):
    """Progress is asked of the speed the navigator asked for, not of its full speed: a
    robot held 0.2 m short of its waypoint, slowed there to a quarter (nav_slow), is
    judged once a full window's way has been asked: four windows, not one."""
    par = NAV.replace(nav_slow=0.8)
    out = held_in_place(core.Controller(par, 5), 3000, [(0.0, 0.2)])
    stalls = [k for k, o in enumerate(out) if o.flags & FLAG_STALL]
    assert stalls[0] == round(4 * par.stall_window / par.dt) - 1


def test_backing_off_goes_backwards_and_aside_by_turns(core):
    out = held_in_place(core.Controller(NAV, 5), 3000, [(0.0, 2.0)])
    backing = [o.command for o in out if o.nav_state == NAV_BACKING]
    assert all(c[1] < 0 for c in backing[60:140])  # once the rate limit has turned it
    sides = [np.sign(o.command[0]) for o in out if o.nav_state == NAV_BACKING]
    assert 1.0 in sides and -1.0 in sides  # right on the first try, left on the second


def test_a_robot_against_a_wall_gives_up_standing(walked):
    """A wall across the path (docs/spec.md section 14), the pose fixed from the
    simulation's truth every 0.5 s: the stall is seen, three recoveries are tried, the
    robot gives up standing, upright, short of the wall."""
    w = Walk(
        period=5,
        seconds=60,
        terrain=Terrain("flat", wall_y=0.6),
        route=((0.0, 1.5),),
        pose_fix_s=0.5,
    )
    log, m = walked(w)
    stalls = np.flatnonzero(log["flags"] & FLAG_STALL)
    assert len(stalls) == NAV.stall_tries + 1 and log["nav_state"][-1] == NAV_GAVE_UP
    assert {3, 4} <= set(log["nav_state"].tolist()) and 8 in log["period"]
    assert not m["fell"] and not m["route_reached"] and log["body"][-1, 1] < 0.6
    assert m["stall_events"] == NAV.stall_tries + 1 and m["gave_up"]
    assert np.abs(log["command"][-50:]).max() == 0.0  # standing


def test_a_new_route_during_a_recovery_restores_the_walks_gait(core):
    ctl = core.Controller(NAV, 5)
    out = held_in_place(ctl, 400, [(0.0, 2.0)])
    assert out[-1].nav_state == NAV_WAVE and out[-1].period == 8
    ctl.set_route([(1.0, 1.0)])
    ctl.step([LOAD] * 6)
    assert ctl.step([LOAD] * 6).period == 5 and ctl.period == 5
