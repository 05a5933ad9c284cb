"""docs/spec.md section 3: the gait table, reproduced from reset by the controller alone."""

import numpy as np
import pytest

from hexapod import Params, gaits
from tests.builds import _core

# p: (swing steps, who swings together in order from RH's group, periodic within)
TABLE = {
    4: (9, [{"RH", "RF", "LM"}, {"RM", "LH", "LF"}], 900),
    5: (11, [{"RH", "LM"}, {"RM", "LF"}, {"RF", "LH"}], 224),
    6: (13, [{"RH"}, {"LH"}, {"RM"}, {"LM"}, {"RF"}, {"LF"}], 268),
    8: (17, [{"RH"}, {"RM"}, {"RF"}, {"LH"}, {"LM"}, {"LF"}], 346),
    9: (19, [{"RH"}, {"RM"}, {"RF"}, {"LH"}, {"LM"}, {"LF"}], 505),
}
MARGIN = 1.1  # steps-to-periodic may exceed the spec's "about" figure by 10%


@pytest.mark.parametrize("p", sorted(TABLE))
def test_gait_table(core, p):
    swing_steps, groups, within = TABLE[p]
    row, _ = gaits.analyze(core, p, steps=3000)
    assert row["measured_period"] == p * (2 * p + 1) == gaits.gait_period(p)
    assert row["swing_steps"] == [swing_steps] * 6 == [2 * p + 1] * 6
    assert [set(g) for g in gaits.rotate_to(row["groups"])] == groups
    assert row["periodic_from"] is not None and row["periodic_from"] <= within * MARGIN


def test_p1_stands_still(core):
    res = gaits.run_controller(core, 1, 1000)
    assert not res["swing"].any()
    assert np.ptp(res["joints"], axis=0).max() == 0.0
    assert np.ptp(res["signal"], axis=0).max() == 0.0


@pytest.mark.needs_c
@pytest.mark.parametrize("p", [2, 3, 7, 10])
def test_unusable_periods_give_no_steady_gait(p):
    """docs/spec.md section 3: p = 2 never switches; 3, 7 and 10 give no gait with equal legs."""
    row, _ = gaits.analyze(_core, p, steps=4000)
    clean = row["measured_period"] == gaits.gait_period(p) and row["swing_steps"] == [2 * p + 1] * 6
    assert not clean


@pytest.mark.parametrize("switch_at", [1000, 1017, 1044, 1071])
def test_switch_6_to_8_is_smooth_and_periodic(core, switch_at):
    n = switch_at + 1200
    periods = np.full(n, 6, np.int32)
    periods[switch_at:] = 8
    res = gaits.run_controller(core, 6, n, periods=periods)
    after = res["swing"][switch_at:]
    t0 = gaits.periodic_from(after, gaits.gait_period(8))
    assert t0 is not None and t0 <= 300
    jump = np.abs(np.diff(res["signal"], axis=0)).max()
    assert jump <= 2 / 13 + 1e-15


@pytest.mark.needs_c
def test_latch_reset_variant_jumps():
    """Why latch_reset is off by default: docs/spec.md section 3's integrator reset, taken
    literally, makes the leg signals jump after a gait switch (the spec promises <= 2/13)."""
    periods = np.full(2200, 6, np.int32)
    periods[1000:] = 8
    res = gaits.run_controller(_core, 6, 2200, Params(feedback=0, latch_reset=1), periods)
    assert np.abs(np.diff(res["signal"][1000:], axis=0)).max() > 1.0
