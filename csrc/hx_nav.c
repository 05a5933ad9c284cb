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
 * reached within nav_arrive; at the last one the command goes to 0: the robot stands.
 * Crabbing (nav_crab): e is the error to the heading the route began with instead, and
 * the speed (not cut by e) points at the look-ahead point: forwards, sideways, backwards.
 *
 * A stall: the distance to the waypoint shrank by less than stall_progress of the way
 * asked, judged each time the speed asked adds up to stall_window at full speed (so a
 * robot slowed near a waypoint is judged over a longer window, one turning on the spot
 * not by it), or the turn has been at its limit, one way, for stall_turn_s and the
 * heading has turned that way by less than stall_progress of the turn asked. Recovery
 * (HX_FLAG_STALL that step): back off stall_back, backwards and aside (right, then left,
 * by turns; crabbing, against the way it walked and across it), at half the speed; two
 * cycles of the wave gait (p = 8) walking on; then the gait again, with half the turn
 * authority until the next waypoint. After stall_tries recoveries, the next stall gives
 * up: the command goes to 0 and the robot stands (HX_NAV_GAVE_UP).
 *
 * Avoidance (par.avoid), a reflex on the pursuit's command: a side (the right legs' three
 * IR sensors, the left's) is near once its nearest reading falls below avoid_near, and
 * clear again only beyond avoid_clear (hysteresis: no dithering at the threshold). While
 * a side is near (HX_FLAG_AVOID), the turn is avoid_turn of the gait's yaw-rate limit away
 * from the nearer side, and the forward speed falls linearly to 0 at avoid_stop; stall
 * judging pauses. Once both are clear the pursuit takes the robot back to its route.
 * Crabbing, it keeps its heading and speed and steps aside instead (sidestep()).
 *
 * Memory (par.avoid_memory, on top of the reflex): each IR reading within avoid_clear is
 * a point on something, put into the world by the pose estimate from its sensor's mount
 * (the leg's TC joint) along its direction, and kept (HX_OBST_MAX of them, the oldest
 * written over first; none kept within OBST_MERGE of another), beside the points of a map
 * given in advance (hx_set_obstacles; never written over). The pursuit then walks
 * the way nearest the look-ahead point's, in steps of 15 deg up to 90 deg either side
 * (the last detour's side first), along whose first avoid_look (at most the waypoint's
 * distance) no kept point lies within avoid_radius; if none is free, the way blocked
 * furthest ahead (HX_FLAG_AVOID while it detours). The robot so goes round what it has
 * seen, where the reflex alone lets go of it as soon as the sensors do and the pursuit
 * turns back into it. With the memory a stall is judged while avoiding too, by the way
 * walked or turned instead of the progress to the waypoint, over windows of
 * stall_window whatever speed is asked: a detour is no stall, a robot pinned against
 * something is.
 *
 * Plan (par.avoid_plan, on top of the memory): every PLAN_EVERY steps, and as a waypoint
 * is reached, the steps from each cell of a HX_PLAN_N x HX_PLAN_N grid of PLAN_CELL
 * squares (round the robot and its waypoint) to the waypoint's cell, moving to any of the
 * eight neighbours and through no cell whose centre lies within avoid_radius of a kept
 * point: a breadth-first search from the waypoint, in integers (the points in quarter
 * cells), so every build gets the same steps. The detour then weighs its ways by them:
 * of the ways 0..180 deg either side whose first avoid_look is free, the one whose end is
 * fewest steps from the waypoint (on a tie the nearest turn, the last side first; the
 * other side only PLAN_SWITCH steps fewer); if none is free and reached, the memory's
 * choice. So it goes round a wall, or back out of
 * a gap too narrow for it, however far off the look-ahead point's way the way round
 * lies; what it has not seen the plan takes to be free. */
#include "hx_math.h"
#include "hx_stages.h"

static double clampd(double v, double lo, double hi) { return v < lo ? lo : v > hi ? hi : v; }

