"""Inputs exactly on the thresholds and limits, where `<=` and `<` part ways."""

import math

import numpy as np
import pytest

from hexapod import Params
from hexapod.params import DELAY_LEN, FB_S1, FB_S2, FB_S3, FB_S4, NLEGS

P = Params()


def exactly(target):
    """The force (N) whose normalised value f = F * 6 / (m g), as the core computes it,
    is exactly `target` (a threshold)."""
    inv = float(NLEGS) / (P.total_mass * P.gravity)
    F = target * P.leg_load
    for _ in range(64):
        if F * inv == target:
            return F
        F = math.nextafter(F, 0.0 if F * inv > target else math.inf)
    raise AssertionError(f"no force gives exactly {target}")


def in_stance(core):
    """A settled controller stepped until leg 0 is a few steps into a stance (of 44)."""
    ctl = core.Controller(P, 5)
    ctl.run(np.full((1000, NLEGS), P.leg_load))
    while not ctl.step([P.leg_load] * NLEGS).swing[0]:
        pass
    while ctl.step([P.leg_load] * NLEGS).swing[0]:
        pass
    for _ in range(3):
        ctl.step([P.leg_load] * NLEGS)
    return ctl


def test_at_f_low_the_foot_has_no_ground(core):
    ctl = in_stance(core)
    out = ctl.step([exactly(P.f_low)] + [P.leg_load] * 5)
    assert out.fb_state[0] == FB_S1
    out = ctl.step([math.nextafter(exactly(P.f_low), math.inf)] + [P.leg_load] * 5)
    assert out.fb_state[0] in (FB_S2, FB_S4)


def test_at_f_high_the_foot_is_overloaded(core):
    ctl = in_stance(core)
    for _ in range(3):  # depress the foot first: d > D_PRE
        assert ctl.step([0.0] + [P.leg_load] * 5).fb_state[0] == FB_S1
    out = ctl.step([exactly(P.f_high)] + [P.leg_load] * 5)
    assert out.fb_state[0] == FB_S3
    out = ctl.step([math.nextafter(exactly(P.f_high), 0.0)] + [P.leg_load] * 5)
    assert out.fb_state[0] == FB_S2


def test_delay_line_holds_exactly_its_length(core):
    core.Controller(P.replace(tau=18, tau_l=DELAY_LEN - 1 - 36), 4)  # the longest lag
    with pytest.raises(ValueError):
        core.Controller(P.replace(tau=18, tau_l=DELAY_LEN - 36), 4)
    # the core's own check, behind Params.validate (the firmware has only the core's)
    from hexapod.reference.hx_ctrl import hx_params_check

    assert hx_params_check(P.replace(tau=18, tau_l=DELAY_LEN - 1 - 36))
    assert not hx_params_check(P.replace(tau=18, tau_l=DELAY_LEN - 36))


def test_s4_at_exactly_the_predefined_depression(core):
    """d == D_PRE (0: the foot on its path) under load: slow depress (S4), not hold."""
    ctl = in_stance(core)
    out = ctl.step([P.leg_load] * NLEGS)
    assert out.dz[0] <= 0.0 and out.fb_state[0] in (FB_S3, FB_S4)
