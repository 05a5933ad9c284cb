"""Own math functions: error bound against correctly rounded values, special values,
C = Python bit for bit, and one copy of the coefficients."""

import math
import re
from pathlib import Path

import mpmath as mp
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from hexapod import reference
from hexapod.reference import hx_math
from tests.builds import _core

mp.mp.dps = 40
ROOT = Path(__file__).resolve().parent.parent

# function, its exact twin in mpmath, the range the controller uses, documented bound (ulp)
FUNCS = {
    "exp": (lambda m: m.exp, mp.exp, (-745.0, 709.0), 2.0),
    "tanh": (lambda m: m.tanh, mp.tanh, (-25.0, 25.0), 2.0),
    "sigmoid": (lambda m: m.sigmoid, lambda a: 1 / (1 + mp.exp(-a)), (-40.0, 40.0), 2.5),
    "asin": (lambda m: m.asin, mp.asin, (-1.0, 1.0), 2.0),
    "acos": (lambda m: m.acos, mp.acos, (-1.0, 1.0), 2.0),
    "sin": (lambda m: lambda x: m.sincos(x)[0], mp.sin, (-10.0, 10.0), 2.0),
    "cos": (lambda m: lambda x: m.sincos(x)[1], mp.cos, (-10.0, 10.0), 2.0),
}


def ulp_error(got, exact):
    t = float(exact)
    if t == 0.0:
        return 0.0 if got == 0.0 else math.inf
    return float(abs(mp.mpf(got) - exact) / math.ulp(t))


@pytest.mark.parametrize("name", sorted(FUNCS))
def test_error_bound(name):
    get, exact, (lo, hi), bound = FUNCS[name]
    rng = np.random.default_rng(1)
    xs = np.concatenate(
        [rng.uniform(lo, hi, 4000), rng.uniform(-1, 1, 2000) * min(1, hi), np.linspace(lo, hi, 501)]
    )
    f = get(reference)
    worst = max(ulp_error(f(float(x)), exact(mp.mpf(float(x)))) for x in xs)
    assert worst <= bound, f"{name}: {worst:.2f} ulp"
    # and against Python's math (itself within 1 ulp), where it has the function
    if hasattr(math, name):
        g = getattr(math, name)
        assert all(
            abs(f(float(x)) - g(float(x))) <= (bound + 1) * math.ulp(g(float(x))) for x in xs[:1000]
        )


def test_atan2_error_bound():
    rng = np.random.default_rng(2)
    pts = rng.normal(size=(6000, 2)) * rng.choice([1e-3, 1.0, 1e3], size=(6000, 1))
    worst = max(
        ulp_error(reference.atan2(float(y), float(x)), mp.atan2(mp.mpf(float(y)), mp.mpf(float(x))))
        for y, x in pts
    )
    assert worst <= 2.0, worst


INF, NAN = math.inf, math.nan


@pytest.mark.needs_c
@pytest.mark.parametrize("m", [_core, reference], ids=["c", "ref"])
def test_special_values(m):
    assert m.exp(0.0) == 1.0 and m.exp(1000.0) == INF and m.exp(-1000.0) == 0.0
    assert m.exp(INF) == INF and m.exp(-INF) == 0.0 and math.isnan(m.exp(NAN))
    assert m.exp(709.7) < INF and 0.0 < m.exp(-744.0) < 1e-300
    assert m.tanh(0.0) == 0.0 and m.tanh(1e300) == 1.0 and m.tanh(-1e300) == -1.0
    assert m.tanh(INF) == 1.0 and m.tanh(-INF) == -1.0 and math.isnan(m.tanh(NAN))
    assert m.sigmoid(1e300) == 1.0 and m.sigmoid(-1e300) == 0.0 and m.sigmoid(0.0) == 0.5
    assert m.acos(1.0) == 0.0 and m.acos(-1.0) == hx_math.PI and m.acos(0.0) == hx_math.PIO2
    assert m.asin(1.0) == hx_math.PIO2 and m.asin(-1.0) == -hx_math.PIO2 and m.asin(0.0) == 0.0
    assert m.acos(1.0 + 1e-12) == 0.0 and m.asin(-1.0 - 1e-12) == -hx_math.PIO2  # clamped
    assert math.isnan(m.acos(NAN)) and math.isnan(m.asin(NAN))
    assert m.atan2(0.0, 0.0) == 0.0 and m.atan2(0.0, -0.0) == hx_math.PI
    assert m.atan2(-0.0, -1.0) == -hx_math.PI and m.atan2(1.0, 0.0) == hx_math.PIO2
    assert m.atan2(INF, INF) == hx_math.PIO4 and m.atan2(-1.0, INF) == -0.0
    assert m.atan2(1.0, -INF) == hx_math.PI and math.isnan(m.atan2(NAN, 1.0))
    assert m.sincos(0.0) == (0.0, 1.0)
    assert all(math.isnan(v) for v in m.sincos(INF) + m.sincos(NAN) + m.sincos(1e7))


finite = st.floats(allow_nan=False, allow_infinity=False)


