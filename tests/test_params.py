"""One parameter set: C struct and Python dataclass agree; bad values are refused."""

import dataclasses
import math
import re
from pathlib import Path

import numpy as np
import pytest

from hexapod import Params
from hexapod.params import PMAX
from tests.builds import _core

ROOT = Path(__file__).resolve().parent.parent


def header_fields():
    h = (ROOT / "csrc" / "hx.h").read_text()
    body = h[h.index("typedef struct {\n    double dt;") : h.index("} hx_params;")]
    names = []
    for line in body.splitlines()[1:]:
        decl = line.split("/*")[0].strip()
        if decl:
            names += [
                n.strip() for n in re.match(r"(?:double|int)\s+(.*);", decl).group(1).split(",")
            ]
    return names


@pytest.mark.needs_c
def test_c_defaults_equal_python_defaults():
    c = _core.params_default()
    py = Params().as_dict()
    assert list(py) == header_fields()  # same fields, same order as hx_params
    assert set(c) == set(py)  # and the binding declares them all
    for name, v in py.items():  # Python's bools and enums are the C struct's ints
        assert c[name] == v and type(c[name]) is (float if type(v) is float else int), name
        assert isinstance(v, float) == isinstance(c[name], float), name


def test_header_constants_match_python():
    h = (ROOT / "csrc" / "hx.h").read_text()
    from hexapod import params as P

    for c_name, py in [
        ("HX_PMAX", P.PMAX),
        ("HX_DELAY_LEN", P.DELAY_LEN),
        ("HX_NJOINTS", P.NJOINTS),
        ("HX_LEGS", len(P.LEGS)),
    ]:
        assert int(re.search(rf"#define {c_name} (\d+)", h).group(1)) == py
    for c_name, py in [
        ("HX_FLAG_IK_CLAMPED", P.FLAG_IK_CLAMPED),
        ("HX_FLAG_SENSOR_REJECTED", P.FLAG_SENSOR_REJECTED),
        ("HX_FLAG_CPG_RESTART", P.FLAG_CPG_RESTART),
        ("HX_MODEL_FORWARD", P.MODEL_FORWARD),
        ("HX_SWING_SEMICIRCLE", P.SWING_SEMICIRCLE),
        ("HX_FB_S4", P.FB_S4),
    ]:
        assert int(re.search(rf"{c_name} = (\d+)", h).group(1)) == py
    assert float(re.search(r"#define HX_MAX_LENGTH (\S+)", h).group(1)) == P.MAX_LENGTH


@pytest.mark.parametrize(
    "change",
    [
        {"dt": 0.0},
        {"l2": -0.1},
        {"l3": math.nan},
        {"mu_init": 0.5},
        {"tau": 60},
        {"f_low": 0.9, "f_high": 0.5},
        {"dz_min": 0.1},
        {"model": 2},
        {"feedback": 3},
        {"stride": math.inf},
        {"tau": 1.5},
        {"gravity": 0.0},
        {"tc_min": 2.0},
    ],
)
def test_bad_params_raise(core, change):
    with pytest.raises(ValueError):
        core.Controller(Params(**change), 4)


@pytest.mark.parametrize("p", [0, -1, PMAX + 1, 2.5, "4", None, True])
def test_bad_period_raises_and_leaves_state(core, p):
    with pytest.raises(ValueError):
        core.Controller(Params(), p)
    a, b = core.Controller(Params(), 5), core.Controller(Params(), 5)
    a.run(np.zeros((100, 6)))
    b.run(np.zeros((100, 6)))
    with pytest.raises(ValueError):
        a.set_period(p)
    assert a.period == 5
    assert dataclasses.astuple(a.step([1.0] * 6)) == dataclasses.astuple(b.step([1.0] * 6))


def test_bad_periods_in_a_batch_raise_before_any_step(core):
    ctl = core.Controller(Params(), 4)
    with pytest.raises(ValueError):
        ctl.run(np.zeros((10, 6)), periods=[4] * 9 + [0])
    with pytest.raises(ValueError):
        ctl.run(np.zeros((10, 6)), periods=[4] * 9)
    fresh = core.Controller(Params(), 4)
    assert dataclasses.astuple(ctl.step([0.0] * 6)) == dataclasses.astuple(fresh.step([0.0] * 6))


def test_reset_returns_to_the_start(core):
    ctl = core.Controller(Params(), 6)
    first = ctl.run(np.zeros((300, 6)))
    ctl.set_period(8)
    ctl.run(np.zeros((50, 6)))
    ctl.reset()
    assert ctl.period == 6
    again = ctl.run(np.zeros((300, 6)))
    assert all(np.array_equal(first[k], again[k]) for k in first)
