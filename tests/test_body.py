"""Body-level feedback, heading hold and levelling (ours; docs/spec.md section 11): C and
reference bit for bit under random IMU readings (non-finite and out-of-range ones too)
with random gains, commands and gait switches, never a NaN out; a rejected reading is
flagged and the feature holds its output; off, the IMU changes nothing; the signs and
sizes of the corrections."""

import math

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from hexapod import Params, reference, velocity_limits
from hexapod.params import (
    FB_S1,
    FLAG_CMD_SATURATED,
    FLAG_IMU_REJECTED,
    MAX_GAIN,
    MODEL_FORWARD,
    NLEGS,
    PMAX,
)
from tests.builds import _core

from .conftest import assert_runs_identical, command_schedule

P = Params()
LOAD = P.leg_load
STEPS = 400
BODY = Params(heading_hold=True, level=True)
reading = st.floats(-7.0, 7.0) | st.sampled_from(
    [
        np.nan,
        np.inf,
        -np.inf,
        1e300,
        -1e-310,
        -0.0,
        2 * math.pi,
        -2 * math.pi,
        math.pi,
        -math.pi,
        math.nextafter(2 * math.pi, 9.0),
    ]
)
gain = st.floats(0.0, MAX_GAIN) | st.sampled_from([0.0, MAX_GAIN])


@st.composite
def case(draw):
    """Params with heading hold, levelling and maybe the inclination posture (random
    gains), a start period, a gait schedule,
    commands, and IMU rows: a smooth sway, with random readings spliced in."""
    par = BODY.replace(
        heading_gain=draw(gain),
        heading_max=draw(st.floats(0.0, 2.0) | gain),
        level_kp=draw(st.floats(0.0, 5.0) | gain),
        level_ki=draw(st.floats(0.0, 50.0) | gain),
        level_deadband=draw(st.floats(0.0, 0.05)),
        level_i_max=draw(st.floats(0.0, 0.5) | gain),
        level_tau=draw(st.floats(0.0, 0.5) | gain),
        level_max=draw(st.floats(0.0, 1.0) | gain),
        level_rate=draw(st.floats(0.0, 0.3) | gain),
        incline=draw(st.booleans()),
        incline_tau=draw(st.floats(0.0, 5.0) | gain),
        incline_max=draw(st.floats(0.0, 0.1) | gain),
        feedback=draw(st.booleans()),
    )
    p0 = draw(st.integers(1, PMAX))
    periods = np.full(STEPS, p0, np.int32)
    for t, p in draw(
        st.dictionaries(st.integers(1, STEPS - 1), st.integers(1, PMAX), max_size=3)
    ).items():
        periods[t:] = p
    cmds = command_schedule(draw, st, STEPS, 0.3, 2.0, 4)
    seed = draw(st.integers(0, 2**32 - 1))
    rng = np.random.default_rng(seed)
    t = np.arange(STEPS) * P.dt
    imu = np.stack([0.1 * np.sin(3 * t), 0.08 * np.cos(2 * t), np.sin(0.5 * t) * 3.1], axis=1)
    for (i, j), v in draw(
        st.dictionaries(
            st.tuples(st.integers(0, STEPS - 1), st.integers(0, 2)), reading, max_size=30
        )
    ).items():
        imu[i, j] = v
    forces = rng.uniform(0.0, 2.5 * LOAD, (STEPS, NLEGS))
    return par, p0, forces, periods, cmds, imu


@pytest.mark.needs_c
@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(case())
def test_c_equals_reference_under_random_imu(c):
    par, p0, forces, periods, cmds, imu = c
    a = _core.Controller(par, p0).run(forces, periods, cmds, imu)
    b = reference.Controller(par, p0).run(forces, periods, cmds, imu)
    assert_runs_identical(a, b)
    for k in ("joints", "foot", "dz", "dz_level", "command", "yaw_correction"):
        assert np.isfinite(a[k]).all(), k
    bad = ~(np.isfinite(imu) & (np.abs(imu) <= 2 * math.pi)).all(axis=1)
    assert np.array_equal((a["flags"] & FLAG_IMU_REJECTED) > 0, bad)
    assert (np.abs(a["dz_level"]) <= par.level_max).all()


