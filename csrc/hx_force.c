/* Contact-force feedback (paper 2.5, Figs 6-7; docs/spec.md section 6). In stance the foot is
 * pushed down until it feels load and held there; in swing, with no reading, or
 * with feedback off, the offset returns to the predefined trajectory no faster
 * than the swing itself moves (2/W per step), so the foot target never jumps.
 * With levelling on (ours, docs/spec.md section 11), a stance leg that levelling holds
 * lifted is not pushed down when it loses its load: it lost it because it was lifted. */
#include "hx_stages.h"

int hx_force_step(hx_state *st, int leg, int swing, int valid, double force, int lifted)
{
    const hx_params *par = &st->par;
    double dz = st->dz[leg];
    int state;

    if (!par->feedback || swing || !valid) {
        if (dz > st->up)
            dz -= st->up;
        else if (dz < -st->up)
            dz += st->up;
        else
            dz = 0.0;
        state = HX_FB_NONE;
    } else {
        double f = force * st->inv_leg_load;
        double d = -dz;
        if (f <= par->f_low) {
            if (!lifted)
                dz -= par->r_fast;
            state = HX_FB_S1;
        } else if (d <= par->d_pre) {
            dz -= par->r_slow;
            state = HX_FB_S4;
        } else if (f >= par->f_high) {
            dz += par->r_slow;
            state = HX_FB_S3;
        } else {
            state = HX_FB_S2;
        }
        if (dz < par->dz_min)
            dz = par->dz_min;
        else if (dz > par->dz_max)
            dz = par->dz_max;
    }
    st->dz[leg] = dz;
    return state;
}
