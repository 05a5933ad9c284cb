/* Body-level feedback from the IMU: heading hold and attitude levelling (ours, beyond the
 * paper; docs/spec.md section 11). Both off by default; off, nothing here touches the
 * paper controller's outputs (the golden test holds them to the bit).
 *
 * Heading hold: the heading to hold is taken from the first valid yaw reading and
 * advanced by the commanded yaw rate each step; its wrapped error adds a yaw rate,
 * gain x error, at most heading_max, both in units of the gait's yaw-rate limit, to the
 * command, through the command's reach scaling and rate limit (hx_cmd.c).
 * Levelling: roll and pitch (low-passed if level_tau > 0) beyond a deadband feed a PI
 * with a clamped integral; its output u is the tilt the stance feet correct, each by its
 * lever from the stance feet's centroid (cx, cy): a foot at (x, y) in the body frame
 * moves by (y - cy) u_pitch -
 * (x - cx) u_roll (the low side's feet push down, the others lift as much: the body
 * turns about its support and does not rise), in units of lift, at most level_max,
 * added to the force-feedback offset (hx_ctrl.c).
 * Inclination posture (docs/spec.md section 15): on a slope the centre of mass, h =
 * -neutral_z over the feet, lies h sin(a) downhill of their centre; the body moves
 * uphill in its own plane by h tan(a), a the roll and pitch low-passed over incline_tau
 * (the gait's rocking averaged out), at most incline_max each way: along y by
 * h tan(pitch) (nose up: uphill ahead), along x by -h tan(roll) (right side down:
 * uphill to the left).
 * A reading that is not finite or beyond +-2 pi is rejected and flagged; the feature
 * holds its last output (the heading to hold still advances). */
#include "hx_math.h"
#include "hx_stages.h"

static double clampd(double v, double lim) { return v > lim ? lim : v < -lim ? -lim : v; }

static double deadband(double e, double d) { return e > d ? e - d : e < -d ? e + d : 0.0; }

void hx_body_init(hx_state *st)
{
    double m = 0.0;
    int leg;
    for (leg = 0; leg < HX_LEGS; leg++) {
        double q = st->foot_x[leg] * st->foot_x[leg] + st->foot_y[leg] * st->foot_y[leg];
        if (q > m)
            m = q;
        st->dzl[leg] = 0.0;
    }
    st->foot_r = hx_sqrt(m);
    st->hh_latched = 0;
    st->hh_target = st->yaw_corr = 0.0;
    st->lv_i[0] = st->lv_i[1] = st->lv_u[0] = st->lv_u[1] = 0.0;
    st->lv_cx = st->lv_cy = 0.0;
    st->inv_lift = st->par.level ? hx_div(1.0, st->par.lift) : 0.0;
    st->lv_a = hx_div(st->par.dt, st->par.level_tau + st->par.dt);
    st->lv_f[0] = st->lv_f[1] = 0.0;
    st->in_a = hx_div(st->par.dt, st->par.incline_tau + st->par.dt);
    st->in_f[0] = st->in_f[1] = st->in_shift[0] = st->in_shift[1] = 0.0;
    hx_body_set_period(st);
}

/* the yaw rate at which the furthest foot strides the paper's stride per stance */
void hx_body_set_period(hx_state *st)
{
    double t = (double)hx_stance_steps(st) * st->par.dt * st->foot_r;
    st->yaw_lim = t > 0.0 ? hx_div(st->par.stride, t) : 0.0;
}

static unsigned heading(hx_state *st, double yaw)
{
    const hx_params *par = &st->par;
    unsigned rejected = hx_angle_ok(yaw) ? 0u : HX_FLAG_IMU_REJECTED;
    if (st->hh_latched)
        st->hh_target = hx_wrap(st->hh_target + (st->cmd_on ? st->cmd[2] : 0.0) * par->dt);
    if (!rejected) {
        if (!st->hh_latched) {
            st->hh_target = hx_wrap(yaw);
            st->hh_latched = 1;
        }
        st->yaw_corr = clampd(par->heading_gain * st->yaw_lim * hx_wrap(st->hh_target - hx_wrap(yaw)),
                              par->heading_max * st->yaw_lim);
    }
    st->cmd_stale = 1; /* the goal follows the correction (hx_cmd_step) */
    return rejected;
}

