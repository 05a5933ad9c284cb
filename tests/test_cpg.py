"""docs/spec.md sections 2 and 9: the chaos-control CPG converges to period p; mu > 0
restarts it."""

import numpy as np
import pytest

from hexapod import Params
from hexapod.params import FLAG_CPG_RESTART


@pytest.mark.parametrize("p", [4, 5, 6, 8, 9])
def test_converges_to_period_p(core, p):
    """Converged = |x(t) - x(t-p)| < 1e-7 (docs/spec.md section 9; p = 4 needs up to
    ~2600 steps)."""
    res = core.Controller(Params(), p).run(np.zeros((5000, 6)))
    x = np.stack([res["x1"], res["x2"]], axis=1)[-500:]
    assert np.abs(x[p:] - x[:-p]).max() < 1e-7
    for q in range(1, p):  # not a shorter period
        if p % q == 0:
            assert np.abs(x[q:] - x[:-q]).max() > 1e-3
    assert res["mu"][-1] == pytest.approx(-0.95, abs=0.05)
    assert not (res["flags"] & FLAG_CPG_RESTART).any()


def test_uncontrolled_cpg_is_not_periodic(core):
    res = core.Controller(Params(cpg_rate=0.0, mu_init=-1e-300), 4).run(np.zeros((2000, 6)))
    x = res["x1"][-600:]
    assert all(np.abs(x[q:] - x[:-q]).max() > 1e-3 for q in range(1, 61))


def test_mu_above_zero_restarts(core):
    """A large adaption rate pushes mu past 0 at the first control event."""
    p = 4
    res = core.Controller(Params(cpg_rate=50.0), p).run(np.zeros((20, 6)))
    restarted = np.flatnonzero(res["flags"] & FLAG_CPG_RESTART)
    assert len(restarted) > 0
    t = restarted[0]
    assert t == p  # the first control event is the (p+1)-th step
    assert res["mu"][t] == -1.0 and res["x1"][t] == 0.0 and res["x2"][t] == 0.0


def test_p3_fails_and_restarts(core):
    """p = 3 drives mu past 0 from reset (docs/spec.md: unusable); the core restarts it."""
    res = core.Controller(Params(), 3).run(np.zeros((4000, 6)))
    assert (res["flags"] & FLAG_CPG_RESTART).any()
    assert (res["mu"] <= 0).all()


def test_period_change_restarts_cpg_only(core):
    ctl = core.Controller(Params(), 6)
    ctl.run(np.zeros((500, 6)))
    before = ctl.step([0.0] * 6)
    ctl.set_period(8)
    after = ctl.step([0.0] * 6)
    # the first step after a restart from (0, 0): x = sigmoid(theta)
    assert after.x1 == core.sigmoid(-3.4) and after.x2 == core.sigmoid(3.8)
    assert after.period == 8
    # delay line and integrator were kept: the leg signals move on smoothly
    assert max(abs(a - b) for a, b in zip(after.signal, before.signal)) <= 2 / 13
