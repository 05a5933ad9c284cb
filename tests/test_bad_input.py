"""Bad sensor input is flagged and never reaches the outputs as NaN."""
import math

import numpy as np
import pytest

from hexapod import Params
from hexapod.params import FLAG_SENSOR_REJECTED

BAD = [math.nan, math.inf, -math.inf, -1.0, -1e-300]


def test_bad_forces_are_flagged_outputs_finite(core):
    rng = np.random.default_rng(5)
    f = rng.uniform(0, 10, (3000, 6))
    mask = rng.random(f.shape) < 0.2
    f[mask] = rng.choice(BAD, size=mask.sum())
    res = core.Controller(Params(), 4).run(f, periods=np.repeat([4, 9, 5], 1000))
    for k, v in res.items():
        if v.dtype == np.float64:
            assert np.isfinite(v).all(), k
    rejected = np.array([[bool(r >> leg & 1) for leg in range(6)] for r in res["sensor_rejected"]])
    assert np.array_equal(rejected, mask)
    assert np.array_equal(res["flags"] & FLAG_SENSOR_REJECTED != 0, mask.any(axis=1))


def test_zero_and_huge_forces_are_readings(core):
    res = core.Controller(Params(), 1).run(np.array([[0.0] * 6, [1e300] * 6, [-0.0] * 6]))
    assert (res["sensor_rejected"] == 0).all()


@pytest.mark.parametrize("forces", [np.zeros((5, 5)), np.zeros(6), np.zeros((2, 6, 1)),
                                    [["a"] * 6]])
def test_bad_force_shapes_raise(core, forces):
    with pytest.raises(ValueError):
        core.Controller(Params(), 4).run(forces)


def test_step_wants_six_forces(core):
    with pytest.raises(ValueError):
        core.Controller(Params(), 4).step([1.0] * 5)


def test_empty_batch(core):
    res = core.Controller(Params(), 4).run(np.zeros((0, 6)))
    assert res["joints"].shape == (0, 19)
