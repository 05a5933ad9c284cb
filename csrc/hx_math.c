/* Own exp / tanh / sigmoid / atan2 / asin / acos / sincos, and sqrt and division.
 *
 * Range reduction + polynomial, only + - * / and sqrt (all correctly rounded in
 * IEEE-754), so the host build, the Cortex-M3 soft-float build and the Python
 * mirror (hexapod/reference/hx_math.py) produce the same bits. Coefficients come
 * from tools/fit_math.py; tests/test_math.py proves both copies are equal. */
#include "hx_math.h"

#include <math.h> /* sqrt and HUGE_VAL only */
#include <stdint.h>

static const double PI_LO = 0x1.1a62633145c07p-53; /* pi - HX_PI */
static const double PIO2 = 0x1.921fb54442d18p+0;
static const double PIO2_LO = 0x1.1a62633145c07p-54;
static const double PIO4 = 0x1.921fb54442d18p-1;
static const double PIO4_LO = 0x1.1a62633145c07p-55;
static const double ATAN_HALF = 0x1.dac670561bb4fp-2; /* arctan 1/2 */
static const double ATAN_HALF_LO = 0x1.a2b7f222f65e2p-56;

/* exp: x = k ln2 + r, ln2 split so that k * LN2_HI is exact for |k| < 2^11 */
static const double INV_LN2 = 0x1.71547652b82fep+0;
static const double LN2_HI = 0x1.62e42fee00000p-1;
static const double LN2_LO = 0x1.a39ef35793c76p-33;
static const double EXP_MAX = 0x1.62e42fefa39efp+9; /* ln(DBL_MAX) */
static const double EXP_MIN = -745.2;
/* sin/cos: x = k pi/2 + r, pi/2 split in three; k * PIO2_1 exact for |k| < 2^20 */
static const double TWO_OVER_PI = 0x1.45f306dc9c883p-1;
static const double PIO2_1 = 0x1.921fb54400000p+0;
static const double PIO2_2 = 0x1.0b4611a600000p-34;
static const double PIO2_3 = 0x1.3198a2e037073p-69;

static const double EXPM1_P[10] = {
    0x1.0000000000003p-1, 0x1.5555555555560p-3, 0x1.555555555369cp-5,
    0x1.111111110e9dep-7, 0x1.6c16c17ad846ep-10, 0x1.a01a01b591319p-13,
    0x1.a019b0f8da440p-16, 0x1.71dde2f050574p-19, 0x1.289a6f4d141dap-22,
    0x1.af948a0cb8abbp-26,
};
static const double TANH_P[11] = {
    -0x1.5555555555556p-2, 0x1.1111111111087p-3, -0x1.ba1ba1ba0bfdcp-5,
    0x1.664f487c676d4p-6, -0x1.226e33f5da56fp-7, 0x1.d6d370f5803dap-9,
    -0x1.7d9b5a872c155p-10, 0x1.34e8dad3f3b2dp-11, -0x1.edb3cb1bc8d21p-13,
    0x1.6a5c05a2f24d0p-14, -0x1.688f0b8135a52p-16,
};
static const double ATAN_P[8] = {
    -0x1.5555555555555p-2, 0x1.9999999994083p-3, -0x1.2492491d4cdc6p-3,
    0x1.c71c6a825a81cp-4, -0x1.745b4cd70897cp-4, 0x1.3ad60ceaa3200p-4,
    -0x1.0c6e9966497bfp-4, 0x1.82da8c1edbc5ap-5,
};
static const double ASIN_P[13] = {
    0x1.5555555555568p-3, 0x1.333333332ba5dp-4, 0x1.6db6db77fd858p-5,
    0x1.f1c716f047999p-6, 0x1.6e8c66d284580p-6, 0x1.1c3e9e1c10aecp-6,
    0x1.cb4cefe28c85ep-7, 0x1.6b4a322173eb6p-7, 0x1.9c49ee34b6392p-7,
    -0x1.9c46de76e8ef0p-9, 0x1.3909d1b7eb5f0p-5, -0x1.671889df3bb26p-5,
    0x1.7c961d84989f1p-5,
};
static const double SIN_P[7] = {
    -0x1.555555555555bp-3, 0x1.1111111111306p-7, -0x1.a01a01a0c322dp-13,
    0x1.71de3b9fa4029p-19, -0x1.ae669709cbf10p-26, 0x1.62ef00b8687efp-33,
    -0x1.5e3c0da9d7d97p-40,
};
static const double COS_P[7] = {
    0x1.5555555555557p-5, -0x1.6c16c16c16dc6p-10, 0x1.a01a01a0cb381p-16,
    -0x1.27e4fced80fc7p-22, 0x1.1ef03763d4a72p-29, -0x1.97ee71e4436e7p-37,
    0x1.128af8e4c9156p-43,
};

