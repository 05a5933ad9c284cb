/* Pose estimate: dead reckoning from the robot's own senses (ours, beyond the paper;
 * docs/spec.md section 14). Off by default (par.pose); off, nothing here runs.
 *
 * Each step, the feet that are down (stance, and a valid force above F_L) now and at the
 * last step moved under the body by d_i; with the body's small motion t (m, in its frame
 * at the last step) and dth (rad), a foot fixed on the ground at (x_i, y_i) moves by
 *   d_i = (-t_x + dth y_i, -t_y - dth x_i),
 * so dth is the least-squares rotation of the d_i about their centroid (three feet or
 * more; else 0) and t follows from their mean. The feet are the controller's own
 * targets (forward kinematics of what it commands): slipping feet are drift. The
 * heading is the IMU's yaw from its first valid reading (the start faces +y), or the
 * odometry's dth while there is none; t turns into the world by the last step's
 * heading. A fix from outside (hx_set_pose_fix) replaces the estimate at the next
 * step, and from then on the IMU's yaw is taken relative to it. */
#include "hx_math.h"
#include "hx_stages.h"

void hx_pose_init(hx_state *st)
{
    int leg;
    st->pose[0] = st->pose[1] = st->pose[2] = 0.0;
    st->pose_yaw_off = 0.0;
    st->pose_imu = st->pose_fix_pending = 0;
    for (leg = 0; leg < HX_LEGS; leg++)
        st->pose_down[leg] = 0;
    st->pose_sc_at = 0.0;
    hx_sincos(0.0, &st->pose_sc[0], &st->pose_sc[1]);
}

/* sin and cos of the estimate's yaw. The navigator and the estimate ask them of the same
 * yaw in a step (the estimate moves it after), so the last pair is kept: the same bits,
 * one sincos fewer a step (docs/firmware.md, "Cost") */
void hx_pose_sincos(hx_state *st, double *s, double *c)
{
    if (!hx_same(st->pose[2], st->pose_sc_at)) {
        st->pose_sc_at = st->pose[2];
        hx_sincos(st->pose_sc_at, &st->pose_sc[0], &st->pose_sc[1]);
    }
    *s = st->pose_sc[0];
    *c = st->pose_sc[1];
}

static int position_ok(double v) { return v >= -HX_MAX_POSITION && v <= HX_MAX_POSITION; }

int hx_set_pose_fix(hx_state *st, double x, double y, double yaw)
{
    if (!position_ok(x) || !position_ok(y) || !hx_angle_ok(yaw)) /* NaN fails all three */
        return HX_EINVAL;
    st->pose_fix[0] = x;
    st->pose_fix[1] = y;
    st->pose_fix[2] = hx_wrap(yaw);
    st->pose_fix_pending = 1;
    return HX_OK;
}

/* leg's foot target (its leg frame) in the body frame */
static void body_foot(const hx_params *par, int leg, const double foot[3], double b[2])
{
    double x = par->hip_x + foot[0];
    b[0] = leg < 3 ? x : -x;
    b[1] = par->hip_y * (double)(1 - leg % 3) + foot[1];
}

/* the body's motion since the last step from the feet down at both: t[2], dth */
static double odometry(hx_state *st, const int down[HX_LEGS], double b[HX_LEGS][2],
                       double t[2])
{
    double cx = 0.0, cy = 0.0, mx = 0.0, my = 0.0, num = 0.0, den = 0.0, dth = 0.0, k;
    int leg, n = 0;
    for (leg = 0; leg < HX_LEGS; leg++)
        if (down[leg] && st->pose_down[leg]) {
            cx += st->pose_foot[leg][0];
            cy += st->pose_foot[leg][1];
            mx += b[leg][0] - st->pose_foot[leg][0];
            my += b[leg][1] - st->pose_foot[leg][1];
            n++;
        }
    t[0] = t[1] = 0.0;
    if (!n)
        return 0.0;
    k = hx_div(1.0, (double)n);
    cx *= k;
    cy *= k;
    mx *= k;
    my *= k;
    if (n >= 3) {
        for (leg = 0; leg < HX_LEGS; leg++)
            if (down[leg] && st->pose_down[leg]) {
                double qx = st->pose_foot[leg][0] - cx, qy = st->pose_foot[leg][1] - cy;
                double dx = b[leg][0] - st->pose_foot[leg][0] - mx;
                double dy = b[leg][1] - st->pose_foot[leg][1] - my;
                num += qy * dx - qx * dy;
                den += qx * qx + qy * qy;
            }
        if (den > 0.0)
            dth = hx_div(num, den);
    }
    t[0] = dth * cy - mx;
    t[1] = -dth * cx - my;
    return dth;
}

void hx_pose_step(hx_state *st, const hx_inputs *in, const hx_outputs *out)
{
    const hx_params *par = &st->par;
    double b[HX_LEGS][2], t[2], dth, s, c;
    int down[HX_LEGS], leg, imu = hx_angle_ok(in->yaw);
    for (leg = 0; leg < HX_LEGS; leg++) {
        double f = in->force[leg];
        body_foot(par, leg, out->foot[leg], b[leg]);
        down[leg] = !out->swing[leg] && hx_isfinite(f) && f * st->inv_leg_load > par->f_low;
    }
    dth = odometry(st, down, b, t);
    t[0] *= par->pose_stride_x; /* what the ground takes of the stride (calibrated) */
    t[1] *= par->pose_stride_y;
    if (dth > 1.0 || dth < -1.0) /* more than a radian a step is no walk: feet targets */
        dth = dth > 0.0 ? 1.0 : -1.0; /* that jumped; and hx_wrap takes one turn */
    hx_pose_sincos(st, &s, &c);
    st->pose[0] += c * t[0] - s * t[1];
    st->pose[1] += s * t[0] + c * t[1];
    if (imu && !st->pose_imu) { /* the first valid yaw: the heading the estimate began in */
        st->pose_yaw_off = hx_wrap(st->pose[2] - hx_wrap(in->yaw));
        st->pose_imu = 1;
    }
    st->pose[2] = hx_wrap(imu ? hx_wrap(in->yaw) + st->pose_yaw_off : st->pose[2] + dth);
    if (st->pose_fix_pending) {
        st->pose[0] = st->pose_fix[0];
        st->pose[1] = st->pose_fix[1];
        st->pose[2] = st->pose_fix[2];
        if (imu)
            st->pose_yaw_off = hx_wrap(st->pose_fix[2] - hx_wrap(in->yaw));
        st->pose_fix_pending = 0;
    }
    for (leg = 0; leg < HX_LEGS; leg++) {
        st->pose_foot[leg][0] = b[leg][0];
        st->pose_foot[leg][1] = b[leg][1];
        st->pose_down[leg] = down[leg];
    }
}
