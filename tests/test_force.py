"""docs/spec.md section 6: contact-force feedback, driven through S1-S4 by constructed
force sequences."""

import numpy as np
import pytest

from hexapod import Params
from hexapod.params import FB_NONE, FB_S1, FB_S2, FB_S3, FB_S4

P = Params(r_fast=0.3, r_slow=0.1)  # the paper's rates: round numbers to follow
LOAD = P.total_mass * P.gravity / 6  # static per-leg load, N


def stand(core, forces, par=P):
    """p = 1 stands still: every leg in stance, so feedback acts on every step."""
    return core.Controller(par, 1).run(np.asarray(forces, float))


def test_s1_fast_depress_then_clamp(core):
    res = stand(core, np.zeros((4, 6)))
    assert (res["fb_state"] == FB_S1).all()
    assert res["dz"][:, 0].tolist() == [-0.3, -0.5, -0.5, -0.5]
    z = res["foot"][:, 0, 2]
    assert z[1] == pytest.approx(P.neutral_z - 0.5 * P.lift)


def test_s2_holds_s3_elevates_s4_depresses(core):
    f = [0.0] * 2 + [0.45 * LOAD] * 3 + [1.0 * LOAD] * 12
    res = stand(core, np.repeat(np.array(f)[:, None], 6, axis=1))
    states = res["fb_state"][:, 3].tolist()
    dz = res["dz"][:, 3]
    assert states[:2] == [FB_S1, FB_S1] and states[2:5] == [FB_S2] * 3
    assert np.all(dz[2:5] == -0.5)  # hold at the depression it reached
    assert states[5:10] == [FB_S3] * 5  # slow elevate while below the path
    assert np.allclose(dz[5:10], [-0.4, -0.3, -0.2, -0.1, 0.0], atol=1e-12)
    # at the path under load the paper's rules cycle S3/S4 within one r_slow of it
    tail = states[10:]
    assert FB_S4 in tail and set(tail) <= {FB_S3, FB_S4}
    assert np.abs(dz[10:]).max() <= P.r_slow + 1e-12


def test_thresholds_are_in_units_of_the_static_load(core):
    just_below = stand(core, np.full((1, 6), P.f_low * LOAD * 0.999))
    just_above = stand(core, np.full((1, 6), P.f_low * LOAD * 1.001))
    assert (just_below["fb_state"] == FB_S1).all() and (just_above["fb_state"] == FB_S4).all()


def test_dz_upper_clamp(core):
    par = Params(r_slow=0.4, dz_max=0.1)
    f = [0.0] * 2 + [LOAD] * 3
    res = stand(core, np.repeat(np.array(f)[:, None], 6, axis=1), par)
    assert res["dz"][:, 0].max() == 0.1


def test_feedback_off_and_rejected_readings_follow_the_path(core):
    res = stand(core, np.zeros((5, 6)), Params(feedback=0))
    assert (res["dz"] == 0).all() and (res["fb_state"] == FB_NONE).all()
    f = np.zeros((6, 6))
    f[3:, 2] = np.nan
    res = stand(core, f)
    assert res["fb_state"][3:, 2].tolist() == [FB_NONE] * 3
    assert res["dz"][5, 2] == 0.0  # back on the predefined trajectory
    assert (res["sensor_rejected"][3:] == 1 << 2).all()


@pytest.mark.parametrize("p", [4, 6, 9])
def test_swing_returns_offset_without_jumps(core, p):
    """No load at all: stance drives dz to the clamp, swing brings it back to 0 at the
    swing's own pace; the foot never moves more than twice a normal step."""
    res = core.Controller(P, p).run(np.zeros((1500, 6)))
    W = 2 * p + 1
    dz, swing = res["dz"][400:], res["swing"][400:].astype(bool)
    assert dz.min() == P.dz_min
    step = np.abs(np.diff(dz, axis=0))
    in_swing = swing[1:] & swing[:-1]
    assert step[in_swing].max() <= 2 / W + 1e-12
    # dz is back at 0 before each swing ends
    ends = swing[:-1] & ~swing[1:]
    assert np.all(dz[:-1][ends] == 0.0)
    foot = res["foot"][400:]
    move = np.linalg.norm(np.diff(foot, axis=0), axis=2)
    normal = np.hypot(P.stride / W, P.lift * 2 / W)  # one swing step of the plain path
    assert move.max() <= 2 * max(normal, P.r_fast * P.lift)
