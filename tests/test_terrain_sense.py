"""The auto gait (csrc/hx_terrain.c; docs/spec.md section 15): the ground classified per
gait cycle from the controller's own signals, and the gait it sets, on made-up inputs;
the C core and the reference to the bit."""

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from hexapod import Params, reference
from hexapod.gaits import gait_period
from hexapod.params import (
    MAX_GAIN,
    PMAX,
    TERRAIN_FIRM,
    TERRAIN_GRAVEL,
    TERRAIN_NONE,
    TERRAIN_SLOPE,
)
from tests.builds import _core

from .conftest import assert_runs_identical, command_schedule

P = Params()
AUTO = P.replace(auto_gait=True)
LOAD = P.leg_load


def regular(n, p, jitter=0.0, seed=0):
    """Stance-like forces that repeat every gait cycle of p (a leg's load rising and
    falling), each cycle's peaks moved by up to `jitter` leg loads."""
    L = gait_period(p)
    k = np.arange(n)
    base = LOAD * (1.0 + 0.5 * np.sin(2 * np.pi * (k[:, None] / L + np.arange(6) / 6)))
    rng = np.random.default_rng(seed)
    bumps = rng.uniform(-jitter, jitter, (n // L + 1, 6))[k // L] * LOAD
    return np.clip(base + bumps, 0.0, None)


def run(core, params, p, forces, pitch=0.0, commands=None):
    imu = np.zeros((len(forces), 3))
    imu[:, 1] = pitch
    return core.Controller(params, p).run(forces, commands=commands, imu=imu)


def test_off_it_senses_nothing_and_keeps_the_gait(core):
    out = run(core, P, 4, regular(800, 4, jitter=1.0), pitch=0.3)
    assert (out["terrain"] == TERRAIN_NONE).all() and (out["terrain_features"] == 0).all()
    assert (out["period"] == 4).all()


def test_calm_level_ground_is_firm_and_the_gait_stays(core):
    """Tripod on regular ground: no class for the settling cycles, then firm."""
    L = gait_period(4)
    out = run(core, AUTO, 4, regular(12 * L, 4))
    first = np.flatnonzero(out["terrain"] != TERRAIN_NONE)[0]
    assert first == (AUTO.terrain_settle + 1) * L - 1  # the end of the first judged cycle
    assert (out["terrain"][first:] == TERRAIN_FIRM).all() and (out["period"] == 4).all()


def test_a_tilt_is_a_slope_and_sets_the_slope_gait(core):
    """0.25 rad of pitch: a slope from the first judged cycle; after terrain_hold of
    them the period is gait_slope, from the next step on."""
    L = gait_period(4)
    out = run(core, AUTO, 4, regular(12 * L, 4), pitch=0.25)
    judged = (AUTO.terrain_settle + 1) * L - 1
    assert out["terrain"][judged] == TERRAIN_SLOPE
    switch = judged + (AUTO.terrain_hold - 1) * L
    assert (out["period"][: switch + 1] == 4).all() and out["period"][switch + 1] == 9
    assert out["terrain_features"][judged][0] == pytest.approx(0.25)


def test_irregular_loads_are_gravel(core):
    """Peaks that change by up to 0.8 leg loads from one tripod cycle to the next:
    gravel wherever the irregularity is beyond terrain_rough, and the gravel gait once
    two such cycles come in a row."""
    out = run(core, AUTO, 4, regular(20 * gait_period(4), 4, jitter=0.8))
    feat, sensed = out["terrain_features"], out["terrain"]
    ends = np.flatnonzero(np.any(np.diff(feat, axis=0) != 0, axis=1)) + 1
    assert (
        sensed[ends] == np.where(feat[ends, 2] > AUTO.terrain_rough, TERRAIN_GRAVEL, TERRAIN_FIRM)
    ).all()
    gravel = ends[sensed[ends] == TERRAIN_GRAVEL]
    pairs = [b for a, b in zip(gravel, gravel[1:]) if b - a == gait_period(4)]
    assert pairs and out["period"][pairs[0] + 1] == AUTO.gait_gravel


def test_cycles_walked_turning_are_not_judged(core):
    """A yaw-rate command beyond terrain_turn of the gait's limit: no class at all."""
    n = 12 * gait_period(4)
    cmds = np.full((n, 3), np.nan)
    cmds[0] = (0.0, 0.05, 0.5)
    out = run(core, AUTO, 4, regular(n, 4), pitch=0.25, commands=cmds)
    assert (out["terrain"] == TERRAIN_NONE).all() and (out["period"] == 4).all()


def test_a_schedule_given_to_run_wins_over_the_auto_gait(core):
    f = regular(12 * gait_period(4), 4)
    imu = np.zeros((len(f), 3))
    imu[:, 1] = 0.25
    out = core.Controller(AUTO, 4).run(f, np.full(len(f), 4), imu=imu)
    assert (out["period"] == 4).all() and TERRAIN_SLOPE in out["terrain"]


def test_bad_auto_gait_settings_are_refused():
    for bad in (
        dict(terrain_hold=0),
        dict(terrain_settle=0),
        dict(gait_slope=PMAX + 1),
        dict(terrain_tilt=-0.1),
    ):
        with pytest.raises(ValueError):
            AUTO.replace(**bad).validate()


gain = st.floats(0.0, MAX_GAIN) | st.sampled_from([0.0, MAX_GAIN])


@st.composite
def case(draw):
    """Random auto gait settings, forces with random per-cycle jitter and readings that
    are not, pitch segments, commands that turn or do not."""
    par = AUTO.replace(
        terrain_tilt=draw(st.floats(0.0, 0.4) | gain),
        terrain_rough=draw(st.floats(0.0, 1.0)),
        terrain_bumpy=draw(st.floats(0.0, 0.5)),
        terrain_soft=draw(st.floats(0.0, 3.0)),
        terrain_calm4=draw(st.floats(0.0, 0.02)),
        terrain_calm5=draw(st.floats(0.0, 0.02)),
        terrain_calm6=draw(st.floats(0.0, 0.02)),
        terrain_hold=draw(st.integers(1, 4)),
        terrain_settle=draw(st.integers(1, 3)),
        terrain_turn=draw(st.floats(0.0, 1.0)),
        gait_firm=draw(st.integers(1, PMAX)),
        gait_gravel=draw(st.integers(1, PMAX)),
        gait_grass=draw(st.integers(1, PMAX)),
        gait_slope=draw(st.integers(1, PMAX)),
    )
    p0 = draw(st.sampled_from([4, 5, 6]))
    n = 900
    f = regular(n, p0, jitter=draw(st.floats(0.0, 1.0)), seed=draw(st.integers(0, 1000)))
    for i, v in draw(
        st.dictionaries(st.integers(0, n - 1), st.sampled_from([np.nan, -1.0, np.inf]), max_size=10)
    ).items():
        f[i, i % 6] = v
    imu = np.zeros((n, 3))
    for start, tilt in draw(
        st.dictionaries(st.integers(0, n - 1), st.floats(-0.5, 0.5), max_size=3)
    ).items():
        imu[start:, 1] = tilt
    imu[:, 1] += 0.01 * np.sin(np.arange(n) / 3.0)
    for i in draw(st.lists(st.integers(0, n - 1), max_size=5)):
        imu[i, 1] = np.nan
    return par, p0, f, imu, command_schedule(draw, st, n, 0.2, 1.0, 3)


@pytest.mark.needs_c
@settings(max_examples=30, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(case())
def test_c_equals_reference_with_the_auto_gait(c):
    par, p0, f, imu, cmds = c
    a = _core.Controller(par, p0).run(f, commands=cmds, imu=imu)
    b = reference.Controller(par, p0).run(f, commands=cmds, imu=imu)
    assert_runs_identical(a, b)
    assert np.isfinite(a["terrain_features"]).all()
