/* Inverse and forward kinematics of one leg (paper 2.4, eqs 13-19; SPEC 5).
 * Knee-up branch. cos/sin of the TC angle come from x/r, y/r, so the inverse
 * needs no trigonometry besides atan2 and acos. Out-of-reach targets are moved
 * to the nearest reachable point along the line from the CTr joint; joint
 * limits are clamped; a non-finite target becomes the neutral foot; all are
 * reported, never NaN. */
#include <math.h>

#include "hx.h"
#include "hx_math.h"

#define LMIN_EPS 1e-6 /* m: keeps L > 0 when femur and tibia are equal */

static double clampd(double v, double lo, double hi, unsigned *hit)
{
    if (v < lo) {
        *hit = 1u;
        return lo;
    }
    if (v > hi) {
        *hit = 1u;
        return hi;
    }
    return v;
}

unsigned hx_ik(const hx_params *par, const double foot[3], double q[3])
{
    double x = foot[0], y = foot[1], z = foot[2];
    double l2 = par->l2, l3 = par->l3;
    double lmax = l2 + l3, lmin = l2 > l3 ? l2 - l3 : l3 - l2;
    double rr, l, alpha, beta, ctr;
    unsigned hit = 0u;

    if (lmin < LMIN_EPS)
        lmin = LMIN_EPS;
    if (!hx_isfinite(x) || !hx_isfinite(y) || !hx_isfinite(z)) { /* no target: neutral */
        x = par->neutral_x;
        y = par->neutral_y;
        z = par->neutral_z;
        hit = 1u;
    }
    rr = sqrt(x * x + y * y) - par->l1; /* horizontal distance from the CTr joint */
    l = sqrt(rr * rr + z * z);
    if (l > lmax) {
        double s = lmax / l;
        rr *= s;
        z *= s;
        l = lmax;
        hit = 1u;
    } else if (l < lmin) {
        if (l > 0.0) {
            double s = lmin / l;
            rr *= s;
            z *= s;
        } else {
            z = -lmin;
        }
        l = lmin;
        hit = 1u;
    }
    alpha = hx_acos((l2 * l2 + l3 * l3 - l * l) / (2.0 * l2 * l3));
    beta = hx_acos((l * l + l2 * l2 - l3 * l3) / (2.0 * l2 * l));
    q[0] = clampd(hx_atan2(y, x), par->tc_min, par->tc_max, &hit);
    ctr = hx_atan2(z, rr) + beta;
    if (ctr > HX_PI) /* foot above and behind the CTr joint */
        ctr -= 2.0 * HX_PI;
    q[1] = clampd(ctr, par->ctr_min, par->ctr_max, &hit);
    q[2] = clampd(alpha - HX_PI, par->fti_min, par->fti_max, &hit);
    return hit;
}

void hx_fk(const hx_params *par, const double q[3], double foot[3])
{
    double s0, c0, s1, c1, s12, c12, r;
    hx_sincos(q[0], &s0, &c0);
    hx_sincos(q[1], &s1, &c1);
    hx_sincos(q[1] + q[2], &s12, &c12);
    r = par->l1 + par->l2 * c1 + par->l3 * c12;
    foot[0] = r * c0;
    foot[1] = r * s0;
    foot[2] = par->l2 * s1 + par->l3 * s12;
}