#define OBST_MERGE 0.04 /* m */
#define PLAN_Q 40.0     /* quarter cells a metre: PLAN_CELL is 0.1 m */
#define PLAN_EVERY 10   /* steps from one plan to the next */
#define PLAN_MARGIN 4   /* cells: the robot's cell at least this far inside the grid */
#define PLAN_WALL 254   /* a cell within avoid_radius of a kept point */
#define PLAN_FAR 255    /* a cell the search did not reach */
#define PLAN_SWITCH 2   /* steps: a way on the other side than the last detour's is taken
                           only if that many fewer (hysteresis: no dithering between two) */

static void nav_reset(hx_state *st)
{
    st->route_i = st->nav_t = st->nav_turn_sat = st->nav_tries = 0;
    st->nav_sat_how = 0u;
    st->nav_tw = st->nav_sat_yaw = st->nav_sat_turned = 0.0;
    st->nav_switch = 0;
    st->nav_period = st->p;
    st->nav_d0 = 0.0;
    st->nav_p0[0] = st->nav_p0[1] = st->nav_p0[2] = 0.0;
    st->nav_avoided = 0;
    st->nav_turn_k = 1.0;
    st->nav_back[0] = 0.0;
    st->nav_back[1] = 1.0;
    st->plan_ok = st->plan_t = 0;
    st->plan_wp = -1;
}

void hx_nav_init(hx_state *st)
{
    st->avoid_near[0] = st->avoid_near[1] = 0;
    st->obst_n = st->obst_next = st->map_n = 0;
    st->obst_side = 1;
    st->route_n = 0;
    st->nav_state = HX_NAV_OFF;
    st->route_x0 = st->route_y0 = st->route_yaw0 = 0.0;
    nav_reset(st);
}

/* every one of the n coordinates xy[] within +-HX_MAX_POSITION (NaN is not) */
static int in_range(const double *xy, int n)
{
    int i;
    for (i = 0; i < n; i++)
        if (!(xy[i] >= -HX_MAX_POSITION && xy[i] <= HX_MAX_POSITION))
            return 0;
    return 1;
}

int hx_set_route(hx_state *st, const double *xy, int n)
{
    int i, wave = st->nav_state == HX_NAV_WAVE; /* a recovery's gait: back to the walk's */
    if (n < 1 || n > HX_ROUTE_MAX || !st->par.nav || !in_range(xy, 2 * n))
        return HX_EINVAL;
    for (i = 0; i < 2 * n; i++)
        st->route[i] = xy[i];
    st->route_n = n;
    st->route_x0 = st->pose_fix_pending ? st->pose_fix[0] : st->pose[0]; /* where it stands */
    st->route_y0 = st->pose_fix_pending ? st->pose_fix[1] : st->pose[1];
    st->route_yaw0 = st->pose_fix_pending ? st->pose_fix[2] : st->pose[2];
    if (wave)
        st->nav_switch = st->nav_period;
    i = st->nav_switch;
    nav_reset(st);
    if (i) { /* the walk's gait from the next step on */
        st->nav_switch = i;
        st->nav_period = i;
    }
    st->nav_d0 = hx_sqrt((xy[0] - st->route_x0) * (xy[0] - st->route_x0) +
                         (xy[1] - st->route_y0) * (xy[1] - st->route_y0));
    st->nav_p0[0] = st->route_x0;
    st->nav_p0[1] = st->route_y0;
    st->nav_p0[2] = st->route_yaw0;
    st->nav_state = HX_NAV_GOING;
    return HX_OK;
}

int hx_set_obstacles(hx_state *st, const double *xy, int n)
{
    int i;
    if (n < 0 || n > HX_MAP_MAX || !st->par.avoid_memory || !in_range(xy, 2 * n))
        return HX_EINVAL;
    for (i = 0; i < n; i++) {
        st->map[i][0] = xy[2 * i];
        st->map[i][1] = xy[2 * i + 1];
    }
    st->map_n = n;
    st->plan_t = 0; /* planned again at the next step */
    return HX_OK;
}

/* kept point k of the memory's and the map's, the memory's first */
static const double *kept(const hx_state *st, int k)
{
    return k < st->obst_n ? st->obst[k] : st->map[k - st->obst_n];
}

static void command(hx_state *st, double vx, double vy, double wz)
{
    st->cmd_clamped = 0;
    st->cmd[0] = vx;
    st->cmd[1] = vy;
    st->cmd[2] = wz;
    st->cmd_on = 1;
    st->cmd_stale = 1;
}

