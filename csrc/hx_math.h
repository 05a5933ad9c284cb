/* Own math functions of the core (no libm but sqrt): same bits on every target.
 * Accuracy (tests/test_math.py): exp, tanh, atan2, asin, acos, sin, cos within
 * 2 ulp of the correctly rounded result; sigmoid within 2.5 ulp. */
#ifndef HX_MATH_H
#define HX_MATH_H

#define HX_PI 0x1.921fb54442d18p+1
#define HX_TRIG_MAX 1.0e6 /* sincos domain; NaN outside (never used by the core) */

double hx_exp(double x);
double hx_tanh(double x);
double hx_sigmoid(double a);
double hx_atan2(double y, double x);
double hx_asin(double x); /* arguments outside [-1, 1] are clamped */
double hx_acos(double x); /* arguments outside [-1, 1] are clamped */
void hx_sincos(double x, double *s, double *c);
int hx_same(double a, double b); /* the same bit pattern */
int hx_isfinite(double x);
double hx_sqrt(double x);       /* = sqrt(x), bit for bit */
double hx_div(double a, double b); /* = a / b, bit for bit */
/* c[0] + c[1] v + ... + c[n-1] v^(n-1), from the highest power down (hx_poly.c) */
double hx_horner(const double *c, int n, double v);
/* an angle a sensor may give: finite, within +-2 pi (so that hx_wrap takes one turn) */
int hx_angle_ok(double a);
double hx_wrap(double a); /* into (-pi, pi], for |a| <= 4 pi */

#endif
