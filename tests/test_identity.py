"""The central property: the C core and the pure-Python reference agree bit for bit."""

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from hexapod import Params, reference
from hexapod.params import MODEL_FORWARD, MODEL_IK, PMAX, SWING_SEMICIRCLE, SWING_TENT
from tests.builds import _core

from .conftest import assert_runs_identical

pytestmark = pytest.mark.needs_c  # C against the reference, throughout

STEPS = 2000

# sane ranges around the defaults: geometry, feedback constants, CPG weights
params_st = st.builds(
    Params,
    w11=st.floats(-24.0, -20.0),
    w12=st.floats(5.0, 6.5),
    w21=st.floats(-7.0, -6.0),
    theta1=st.floats(-3.6, -3.2),
    theta2=st.floats(3.6, 4.0),
    cpg_rate=st.floats(0.0, 0.2),
    hyst_steep=st.floats(1.0, 10.0),
    latch_reset=st.sampled_from([0, 1]),
    tau=st.integers(0, 20),
    tau_l=st.integers(0, 80),
    stride=st.floats(0.0, 0.2),
    lift=st.floats(0.0, 0.1),
    swing_profile=st.sampled_from([SWING_TENT, SWING_SEMICIRCLE]),
    model=st.sampled_from([MODEL_IK, MODEL_FORWARD]),
    l1=st.floats(0.0, 0.1),
    l2=st.floats(0.03, 0.15),
    l3=st.floats(0.03, 0.2),
    neutral_x=st.floats(0.0, 0.3),
    neutral_y=st.floats(-0.05, 0.05),
    neutral_z=st.floats(-0.3, 0.05),
    feedback=st.sampled_from([0, 1]),
    f_low=st.floats(0.0, 0.5),
    f_high=st.floats(0.5, 1.5),
    r_fast=st.floats(0.0, 0.5),
    r_slow=st.floats(0.0, 0.3),
    dz_min=st.floats(-1.0, 0.0),
    dz_max=st.floats(0.0, 1.0),
    body_mass=st.floats(0.5, 5.0),
)

special = st.sampled_from([np.nan, np.inf, -np.inf, -1.0, -0.0, 0.0, 1e300])


@st.composite
def scenario(draw):
    par = draw(params_st)
    p0 = draw(st.integers(1, PMAX))
    periods = np.full(STEPS, p0, np.int32)
    for t in sorted(draw(st.lists(st.integers(1, STEPS - 1), max_size=6))):
        periods[t:] = draw(st.integers(1, PMAX))
    seed = draw(st.integers(0, 2**32 - 1))
    rng = np.random.default_rng(seed)
    scale = par.total_mass * par.gravity / 6
    forces = rng.uniform(0.0, 3.0 * scale, (STEPS, 6))
    forces[rng.random((STEPS, 6)) < 0.3] = 0.0  # feet in the air
    for _ in range(draw(st.integers(0, 40))):
        forces[rng.integers(STEPS), rng.integers(6)] = draw(special)
    return par, p0, periods, forces


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(scenario())
def test_c_equals_reference_bit_for_bit(case):
    par, p0, periods, forces = case
    a = _core.Controller(par, p0).run(forces, periods)
    b = reference.Controller(par, p0).run(forces, periods)
    assert_runs_identical(a, b)


def test_step_path_equals_batch_path():
    """Per-step and batch calls of each implementation give the same bits."""
    rng = np.random.default_rng(7)
    forces = rng.uniform(0, 10, (300, 6))
    forces[5, 1] = np.nan
    for core in (_core, reference):
        batch = core.Controller(Params(), 5).run(forces)
        ctl = core.Controller(Params(), 5)
        for t in range(len(forces)):
            o = ctl.step(forces[t])
            assert np.array_equal(
                np.array(o.joints).view(np.uint64), batch["joints"][t].view(np.uint64)
            )
            assert o.sensor_rejected == batch["sensor_rejected"][t]
            assert o.fb_state == tuple(batch["fb_state"][t])


def test_default_run_identical_long():
    """10k steps of every default gait with a switch, both models."""
    forces = np.random.default_rng(3).uniform(0, 8, (10000, 6))
    periods = np.repeat(np.array([4, 5, 6, 8, 9], np.int32), 2000)
    for model in (MODEL_IK, MODEL_FORWARD):
        par = Params(model=model)
        assert_runs_identical(
            _core.Controller(par, 4).run(forces, periods),
            reference.Controller(par, 4).run(forces, periods),
        )
