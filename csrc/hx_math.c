/* Own exp / tanh / sigmoid / atan2 / asin / acos / sincos.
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
static const double ATAN_HALF = 0x1.dac670561bb4fp-2; /* atan(0.5) */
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

static const double EXPM1_P[12] = {
    0x1.0000000000001p-1, 0x1.555555555555ep-3, 0x1.5555555555890p-5,
    0x1.111111110ed94p-7, 0x1.6c16c16a12646p-10, 0x1.a01a01a90cfa7p-13,
    0x1.a01a0ef551c87p-16, 0x1.71de3ecf826dfp-19, 0x1.27c1f0e5be32cp-22,
    0x1.ada2e48996240p-26, 0x1.5e748ed3cf7f6p-29, 0x1.c9bccf72b0fa1p-32,
};
static const double TANH_P[12] = {
    -0x1.5555555555558p-2, 0x1.1111111110ea9p-3, -0x1.ba1ba1b9ce4eep-5,
    0x1.664f4864b5ecap-6, -0x1.226e2f50d9de5p-7, 0x1.d6d26008a1db2p-9,
    -0x1.7d87b8ce9b13fp-10, 0x1.33ff78e32470ap-11, -0x1.dfb649bc783f0p-13,
    0x1.276cca15cd49cp-14, 0x1.586a12a1a2100p-23, -0x1.aaf5be3cbc318p-17,
};
static const double ATAN_P[9] = {
    -0x1.5555555555559p-2, 0x1.9999999999a50p-3, -0x1.24924924a9d01p-3,
    0x1.c71c71df4e46bp-4, -0x1.745d1bb3e3010p-4, 0x1.3b13c5801b84fp-4,
    -0x1.10fdcd7df2a5fp-4, 0x1.dca5bd829a7b2p-5, -0x1.6735d29b23d56p-5,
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

/* c[0] + c[1] v + ... evaluated from the highest power down */
static double horner(const double *c, int n, double v)
{
    double acc = c[n - 1];
    int i;
    for (i = n - 2; i >= 0; i--)
        acc = acc * v + c[i];
    return acc;
}

int hx_isfinite(double x) { return x - x == 0.0; }

/* nearest integer (ties away from zero); callers guarantee |t| < 2^30 */
static int round_to_int(double t) { return t >= 0.0 ? (int)(t + 0.5) : (int)(t - 0.5); }

/* 2^k for -1022 <= k <= 1023, built from its bit pattern */
static double pow2(int k)
{
    union { double d; uint64_t u; } v;
    v.u = (uint64_t)(k + 1023) << 52;
    return v.d;
}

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
static double expm1_kernel(double r) { return r + r * r * horner(EXPM1_P, 12, r); }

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
    return x + x * v * horner(TANH_P, 12, v);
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
    else /* tanh a = 1 - 2 / (exp(2a) + 1), no cancellation for a > 0.55 */
        t = 1.0 - 2.0 / (hx_exp(2.0 * ax) + 1.0);
    return x < 0.0 ? -t : t;
}

/* 1 / (1 + exp(-a)); 0 or 1 in the limits, never a division by zero */
double hx_sigmoid(double a) { return 1.0 / (1.0 + hx_exp(-a)); }

/* atan(u) for |u| <= 0.25 */
static double atan_kernel(double u)
{
    double v = u * u;
    return u + u * v * horner(ATAN_P, 9, v);
}

/* atan(n / d) for 0 <= n <= d, d > 0: three intervals, each reduced with one division
 * to |u| <= 0.25 */
static double atan_ratio(double n, double d)
{
    if (n < 0.25 * d)
        return atan_kernel(n / d);
    if (n < 0.75 * d) /* atan t = atan(1/2) + atan((t - 1/2) / (1 + t/2)) */
        return ATAN_HALF + (atan_kernel((n - 0.5 * d) / (d + 0.5 * n)) + ATAN_HALF_LO);
    return PIO4 + (atan_kernel((n - d) / (n + d)) + PIO4_LO); /* pi/4 + atan((t-1)/(t+1)) */
}

static int sign_bit(double x)
{
    union { double d; uint64_t u; } v;
    v.d = x;
    return (int)(v.u >> 63);
}

double hx_atan2(double y, double x)
{
    double ax, ay, a;
    if (x != x || y != y)
        return x + y;
    ax = x < 0.0 ? -x : x;
    ay = y < 0.0 ? -y : y;
    if (ax == HUGE_VAL || ay == HUGE_VAL) /* keep inf / inf out of the ratios */
        a = ax == ay ? PIO4 : ay == HUGE_VAL ? PIO2 : 0.0;
    else if (ay == 0.0 && ax == 0.0)
        a = 0.0;
    else if (ay <= ax)
        a = atan_ratio(ay, ax);
    else
        a = PIO2 - (atan_ratio(ax, ay) - PIO2_LO);
    if (sign_bit(x))
        a = HX_PI - (a - PI_LO);
    return sign_bit(y) ? -a : a;
}

/* asin(x) for |x| <= 0.56 */
static double asin_kernel(double x)
{
    double v = x * x;
    return x + x * v * horner(ASIN_P, 13, v);
}

double hx_asin(double x)
{
    double ax, a, s;
    if (x != x)
        return x;
    ax = x < 0.0 ? -x : x;
    if (ax > 1.0)
        ax = 1.0;
    if (ax <= 0.56) { /* above, 2 asin(s) < 1 keeps the subtraction below exact-ish */
        a = asin_kernel(ax);
    } else { /* asin a = pi/2 - 2 asin(sqrt((1 - a) / 2)) */
        s = sqrt((1.0 - ax) * 0.5);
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
    s = sqrt((1.0 - (x > 0.0 ? x : -x)) * 0.5);
    a = 2.0 * asin_kernel(s);
    if (x > 0.0) /* acos x = 2 asin(sqrt((1 - x) / 2)) */
        return a;
    return HX_PI - (a - PI_LO); /* acos x = pi - 2 asin(sqrt((1 + x) / 2)) */
}

static double sin_kernel(double r)
{
    double v = r * r;
    return r + r * v * horner(SIN_P, 7, v);
}

static double cos_kernel(double r)
{
    double v = r * r;
    return (1.0 - 0.5 * v) + v * v * horner(COS_P, 7, v);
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
