/* Body velocity command: steering (docs/spec.md section 10; the paper's future work).
 *
 * The command (vx, vy, wz) becomes one stride per stance, D = (Dx, Dy, Dth) = command x
 * stance duration. Leg i, its neutral foot at (x_i, y_i) in the body frame, moves its
 * foot along the body's rigid motion there: d_i = (Dx - Dth y_i, Dy + Dth x_i), a chord
 * of the arc. One scale for all legs keeps every d_i within the paper's stride (the
 * motion stays rigid); the stride in effect walks to its goal by at most one stance
 * step's worth of the paper's stride per step, so no foot target jumps. With no command
 * set, D = (0, stride, 0): the paper's fixed stride, to the bit. */
#include "hx_math.h"
#include "hx_stages.h"

int hx_stance_steps(const hx_state *st)
{
    int n = (st->p - 1) * (2 * st->p + 1); /* p = 1 has none */
    return n < 1 ? 1 : n;
}

/* The neutral feet are mirrored (hx_cmd_init): leg i and leg i + 3 share their y, and
 * their x are x0 and -x0. So d_i = (D0 - D2 y_i, D1 + D2 x_i) has three x parts (one a
 * leg pair) and two y parts (one a side; D1 + D2 (-x0) is D1 - D2 x0, the negation
 * exact): each is computed once, the same bits as leg by leg for half the arithmetic. */

/* the largest |d_i|^2 for the stride-per-stance D */
static double max_leg_sq(const hx_state *st, const double D[3])
{
    double m = 0.0, dx2[3], dy2[2], r = D[2] * st->foot_x[0];
    int i, side;
    for (i = 0; i < 3; i++) {
        double dx = D[0] - D[2] * st->foot_y[i];
        dx2[i] = dx * dx;
    }
    dy2[0] = (D[1] + r) * (D[1] + r); /* the right legs (0-2), the left (3-5) */
    dy2[1] = (D[1] - r) * (D[1] - r);
    for (side = 0; side < 2; side++)
        for (i = 0; i < 3; i++) {
            double q = dx2[i] + dy2[side];
            if (q > m)
                m = q;
        }
    return m;
}

static void leg_strides(hx_state *st)
{
    const double *D = st->cmd_stride;
    double r = D[2] * st->foot_x[0], hy[2];
    int i;
    hy[0] = 0.5 * (D[1] + r);
    hy[1] = 0.5 * (D[1] - r);
    for (i = 0; i < 3; i++) {
        double hx = 0.5 * (D[0] - D[2] * st->foot_y[i]);
        st->half_stride[i][0] = hx;
        st->half_stride[i + 3][0] = -hx; /* leg frame: x mirrored (0.5 (-dx), exactly) */
        st->half_stride[i][1] = hy[0];
        st->half_stride[i + 3][1] = hy[1];
    }
}

static void velocity(hx_state *st)
{
    double t = (double)hx_stance_steps(st) * st->par.dt;
    int i;
    for (i = 0; i < 3; i++)
        st->cmd_vel[i] = hx_div(st->cmd_stride[i], t);
}

/* goal scaled down uniformly to what lim reaches; 1 if it had to be */
static int fit(hx_state *st, double lim)
{
    double m = max_leg_sq(st, st->cmd_goal), k;
    int i;
    if (!(m > lim * lim))
        return 0;
    k = hx_div(lim, hx_sqrt(m));
    for (i = 0; i < 3; i++)
        st->cmd_goal[i] *= k;
    return 1;
}

/* the stride the command asks for at the current period (the paper's stride if no
 * command is set), scaled to the legs' reach. With heading hold, its yaw-rate
 * correction on top: the reach is split, the stride gets 1 - h of it and the correction
 * h = min(heading_max, 1) (its clamp, heading_max times the gait's yaw-rate limit,
 * moves the furthest foot by at most heading_max strides), so that a correction never
 * takes the stride's share (docs/spec.md section 11). Computed once a step at most, in
 * hx_cmd_step, after whatever changed its inputs (a command, the navigator's, heading
 * hold's correction, a period) marked it stale. */