def test_off_the_imu_changes_nothing(core):
    rng = np.random.default_rng(1)
    forces = rng.uniform(0.0, 2.0 * LOAD, (600, NLEGS))
    imu = rng.uniform(-7.0, 7.0, (600, 3))
    imu[::7] = np.nan
    ctl = core.Controller(P, 5)
    assert_runs_identical(ctl.run(forces, imu=imu), core.Controller(P, 5).run(forces))
    a, b = core.Controller(P, 5), core.Controller(P, 5)
    for t in range(50):  # step() alike
        assert a.step(forces[t], *imu[t]) == b.step(forces[t])
    off = core.Controller(P, 5).run(forces, imu=imu)
    assert not off["dz_level"].any() and not off["yaw_correction"].any()
    assert not (off["flags"] & FLAG_IMU_REJECTED).any()


def hold(core, par, yaw, period=5, steps=300, command=None):
    """A run on static loads with the IMU's yaw given per step (roll = pitch = 0)."""
    imu = np.zeros((steps, 3))
    imu[:, 2] = yaw
    cmds = None
    if command is not None:
        cmds = np.full((steps, 3), np.nan)
        cmds[0] = command
    return core.Controller(par, period).run(np.full((steps, NLEGS), LOAD), None, cmds, imu)


def test_heading_hold_turns_back_by_the_bounded_gain(core):
    par = P.replace(heading_hold=True)
    lim = velocity_limits.command_limits(par, 5)["yaw_rate_rad_s"]
    yaw = np.zeros(300)
    yaw[100:] = 0.02  # turned left by 0.02 rad: hold turns right, gain x error
    r = hold(core, par, yaw)
    assert not r["yaw_correction"][:100].any()
    assert r["yaw_correction"][100:] == pytest.approx(-par.heading_gain * lim * 0.02)
    # the reach is split: the paper's stride keeps 1 - heading_max of it whatever the
    # correction, and the correction comes in full: nothing scaled, nothing saturated
    v = velocity_limits.command_limits(par, 5)["speed_m_s"]
    assert r["command"][-1, 1] == pytest.approx((1 - par.heading_max) * v)
    assert r["command"][-1, 2] == pytest.approx(-par.heading_gain * lim * 0.02)
    assert not (r["flags"] & FLAG_CMD_SATURATED).any()
    yaw[200:] = -1.0  # far to the right: the correction is at its bound, the stride kept
    r = hold(core, par, yaw)
    assert r["yaw_correction"][-1] == pytest.approx(par.heading_max * lim)
    assert r["command"][-1, 1] == pytest.approx((1 - par.heading_max) * v)
    assert r["command"][-1, 2] == pytest.approx(par.heading_max * lim)


def test_a_command_beyond_the_strides_share_is_saturated(core):
    """With heading hold a command gets 1 - heading_max of the reach: beyond it, scaled
    and flagged; within it, as asked. A correction allowed beyond the reach
    (heading_max > 1) is scaled with everything, and flagged."""
    par = P.replace(heading_hold=True)
    v = velocity_limits.command_limits(par, 5)["speed_m_s"]
    r = hold(core, par, np.zeros(300), command=(0.0, 0.5 * v, 0.0))
    assert r["command"][-1, 1] == pytest.approx(0.5 * v) and not r["flags"][-1] & FLAG_CMD_SATURATED
    r = hold(core, par, np.zeros(300), command=(0.0, 0.9 * v, 0.0))
    assert r["command"][-1, 1] == pytest.approx(0.6 * v) and r["flags"][-1] & FLAG_CMD_SATURATED
    yaw = np.r_[np.zeros(100), np.full(200, -1.0)]
    r = hold(core, par.replace(heading_max=1.6), yaw)
    assert r["command"][-1, 1] == pytest.approx(0.0, abs=1e-12)  # 1 - min(1.6, 1) = 0
    assert (r["flags"][150:] & FLAG_CMD_SATURATED).all()


