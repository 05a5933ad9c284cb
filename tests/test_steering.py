"""The body velocity command (docs/spec.md section 10): C and reference bit for bit under
random command schedules (non-finite and absurd commands too), never a NaN out, the
saturation scale and flag, the rate limit (no foot target jumps), and the kinematics:
stance feet move under the body as the commanded rigid motion says."""

import math

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from hexapod import Params, reference, velocity_limits
from hexapod.params import FLAG_CMD_SATURATED, MODEL_FORWARD, PMAX
from tests.builds import _core

from .conftest import bits

P = Params()
LOAD = P.leg_load
STEPS = 500
weird = st.sampled_from([np.nan, np.inf, -np.inf, 1e300, -1e300, 1e-310, -0.0, 11.0, -10.0])
speed = st.floats(-0.4, 0.4) | weird
yaw = st.floats(-2.0, 2.0) | weird


@st.composite
def schedule(draw):
    """(period, {step: period}, {step: command}) with commands anywhere in the run."""
    p0 = draw(st.integers(1, PMAX))
    gaits = draw(st.dictionaries(st.integers(1, STEPS - 1), st.integers(1, PMAX), max_size=3))
    cmds = draw(
        st.dictionaries(st.integers(0, STEPS - 1), st.tuples(speed, speed, yaw), max_size=8)
    )
    return p0, gaits, cmds, draw(st.integers(0, 2**32 - 1))


def step_run(core, p0, gaits, cmds, seed, params=P):
    """Per-step run; a refused command is noted and the run goes on."""
    rng = np.random.default_rng(seed)
    forces = rng.uniform(0.0, 2.5 * LOAD, (STEPS, 6))
    ctl = core.Controller(params, p0)
    outs, refused = [], []
    for t in range(STEPS):
        if t in gaits:
            ctl.set_period(gaits[t])
        if t in cmds:
            try:
                ctl.set_command(*cmds[t])
            except ValueError:
                refused.append(t)
        outs.append(ctl.step(forces[t]))
    return outs, refused


@pytest.mark.needs_c
@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(schedule())
def test_c_equals_reference_under_random_commands(case):
    a, ra = step_run(_core, *case)
    b, rb = step_run(reference, *case)
    assert (
        ra == rb == [t for t, c in sorted(case[2].items()) if not all(math.isfinite(v) for v in c)]
    )
    for t, (x, y) in enumerate(zip(a, b)):
        for k in ("joints", "foot", "command"):
            assert np.array_equal(bits(np.array(getattr(x, k))), bits(np.array(getattr(y, k)))), (
                t,
                k,
            )
        assert (x.flags, x.ik_clamped) == (y.flags, y.ik_clamped), t
        assert np.isfinite(x.joints).all() and np.isfinite(x.foot).all()
        assert np.isfinite(x.command).all()


def run(core, period, cmds, steps, periods=None):
    c = np.full((steps, 3), np.nan)
    for t, v in cmds.items():
        c[t] = v
    return core.Controller(P, period).run(np.full((steps, 6), LOAD), periods, c)


def test_batch_commands_equal_step_commands(core):
    cmds = {0: (0.02, 0.05, 0.1), 120: (-0.1, 0.0, -0.5), 250: (0.0, -0.05, 0.0)}
    batch = run(core, 5, cmds, 400)
    ctl = core.Controller(P, 5)
    for t in range(400):
        if t in cmds:
            ctl.set_command(*cmds[t])
        o = ctl.step([LOAD] * 6)
        assert np.array_equal(bits(np.array(o.joints)), bits(batch["joints"][t]))
        assert np.array_equal(bits(np.array(o.command)), bits(batch["command"][t]))


def test_refused_command_keeps_the_last(core):
    ctl = core.Controller(P, 4)
    ctl.set_command(0.05, 0.0, 0.0)
    for bad in ((math.nan, 0, 0), (0, math.inf, 0), (0, 0, -math.inf)):
        with pytest.raises(ValueError, match="finite"):
            ctl.set_command(*bad)
    for _ in range(200):
        o = ctl.step([LOAD] * 6)
    assert o.command == pytest.approx((0.05, 0.0, 0.0), rel=1e-12)


def test_forward_model_takes_no_command(core):
    ctl = core.Controller(P.replace(model=MODEL_FORWARD), 4)
    with pytest.raises(ValueError, match="forward model"):
        ctl.set_command(0.0, 0.1, 0.0)
    with pytest.raises(ValueError, match="forward model"):
        ctl.run(np.zeros((3, 6)), None, [[0.0, 0.1, 0.0]] * 3)
    with pytest.raises(ValueError, match="row 1 is not finite"):
        core.Controller(P, 4).run(np.zeros((3, 6)), None, [[0, 0, 0], [0, np.inf, 0], [0, 0, 0]])


