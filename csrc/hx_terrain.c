/* Terrain sensing and the gait chosen by it (ours, beyond the paper; docs/spec.md
 * section 15). Off by default; off, nothing here runs.
 *
 * Per gait cycle (p (2p + 1) steps, counted from the last change of period) three
 * features of what the controller has: the tilt (the mean IMU pitch), the rocking (the
 * pitch's rms about that mean) and the irregularity (the mean over the legs of the
 * change of each leg's stance peak force from the cycle before, in static leg loads; a
 * regular surface repeats itself). A decision list makes a class of them: a slope
 * beyond terrain_tilt; gravel beyond terrain_rough irregularity; firm bumpy ground
 * beyond terrain_bumpy; grass where the rocking exceeds terrain_soft times the gait's
 * own level on calm ground (terrain_calm4..9; none for the other periods); else firm.
 * The first terrain_settle cycles of a period (the CPG's transition, and a cycle to
 * compare with) give no class; nor does a cycle over which, or over the one before it,
 * the command turned faster than terrain_turn of the gait's yaw-rate limit or changed
 * speed by that share of its speed limit (a navigator's corrections change the feet's
 * loads cycle to cycle whatever the ground). A class seen terrain_hold cycles in a row
 * sets its gait (gait_firm, _gravel, _grass, _slope) at that cycle's end, where the gait
 * has gone round once more; never while the navigator recovers from a stall (it has
 * chosen its own gait). The thresholds: tools/fit_terrain.py. */
#include "hx_math.h"
#include "hx_stages.h"

void hx_terrain_set_period(hx_state *st)
{
    int leg;
    st->tr_k = 0;
    st->tr_cycles = 0;
    st->tr_n = 0;
    st->tr_sp = st->tr_sp2 = 0.0;
    for (leg = 0; leg < HX_LEGS; leg++)
        st->tr_peak[leg] = 0.0;
}

void hx_terrain_init(hx_state *st)
{
    int leg;
    hx_terrain_set_period(st);
    st->tr_cmd[0] = st->tr_cmd[1] = st->tr_cmd[2] = 0.0;
    st->tr_steady = 0;
    for (leg = 0; leg < HX_LEGS; leg++)
        st->tr_last[leg] = 0.0;
    st->tr_class = HX_TERRAIN_NONE;
    st->tr_seen = HX_TERRAIN_NONE;
    st->tr_run = 0;
    st->tr_feat[0] = st->tr_feat[1] = st->tr_feat[2] = 0.0;
}

static double calm_level(const hx_params *par, int p)
{
    switch (p) {
    case 4: return par->terrain_calm4;
    case 5: return par->terrain_calm5;
    case 6: return par->terrain_calm6;
    case 8: return par->terrain_calm8;
    case 9: return par->terrain_calm9;
    default: return 0.0;
    }
}

static int classify(const hx_state *st, double tilt, double rock, double irr)
{
    const hx_params *par = &st->par;
    double calm = calm_level(par, st->p);
    if (tilt > par->terrain_tilt || tilt < -par->terrain_tilt)
        return HX_TERRAIN_SLOPE;
    if (irr > par->terrain_rough)
        return HX_TERRAIN_GRAVEL;
    if (irr > par->terrain_bumpy)
        return HX_TERRAIN_FIRM;
    if (calm > 0.0 && rock > par->terrain_soft * calm)
        return HX_TERRAIN_GRASS;
    return HX_TERRAIN_FIRM;
}

static int gait_of(const hx_params *par, int terrain)
{
    switch (terrain) {
    case HX_TERRAIN_GRAVEL: return par->gait_gravel;
    case HX_TERRAIN_GRASS: return par->gait_grass;
    case HX_TERRAIN_SLOPE: return par->gait_slope;
    default: return par->gait_firm;
    }
}

static double absd(double v) { return v < 0.0 ? -v : v; }

/* whether the command held still over the cycle (and the next starts from it): a
   turn, or a change of speed, changes the feet's loads cycle to cycle whatever the
   ground */
static int calm_command(hx_state *st)
{
    double lim = st->par.terrain_turn * st->yaw_lim;
    int calm = absd(st->cmd_vel[2]) <= lim && absd(st->tr_cmd[2]) <= lim &&
               absd(st->cmd_vel[0] - st->tr_cmd[0]) + absd(st->cmd_vel[1] - st->tr_cmd[1]) <=
                   lim * st->foot_r;
    int i;
    for (i = 0; i < 3; i++)
        st->tr_cmd[i] = st->cmd_vel[i];
    return calm;
}

/* the cycle's end: its features, its class; the gait that follows, or 0 */
static int cycle_end(hx_state *st)
{
    const hx_params *par = &st->par;
    double tilt = 0.0, rock = 0.0, irr = 0.0;
    int leg, c, g, n = st->tr_n, steady;
    for (leg = 0; leg < HX_LEGS; leg++) {
        double peak = st->tr_peak[leg] * st->inv_leg_load;
        irr += peak > st->tr_last[leg] ? peak - st->tr_last[leg] : st->tr_last[leg] - peak;
        st->tr_last[leg] = peak;
        st->tr_peak[leg] = 0.0;
    }
    irr = hx_div(irr, (double)HX_LEGS);
    if (n > 0) {
        double v;
        tilt = hx_div(st->tr_sp, (double)n);
        v = hx_div(st->tr_sp2, (double)n) - tilt * tilt;
        rock = v > 0.0 ? hx_sqrt(v) : 0.0;
    }
    st->tr_n = 0;
    st->tr_sp = st->tr_sp2 = 0.0;
    steady = st->tr_steady;
    st->tr_steady = calm_command(st);
    /* the first cycles of a period are the CPG's transition, and the one after them has
       no settled cycle before it: no class; nor without the IMU */
    if (++st->tr_cycles <= par->terrain_settle || n == 0 || !steady || !st->tr_steady)
        return 0;
    st->tr_feat[0] = tilt;
    st->tr_feat[1] = rock;
    st->tr_feat[2] = irr;
    c = classify(st, tilt, rock, irr);
    st->tr_class = c;
    st->tr_run = c == st->tr_seen ? st->tr_run + 1 : 1;
    st->tr_seen = c;
    g = gait_of(par, c);
    if (st->tr_run >= par->terrain_hold && st->nav_state != HX_NAV_BACKING &&
        st->nav_state != HX_NAV_WAVE && g != st->p)
        return g;
    return 0;
}

int hx_terrain_step(hx_state *st, const hx_inputs *in, const int swing[HX_LEGS])
{
    int leg;
    for (leg = 0; leg < HX_LEGS; leg++) {
        double f = in->force[leg];
        if (!swing[leg] && hx_isfinite(f) && f > st->tr_peak[leg])
            st->tr_peak[leg] = f;
    }
    if (hx_angle_ok(in->pitch)) {
        double a = hx_wrap(in->pitch);
        st->tr_sp += a;
        st->tr_sp2 += a * a;
        st->tr_n++;
    }
    if (++st->tr_k < st->p * (2 * st->p + 1))
        return 0;
    st->tr_k = 0;
    return cycle_end(st);
}