/* bit-level helpers: exact, and on a soft-float target far cheaper than float compares */
static uint64_t bits(double x)
{
    union { double d; uint64_t u; } v;
    v.d = x;
    return v.u;
}

static double from_bits(uint64_t u)
{
    union { double d; uint64_t u; } v;
    v.u = u;
    return v.d;
}

#define SIGN 0x8000000000000000ull
#define INF_BITS 0x7FF0000000000000ull

#define MANT 0x000FFFFFFFFFFFFFull
#define IMPLICIT 0x0010000000000000ull /* also the smallest normal's bits */
#define NORMAL_SPAN (INF_BITS - IMPLICIT) /* u - IMPLICIT < NORMAL_SPAN: u is normal */

/* 2^31 / sqrt(U) at the middle of [i/8, (i+1)/8) for i = 8..31, U in [1, 4): 5 bits */
static const uint32_t RSQRT0[24] = {
    2083365155u, 1970666148u, 1874477404u, 1791125178u, 1717986918u, 1653133683u,
    1595110809u, 1542797797u, 1495315679u, 1451963954u, 1412176548u, 1375490368u,
    1341522400u, 1309952745u, 1280511845u, 1252970736u, 1227133513u, 1202831433u,
    1179918260u, 1158266544u, 1137764631u, 1118314230u, 1099828424u, 1082230034u,
};

/* (d * k) >> sh for a signed d, rounding toward zero: no shift of a negative number */
static int64_t scaled(int64_t d, uint32_t k, int pre, int sh)
{
    uint64_t mag = d < 0 ? (uint64_t)0 - (uint64_t)d : (uint64_t)d;
    int64_t v = (int64_t)(((mag >> pre) * k) >> sh);
    return d < 0 ? -v : v;
}

/* The correctly rounded square root and quotient of IEEE-754 in integer arithmetic: the
 * same bits as sqrt() and "/" (there is one correctly rounded result), for a fraction of
 * soft float's cost on the Cortex-M3 (bit-by-bit loops there; docs/firmware.md). A
 * 32-bit estimate, one correction with the exact residual, then the residual modulo
 * 2^64 (it is small) puts the root or quotient on the right integer. Operands or
 * results off the normal range take the compiler's operation. */