static unsigned level(hx_state *st, double roll, double pitch)
{
    const hx_params *par = &st->par;
    double e[2];
    int i;
    if (!hx_angle_ok(roll) || !hx_angle_ok(pitch))
        return HX_FLAG_IMU_REJECTED;
    e[0] = hx_wrap(roll);
    e[1] = hx_wrap(pitch);
    for (i = 0; i < 2; i++) {
        if (par->level_tau > 0.0) { /* the IMU low-passed: a bounded loop bandwidth */
            st->lv_f[i] += st->lv_a * (e[i] - st->lv_f[i]);
            e[i] = st->lv_f[i];
        }
        e[i] = deadband(e[i], par->level_deadband);
        st->lv_i[i] = clampd(st->lv_i[i] + par->level_ki * e[i] * par->dt, par->level_i_max);
        st->lv_u[i] = par->level_kp * e[i] + st->lv_i[i];
    }
    return 0u;
}

static unsigned incline(hx_state *st, double roll, double pitch)
{
    const hx_params *par = &st->par;
    double e[2], s, c, h = -par->neutral_z;
    int i;
    if (!hx_angle_ok(roll) || !hx_angle_ok(pitch))
        return HX_FLAG_IMU_REJECTED;
    e[0] = hx_wrap(roll);
    e[1] = hx_wrap(pitch);
    for (i = 0; i < 2; i++) {
        st->in_f[i] += st->in_a * (e[i] - st->in_f[i]);
        hx_sincos(st->in_f[i], &s, &c);
        st->in_shift[i] = clampd(c > 0.0 ? hx_div(h * s, c) : 0.0, par->incline_max);
    }
    st->in_shift[0] = -st->in_shift[0];
    return 0u;
}

/* the centroid of this step's stance feet (neutral positions), levelling's pivot */
void hx_body_pivot(hx_state *st, const int swing[HX_LEGS])
{
    double sx = 0.0, sy = 0.0;
    int leg, n = 0;
    for (leg = 0; leg < HX_LEGS; leg++)
        if (!swing[leg]) {
            sx += st->foot_x[leg];
            sy += st->foot_y[leg];
            n++;
        }
    st->lv_cx = n ? hx_div(sx, (double)n) : 0.0;
    st->lv_cy = n ? hx_div(sy, (double)n) : 0.0;
}

unsigned hx_body_step(hx_state *st, const hx_inputs *in)
{
    unsigned rejected = 0u;
    if (st->par.heading_hold)
        rejected |= heading(st, in->yaw);
    if (st->par.level)
        rejected |= level(st, in->roll, in->pitch);
    if (st->par.incline)
        rejected |= incline(st, in->roll, in->pitch);
    return rejected;
}

/* leg's levelling offset this step: towards its lever's share in stance by at most
 * level_rate per step, back to 0 in swing by at most the swing's own 2/W (section 6's
 * return to the path) and never faster than that either way: no target jumps */
double hx_body_level(hx_state *st, int leg, int swing)
{
    const hx_params *par = &st->par;
    double goal = 0.0, d, r = st->up;
    if (!par->level)
        return 0.0;
    if (!swing && par->level_rate < r)
        r = par->level_rate;
    if (!swing)
        goal = clampd(((st->foot_y[leg] - st->lv_cy) * st->lv_u[1] -
                       (st->foot_x[leg] - st->lv_cx) * st->lv_u[0]) * st->inv_lift,
                      par->level_max);
    d = goal - st->dzl[leg];
    st->dzl[leg] = d > r ? st->dzl[leg] + r : d < -r ? st->dzl[leg] - r : goal;
    return st->dzl[leg];
}