@pytest.mark.needs_c
@settings(max_examples=3000, deadline=None)
@given(
    st.one_of(
        finite,
        st.floats(-50, 50),
        st.floats(-1.5, 1.5),
        st.just(math.nan),
        st.just(math.inf),
        st.just(-math.inf),
    ),
    st.one_of(finite, st.floats(-3, 3)),
)
def test_c_math_equals_python_bits(x, y):
    def b(v):
        return np.array(v, np.float64).view(np.uint64).tolist()

    for name in ("exp", "tanh", "sigmoid", "asin", "acos", "sincos"):
        assert b(getattr(_core, name)(x)) == b(getattr(reference, name)(x)), name
    assert b(_core.atan2(x, y)) == b(reference.atan2(x, y))
    assert b(_core.atan2(y, x)) == b(reference.atan2(y, x))


def c_constants():
    src = (ROOT / "csrc" / "hx_math.c").read_text()
    out = {}
    for m in re.finditer(r"static const double (\w+)(\[\d+\])? = (\{[^}]*\}|[^;]*);", src):
        name, body = m.group(1), m.group(3)
        vals = [
            float.fromhex(v) if "x" in v else float(v)
            for v in re.findall(r"-?0x[0-9a-fA-F.]+p[-+]?\d+|-?\d+\.\d+(?:e[-+]?\d+)?", body)
        ]
        out[name] = tuple(vals) if m.group(2) else vals[0]
    return out


def test_one_copy_of_the_coefficients():
    c = c_constants()
    assert len(c) >= 20
    for name, value in c.items():
        assert getattr(hx_math, name) == value, name
    header = (ROOT / "csrc" / "hx_math.h").read_text()
    assert float.fromhex(re.search(r"HX_PI (\S+)", header).group(1)) == hx_math.PI
    assert float(re.search(r"HX_TRIG_MAX (\S+)", header).group(1)) == hx_math.TRIG_MAX


def from_bits(u):
    return np.array(u, np.uint64).view(np.float64).tolist()


def same_bits(a, b):
    return np.array(a).view(np.uint64) == np.array(b).view(np.uint64) or (a != a and b != b)


# mantissas where an estimate is likeliest to land on the wrong integer: all ones, all
# zeros, alternating, around the halves of a word; exponents at both ends of the range
PATTERNS = (
    0,
    1,
    2,
    2**52 - 1,
    2**52 - 2,
    2**51,
    2**51 - 1,
    2**26,
    2**26 - 1,
    0x5555555555555,
    0xAAAAAAAAAAAAA,
)
EDGES = [
    from_bits(e << 52 | m) for m in PATTERNS for e in (1, 2, 100, 1022, 1023, 1024, 2045, 2046)
]
EDGES += [math.nextafter(v, 0.0) for v in EDGES] + [
    0.0,
    -0.0,
    5e-324,
    2.0**-1022 - 5e-324,
    INF,
    -INF,
    NAN,
    -1.0,
    -5e-324,
]


@pytest.mark.needs_c
def test_sqrt_is_the_correctly_rounded_root():
    """hx_sqrt against libm's sqrt (correctly rounded by IEEE 754): random bit patterns,
    random values of the controller's scale, exact squares and their neighbours (where a
    root is closest to a rounding boundary), the edge patterns."""
    rng = np.random.default_rng(3)
    xs = np.concatenate(
        [
            rng.integers(0, 2**63, 100_000, dtype=np.uint64).view(np.float64),
            rng.uniform(0.0, 0.1, 50_000),
        ]
    )
    squares = rng.uniform(0.5, 3.0, 20_000) ** 2
    xs = np.concatenate([xs, squares, np.nextafter(squares, 0), np.nextafter(squares, 9)])
    for x in xs.tolist() + EDGES:
        want = math.sqrt(x) if not x < 0.0 else NAN
        assert same_bits(_core.sqrt(x), want), x


@pytest.mark.needs_c
def test_div_is_the_correctly_rounded_quotient():
    """hx_div against the hardware's division: random bit patterns (every exponent, so
    subnormal and overflowing quotients take the fallback), controller-scale values,
    quotients within a few ulp of 1 and of 2 (where the mantissa shift happens), exact
    quotients, all pairs of edge patterns."""
    rng = np.random.default_rng(4)
    n = 100_000
    a = np.concatenate(
        [rng.integers(0, 2**64, n, dtype=np.uint64).view(np.float64), rng.uniform(-2.0, 2.0, n)]
    )
    b = np.concatenate(
        [rng.integers(0, 2**64, n, dtype=np.uint64).view(np.float64), rng.uniform(-2.0, 2.0, n)]
    )
    near = rng.uniform(1.0, 2.0, 20_000)
    k = rng.integers(-4, 5, near.size)
    pairs = list(zip(a.tolist(), b.tolist()))
    pairs += [(float(x + k_ * math.ulp(x)), float(x)) for x, k_ in zip(near, k)]
    pairs += [(float(2 * x + k_ * math.ulp(2 * x)), float(x)) for x, k_ in zip(near, k)]
    pairs += [(x, y) for x in EDGES for y in EDGES]
    # exact quotients (products of two 26-bit integers by one of them): remainder 0
    f, g = rng.integers(2**20, 2**26, (2, 50_000)).astype(np.float64)
    pairs += list(zip((f * g).tolist(), f.tolist()))
    for x, y in pairs:
        with np.errstate(all="ignore"):
            want = float(np.float64(x) / np.float64(y))
        assert same_bits(_core.div(x, y), want), (x, y)