double hx_sqrt(double x)
{
    uint64_t b = bits(x), m, u, r, s;
    uint32_t uh, y;
    int64_t rem;
    int e, i;
    if (b - IMPLICIT >= NORMAL_SPAN) /* zero, subnormal, negative, inf, NaN */
        return sqrt(x);
    e = (int)(b >> 52) - 1023; /* x = m 2^(e - 52) */
    m = (b & MANT) | IMPLICIT;
    if (e & 1) { /* e even, m in [2^52, 2^54): the root is sqrt(m 2^52) 2^(e/2 - 52) */
        m <<= 1;
        e -= 1;
    }
    u = m << 10; /* U = u / 2^62 in [1, 4) */
    uh = (uint32_t)(u >> 32);
    y = RSQRT0[(u >> 59) - 8]; /* Y = y / 2^31 ~ 1 / sqrt(U) */
    for (i = 0; i < 3; i++) { /* Newton, Y (3 - U Y^2) / 2 <= 1 / sqrt(U): 5, 10, 20, 29 bits */
        uint64_t uy2 = ((uint64_t)uh * (uint32_t)(((uint64_t)y * y) >> 31)) >> 30;
        y = (uint32_t)(((uint64_t)y * (0x180000000ull - uy2)) >> 32);
    }
    s = ((uint64_t)uh * y) >> 30; /* sqrt(U) 2^31 to ~16 units */
    /* r = floor(sqrt(N)), N = m 2^54: s 2^22 + (N - s^2 2^44) / (2 s 2^22), to +-2 */
    rem = (int64_t)(u - s * s);
    r = (s << 22) + (uint64_t)scaled(rem, y, 9, 32);
    rem = (int64_t)((m << 54) - r * r); /* N - r^2, exact: it is far below 2^63 */
    while (rem < 0) {
        rem += (int64_t)(2 * r - 1);
        r--;
    }
    while (rem > (int64_t)(2 * r)) {
        rem -= (int64_t)(2 * r + 1);
        r++;
    }
    /* round(sqrt(m 2^52)) = (floor(2 sqrt(m 2^52)) + 1) / 2: a root is never a tie */
    return from_bits(((uint64_t)(e / 2 + 1023) << 52) + ((r + 1) >> 1) - IMPLICIT);
}

double hx_div(double a, double b)
{
    uint64_t ua = bits(a) & ~SIGN, ub = bits(b) & ~SIGN, ma, mb, q, qh;
    uint32_t bh, z;
    int64_t rem;
    int e;
    if (ua - IMPLICIT >= NORMAL_SPAN || ub - IMPLICIT >= NORMAL_SPAN)
        return a / b;
    e = (int)(ua >> 52) - (int)(ub >> 52) + 1023; /* biased exponent of the quotient */
    ma = (ua & MANT) | IMPLICIT;
    mb = (ub & MANT) | IMPLICIT;
    if (ma < mb) { /* ma / mb in [1, 2) */
        ma <<= 1;
        e--;
    }
    if (e < 1 || e > 2045) /* subnormal or overflowing quotient */
        return a / b;
    bh = (uint32_t)(mb >> 21); /* B = bh / 2^31 in [1, 2) */
    z = (0xFFFFFFFFu / (bh >> 16)) << 14; /* Z = z / 2^31 ~ 1 / B to 15 bits (< 2^31) */
    /* Newton, Z (2 - B Z) <= 1 / B: 29 bits */
    z = (uint32_t)(((uint64_t)z * (0x100000000ull - (((uint64_t)bh * z) >> 31))) >> 31);
    qh = ((uint64_t)(uint32_t)(ma >> 22) * z) >> 30; /* ma 2^31 / mb to +-16: may reach 2^32 */
    /* q = floor(ma 2^53 / mb): qh 2^22 + (ma 2^53 - qh 2^22 mb) / mb, to +-2 */
    rem = (int64_t)((ma << 31) - qh * mb);
    q = (qh << 22) + (uint64_t)scaled(rem, z, 27, 34);
    rem = (int64_t)((ma << 53) - q * mb); /* exact: a few mb */
    while (rem < 0) {
        rem += (int64_t)mb;
        q--;
    }
    while (rem >= (int64_t)mb) {
        rem -= (int64_t)mb;
        q++;
    }
    /* q has one bit below the result's last; ties (rem = 0) to even */
    q = (q >> 1) + ((q & 1) && (rem != 0 || (q & 2)));
    return from_bits(((bits(a) ^ bits(b)) & SIGN) | (((uint64_t)e << 52) + q - IMPLICIT));
}

int hx_isfinite(double x) { return (bits(x) & INF_BITS) != INF_BITS; }

int hx_same(double a, double b) { return bits(a) == bits(b); }