def test_heading_error_wraps_and_the_target_follows_the_command(core):
    par = P.replace(heading_hold=True)
    # held at +pi - 0.01; the IMU reads -pi + 0.01, 0.02 rad further left: a small error
    r = hold(core, par, np.r_[np.full(10, math.pi - 0.01), np.full(290, -math.pi + 0.01)])
    lim = velocity_limits.command_limits(par, 5)["yaw_rate_rad_s"]
    assert r["yaw_correction"][-1] == pytest.approx(-par.heading_gain * lim * 0.02)
    # commanded 0.2 rad/s and turning at exactly that: no correction beyond rounding
    t = np.arange(300) * P.dt
    yaw = (0.2 * t + math.pi) % (2 * math.pi) - math.pi
    r = hold(core, par, yaw, command=(0.0, 0.05, 0.2))
    assert np.abs(r["yaw_correction"]).max() < 1e-9


def test_a_rejected_reading_holds_the_output(core):
    par = BODY
    rng = np.random.default_rng(3)
    imu = np.column_stack(
        [rng.normal(0, 0.05, 300), rng.normal(0, 0.05, 300), rng.normal(0, 0.05, 300)]
    )
    imu[150:160, 2] = np.nan
    imu[200:210, 0] = np.inf
    r = core.Controller(par, 5).run(np.full((300, NLEGS), LOAD), imu=imu)
    assert (r["flags"][150:160] & FLAG_IMU_REJECTED).all()
    assert (r["flags"][200:210] & FLAG_IMU_REJECTED).all()
    assert not (r["flags"][160:200] & FLAG_IMU_REJECTED).any()
    assert (r["yaw_correction"][150:160] == r["yaw_correction"][149]).all()
    # levelling's output held: with P alone (u = kp e), a rejected reading acts as the
    # last good one repeated; each stance leg walks on towards the same share
    par = P.replace(level=True, level_ki=0.0, level_deadband=0.0)
    good = imu.copy()
    good[200:210] = imu[199]
    held = core.Controller(par, 5).run(np.full((300, NLEGS), LOAD), imu=imu)
    same = core.Controller(par, 5).run(np.full((300, NLEGS), LOAD), imu=good)
    assert np.array_equal(held["dz_level"], same["dz_level"])
    assert held["dz_level"][200:210].any()


def test_levelling_pushes_the_low_side_down(core):
    par = P.replace(level=True, feedback=False)
    for roll, pitch in ((0.05, 0.0), (0.0, 0.05)):
        imu = np.tile([roll, pitch, 0.0], (400, 1))
        r = core.Controller(par, 5).run(np.full((400, NLEGS), LOAD), imu=imu)
        stance = r["swing"][-1] == 0
        dz = r["dz_level"][-1]
        right, front, hind = (
            np.arange(6) < 3,
            np.isin(np.arange(6), (0, 3)),
            np.isin(np.arange(6), (2, 5)),
        )
        if roll:  # right side down: right feet push down, left feet lift
            assert (dz[stance & right] < 0).all() and (dz[stance & ~right] > 0).all()
        else:  # nose up: front feet lift, hind feet push down
            assert (dz[stance & front] > 0).all() and (dz[stance & hind] < 0).all()
        assert (dz[~stance] >= -par.level_max).all()
    # within the deadband: nothing; beyond it, only the excess counts
    par = par.replace(level_deadband=0.01, level_ki=0.0)
    imu = np.tile([0.9 * par.level_deadband, -0.9 * par.level_deadband, 0.0], (400, 1))
    r = core.Controller(par, 5).run(np.full((400, NLEGS), LOAD), imu=imu)
    assert not r["dz_level"].any()
    imu[:, 0], imu[:, 1] = par.level_deadband + 0.02, 0.0
    beyond = core.Controller(par, 5).run(np.full((400, NLEGS), LOAD), imu=imu)
    imu[:, 0] = 0.02
    plain = core.Controller(par.replace(level_deadband=0.0), 5).run(
        np.full((400, NLEGS), LOAD), imu=imu
    )
    assert np.allclose(beyond["dz_level"], plain["dz_level"], rtol=1e-9, atol=1e-12)
    assert beyond["dz_level"].any()


