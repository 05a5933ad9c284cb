/* Navigator: a route of waypoints in the world frame -> the body velocity command (ours,
 * beyond the paper; docs/spec.md section 14). Off by default (par.nav); it steers by the
 * pose estimate (par.pose), through the command's reach scaling and rate limit
 * (hx_cmd.c), as a user's command would.
 *
 * Pure pursuit on the route's polyline (from where the robot stood when the route was
 * set): the look-ahead point lies nav_lookahead ahead of the robot's projection on the
 * current leg of the route, never past its waypoint; the heading error e to it sets the
 * yaw rate, nav_turn x e in units of the gait's yaw-rate limit, at most nav_turn_max of
 * it; the forward speed is nav_speed of the gait's (the paper's stride over the stance),
 * in full only while |e| <= nav_heading_full, down to 0 at 3 times that, and slower
 * within nav_slow of the waypoint (down to a quarter: it always arrives). A waypoint is
 * reached within nav_arrive; at the last one the command goes to 0: the robot stands. */
#include "hx_math.h"
#include "hx_stages.h"

static double clampd(double v, double lo, double hi) { return v < lo ? lo : v > hi ? hi : v; }

void hx_nav_init(hx_state *st)
{
    st->route_n = st->route_i = 0;
    st->nav_state = HX_NAV_OFF;
    st->route_x0 = st->route_y0 = 0.0;
}

int hx_set_route(hx_state *st, const double *xy, int n)
{
    int i;
    if (n < 1 || n > HX_ROUTE_MAX || !st->par.nav)
        return HX_EINVAL;
    for (i = 0; i < 2 * n; i++)
        if (!(xy[i] >= -HX_MAX_POSITION && xy[i] <= HX_MAX_POSITION)) /* NaN fails too */
            return HX_EINVAL;
    for (i = 0; i < 2 * n; i++)
        st->route[i] = xy[i];
    st->route_n = n;
    st->route_i = 0;
    st->route_x0 = st->pose_fix_pending ? st->pose_fix[0] : st->pose[0]; /* where it stands */
    st->route_y0 = st->pose_fix_pending ? st->pose_fix[1] : st->pose[1];
    st->nav_state = HX_NAV_GOING;
    return HX_OK;
}

static void command(hx_state *st, double vy, double wz)
{
    st->cmd_clamped = 0;
    st->cmd[0] = 0.0;
    st->cmd[1] = vy;
    st->cmd[2] = wz;
    st->cmd_on = 1;
    hx_cmd_goal(st);
}

/* the look-ahead point on the leg a -> b of the route, from the robot at (x, y) */
static void look_ahead(const hx_state *st, double x, double y, double t[2])
{
    int i = st->route_i;
    double ax = i ? st->route[2 * i - 2] : st->route_x0;
    double ay = i ? st->route[2 * i - 1] : st->route_y0;
    double bx = st->route[2 * i], by = st->route[2 * i + 1];
    double dx = bx - ax, dy = by - ay, len2 = dx * dx + dy * dy, s, len, left, fx, fy;
    if (!(len2 > 0.0)) {
        t[0] = bx;
        t[1] = by;
        return;
    }
    s = clampd(hx_div((x - ax) * dx + (y - ay) * dy, len2), 0.0, 1.0);
    fx = ax + s * dx;
    fy = ay + s * dy;
    len = hx_sqrt(len2);
    left = (1.0 - s) * len;
    s = hx_div(left < st->par.nav_lookahead ? left : st->par.nav_lookahead, len);
    t[0] = fx + s * dx;
    t[1] = fy + s * dy;
}

unsigned hx_nav_step(hx_state *st)
{
    const hx_params *par = &st->par;
    double x = st->pose[0], y = st->pose[1], sn, cs, t[2], wx, wy, bx, by, e, d, k, vmax;
    if (st->nav_state != HX_NAV_GOING)
        return 0u;
    wx = st->route[2 * st->route_i] - x;
    wy = st->route[2 * st->route_i + 1] - y;
    d = hx_sqrt(wx * wx + wy * wy);
    if (d <= par->nav_arrive) {
        if (++st->route_i == st->route_n) {
            st->nav_state = HX_NAV_ARRIVED;
            command(st, 0.0, 0.0);
        }
        return HX_FLAG_WAYPOINT;
    }
    look_ahead(st, x, y, t);
    hx_sincos(st->pose[2], &sn, &cs);
    wx = t[0] - x;
    wy = t[1] - y;
    bx = cs * wx + sn * wy; /* into the body frame: x right, y forward */
    by = cs * wy - sn * wx;
    e = hx_atan2(-bx, by); /* + : the point is to the left, turn left */
    k = par->nav_heading_full > 0.0
            ? clampd(hx_div(3.0 * par->nav_heading_full - (e < 0.0 ? -e : e),
                            2.0 * par->nav_heading_full), 0.0, 1.0)
            : 1.0;
    if (par->nav_slow > 0.0 && d < par->nav_slow)
        k *= clampd(hx_div(d, par->nav_slow), 0.25, 1.0);
    vmax = hx_div(par->stride, (double)hx_stance_steps(st) * par->dt);
    command(st, par->nav_speed * vmax * k,
            clampd(par->nav_turn * st->yaw_lim * e, -par->nav_turn_max * st->yaw_lim,
                   par->nav_turn_max * st->yaw_lim));
    return 0u;
}