static void cmd_goal(hx_state *st)
{
    double t = (double)hx_stance_steps(st) * st->par.dt, r = st->par.stride, lim = r;
    int i, scaled;
    if (st->cmd_on) {
        for (i = 0; i < 3; i++)
            st->cmd_goal[i] = st->cmd[i] * t;
    } else {
        st->cmd_goal[0] = 0.0;
        st->cmd_goal[1] = r;
        st->cmd_goal[2] = 0.0;
    }
    if (st->par.heading_hold)
        lim = r * (1.0 - (st->par.heading_max < 1.0 ? st->par.heading_max : 1.0));
    scaled = fit(st, lim);
    st->cmd_sat = st->cmd_clamped || (scaled && st->cmd_on); /* the paper's stride: not asked */
    if (st->par.heading_hold) {
        st->cmd_goal[2] += st->yaw_corr * t;
        if (fit(st, r)) /* heading_max beyond 1: the correction alone exceeds the reach */
            st->cmd_sat = 1;
    }
}

void hx_cmd_init(hx_state *st)
{
    const hx_params *par = &st->par;
    int leg, i;
    for (leg = 0; leg < HX_LEGS; leg++) {
        double x = par->hip_x + par->neutral_x;
        st->foot_x[leg] = leg < 3 ? x : -x;
        st->foot_y[leg] = par->hip_y * (double)(1 - leg % 3) + par->neutral_y;
    }
    st->cmd_on = st->cmd_clamped = st->cmd_sat = st->cmd_stale = 0;
    for (i = 0; i < 3; i++)
        st->cmd[i] = 0.0;
    st->cmd_stride[0] = 0.0;
    st->cmd_stride[1] = par->stride;
    st->cmd_stride[2] = 0.0;
    for (i = 0; i < 3; i++)
        st->cmd_goal[i] = st->cmd_stride[i];
    leg_strides(st);
    velocity(st);
}

void hx_cmd_set_period(hx_state *st)
{
    if (st->cmd_on)
        st->cmd_stale = 1;
    velocity(st);
}

int hx_set_command(hx_state *st, double vx, double vy, double wz)
{
    double c[3];
    int i;
    c[0] = vx;
    c[1] = vy;
    c[2] = wz;
    if (!hx_isfinite(vx) || !hx_isfinite(vy) || !hx_isfinite(wz) ||
        st->par.model != HX_MODEL_IK)
        return HX_EINVAL;
    st->cmd_clamped = 0;
    for (i = 0; i < 3; i++) {
        if (c[i] > HX_MAX_SPEED || c[i] < -HX_MAX_SPEED) {
            c[i] = c[i] > 0.0 ? HX_MAX_SPEED : -HX_MAX_SPEED;
            st->cmd_clamped = 1;
        }
        st->cmd[i] = c[i];
    }
    st->cmd_on = 1;
    st->cmd_stale = 1;
    return HX_OK;
}

void hx_cmd_step(hx_state *st)
{
    double e[3], lim, m;
    int i;
    if (st->cmd_stale) {
        st->cmd_stale = 0;
        cmd_goal(st);
    }
    for (i = 0; i < 3; i++)
        e[i] = st->cmd_goal[i] - st->cmd_stride[i];
    if (e[0] == 0.0 && e[1] == 0.0 && e[2] == 0.0)
        return;
    lim = hx_div(st->par.stride, (double)hx_stance_steps(st)); /* one stance step's motion */
    m = max_leg_sq(st, e);
    if (m > lim * lim) {
        double k = hx_div(lim, hx_sqrt(m));
        for (i = 0; i < 3; i++)
            st->cmd_stride[i] += k * e[i];
    } else {
        for (i = 0; i < 3; i++)
            st->cmd_stride[i] = st->cmd_goal[i];
    }
    leg_strides(st);
    velocity(st);
}
