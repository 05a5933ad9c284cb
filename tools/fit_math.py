"""Fit the polynomial coefficients of the core's own math functions.

Run once by hand; its output is pasted into csrc/hx_math.c and
hexapod/reference/hx_math.py (a test proves the two copies are equal).
Each kernel is f(x) = lead(x) + x^m * P(x^2 or x), P fitted in the Chebyshev
basis against mpmath at 40 digits and converted to powers, so only the small
correction term carries fitting error.
"""

import sys

import mpmath as mp
import numpy as np
from numpy.polynomial import chebyshev as C

mp.mp.dps = 40


def fit(resid, lo, hi, deg, nodes=400):
    """Least-squares Chebyshev fit of resid on [lo, hi], returned as power coefficients."""
    k = np.arange(nodes)
    t = np.cos(np.pi * (k + 0.5) / nodes)
    v = lo + (hi - lo) * (t + 1) / 2
    y = np.array([float(resid(mp.mpf(float(vi)))) for vi in v])
    cheb = C.chebfit(t, y, deg)
    # map t = (2 v - lo - hi) / (hi - lo) back to powers of v
    poly = C.cheb2poly(cheb)
    a, b = 2 / (hi - lo), -(hi + lo) / (hi - lo)
    out = np.zeros(deg + 1)
    for i, c in enumerate(poly):
        out[: i + 1] += c * np.polynomial.polynomial.polypow([b, a], i)[: i + 1]
    return [float(c) for c in out]


KERNELS = {
    # expm1(r) = r + r^2 * P(r),            |r| <= ln2/2
    "EXPM1": (lambda r: (mp.expm1(r) - r) / r**2 if r else mp.mpf(1) / 2, -0.35, 0.35, 9),
    # tanh(x) = x + x^3 * P(x^2),           |x| <= 0.55
    "TANH": (
        lambda v: (mp.tanh(mp.sqrt(v)) / mp.sqrt(v) - 1) / v if v else -mp.mpf(1) / 3,
        0.0,
        0.3025,
        10,
    ),
    # atan(u) = u + u^3 * P(u^2),           |u| <= 0.25
    "ATAN": (
        lambda v: (mp.atan(mp.sqrt(v)) / mp.sqrt(v) - 1) / v if v else -mp.mpf(1) / 3,
        0.0,
        0.0625,
        7,
    ),
    # asin(x) = x + x^3 * P(x^2),           |x| <= 0.56
    "ASIN": (
        lambda v: (mp.asin(mp.sqrt(v)) / mp.sqrt(v) - 1) / v if v else mp.mpf(1) / 6,
        0.0,
        0.3136,
        12,
    ),
    # sin(r) = r + r^3 * P(r^2),            |r| <= pi/4
    "SIN": (
        lambda v: (mp.sin(mp.sqrt(v)) / mp.sqrt(v) - 1) / v if v else -mp.mpf(1) / 6,
        0.0,
        0.6169,
        6,
    ),
    # cos(r) = 1 - r^2/2 + r^4 * P(r^2),    |r| <= pi/4
    "COS": (
        lambda v: (mp.cos(mp.sqrt(v)) - 1 + v / 2) / v**2 if v else mp.mpf(1) / 24,
        0.0,
        0.6169,
        6,
    ),
}

if __name__ == "__main__":
    names = sys.argv[1:] or list(KERNELS)
    for name in names:
        resid, lo, hi, deg = KERNELS[name]
        coeffs = fit(resid, lo, hi, deg)
        print(f"{name}: " + ", ".join(c.hex() for c in coeffs))