/* steps in s seconds (at least 1; bounded, so that the cast is defined) */
static int steps_of(const hx_state *st, double s)
{
    double n = hx_div(s, st->par.dt) + 0.5;
    return n < 1.0 ? 1 : n > 1.0e8 ? 100000000 : (int)n;
}

/* the gait's forward speed: the paper's stride over the stance */
static double gait_speed(const hx_state *st)
{
    return hx_div(st->par.stride, (double)hx_stance_steps(st) * st->par.dt);
}

/* the navigator's turn at most, rad/s: its share of the gait's limit, halved after a stall */
static double turn_limit(const hx_state *st)
{
    return st->nav_turn_k * st->par.nav_turn_max * st->yaw_lim;
}

/* the look-ahead point on the leg a -> b of the route, from where the estimate stands */
static void look_ahead(const hx_state *st, double t[2])
{
    double x = st->pose[0], y = st->pose[1];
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

/* distance to the waypoint walked to */
static double to_waypoint(const hx_state *st)
{
    double wx = st->route[2 * st->route_i] - st->pose[0];
    double wy = st->route[2 * st->route_i + 1] - st->pose[1];
    return hx_sqrt(wx * wx + wy * wy);
}

/* the nearest IR reading of the legs first..first+2, m; 1e9 for nothing in range */
static double side_nearest(const hx_inputs *in, int first)
{
    double d = 1.0e9;
    int i;
    for (i = first; i < first + 3; i++)
        if (in->ir[i] > 0.0 && hx_isfinite(in->ir[i]) && in->ir[i] < d)
            d = in->ir[i];
    return d;
}

/* avoidance on the pursuit's yaw rate *wz and speed share *k; 1 while a side is near */
static int avoid(hx_state *st, const hx_inputs *in, double *wz, double *k)
{
    const hx_params *par = &st->par;
    double d[2], lim;
    int s;
    d[0] = side_nearest(in, 0);
    d[1] = side_nearest(in, 3);
    for (s = 0; s < 2; s++)
        st->avoid_near[s] = st->avoid_near[s] ? d[s] <= par->avoid_clear : d[s] < par->avoid_near;
    if (!st->avoid_near[0] && !st->avoid_near[1])
        return 0;
    if (par->nav_crab)
        return 1; /* it keeps its heading and speed: it steps aside instead (sidestep) */
    s = st->avoid_near[0] && (!st->avoid_near[1] || d[0] <= d[1]) ? 0 : 1; /* the nearer */
    lim = par->avoid_turn * st->yaw_lim;
    *wz = s == 0 ? lim : -lim; /* right side near: turn left */
    *k *= clampd(hx_div(d[s] - par->avoid_stop, par->avoid_near - par->avoid_stop), 0.0, 1.0);
    return 1;
}

/* the IR sensors' directions in the body frame (x right, y forward; docs/spec.md
 * section 14): the middle pair straight out, the front and hind pairs 45 deg turned */
#define SQRT_HALF 0x1.6a09e667f3bcdp-1
static const double ir_dir[HX_LEGS][2] = {
    {SQRT_HALF, SQRT_HALF}, {1.0, 0.0}, {SQRT_HALF, -SQRT_HALF},
    {-SQRT_HALF, SQRT_HALF}, {-1.0, 0.0}, {-SQRT_HALF, -SQRT_HALF}};

/* crabbing's avoidance on the velocity (v[0], v[1]): its part into each sensor's
 * obstacle turned along it, to the side the velocity leans (left on a tie), the more
 * the nearer (all of it at avoid_stop) */
static void sidestep(const hx_params *par, const hx_inputs *in, double v[2])
{
    double ox = v[0], oy = v[1], w, ux, uy, c, tx, ty;
    int i;
    for (i = 0; i < HX_LEGS; i++) {
        double d = in->ir[i];
        if (!(d > 0.0 && hx_isfinite(d) && d < par->avoid_clear))
            continue;
        w = clampd(hx_div(par->avoid_clear - d, par->avoid_clear - par->avoid_stop), 0.0, 1.0);
        ux = ir_dir[i][0];
        uy = ir_dir[i][1];
        c = v[0] * ux + v[1] * uy;
        if (c > 0.0) {
            int left = ox * -uy + oy * ux >= 0.0;
            tx = left ? -uy : uy;
            ty = left ? ux : -ux;
            v[0] += w * c * (tx - ux);
            v[1] += w * c * (ty - uy);
        }
    }
}

/* every IR reading within avoid_clear, into the world and kept (the memory) */
static void remember(hx_state *st, const hx_inputs *in)
{
    const hx_params *par = &st->par;
    double sn, cs;
    int leg, j;
    hx_pose_sincos(st, &sn, &cs);
    for (leg = 0; leg < HX_LEGS; leg++) {
        double d = in->ir[leg], bx, by, wx, wy;
        if (!(d > 0.0 && hx_isfinite(d) && d < par->avoid_clear))
            continue;
        bx = (leg < 3 ? par->hip_x : -par->hip_x) + d * ir_dir[leg][0];
        by = par->hip_y * (double)(1 - leg % 3) + d * ir_dir[leg][1];
        wx = st->pose[0] + cs * bx - sn * by;
        wy = st->pose[1] + sn * bx + cs * by;
        for (j = 0; j < st->obst_n; j++) {
            double ex = st->obst[j][0] - wx, ey;
            if (!(ex < OBST_MERGE && ex > -OBST_MERGE)) /* the cheap test first */
                continue;
            ey = st->obst[j][1] - wy;
            if (ex * ex + ey * ey < OBST_MERGE * OBST_MERGE)
                break;
        }
        if (j < st->obst_n)
            continue;
        st->obst[st->obst_next][0] = wx;
        st->obst[st->obst_next][1] = wy;
        st->obst_next = (st->obst_next + 1) % HX_OBST_MAX;
        if (st->obst_n < HX_OBST_MAX)
            st->obst_n++;
    }
}

/* cos, sin of the detours' 15 deg steps, 0..180 deg (the memory turns up to 90, the
 * plan to 180) */
static const double turn_cs[13][2] = {
    {1.0, 0.0}, {0x1.ee8dd4748bf15p-1, 0x1.0907dc1930690p-2}, {0x1.bb67ae8584caap-1, 0.5},
    {SQRT_HALF, SQRT_HALF}, {0.5, 0x1.bb67ae8584caap-1},
    {0x1.0907dc1930690p-2, 0x1.ee8dd4748bf15p-1}, {0.0, 1.0},
    {-0x1.0907dc1930690p-2, 0x1.ee8dd4748bf15p-1}, {-0.5, 0x1.bb67ae8584caap-1},
    {-SQRT_HALF, SQRT_HALF}, {-0x1.bb67ae8584caap-1, 0.5},
    {-0x1.ee8dd4748bf15p-1, 0x1.0907dc1930690p-2}, {-1.0, 0.0}};

/* world coordinate v in quarter cells from -HX_MAX_POSITION; -1 beyond +-it or NaN */
static int quarters(double v)
{
    return v >= -HX_MAX_POSITION && v <= HX_MAX_POSITION
               ? (int)((v + HX_MAX_POSITION) * PLAN_Q)
               : -1;
}

/* the plan: st->plan_d, steps from each cell to the waypoint's (PLAN_WALL, PLAN_FAR:
 * none), cell (x, y) at (y + 1) * HX_PLAN_W + x + 1 inside a border of walls (so that
 * the search needs no bounds); plan_ok 0 if the waypoint's cell is a wall or the pose out
 * of range */
static void plan(hx_state *st)
{
    static const int next[8] = {-HX_PLAN_W - 1, -HX_PLAN_W, -HX_PLAN_W + 1, -1, 1,
                                HX_PLAN_W - 1,  HX_PLAN_W,  HX_PLAN_W + 1};
    unsigned char *d = st->plan_d;
    unsigned short *q = st->plan_q;
    const int n = HX_PLAN_N, w = HX_PLAN_W, far = 4 * n, off = 4 * far; /* + off: a floor */
    int r[2], g[2], a, i, k, head = 0, tail = 0;
    int rq = st->par.avoid_radius < 3.2 ? (int)(st->par.avoid_radius * PLAN_Q) : far;
    r[0] = quarters(st->pose[0]);
    r[1] = quarters(st->pose[1]);
    g[0] = quarters(st->route[2 * st->route_i]);
    g[1] = quarters(st->route[2 * st->route_i + 1]);
    st->plan_ok = 0;
    if (r[0] < 0 || r[1] < 0)
        return;
    for (a = 0; a < 2; a++) { /* the grid between the two, the robot well inside it */
        int rc = r[a] / 4, gc = g[a] / 4, o = (rc + gc) / 2 - n / 2;
        int lo = rc - (n - 1 - PLAN_MARGIN), hi = rc - PLAN_MARGIN;
        o = o < lo ? lo : o > hi ? hi : o;
        st->plan_o[a] = o;
        g[a] = gc - o < 0 ? 0 : gc - o >= n ? n - 1 : gc - o; /* beyond it: its edge */
    }
    for (i = 0; i < w * w; i++)
        d[i] = PLAN_FAR;
    for (i = 0; i < w; i++) /* the border */
        d[i] = d[w * (w - 1) + i] = d[w * i] = d[w * i + w - 1] = PLAN_WALL;
    for (k = 0; k < st->obst_n + st->map_n; k++) { /* the walls: cells within reach */
        const double *p = kept(st, k);
        int px = quarters(p[0]), py = quarters(p[1]), x, y, x0, x1, y0, y1;
        if (px < 0 || py < 0)
            continue;
        px -= 4 * st->plan_o[0];
        py -= 4 * st->plan_o[1];
        if (px <= -rq - 4 || py <= -rq - 4 || px >= far + rq + 4 || py >= far + rq + 4)
            continue;
        x0 = (px - rq + off) / 4 - off / 4;
        y0 = (py - rq + off) / 4 - off / 4;
        x1 = (px + rq + off) / 4 - off / 4;
        y1 = (py + rq + off) / 4 - off / 4;
        for (y = y0 < 0 ? 0 : y0; y <= y1 && y < n; y++)
            for (x = x0 < 0 ? 0 : x0; x <= x1 && x < n; x++) {
                int dx = 4 * x + 2 - px, dy = 4 * y + 2 - py;
                if (dx * dx + dy * dy < rq * rq)
                    d[(y + 1) * w + x + 1] = PLAN_WALL;
            }
    }
    i = (g[1] + 1) * w + g[0] + 1;
    if (d[i] == PLAN_WALL)
        return;
    d[i] = 0;
    q[tail++] = (unsigned short)i;
    while (head < tail) { /* breadth first from the waypoint: each cell once */
        int c = q[head++], steps = d[c] + 1;
        if (steps >= PLAN_WALL)
            continue;
        for (k = 0; k < 8; k++)
            if (d[c + next[k]] == PLAN_FAR) {
                d[c + next[k]] = (unsigned char)steps;
                q[tail++] = (unsigned short)(c + next[k]);
            }
    }
    st->plan_ok = 1;
}

/* the plan's steps from the world point (x, y); PLAN_WALL or more for none */
static int plan_steps(const hx_state *st, double x, double y)
{
    int qx = quarters(x), qy = quarters(y), cx, cy;
    if (qx < 0 || qy < 0)
        return PLAN_FAR;
    cx = qx / 4 - st->plan_o[0];
    cy = qy / 4 - st->plan_o[1];
    if (cx < 0 || cy < 0 || cx >= HX_PLAN_N || cy >= HX_PLAN_N)
        return PLAN_FAR;
    return st->plan_d[(cy + 1) * HX_PLAN_W + cx + 1];
}

/* how far along (vx, vy) (body frame, unit), up to look, no point of q lies within
 * avoid_radius of the way; it stops looking once that is no more than most */
static double free_along(const hx_state *st, const double (*q)[2], int n, double vx,
                         double vy, double look, double most)
{
    double free = look;
    int i;
    for (i = 0; i < n && free > most; i++) {
        double a = q[i][0] * vx + q[i][1] * vy, c;
        if (!(a > 0.0 && a < free))
            continue;
        c = q[i][0] * vy - q[i][1] * vx;
        if (c < st->par.avoid_radius && c > -st->par.avoid_radius)
            free = a;
    }
    return free;
}

/* the way turned by j 15 deg steps (+ to the left) from (ux, uy) */
static void turned(int j, double ux, double uy, double v[2])
{
    double c = turn_cs[j < 0 ? -j : j][0], s = j < 0 ? -turn_cs[-j][1] : turn_cs[j][1];
    v[0] = ux * c - uy * s;
    v[1] = ux * s + uy * c;
}

/* the plan's choice (see the header); 0 with *ok 0 if no way is free and reached */
static int planned(hx_state *st, const double (*q)[2], int n, double ux, double uy,
                   double look, double sn, double cs, int *ok)
{
    int j, side, best = 0, fewest = PLAN_WALL + PLAN_SWITCH;
    for (j = 0; j < 13; j++)
        for (side = 0; side < (j && j < 12 ? 2 : 1); side++) {
            int sg = side ? -st->obst_side : st->obst_side, steps;
            double v[2], ex, ey;
            turned(sg * j, ux, uy, v);
            ex = look * v[0]; /* the way's end, body frame, then the world's */
            ey = look * v[1];
            steps = plan_steps(st, st->pose[0] + cs * ex - sn * ey,
                               st->pose[1] + sn * ex + cs * ey);
            if (steps >= PLAN_WALL)
                continue;
            steps += side ? PLAN_SWITCH : 0; /* the other side must be that much better */
            if (steps >= fewest || free_along(st, q, n, v[0], v[1], look, -1.0) < look)
                continue;
            fewest = steps;
            best = sg * j;
        }
    *ok = fewest < PLAN_WALL + PLAN_SWITCH;
    if (best)
        st->obst_side = best > 0 ? 1 : -1;
    return best;
}

/* the detour from the way (ux, uy; body frame, unit) in 15 deg steps, + to the left: the
 * plan's choice if it has one; else the first, nearest first, whose first avoid_look (or
 * d, the waypoint's distance, if nearer) passes no kept point within avoid_radius; if
 * none is free, the one blocked furthest ahead */
static int detour(hx_state *st, double ux, double uy, double d)
{
    const hx_params *par = &st->par;
    double look = d < par->avoid_look ? d : par->avoid_look, reach = look + par->avoid_radius;
    double q[HX_OBST_MAX + HX_MAP_MAX][2], sn, cs, most = -1.0;
    int i, j, side, n = 0, best = 0;
    hx_pose_sincos(st, &sn, &cs);
    for (i = 0; i < st->obst_n + st->map_n; i++) { /* the points in reach, body frame */
        const double *p = kept(st, i);
        double wx = p[0] - st->pose[0], wy = p[1] - st->pose[1];
        if (wx * wx + wy * wy < reach * reach) {
            q[n][0] = cs * wx + sn * wy;
            q[n][1] = cs * wy - sn * wx;
            n++;
        }
    }
    if (par->avoid_plan && st->plan_ok) {
        int ok;
        j = planned(st, (const double (*)[2])q, n, ux, uy, look, sn, cs, &ok);
        if (ok)
            return j;
    }
    for (j = 0; j < 7; j++)
        for (side = 0; side < (j ? 2 : 1); side++) {
            int sg = side ? -st->obst_side : st->obst_side;
            double v[2], free;
            turned(sg * j, ux, uy, v);
            free = free_along(st, (const double (*)[2])q, n, v[0], v[1], look, most);
            if (free >= look) {
                if (j)
                    st->obst_side = sg;
                return sg * j;
            }
            if (free > most) { /* past most it is neither free nor the best */
                most = free;
                best = sg * j;
            }
        }
    if (best)
        st->obst_side = best > 0 ? 1 : -1;
    return best;
}

/* pure pursuit towards the waypoint at distance d, with avoidance; HX_FLAG_AVOID while
 * avoiding, with 1 if the turn is at its limit to the left, 2 to the right; *asked: the
 * speed asked, as a share of the full nav_speed (avoiding, 1: going round something, a
 * window is stall_window long, and any way walked or turned is progress) */
static unsigned pursue(hx_state *st, const hx_inputs *in, double d, double *asked)
{
    const hx_params *par = &st->par;
    double sn, cs, t[2], wx, wy, bx, by, e, k, lim, wz, v, n, vel[2];
    int avoiding, j = 0;
    look_ahead(st, t);
    hx_pose_sincos(st, &sn, &cs);
    wx = t[0] - st->pose[0];
    wy = t[1] - st->pose[1];
    bx = cs * wx + sn * wy; /* into the body frame: x right, y forward */
    by = cs * wy - sn * wx;
    if (par->avoid_memory) { /* the way round what it has seen: (bx, by) turned */
        n = hx_sqrt(bx * bx + by * by);
        j = n > 0.0 ? detour(st, hx_div(bx, n), hx_div(by, n), d) : 0;
        if (j) {
            turned(j, bx, by, vel);
            bx = vel[0];
            by = vel[1];
        }
    }
    k = 1.0;
    if (par->nav_crab) /* the heading the route began with, whichever way the point lies */
        e = hx_wrap(st->route_yaw0 - st->pose[2]);
    else
        e = hx_atan2(-bx, by); /* + : the point is to the left, turn left */
    if (par->nav_heading_full > 0.0 && !par->nav_crab)
        k = clampd(hx_div(3.0 * par->nav_heading_full - (e < 0.0 ? -e : e),
                          2.0 * par->nav_heading_full), 0.0, 1.0);
    if (par->nav_slow > 0.0 && d < par->nav_slow)
        k *= clampd(hx_div(d, par->nav_slow), 0.25, 1.0);
    lim = turn_limit(st);
    wz = clampd(par->nav_turn * st->yaw_lim * e, -lim, lim);
    avoiding = (par->avoid && avoid(st, in, &wz, &k)) || j;
    v = par->nav_speed * gait_speed(st) * k;
    *asked = avoiding ? 1.0 : k;
    if (par->nav_crab) { /* that speed towards the point, in the body frame */
        n = hx_sqrt(bx * bx + by * by);
        v = n > 0.0 ? hx_div(v, n) : 0.0;
        vel[0] = v * bx;
        vel[1] = v * by;
        if (avoiding)
            sidestep(par, in, vel);
        command(st, vel[0], vel[1], wz);
    } else
        command(st, 0.0, v, wz);
    return (avoiding ? HX_FLAG_AVOID : 0u) |
           (lim <= 0.0 ? 0u : wz >= lim ? 1u : wz <= -lim ? 2u : 0u);
}

/* a run of steps with the turn at its limit, the same way (how: pursue's 1 left, 2 right),
 * and how far the heading has turned that way in it */
static void turn_held(hx_state *st, unsigned how)
{
    int held = how == 1u || how == 2u;
    if (!held || how != st->nav_sat_how)
        st->nav_turn_sat = 0;
    if (held && st->nav_turn_sat++) {
        double dth = hx_wrap(st->pose[2] - st->nav_sat_yaw);
        st->nav_sat_turned += how == 1u ? dth : -dth;
    } else if (held)
        st->nav_sat_turned = 0.0; /* a run's first step */
    st->nav_sat_how = how;
    st->nav_sat_yaw = st->pose[2];
}

static void progress_window(hx_state *st, double d)
{
    st->nav_tw = 0.0;
    st->nav_d0 = d;
    st->nav_p0[0] = st->pose[0];
    st->nav_p0[1] = st->pose[1];
    st->nav_p0[2] = st->pose[2];
    st->nav_avoided = 0;
}

/* a stall: recover (back off, then the wave gait with half the turn), or give up */
static unsigned stalled(hx_state *st)
{
    if (++st->nav_tries > st->par.stall_tries) {
        st->nav_state = HX_NAV_GAVE_UP;
        command(st, 0.0, 0.0, 0.0);
    } else {
        double n = hx_sqrt(st->cmd[0] * st->cmd[0] + st->cmd[1] * st->cmd[1]);
        st->nav_back[0] = n > 0.0 ? hx_div(st->cmd[0], n) : 0.0; /* the way it walked */
        st->nav_back[1] = n > 0.0 ? hx_div(st->cmd[1], n) : 1.0;
        st->nav_state = HX_NAV_BACKING;
        st->nav_t = 0;
        st->nav_turn_k = 0.5;
    }
    return HX_FLAG_STALL;
}

unsigned hx_nav_step(hx_state *st, const hx_inputs *in)
{
    const hx_params *par = &st->par;
    double d, v, asked;
    unsigned flags = 0u, how;
    if (par->avoid_memory && (st->nav_state == HX_NAV_GOING || st->nav_state == HX_NAV_WAVE ||
                              st->nav_state == HX_NAV_BACKING))
        remember(st, in);
    if (st->nav_state == HX_NAV_BACKING) { /* back and aside, right and left by turns */
        double ux = st->nav_back[0], uy = st->nav_back[1], a = (st->nav_tries & 1) ? 1.0 : -1.0;
        v = 0.5 * par->nav_speed * gait_speed(st);
        if (par->nav_crab) /* against the way it walked, and across it */
            command(st, (a * uy - ux) * v, (-a * ux - uy) * v, 0.0);
        else
            command(st, a * v, -v, 0.0);
        if (++st->nav_t >= steps_of(st, v > 0.0 ? hx_div(par->stall_back, v) : 0.0)) {
            st->nav_state = HX_NAV_WAVE;
            st->nav_t = 0;
            st->nav_period = st->p;
            st->nav_switch = 8; /* hx_step switches the gait */
        }
        return 0u;
    }
    if (st->nav_state != HX_NAV_GOING && st->nav_state != HX_NAV_WAVE)
        return 0u;
    d = to_waypoint(st);
    if (d <= par->nav_arrive) {
        st->nav_turn_k = 1.0; /* the next leg of the route with all of it */
        st->nav_turn_sat = 0;
        if (++st->route_i == st->route_n) {
            st->nav_state = HX_NAV_ARRIVED;
            command(st, 0.0, 0.0, 0.0);
            return HX_FLAG_WAYPOINT;
        }
        progress_window(st, to_waypoint(st));
        return HX_FLAG_WAYPOINT;
    }
    if (par->avoid_plan && (--st->plan_t < 0 || st->plan_wp != st->route_i)) {
        st->plan_t = PLAN_EVERY - 1;
        st->plan_wp = st->route_i;
        if (st->obst_n || st->map_n)
            plan(st);
        else
            st->plan_ok = 0; /* nothing seen: every way is free */
    }
    how = pursue(st, in, d, &asked);
    turn_held(st, how & 3u);
    flags = how & HX_FLAG_AVOID;
    if (st->nav_state == HX_NAV_WAVE) { /* two cycles of p = 8, then the gait again */
        if (++st->nav_t >= 2 * 8 * 17) {
            st->nav_switch = st->nav_period;
            st->nav_state = HX_NAV_GOING;
            st->nav_turn_sat = 0;
            progress_window(st, d);
        }
        return flags;
    }
    if (flags && !par->avoid_memory)
        return flags; /* no stall is judged while the reflex alone avoids */
    if (flags)
        st->nav_avoided = 1;
    if (st->nav_turn_sat >= steps_of(st, par->stall_turn_s)) {
        /* held at its limit: it must have turned stall_progress of the turn asked */
        double lim = turn_limit(st);
        if (st->nav_sat_turned < par->stall_progress * lim * par->stall_turn_s)
            return flags | stalled(st);
        st->nav_turn_sat = 0;
    }
    if ((st->nav_tw += asked) >= steps_of(st, par->stall_window)) {
        /* going round something, any way walked or turned is progress (a turn by the
           arc of the furthest foot); pinned, none is */
        double ex = st->pose[0] - st->nav_p0[0], ey = st->pose[1] - st->nav_p0[1];
        double dth = hx_wrap(st->pose[2] - st->nav_p0[2]);
        double got = st->nav_avoided
                         ? hx_sqrt(ex * ex + ey * ey) + (dth < 0.0 ? -dth : dth) * st->foot_r
                         : st->nav_d0 - d;
        if (got < par->stall_progress * par->nav_speed * gait_speed(st) * par->stall_window)
            flags |= stalled(st);
        progress_window(st, d);
    }
    return flags;
}
