"""Own exp / tanh / sigmoid / atan2 / asin / acos / sincos: mirror of csrc/hx_math.c.

Every function here performs the same IEEE-754 double operations, in the same
order, as its C twin, so both give the same bits. Coefficients come from
tools/fit_math.py; tests/test_math.py proves they equal the C copies.
Only + - * / and sqrt are used: those are correctly rounded in both languages.
"""
import math

from .hx_poly import hx_horner

H = float.fromhex

INF = math.inf
PI = H("0x1.921fb54442d18p+1")
PI_LO = H("0x1.1a62633145c07p-53")  # pi - PI
PIO2 = H("0x1.921fb54442d18p+0")
PIO2_LO = H("0x1.1a62633145c07p-54")
PIO4 = H("0x1.921fb54442d18p-1")
PIO4_LO = H("0x1.1a62633145c07p-55")
ATAN_HALF = H("0x1.dac670561bb4fp-2")  # atan(0.5)
ATAN_HALF_LO = H("0x1.a2b7f222f65e2p-56")

# exp: x = k ln2 + r with ln2 split so that k * LN2_HI is exact for |k| < 2^11
INV_LN2 = H("0x1.71547652b82fep+0")
LN2_HI = H("0x1.62e42fee00000p-1")
LN2_LO = H("0x1.a39ef35793c76p-33")
EXP_MAX = H("0x1.62e42fefa39efp+9")  # ln(DBL_MAX)
EXP_MIN = -745.2
# sin/cos: x = k pi/2 + r, pi/2 split in three; k * PIO2_1 exact for |k| < 2^20
TWO_OVER_PI = H("0x1.45f306dc9c883p-1")
PIO2_1 = H("0x1.921fb54400000p+0")
PIO2_2 = H("0x1.0b4611a600000p-34")
PIO2_3 = H("0x1.3198a2e037073p-69")
TRIG_MAX = 1.0e6  # outside [-TRIG_MAX, TRIG_MAX] (never used by the core) sincos is NaN

EXPM1_P = tuple(map(H, (
    "0x1.0000000000003p-1", "0x1.5555555555560p-3", "0x1.555555555369cp-5",
    "0x1.111111110e9dep-7", "0x1.6c16c17ad846ep-10", "0x1.a01a01b591319p-13",
    "0x1.a019b0f8da440p-16", "0x1.71dde2f050574p-19", "0x1.289a6f4d141dap-22",
    "0x1.af948a0cb8abbp-26")))
TANH_P = tuple(map(H, (
    "-0x1.5555555555556p-2", "0x1.1111111111087p-3", "-0x1.ba1ba1ba0bfdcp-5",
    "0x1.664f487c676d4p-6", "-0x1.226e33f5da56fp-7", "0x1.d6d370f5803dap-9",
    "-0x1.7d9b5a872c155p-10", "0x1.34e8dad3f3b2dp-11", "-0x1.edb3cb1bc8d21p-13",
    "0x1.6a5c05a2f24d0p-14", "-0x1.688f0b8135a52p-16")))
ATAN_P = tuple(map(H, (
    "-0x1.5555555555555p-2", "0x1.9999999994083p-3", "-0x1.2492491d4cdc6p-3",
    "0x1.c71c6a825a81cp-4", "-0x1.745b4cd70897cp-4", "0x1.3ad60ceaa3200p-4",
    "-0x1.0c6e9966497bfp-4", "0x1.82da8c1edbc5ap-5")))
ASIN_P = tuple(map(H, (
    "0x1.5555555555568p-3", "0x1.333333332ba5dp-4", "0x1.6db6db77fd858p-5",
    "0x1.f1c716f047999p-6", "0x1.6e8c66d284580p-6", "0x1.1c3e9e1c10aecp-6",
    "0x1.cb4cefe28c85ep-7", "0x1.6b4a322173eb6p-7", "0x1.9c49ee34b6392p-7",
    "-0x1.9c46de76e8ef0p-9", "0x1.3909d1b7eb5f0p-5", "-0x1.671889df3bb26p-5",
    "0x1.7c961d84989f1p-5")))
SIN_P = tuple(map(H, (
    "-0x1.555555555555bp-3", "0x1.1111111111306p-7", "-0x1.a01a01a0c322dp-13",
    "0x1.71de3b9fa4029p-19", "-0x1.ae669709cbf10p-26", "0x1.62ef00b8687efp-33",
    "-0x1.5e3c0da9d7d97p-40")))
COS_P = tuple(map(H, (
    "0x1.5555555555557p-5", "-0x1.6c16c16c16dc6p-10", "0x1.a01a01a0cb381p-16",
    "-0x1.27e4fced80fc7p-22", "0x1.1ef03763d4a72p-29", "-0x1.97ee71e4436e7p-37",
    "0x1.128af8e4c9156p-43")))


def is_finite(x):
    return x - x == 0.0


def angle_ok(a):
    return is_finite(a) and -2.0 * PI <= a <= 2.0 * PI


def wrap(a):
    while a > PI:
        a -= 2.0 * PI
    while a <= -PI:
        a += 2.0 * PI
    return a


def round_to_int(t):
    """Nearest integer (ties away from zero) of |t| < 2^30, as the C cast does."""
    return int(t + 0.5) if t >= 0.0 else int(t - 0.5)


def pow2(k):
    """2^k for -1022 <= k <= 1023, exact."""
    return math.ldexp(1.0, k)


