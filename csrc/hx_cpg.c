/* Chaos-control CPG (paper 2.1, eqs 1-4; docs/spec.md section 2).
 * Two sigmoid neurons run p free steps, then one controlled step: the control
 * input c = mu W (x(t) - x(t-p)) pushes the chaotic map onto a period-p orbit. */
#include "hx_math.h"
#include "hx_stages.h"

void hx_cpg_restart(hx_state *st)
{
    st->x1 = 0.0;
    st->x2 = 0.0;
    st->mu = st->par.mu_init;
    st->cpg_phase = 0;
    st->hist_idx = 0;
    st->h1[0] = 0.0;
    st->h2[0] = 0.0;
}

int hx_cpg_step(hx_state *st)
{
    const hx_params *par = &st->par;
    double c1 = 0.0, c2 = 0.0, n1, n2;
    int p = st->p;

    if (st->cpg_phase == p) { /* control event: compare with x(t - p) */
        int j = st->hist_idx - p;
        double d1, d2;
        if (j < 0)
            j += HX_PMAX + 1;
        d1 = st->x1 - st->h1[j];
        d2 = st->x2 - st->h2[j];
        c1 = st->mu * (par->w11 * d1 + par->w12 * d2);
        c2 = st->mu * (par->w21 * d1 + par->w22 * d2);
        st->mu += hx_div(par->cpg_rate * (d1 * d1 + d2 * d2), (double)p);
    }
    n1 = hx_sigmoid(par->theta1 + par->w11 * st->x1 + par->w12 * st->x2 + c1);
    n2 = hx_sigmoid(par->theta2 + par->w21 * st->x1 + par->w22 * st->x2 + c2);
    st->x1 = n1;
    st->x2 = n2;
    st->cpg_phase = st->cpg_phase == p ? 0 : st->cpg_phase + 1;
    st->hist_idx = st->hist_idx == HX_PMAX ? 0 : st->hist_idx + 1;
    st->h1[st->hist_idx] = n1;
    st->h2[st->hist_idx] = n2;

    if (st->mu > 0.0) { /* mu only grows: past 0 the control has failed for good */
        hx_cpg_restart(st);
        return 1;
    }
    return 0;
}