/* the bound also keeps hx_wrap to one turn (1e300 - 2 pi is 1e300) */
int hx_angle_ok(double a) { return hx_isfinite(a) && a >= -2.0 * HX_PI && a <= 2.0 * HX_PI; }

double hx_wrap(double a)
{
    while (a > HX_PI)
        a -= 2.0 * HX_PI;
    while (a <= -HX_PI)
        a += 2.0 * HX_PI;
    return a;
}

/* nearest integer (ties away from zero); callers guarantee |t| < 2^30 */
static int round_to_int(double t) { return t >= 0.0 ? (int)(t + 0.5) : (int)(t - 0.5); }

/* 2^k for -1022 <= k <= 1023, built from its bit pattern */
static double pow2(int k) { return from_bits((uint64_t)(k + 1023) << 52); }

/* x * 2^k for -1080 <= k <= 1024 in at most two exact power-of-two steps */
static double scale2(double x, int k)
{
    if (k > 1023)
        return x * pow2(1023) * pow2(k - 1023);
    if (k < -1022)
        return x * pow2(k + 54) * pow2(-54);
    return x * pow2(k);
}

/* exp(r) - 1 for |r| <= ln2/2 */
static double expm1_kernel(double r) { return r + r * r * hx_horner(EXPM1_P, 10, r); }

double hx_exp(double x)
{
    int k;
    double r;
    if (x != x)
        return x;
    if (x > EXP_MAX)
        return HUGE_VAL;
    if (x < EXP_MIN)
        return 0.0;
    k = round_to_int(x * INV_LN2);
    r = (x - k * LN2_HI) - k * LN2_LO;
    return scale2(1.0 + expm1_kernel(r), k);
}

/* tanh(x) for |x| <= 0.55 */
static double tanh_kernel(double x)
{
    double v = x * x;
    return x + x * v * hx_horner(TANH_P, 11, v);
}

double hx_tanh(double x)
{
    double ax = x < 0.0 ? -x : x, t;
    if (ax != ax)
        return x;
    if (ax > 22.0)
        t = 1.0;
    else if (ax <= 0.55)
        t = tanh_kernel(ax);
    else /* tanh a = 1 - 2 / (e^(2a) + 1), no cancellation for a > 0.55 */
        t = 1.0 - hx_div(2.0, hx_exp(2.0 * ax) + 1.0);
    return x < 0.0 ? -t : t;
}

/* 1 / (1 + exp(-a)); 0 or 1 in the limits, never a division by zero */
double hx_sigmoid(double a) { return hx_div(1.0, 1.0 + hx_exp(-a)); }

/* atan(u) for |u| <= 0.25 */
static double atan_kernel(double u)
{
    double v = u * u;
    return u + u * v * hx_horner(ATAN_P, 8, v);
}

/* x 2^-k for k = 1, 2: by the exponent alone where that is exact (x normal, its exponent
 * field above k), else the multiply; the same bits as 0.5 x and 0.25 x, for a few
 * instructions where a soft-float multiply takes 36 */
static double down(double x, int k)
{
    uint64_t e = bits(x) & INF_BITS, step = (uint64_t)k << 52;
    if (e > step && e != INF_BITS)
        return from_bits(bits(x) - step);
    return x * (k == 1 ? 0.5 : 0.25);
}

/* atan(n / d) for 0 <= n <= d, d > 0: three intervals, each reduced with one division
 * to |u| <= 0.25; n < d / 4 compared as bit patterns (non-negative doubles order as
 * those do) */
static double atan_ratio(double n, double d)
{
    if (bits(n) < bits(down(d, 2)))
        return atan_kernel(hx_div(n, d));
    if (n < 0.75 * d) /* arctan t = arctan 1/2 + arctan((t - 1/2) / (1 + t/2)) */
        return ATAN_HALF + (atan_kernel(hx_div(n - down(d, 1), d + down(n, 1))) + ATAN_HALF_LO);
    return PIO4 + (atan_kernel(hx_div(n - d, n + d)) + PIO4_LO); /* pi/4 + arctan((t-1)/(t+1)) */
}

