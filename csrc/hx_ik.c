/* Inverse and forward kinematics of one leg (paper 2.4, eqs 13-19; docs/spec.md section 5).
 * Knee-up branch, in three atan2 and two square roots (no acos, no division but
 * atan2's own): cheap on a soft-float Cortex-M3. Out-of-reach targets are moved
 * to the nearest reachable point along the line from the CTr joint; joint
 * limits are clamped; a non-finite target becomes the neutral foot; all are
 * reported, never NaN. */
#include "hx_math.h"
#include "hx_stages.h"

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

void hx_ik_geom_init(const hx_params *par, hx_ik_geom *g)
{
    double l2 = par->l2, l3 = par->l3, d = l2 > l3 ? l2 - l3 : l3 - l2;
    g->lmax = l2 + l3;
    g->lmin = d < LMIN_EPS ? LMIN_EPS : d;
    g->lmax_sq = g->lmax * g->lmax;
    g->lmin_sq = g->lmin * g->lmin;
    g->d_sq = d * d;
    g->cb0 = l2 * l2 - l3 * l3;
    g->ca0 = l2 * l2 + l3 * l3;
}

unsigned hx_ik_solve(const hx_params *par, const hx_ik_geom *g, const double foot[3],
                     double q[3])
{
    double x = foot[0], y = foot[1], z = foot[2];
    double rr, l_sq, k16, s, cb, ca;
    unsigned hit = 0u;

    if (!hx_isfinite(x) || !hx_isfinite(y) || !hx_isfinite(z)) { /* no target: neutral */
        x = par->neutral_x;
        y = par->neutral_y;
        z = par->neutral_z;
        hit = 1u;
    }
    rr = hx_sqrt(x * x + y * y) - par->l1; /* horizontal distance from the CTr joint */
    l_sq = rr * rr + z * z;             /* squared distance CTr joint - foot */
    if (l_sq > g->lmax_sq) {
        double f = hx_div(g->lmax, hx_sqrt(l_sq));
        rr *= f;
        z *= f;
        l_sq = g->lmax_sq;
        hit = 1u;
    } else if (l_sq < g->lmin_sq) {
        if (l_sq > 0.0) {
            double f = hx_div(g->lmin, hx_sqrt(l_sq));
            rr *= f;
            z *= f;
        } else {
            z = -g->lmin;
        }
        l_sq = g->lmin_sq;
        hit = 1u;
    }
    /* the femur-tibia-reach triangle of area K: s = 4K (Heron, as a product of two
     * non-negative factors) = 2 l2 L sin(beta) = 2 l2 l3 sin(alpha), and the cosines
     * on the same scales: cb = 2 l2 L cos(beta), ca = 2 l2 l3 cos(alpha) */
    k16 = (g->lmax_sq - l_sq) * (l_sq - g->d_sq);
    s = hx_sqrt(k16 > 0.0 ? k16 : 0.0);
    cb = l_sq + g->cb0;
    ca = g->ca0 - l_sq;
    q[0] = clampd(hx_atan2(y, x), par->tc_min, par->tc_max, &hit);
    /* CTr = gamma + beta: the direction to the foot turned up by beta, in one atan2 */
    q[1] = clampd(hx_atan2(z * cb + rr * s, rr * cb - z * s), par->ctr_min, par->ctr_max, &hit);
    q[2] = clampd(hx_atan2(-s, -ca), par->fti_min, par->fti_max, &hit); /* alpha - pi */
    return hit;
}

unsigned hx_ik(const hx_params *par, const double foot[3], double q[3])
{
    hx_ik_geom g;
    hx_ik_geom_init(par, &g);
    return hx_ik_solve(par, &g, foot, q);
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
