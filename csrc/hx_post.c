/* Post-processing and delay line (paper 2.2, eq 5; docs/spec.md section 3).
 * Once per window W = 2p + 1 the CPG output kicks a hysteresis latch; an
 * integrator rises -1 -> +1 in one window while the latch is high (swing) and
 * falls back over p - 1 windows (stance). A delay line spreads it over the legs. */
#include "hx_math.h"
#include "hx_stages.h"

void hx_post_set_period(hx_state *st)
{
    int p = st->p;
    st->win = 2 * p + 1;
    st->win_phase = 0;
    st->up = 2.0 / (double)st->win;
    st->down = p > 1 ? 2.0 / (double)((p - 1) * st->win) : 0.0;
}

void hx_post_reset(hx_state *st)
{
    int i;
    st->a = 0.0;
    st->o = 0.0;
    st->g_in = 0.0;
    st->g_out = 0.0; /* the tanh of 0 */
    for (i = 0; i < HX_DELAY_LEN; i++)
        st->delay[i] = 0.0;
    st->head = 0;
    for (i = 0; i < HX_LEGS; i++)
        st->sig_prev[i] = 0.0;
}

void hx_post_step(hx_state *st, double x1)
{
    const hx_params *par = &st->par;
    double u = st->win_phase == 0 ? par->hyst_gain * (x1 - par->hyst_offset) : 0.0;
    double s = par->hyst_steep * (par->hyst_self * st->a + u), a;

    /* between kicks the latch sits at a fixed point of its map: the same argument
     * again gives the same value, so keep the last one (a third of a step's cost on
     * the Cortex-M3) */
    if (s != st->g_in) {
        st->g_in = s;
        st->g_out = hx_tanh(s);
    }
    a = st->g_out;

    st->win_phase = st->win_phase + 1 == st->win ? 0 : st->win_phase + 1;
    if (par->latch_reset && (a - st->a > 0.5 || st->a - a > 0.5))
        st->o = a > 0.0 ? -1.0 : 1.0;
    if (st->p > 1) { /* p = 1: stand still, output held */
        st->o += a > 0.0 ? st->up : -st->down;
        if (st->o > 1.0)
            st->o = 1.0;
        else if (st->o < -1.0)
            st->o = -1.0;
    }
    st->a = a;
    st->head = st->head + 1 == HX_DELAY_LEN ? 0 : st->head + 1;
    st->delay[st->head] = st->o;
}

/* leg signal: RH o(t), RM o(t - tau), RF o(t - 2 tau), left legs tau_l later */
double hx_post_signal(const hx_state *st, int leg)
{
    static const int n_tau[HX_LEGS] = {2, 1, 0, 2, 1, 0};
    int lag = n_tau[leg] * st->par.tau + (leg >= 3 ? st->par.tau_l : 0);
    int j = st->head - lag;
    if (j < 0)
        j += HX_DELAY_LEN;
    return st->delay[j];
}
