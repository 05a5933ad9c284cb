"""The foot's path in numbers (docs/spec.md section 4) and the frame conventions
(section 1): where each foot goes, how far, how high, which way, in both builds."""

import math

import numpy as np
import pytest

from hexapod import Params
from hexapod.params import NLEGS

P = Params(feedback=False)


def steady(core, p, params=P, cycles=2):
    """A settled controller's outputs over `cycles` gait periods (open loop)."""
    ctl = core.Controller(params, p)
    ctl.run(np.full((1000, NLEGS), params.leg_load))
    n = cycles * p * (2 * p + 1)
    return ctl.run(np.full((n, NLEGS), params.leg_load))


@pytest.mark.parametrize("p", [4, 5, 8])
def test_foot_path_geometry(core, p):
    r = steady(core, p)
    foot, swing = r["foot"], r["swing"].astype(bool)
    W = 2 * p + 1
    assert np.all(foot[:, :, 0] == P.neutral_x)  # no sideways motion
    y = foot[:, :, 1] - P.neutral_y
    assert y.max() == pytest.approx(P.stride / 2, abs=1e-12)  # AEP: stride/2 ahead
    assert y.min() == pytest.approx(-P.stride / 2, abs=1e-12)  # PEP: stride/2 behind
    z = foot[:, :, 2] - P.neutral_z
    assert np.all(z[~swing] == 0.0)  # stance on the path
    assert z.max() == pytest.approx(P.lift * (1 - 1 / W), abs=1e-12)  # the tent's top step
    # stance pushes the foot back (the body goes forward), swing carries it forward
    dy = np.diff(y, axis=0)
    st = ~swing[1:] & ~swing[:-1]
    assert np.all(dy[st] <= 1e-15) and (dy[st] < 0).mean() > 0.95
    assert np.all(dy[swing[1:] & swing[:-1]] > 0)
    assert (swing.sum(axis=0) == 2 * W).all()  # W swing steps per cycle


def test_semicircle_reaches_its_top(core):
    r = steady(core, 5, P.replace(swing_profile=1))
    W = 11
    z = r["foot"][:, :, 2] - P.neutral_z
    assert z.max() == pytest.approx(P.lift * math.sqrt(1 - (1 / W) ** 2), abs=1e-12)


def test_joint_conventions(core):
    """TC positive forward, CTr positive up, FTi negative (knee up), for every leg."""
    ik = core.ik
    n = (P.neutral_x, P.neutral_y, P.neutral_z)
    q0, _ = ik(P, n)
    qf, _ = ik(P, (n[0], n[1] + 0.03, n[2]))
    qu, _ = ik(P, (n[0], n[1], n[2] + 0.03))
    assert q0[0] == pytest.approx(0.0, abs=1e-15) and qf[0] > 0.1
    assert qu[1] > q0[1]
    assert q0[2] < 0 and qu[2] < 0


def test_ik_exactly_at_full_reach_is_not_clamped(core):
    """rr^2 + z^2 == (L2 + L3)^2 to the last bit: reachable; a few ulps further out (as
    soon as the squares tell them apart): clamped."""
    x, z = 0.21000000000000002, -0.12
    q, hit = core.ik(P, (x, 0.0, z))
    assert not hit and q[2] == pytest.approx(0.0, abs=1e-7)  # leg straight
    beyond = x
    for _ in range(8):
        beyond = math.nextafter(beyond, 1.0)
        if core.ik(P, (beyond, 0.0, z))[1]:
            break
    else:
        raise AssertionError("8 ulps beyond full reach still not clamped")