@pytest.mark.parametrize("p", [4, 5, 8])
def test_command_within_reach_is_reached_exactly(core, p):
    speed = P.stride / velocity_limits.stance_time(P, p)
    v = (0.3 * speed, -0.2 * speed, 0.1)
    r = run(core, p, {0: v}, 600)
    assert r["command"][-1] == pytest.approx(v, rel=1e-12)
    assert not (r["flags"] & FLAG_CMD_SATURATED).any()


@pytest.mark.parametrize(
    "v", [(1.0, 0.0, 0.0), (0.0, -0.5, 0.0), (0.0, 0.0, 3.0), (0.3, 0.3, -2.0), (1e300, 0.0, 0.0)]
)
def test_saturated_command_scaled_uniformly_and_flagged(core, v):
    p = 4
    r = run(core, p, {0: v}, 300)
    got = r["command"][-1]
    assert (r["flags"][1:] & FLAG_CMD_SATURATED).all()
    clamped = np.clip(v, -10.0, 10.0)
    nz = clamped != 0
    k = got[nz] / clamped[nz]
    assert np.allclose(k, k[0]) and 0 < k[0] < 1
    assert np.all(got[~nz] == 0.0)
    # the furthest leg's stride is the paper's: max half-excursion of a foot = stride/2
    stance = r["foot"][-150:]
    excursion = np.hypot(stance[..., 0] - P.neutral_x, stance[..., 1] - P.neutral_y)
    assert excursion.max() == pytest.approx(P.stride / 2, rel=1e-9)


def foot_motion(r, start):
    """Largest per-step horizontal move of any foot target from step `start` on (m); the
    command does not touch the height."""
    return np.abs(np.diff(r["foot"][start:, :, :2], axis=0)).max()


@pytest.mark.parametrize("p", [4, 5, 8])
def test_step_change_of_command_moves_no_foot_target_more_than_walking(core, p):
    """Command reversals and jumps to saturation while walking: no foot target moves in
    one step more than twice a swing step of the paper's walk (docs/spec.md section 4's
    continuity rule); without the rate limit a reversal would move one by 0.1 m."""
    paper = run(core, p, {}, 600)
    limit = foot_motion(paper, 200)
    jumps = {
        200: (0.0, -1.0, 0.0),
        320: (1.0, 0.0, 2.0),
        380: (0.0, 0.0, -3.0),
        470: (-0.5, 0.5, 0.0),
        520: (0.0, 0.0, 0.0),
    }
    r = run(core, p, jumps, 800)
    assert foot_motion(r, 200) <= 2 * limit
    # and the velocity in effect ramps: no jump of more than one step's rate limit
    assert np.abs(np.diff(r["command"][:, 1])).max() < 0.05


def body_frame(foot, leg):
    """Leg-frame foot -> body frame (docs/spec.md section 1)."""
    side = 1.0 if leg < 3 else -1.0
    y_hip = P.hip_y * (1 - leg % 3)
    return np.stack([side * (P.hip_x + foot[..., 0]), y_hip + foot[..., 1]], axis=-1)


@pytest.mark.parametrize(
    "v", [(0.05, 0.0, 0.0), (0.0, -0.08, 0.0), (0.0, 0.0, 0.4), (0.02, 0.04, -0.2)]
)
def test_stance_feet_move_as_the_rigid_body_says(core, v):
    """Mid-stance, each foot moves under the body by -(v + w x r) dt (the chord of the
    arc; r its neutral position): the signs and the geometry of the command."""
    p = 5
    r = run(core, p, {0: v}, 700)
    assert r["command"][-1] == pytest.approx(v, rel=1e-12)
    for leg in range(6):
        xy = body_frame(r["foot"][400:, leg], leg)
        stance = np.diff(r["signal"][400:, leg]) < 0  # moving through stance
        vel = np.diff(xy, axis=0)[stance].mean(axis=0) / P.dt
        rx = xy[:, 0].mean()  # the neutral foot (the stride is symmetric about it)
        ry = xy[:, 1].mean()
        want = -np.array([v[0] - v[2] * ry, v[1] + v[2] * rx])
        assert vel == pytest.approx(want, abs=2e-3), leg


def test_gait_change_keeps_the_speed_and_ramps_the_stride(core):
    v = (0.0, 0.03, 0.0)
    periods = np.repeat(np.array([4, 8], np.int32), 500)
    r = run(core, 4, {0: v}, 1000, periods)
    assert r["command"][499] == pytest.approx(v, rel=1e-12)
    assert r["command"][-1] == pytest.approx(v, rel=1e-12)
    # the stride at p = 8 is 0.03 x 2.38 s = 71 mm, at p = 4 16 mm: the foot targets ramp
    paper = run(core, 8, {}, 600)
    assert foot_motion(r, 500) <= 2 * foot_motion(paper, 200)


def test_no_command_reports_the_paper_speed(core):
    for p in (4, 5, 6, 8, 9):
        r = run(core, p, {}, 5)
        assert r["command"][-1] == pytest.approx(
            (0.0, P.stride / velocity_limits.stance_time(P, p), 0.0), rel=1e-12
        )
