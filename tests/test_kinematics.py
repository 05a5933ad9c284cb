"""docs/spec.md section 5: FK(IK(p)) = p over the reachable workspace; unreachable
targets clamped."""

import math

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from hexapod import Params
from hexapod.params import FLAG_IK_CLAMPED, MODEL_FORWARD

P = Params()

# joint angles inside the limits, knee-up (FTi < 0), foot away from the singular spots
EPS = 1e-6
joints = st.tuples(
    st.floats(P.tc_min + EPS, P.tc_max - EPS),
    st.floats(P.ctr_min + EPS, P.ctr_max - EPS),
    st.floats(P.fti_min + EPS, -0.05),
)


@settings(max_examples=400, deadline=None)
@given(joints)
def test_fk_ik_roundtrip(core, q):
    foot = core.fk(P, q)
    r = P.l1 + P.l2 * math.cos(q[1]) + P.l3 * math.cos(q[1] + q[2])  # signed, along the coxa
    reach = math.hypot(r - P.l1, foot[2])
    if r < 1e-3 or not abs(P.l2 - P.l3) + 1e-6 < reach < P.l2 + P.l3 - 1e-6:
        return  # outside the region where IK has a unique knee-up answer
    q2, clamped = core.ik(P, foot)
    assert not clamped
    assert max(abs(a - b) for a, b in zip(core.fk(P, q2), foot)) < 1e-9
    assert max(abs(a - b) for a, b in zip(q2, q)) < 1e-6


def test_conventions_at_named_postures(core):
    """Joint zeros and signs of csrc/hx.h, by forward kinematics."""
    L = P.l1 + P.l2 + P.l3
    assert np.allclose(core.fk(P, (0, 0, 0)), (L, 0, 0), atol=1e-15)  # leg straight out
    assert np.allclose(core.fk(P, (math.pi / 2, 0, 0)), (0, L, 0), atol=1e-15)  # TC+ = forward
    f = core.fk(P, (0, 0.3, 0))
    assert f[2] > 0  # CTr+ = up
    f = core.fk(P, (0, 0, -math.pi / 2))
    assert np.allclose(f, (P.l1 + P.l2, 0, -P.l3), atol=1e-15)  # FTi- = tibia down


def test_neutral_posture(core):
    q, clamped = core.ik(P, (P.neutral_x, P.neutral_y, P.neutral_z))
    assert not clamped and q[0] == 0.0 and q[1] > 0 and -math.pi < q[2] < 0


@settings(max_examples=300, deadline=None)
@given(st.tuples(*[st.floats(-1.0, 1.0)] * 3))
def test_any_target_gives_finite_joints_within_limits(core, foot):
    q, clamped = core.ik(P, foot)
    assert all(math.isfinite(v) for v in q)
    assert P.tc_min <= q[0] <= P.tc_max and P.ctr_min <= q[1] <= P.ctr_max
    assert P.fti_min <= q[2] <= P.fti_max
    if not clamped:
        assert max(abs(a - b) for a, b in zip(core.fk(P, q), foot)) < 1e-9


def test_unreachable_targets_are_clamped_and_flagged(core):
    for foot in [
        (1.0, 0.0, 0.0),
        (0.05, 0.0, 0.0),
        (0.0, 0.0, 0.0),
        (0.13, 0.0, -5.0),
        (math.nan, 0.0, 0.0),
        (0.1, math.inf, -0.1),
    ]:
        q, clamped = core.ik(P, foot)
        assert clamped and all(math.isfinite(v) for v in q)
    q, _ = core.ik(P, (1.0, 0.0, 0.0))  # too far: the leg points at it, stretched
    assert np.allclose(core.fk(P, q), (P.l1 + P.l2 + P.l3, 0.0, 0.0), atol=1e-9)


def test_controller_flags_unreachable_neutral(core):
    par = Params(neutral_z=-0.5)
    res = core.Controller(par, 4).run(np.zeros((50, 6)))
    assert (res["flags"] & FLAG_IK_CLAMPED).all() and (res["ik_clamped"] == 0b111111).all()
    assert np.isfinite(res["joints"]).all()


def test_forward_model_moves_joints_directly(core):
    par = Params(model=MODEL_FORWARD, feedback=0)
    res = core.Controller(par, 4).run(np.zeros((1500, 6)))
    tc = res["joints"][:, 0::3][:, :6]
    assert np.allclose(tc, np.clip(par.fwd_k1 * res["signal"], par.tc_min, par.tc_max))
    ctr0 = core.ik(par, (par.neutral_x, par.neutral_y, par.neutral_z))[0]
    assert np.all(res["joints"][:, 2:18:3] == ctr0[2])
    # foot targets reported are where those joints put the foot
    t = 1400
    for leg in range(6):
        assert np.allclose(
            core.fk(par, res["joints"][t, 3 * leg : 3 * leg + 3]), res["foot"][t, leg], atol=1e-15
        )
