"""Navigator, a route of waypoints -> the body velocity command (ours; docs/spec.md section
14): mirror of csrc/hx_nav.c."""
import math

from ..params import FLAG_WAYPOINT, MAX_POSITION, NAV_ARRIVED, NAV_GOING, NAV_OFF, ROUTE_MAX
from .hx_cmd import hx_cmd_goal, hx_stance_steps
from .hx_math import hx_atan2, hx_sincos


def _clamp(v, lo, hi):
    return lo if v < lo else hi if v > hi else v


def hx_nav_init(st):
    st.route = []
    st.route_n = st.route_i = 0
    st.nav_state = NAV_OFF
    st.route_x0 = st.route_y0 = 0.0


def hx_set_route(st, xy):
    """False (nothing changed) where the C core returns HX_EINVAL; xy: [x0, y0, x1, ...]."""
    n = len(xy) // 2
    if not 1 <= n <= ROUTE_MAX or not st.par.nav:
        return False
    if not all(-MAX_POSITION <= v <= MAX_POSITION for v in xy):
        return False
    st.route = list(xy)
    st.route_n, st.route_i = n, 0
    st.route_x0, st.route_y0 = (st.pose_fix if st.pose_fix_pending else st.pose)[:2]
    st.nav_state = NAV_GOING
    return True


def _command(st, vy, wz):
    st.cmd_clamped = False
    st.cmd = [0.0, vy, wz]
    st.cmd_on = True
    hx_cmd_goal(st)


def _look_ahead(st, x, y):
    i = st.route_i
    ax = st.route[2 * i - 2] if i else st.route_x0
    ay = st.route[2 * i - 1] if i else st.route_y0
    bx, by = st.route[2 * i], st.route[2 * i + 1]
    dx, dy = bx - ax, by - ay
    len2 = dx * dx + dy * dy
    if not len2 > 0.0:
        return bx, by
    s = _clamp(((x - ax) * dx + (y - ay) * dy) / len2, 0.0, 1.0)
    fx, fy = ax + s * dx, ay + s * dy
    length = math.sqrt(len2)
    left = (1.0 - s) * length
    s = (left if left < st.par.nav_lookahead else st.par.nav_lookahead) / length
    return fx + s * dx, fy + s * dy


def hx_nav_step(st):
    par = st.par
    if st.nav_state != NAV_GOING:
        return 0
    x, y = st.pose[0], st.pose[1]
    wx = st.route[2 * st.route_i] - x
    wy = st.route[2 * st.route_i + 1] - y
    d = math.sqrt(wx * wx + wy * wy)
    if d <= par.nav_arrive:
        st.route_i += 1
        if st.route_i == st.route_n:
            st.nav_state = NAV_ARRIVED
            _command(st, 0.0, 0.0)
        return FLAG_WAYPOINT
    tx, ty = _look_ahead(st, x, y)
    sn, cs = hx_sincos(st.pose[2])
    wx, wy = tx - x, ty - y
    bx = cs * wx + sn * wy
    by = cs * wy - sn * wx
    e = hx_atan2(-bx, by)
    full = par.nav_heading_full
    k = 1.0
    if full > 0.0:
        k = _clamp((3.0 * full - (-e if e < 0.0 else e)) / (2.0 * full), 0.0, 1.0)
    if par.nav_slow > 0.0 and d < par.nav_slow:
        k *= _clamp(d / par.nav_slow, 0.25, 1.0)
    vmax = par.stride / (float(hx_stance_steps(st)) * par.dt)
    lim = par.nav_turn_max * st.yaw_lim
    _command(st, par.nav_speed * vmax * k, _clamp(par.nav_turn * st.yaw_lim * e, -lim, lim))
    return 0