def scale2(x, k):
    """x * 2^k for -1080 <= k <= 1024 in at most two exact power-of-two steps."""
    if k > 1023:
        return x * pow2(1023) * pow2(k - 1023)
    if k < -1022:
        return x * pow2(k + 54) * pow2(-54)
    return x * pow2(k)


def expm1_kernel(r):
    """exp(r) - 1 for |r| <= ln2/2."""
    return r + r * r * hx_horner(EXPM1_P, r)


def reduce_ln2(x):
    """k, r with x = k ln2 + r, |r| <= ln2/2 (|x| <= 746)."""
    k = round_to_int(x * INV_LN2)
    return k, (x - k * LN2_HI) - k * LN2_LO


def hx_exp(x):
    if x != x:
        return x
    if x > EXP_MAX:
        return INF
    if x < EXP_MIN:
        return 0.0
    k, r = reduce_ln2(x)
    return scale2(1.0 + expm1_kernel(r), k)


def tanh_kernel(x):
    """tanh(x) for |x| <= 0.55."""
    v = x * x
    return x + x * v * hx_horner(TANH_P, v)


def hx_tanh(x):
    ax = -x if x < 0.0 else x
    if ax != ax:
        return x
    if ax > 22.0:
        t = 1.0
    elif ax <= 0.55:
        t = tanh_kernel(ax)
    else:  # tanh a = 1 - 2 / (exp(2a) + 1), no cancellation for a > 0.55
        t = 1.0 - 2.0 / (hx_exp(2.0 * ax) + 1.0)
    return -t if x < 0.0 else t


def hx_sigmoid(a):
    """1 / (1 + exp(-a)); 0 or 1 in the limits, never a division by zero."""
    return 1.0 / (1.0 + hx_exp(-a))


def atan_kernel(u):
    """atan(u) for |u| <= 0.25."""
    v = u * u
    return u + u * v * hx_horner(ATAN_P, v)


def atan_ratio(n, d):
    """atan(n / d) for 0 <= n <= d, d > 0: three intervals, one division each."""
    if n < 0.25 * d:
        return atan_kernel(n / d)
    if n < 0.75 * d:  # atan t = atan(1/2) + atan((t - 1/2) / (1 + t/2))
        return ATAN_HALF + (atan_kernel((n - 0.5 * d) / (d + 0.5 * n)) + ATAN_HALF_LO)
    return PIO4 + (atan_kernel((n - d) / (n + d)) + PIO4_LO)  # pi/4 + atan((t-1)/(t+1))


def sign_bit(x):
    return math.copysign(1.0, x) < 0.0


def hx_atan2(y, x):
    if x != x or y != y:
        return x + y
    ax = math.fabs(x)  # +0.0 for -0.0: atan2(-0.0, 1) is -0.0
    ay = math.fabs(y)
    if ax == INF or ay == INF:  # keep inf / inf out of the ratios
        a = PIO4 if ax == ay else PIO2 if ay == INF else 0.0
    elif ay == 0.0 and ax == 0.0:
        a = 0.0
    elif ay <= ax:
        a = atan_ratio(ay, ax)
    else:
        a = PIO2 - (atan_ratio(ax, ay) - PIO2_LO)
    if sign_bit(x):
        a = PI - (a - PI_LO)
    return -a if sign_bit(y) else a


def asin_kernel(x):
    """asin(x) for |x| <= 0.56."""
    v = x * x
    return x + x * v * hx_horner(ASIN_P, v)


def hx_asin(x):
    """asin on [-1, 1]; arguments outside are clamped (IK cosines may round past 1)."""
    if x != x:
        return x
    ax = -x if x < 0.0 else x
    if ax > 1.0:
        ax = 1.0
    if ax <= 0.56:  # above, 2 arcsin s < 1 keeps the subtraction below nearly exact
        a = asin_kernel(ax)
    else:  # asin a = pi/2 - 2 asin(sqrt((1 - a) / 2))
        s = math.sqrt((1.0 - ax) * 0.5)
        a = PIO2 - (2.0 * asin_kernel(s) - PIO2_LO)
    return -a if x < 0.0 else a


def hx_acos(x):
    """acos on [-1, 1]; arguments outside are clamped."""
    if x != x:
        return x
    if x > 1.0:
        x = 1.0
    elif x < -1.0:
        x = -1.0
    if -0.5 <= x <= 0.5:  # acos x = pi/2 - asin x
        return PIO2 - (asin_kernel(x) - PIO2_LO)
    s = math.sqrt((1.0 - (x if x > 0.0 else -x)) * 0.5)
    a = 2.0 * asin_kernel(s)
    if x > 0.0:  # acos x = 2 asin(sqrt((1 - x) / 2))
        return a
    return PI - (a - PI_LO)  # acos x = pi - 2 asin(sqrt((1 + x) / 2))


def sin_kernel(r):
    v = r * r
    return r + r * v * hx_horner(SIN_P, v)


def cos_kernel(r):
    v = r * r
    return (1.0 - 0.5 * v) + v * v * hx_horner(COS_P, v)


def hx_sincos(x):
    """(sin x, cos x); NaN for non-finite x, accurate for |x| <= TRIG_MAX."""
    if not (-TRIG_MAX <= x <= TRIG_MAX):
        return x - x if x != x else INF - INF, INF - INF
    k = round_to_int(x * TWO_OVER_PI)
    r = ((x - k * PIO2_1) - k * PIO2_2) - k * PIO2_3
    s, c = sin_kernel(r), cos_kernel(r)
    q = k & 3
    if q == 0:
        return s, c
    if q == 1:
        return c, -s
    if q == 2:
        return -s, -c
    return -c, s