/* non-negative doubles order as their bit patterns do, so the case analysis below
 * runs on integers; the results are those of the float comparisons they replace */
double hx_atan2(double y, double x)
{
    uint64_t bx = bits(x), by = bits(y), ux = bx & ~SIGN, uy = by & ~SIGN;
    double ax = from_bits(ux), ay = from_bits(uy), a;
    if (ux > INF_BITS || uy > INF_BITS) /* NaN */
        return x + y;
    if (ux == INF_BITS || uy == INF_BITS) /* keep inf / inf out of the ratios */
        a = ux == uy ? PIO4 : uy == INF_BITS ? PIO2 : 0.0;
    else if ((ux | uy) == 0)
        a = 0.0;
    else if (uy <= ux)
        a = atan_ratio(ay, ax);
    else
        a = PIO2 - (atan_ratio(ax, ay) - PIO2_LO);
    if (bx & SIGN)
        a = HX_PI - (a - PI_LO);
    return by & SIGN ? -a : a;
}

/* asin(x) for |x| <= 0.56 */
static double asin_kernel(double x)
{
    double v = x * x;
    return x + x * v * hx_horner(ASIN_P, 13, v);
}

double hx_asin(double x)
{
    double ax, a, s;
    if (x != x)
        return x;
    ax = x < 0.0 ? -x : x;
    if (ax > 1.0)
        ax = 1.0;
    if (ax <= 0.56) { /* above, 2 arcsin s < 1 keeps the subtraction below nearly exact */
        a = asin_kernel(ax);
    } else { /* arcsin a = pi/2 - 2 arcsin(sqrt((1 - a) / 2)) */
        s = hx_sqrt((1.0 - ax) * 0.5);
        a = PIO2 - (2.0 * asin_kernel(s) - PIO2_LO);
    }
    return x < 0.0 ? -a : a;
}

double hx_acos(double x)
{
    double s, a;
    if (x != x)
        return x;
    if (x > 1.0)
        x = 1.0;
    else if (x < -1.0)
        x = -1.0;
    if (-0.5 <= x && x <= 0.5) /* acos x = pi/2 - asin x */
        return PIO2 - (asin_kernel(x) - PIO2_LO);
    s = hx_sqrt((1.0 - (x > 0.0 ? x : -x)) * 0.5);
    a = 2.0 * asin_kernel(s);
    if (x > 0.0) /* arccos x = 2 arcsin(sqrt((1 - x) / 2)) */
        return a;
    return HX_PI - (a - PI_LO); /* arccos x = pi - 2 arcsin(sqrt((1 + x) / 2)) */
}

static double sin_kernel(double r)
{
    double v = r * r;
    return r + r * v * hx_horner(SIN_P, 7, v);
}

static double cos_kernel(double r)
{
    double v = r * r;
    return (1.0 - 0.5 * v) + v * v * hx_horner(COS_P, 7, v);
}

void hx_sincos(double x, double *s, double *c)
{
    int k;
    double r, sr, cr;
    if (!(-HX_TRIG_MAX <= x && x <= HX_TRIG_MAX)) {
        *s = x != x ? x - x : HUGE_VAL - HUGE_VAL;
        *c = HUGE_VAL - HUGE_VAL;
        return;
    }
    k = round_to_int(x * TWO_OVER_PI);
    r = ((x - k * PIO2_1) - k * PIO2_2) - k * PIO2_3;
    sr = sin_kernel(r);
    cr = cos_kernel(r);
    switch ((unsigned)k & 3u) {
    case 0: *s = sr; *c = cr; break;
    case 1: *s = cr; *c = -sr; break;
    case 2: *s = -sr; *c = -cr; break;
    default: *s = -cr; *c = sr; break;
    }
}