def test_a_leg_levelling_lifts_is_not_searched_for_ground(core):
    """Rolled right side down, no load on any foot: the right stance feet (pushed down)
    are searched for ground as the paper's S1 says, the left ones (lifted by levelling)
    are not: their force-feedback offset stays where it was."""
    par = P.replace(level=True)
    imu = np.tile([0.05, 0.0, 0.0], (300, 1))
    forces = np.full((300, NLEGS), LOAD)
    forces[250:] = 0.0
    r = core.Controller(par, 5).run(forces, imu=imu)
    right = np.arange(NLEGS) < 3
    seen = np.zeros(2, int)
    for t in range(251, 300):
        stance = (r["swing"][t] == 0) & (r["swing"][t - 1] == 0)
        lifted, pushed = stance & (r["dz_level"][t] > 0), stance & (r["dz_level"][t] < 0)
        assert (r["fb_state"][t][stance] == FB_S1).all()
        assert np.array_equal(r["dz"][t][lifted], r["dz"][t - 1][lifted])
        assert (
            r["dz"][t][pushed] == np.maximum(r["dz"][t - 1][pushed] - par.r_fast, par.dz_min)
        ).all()
        assert not (lifted & right).any() and not (pushed & ~right).any()
        seen += lifted.sum(), (pushed & (r["dz"][t - 1] > par.dz_min)).sum()
    assert (seen > 20).all()
    # levelling off: every unloaded stance foot is searched
    off = core.Controller(P, 5).run(forces, imu=imu)
    st1 = (off["swing"][251:] == 0) & (off["swing"][250:-1] == 0) & (off["dz"][250:-1] > P.dz_min)
    assert (off["dz"][251:][st1] < off["dz"][250:-1][st1]).all()


def test_levelling_offset_never_jumps(core):
    """Stance share, then swing's return to 0: at most the swing's own 2/W per step."""
    par = P.replace(level=True, level_kp=5.0)
    rng = np.random.default_rng(4)
    imu = np.column_stack([rng.normal(0, 0.2, 600), rng.normal(0, 0.2, 600), np.zeros(600)])
    for p in (4, 5, 8):
        r = core.Controller(par, p).run(np.full((600, NLEGS), LOAD), imu=imu)
        step = np.abs(np.diff(r["dz_level"], axis=0))
        assert step.max() <= 2.0 / (2 * p + 1) * (1 + 1e-12)
        assert step.max() > 0


def test_body_feedback_parameters_are_checked(core):
    for bad, msg in (
        (dict(heading_hold=True, model=MODEL_FORWARD), "heading_hold"),
        (dict(level=True, lift=0.0), "level"),
        (dict(level_kp=MAX_GAIN * 2), "level_kp"),
        (dict(heading_gain=-1.0), "heading_gain"),
        (dict(level_max=math.nan), "level_max"),
        (dict(heading_hold=2), "heading_hold"),
    ):
        with pytest.raises(ValueError, match=msg):
            core.Controller(P.replace(**bad), 5)


def test_the_inclination_posture_moves_the_body_uphill(core):
    """Tilted nose up by a (and right side down by b) long past incline_tau: every foot
    target moved back by h tan(a) (and to the right, mirrored in the left legs' frames,
    by h tan(b)), h = -neutral_z; at most incline_max; none with it off."""
    a, b = math.radians(15.0), math.radians(5.0)
    h = -P.neutral_z
    forces = np.full((800, NLEGS), LOAD)  # 16 s: 16 incline_tau, settled to 1e-7
    imu = np.tile([b, a, 0.0], (800, 1))
    plain = core.Controller(P, 1).run(forces, imu=imu)["foot"][-1]
    posed = core.Controller(P.replace(incline=True), 1).run(forces, imu=imu)["foot"][-1]
    shift = posed - plain
    right = np.array([1, 1, 1, -1, -1, -1])  # leg frame x: outwards on either side
    assert shift[:, 1] == pytest.approx(np.full(NLEGS, -h * math.tan(a)), abs=1e-8)
    assert shift[:, 0] == pytest.approx(right * h * math.tan(b), abs=1e-8)
    assert (shift[:, 2] == 0).all()
    capped = core.Controller(P.replace(incline=True, incline_max=0.01), 1).run(forces, imu=imu)
    assert np.abs(capped["foot"][-1] - plain)[:, :2].max() == pytest.approx(0.01)
