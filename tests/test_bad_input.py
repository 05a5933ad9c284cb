"""Bad sensor input is flagged and never reaches the outputs as NaN."""

import math
from dataclasses import fields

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


@pytest.mark.parametrize(
    "forces", [np.zeros((5, 5)), np.zeros(6), np.zeros((2, 6, 1)), [["a"] * 6]]
)
def test_bad_force_shapes_raise(core, forces):
    with pytest.raises(ValueError):
        core.Controller(Params(), 4).run(forces)


def test_step_wants_six_forces(core):
    with pytest.raises(ValueError):
        core.Controller(Params(), 4).step([1.0] * 5)


def test_empty_batch(core):
    res = core.Controller(Params(), 4).run(np.zeros((0, 6)))
    assert res["joints"].shape == (0, 19)


HUGE = [1e160, -1e160, 1e300, -1e300]


@pytest.mark.parametrize(
    "name", [f.name for f in fields(Params) if isinstance(getattr(Params(), f.name), float)]
)
def test_absurd_parameters_are_refused_or_harmless(core, name):
    """Any one float parameter at +-1e160 or +-1e300: the core refuses the set, or every
    output stays finite (link lengths or a stride of 1e160 once gave NaN joint targets)."""
    for v in HUGE:
        try:
            ctl = core.Controller(Params(**{name: v}), 4)
        except ValueError:
            continue
        res = ctl.run(np.full((300, 6), 4.3), periods=np.repeat([4, 8], 150))
        for k, out in res.items():
            if out.dtype == np.float64:
                assert np.isfinite(out).all(), (name, v, k)


def test_lengths_at_the_bound_are_accepted_beyond_refused(core):
    from hexapod.params import MAX_LENGTH

    core.Controller(Params(stride=MAX_LENGTH), 4)
    with pytest.raises(ValueError):
        core.Controller(Params(stride=math.nextafter(MAX_LENGTH, math.inf)), 4)
    with pytest.raises(ValueError):
        core.Controller(Params(neutral_y=-math.nextafter(MAX_LENGTH, math.inf)), 4)
