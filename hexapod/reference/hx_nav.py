"""Navigator, a route of waypoints -> the body velocity command, with stall recovery (ours;
docs/spec.md section 14): mirror of csrc/hx_nav.c."""
import math

from ..params import (
    FLAG_AVOID,
    FLAG_STALL,
    FLAG_WAYPOINT,
    MAX_POSITION,
    NAV_ARRIVED,
    NAV_BACKING,
    NAV_GAVE_UP,
    NAV_GOING,
    NAV_OFF,
    NAV_WAVE,
    ROUTE_MAX,
)
from .hx_cmd import hx_stance_steps
from .hx_math import hx_atan2, wrap
from .hx_pose import hx_pose_sincos


def _clamp(v, lo, hi):
    return lo if v < lo else hi if v > hi else v


def _nav_reset(st):
    st.route_i = st.nav_t = st.nav_turn_sat = st.nav_tries = 0
    st.nav_tw = 0.0  # the progress window: steps of full speed asked
    st.nav_sat_how, st.nav_sat_yaw, st.nav_sat_turned = 0, 0.0, 0.0
    st.nav_switch = 0
    st.nav_period = st.p
    st.nav_d0 = 0.0
    st.nav_p0 = [0.0, 0.0, 0.0]
    st.nav_avoided = False
    st.nav_turn_k = 1.0
    st.nav_back = [0.0, 1.0]
    st.plan_ok, st.plan_t, st.plan_wp = False, 0, -1


def hx_nav_init(st):
    st.avoid_near = [False, False]
    st.obst = []  # remembered IR hits, world frame: a ring of OBST_MAX
    st.obst_next = 0
    st.map = []  # the points of a map given in advance (hx_set_obstacles)
    st.obst_side = 1
    st.plan_d, st.plan_o = [_PLAN_FAR] * (PLAN_N * PLAN_N), [0, 0]
    st.route = []
    st.route_n = 0
    st.nav_state = NAV_OFF
    st.route_x0 = st.route_y0 = st.route_yaw0 = 0.0
    _nav_reset(st)


def _in_range(xy):
    """Every coordinate within +-MAX_POSITION (NaN is not)."""
    return all(-MAX_POSITION <= v <= MAX_POSITION for v in xy)


def hx_set_route(st, xy):
    """False (nothing changed) where the C core returns HX_EINVAL; xy: [x0, y0, x1, ...]."""
    n = len(xy) // 2
    if not 1 <= n <= ROUTE_MAX or not st.par.nav or not _in_range(xy):
        return False
    st.route = list(xy)
    st.route_n = n
    st.route_x0, st.route_y0, st.route_yaw0 = st.pose_fix if st.pose_fix_pending else st.pose
    back = st.nav_period if st.nav_state == NAV_WAVE else 0  # a recovery's gait: undone
    _nav_reset(st)
    if back:
        st.nav_switch = st.nav_period = back
    dx, dy = xy[0] - st.route_x0, xy[1] - st.route_y0
    st.nav_d0 = math.sqrt(dx * dx + dy * dy)
    st.nav_p0 = [st.route_x0, st.route_y0, st.route_yaw0]
    st.nav_state = NAV_GOING
    return True


MAP_MAX = 32  # HX_MAP_MAX


def hx_set_obstacles(st, xy):
    """False (nothing changed) where the C core returns HX_EINVAL; xy: [x0, y0, x1, ...]."""
    n = len(xy) // 2
    if not 0 <= n <= MAP_MAX or not st.par.avoid_memory or not _in_range(xy):
        return False
    st.map = [(xy[2 * i], xy[2 * i + 1]) for i in range(n)]
    st.plan_t = 0  # planned again at the next step
    return True


def _command(st, vx, vy, wz):
    st.cmd_clamped = False
    st.cmd = [vx, vy, wz]
    st.cmd_on = True
    st.cmd_stale = True


def _steps_of(st, s):
    n = s / st.par.dt + 0.5
    return 1 if n < 1.0 else 100000000 if n > 1.0e8 else int(n)


def _gait_speed(st):
    return st.par.stride / (float(hx_stance_steps(st)) * st.par.dt)


def _turn_limit(st):
    return st.nav_turn_k * st.par.nav_turn_max * st.yaw_lim


def _look_ahead(st):
    x, y = st.pose[0], st.pose[1]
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


def _to_waypoint(st):
    wx = st.route[2 * st.route_i] - st.pose[0]
    wy = st.route[2 * st.route_i + 1] - st.pose[1]
    return math.sqrt(wx * wx + wy * wy)


def _side_nearest(ir, first):
    d = 1.0e9
    for v in ir[first:first + 3]:
        if v > 0.0 and math.isfinite(v) and v < d:
            d = v
    return d


def _avoid(st, ir, wz, k):
    """(avoiding, wz, k) after avoidance on the pursuit's yaw rate and speed share."""
    par = st.par
    d = [_side_nearest(ir, 0), _side_nearest(ir, 3)]
    for s in (0, 1):
        st.avoid_near[s] = d[s] <= par.avoid_clear if st.avoid_near[s] else d[s] < par.avoid_near
    if not (st.avoid_near[0] or st.avoid_near[1]):
        return False, wz, k
    if par.nav_crab:
        return True, wz, k  # it keeps its heading and speed: it steps aside instead
    s = 0 if st.avoid_near[0] and (not st.avoid_near[1] or d[0] <= d[1]) else 1
    lim = par.avoid_turn * st.yaw_lim
    k *= _clamp((d[s] - par.avoid_stop) / (par.avoid_near - par.avoid_stop), 0.0, 1.0)
    return True, lim if s == 0 else -lim, k


_H = 0.7071067811865476  # sqrt(1/2)
# the IR sensors' directions in the body frame (x right, y forward): docs/spec.md section 14
_IR_DIRS = ((_H, _H), (1.0, 0.0), (_H, -_H), (-_H, _H), (-1.0, 0.0), (-_H, -_H))


def _sidestep(par, ir, vx, vy):
    """Crabbing's avoidance: the velocity's part into each sensor's obstacle turned along
    it, to the side the velocity already leans (left on a tie), by how near it is."""
    ox, oy = vx, vy
    for i in range(6):
        d = ir[i]
        if not (d > 0.0 and math.isfinite(d) and d < par.avoid_clear):
            continue
        w = _clamp((par.avoid_clear - d) / (par.avoid_clear - par.avoid_stop), 0.0, 1.0)
        ux, uy = _IR_DIRS[i]
        c = vx * ux + vy * uy
        if c > 0.0:
            tx, ty = (-uy, ux) if ox * -uy + oy * ux >= 0.0 else (uy, -ux)
            vx += w * c * (tx - ux)
            vy += w * c * (ty - uy)
    return vx, vy


OBST_MAX = 32  # HX_OBST_MAX
_OBST_MERGE = 0.04


def _remember(st, ir):
    """Every IR reading within avoid_clear, into the world and kept (the memory)."""
    par = st.par
    sn, cs = hx_pose_sincos(st)
    for leg in range(6):
        d = ir[leg]
        if not (d > 0.0 and math.isfinite(d) and d < par.avoid_clear):
            continue
        bx = (par.hip_x if leg < 3 else -par.hip_x) + d * _IR_DIRS[leg][0]
        by = par.hip_y * float(1 - leg % 3) + d * _IR_DIRS[leg][1]
        wx = st.pose[0] + cs * bx - sn * by
        wy = st.pose[1] + sn * bx + cs * by
        if any((ox - wx) * (ox - wx) + (oy - wy) * (oy - wy) < _OBST_MERGE * _OBST_MERGE
               for ox, oy in st.obst):
            continue
        if len(st.obst) < OBST_MAX:
            st.obst.append((wx, wy))
        else:
            st.obst[st.obst_next] = (wx, wy)
        st.obst_next = (st.obst_next + 1) % OBST_MAX


_C30 = 0.8660254037844386  # the detours' 15 deg steps: cos, sin of 0..180 deg
_S15, _C15 = 0.25881904510252074, 0.9659258262890683
_TURN_CS = ((1.0, 0.0), (_C15, _S15), (_C30, 0.5), (_H, _H), (0.5, _C30), (_S15, _C15),
            (0.0, 1.0), (-_S15, _C15), (-0.5, _C30), (-_H, _H), (-_C30, 0.5), (-_C15, _S15),
            (-1.0, 0.0))

PLAN_N = 32  # HX_PLAN_N
_PLAN_Q, _PLAN_EVERY, _PLAN_MARGIN, _PLAN_WALL, _PLAN_FAR = 40.0, 10, 4, 254, 255
_PLAN_SWITCH = 2  # steps: the other side than the last detour's must be that many fewer


def _quarters(v):
    """World coordinate v in quarter cells from -MAX_POSITION; -1 beyond +-it or NaN."""
    return int((v + MAX_POSITION) * _PLAN_Q) if -MAX_POSITION <= v <= MAX_POSITION else -1


def _plan(st):
    """The plan: st.plan_d, steps from each cell to the waypoint's (_PLAN_WALL, _PLAN_FAR:
    none); plan_ok False if the waypoint's cell is a wall or the pose out of range. (The C
    keeps its grid inside a border of walls, to search without bounds tests: the same
    steps.)"""
    n, far = PLAN_N, 4 * PLAN_N
    rad = st.par.avoid_radius
    rq = int(rad * _PLAN_Q) if rad < 3.2 else far
    r = [_quarters(st.pose[0]), _quarters(st.pose[1])]
    g = [_quarters(st.route[2 * st.route_i]), _quarters(st.route[2 * st.route_i + 1])]
    st.plan_ok = False
    if r[0] < 0 or r[1] < 0:
        return
    for a in range(2):  # the grid between the two, the robot well inside it
        rc, gc = r[a] // 4, g[a] // 4
        o = _clamp((rc + gc) // 2 - n // 2, rc - (n - 1 - _PLAN_MARGIN), rc - _PLAN_MARGIN)
        st.plan_o[a] = o
        g[a] = _clamp(gc - o, 0, n - 1)
    d = st.plan_d = [_PLAN_FAR] * (n * n)
    for ox, oy in st.obst + st.map:  # the walls: cells whose centre is within reach
        px, py = _quarters(ox), _quarters(oy)
        if px < 0 or py < 0:
            continue
        px -= 4 * st.plan_o[0]
        py -= 4 * st.plan_o[1]
        if not (-rq - 4 < px < far + rq + 4 and -rq - 4 < py < far + rq + 4):
            continue
        x0, x1 = max(0, (px - rq) // 4), min(n - 1, (px + rq) // 4)
        for y in range(max(0, (py - rq) // 4), min(n - 1, (py + rq) // 4) + 1):
            for x in range(x0, x1 + 1):
                dx, dy = 4 * x + 2 - px, 4 * y + 2 - py
                if dx * dx + dy * dy < rq * rq:
                    d[y * n + x] = _PLAN_WALL
    i = g[1] * n + g[0]
    if d[i] == _PLAN_WALL:
        return
    d[i] = 0
    queue, head = [i], 0
    while head < len(queue):  # breadth first from the waypoint
        c = queue[head]
        head += 1
        if d[c] + 1 >= _PLAN_WALL:
            continue
        cx, cy = c % n, c // n
        for y in (cy - 1, cy, cy + 1):
            for x in (cx - 1, cx, cx + 1):
                if 0 <= x < n and 0 <= y < n and d[y * n + x] == _PLAN_FAR:
                    d[y * n + x] = d[c] + 1
                    queue.append(y * n + x)
    st.plan_ok = True


def _plan_steps(st, x, y):
    """The plan's steps from the world point (x, y); _PLAN_WALL or more for none."""
    qx, qy = _quarters(x), _quarters(y)
    if qx < 0 or qy < 0:
        return _PLAN_FAR
    cx, cy = qx // 4 - st.plan_o[0], qy // 4 - st.plan_o[1]
    if not (0 <= cx < PLAN_N and 0 <= cy < PLAN_N):
        return _PLAN_FAR
    return st.plan_d[cy * PLAN_N + cx]


def _free_along(par, q, vx, vy, look, most):
    """How far along (vx, vy), up to look, no point of q lies within avoid_radius of the
    way; it stops looking once that is no more than most (as the C does)."""
    free = look
    for qx, qy in q:
        if not free > most:
            break
        a = qx * vx + qy * vy
        if a > 0.0 and a < free:
            c = qx * vy - qy * vx
            if c < par.avoid_radius and c > -par.avoid_radius:
                free = a
    return free


def _turned(j, ux, uy):
    """The way turned by j 15 deg steps (+ to the left) from (ux, uy)."""
    c = _TURN_CS[abs(j)][0]
    s = -_TURN_CS[-j][1] if j < 0 else _TURN_CS[j][1]
    return ux * c - uy * s, ux * s + uy * c


def _planned(st, q, ux, uy, look, sn, cs):
    """The plan's choice, and whether a way is free and reached."""
    best, fewest = 0, _PLAN_WALL + _PLAN_SWITCH
    for j in range(13):
        for side in range(2 if 0 < j < 12 else 1):
            sg = -st.obst_side if side else st.obst_side
            vx, vy = _turned(sg * j, ux, uy)
            ex, ey = look * vx, look * vy
            steps = _plan_steps(st, st.pose[0] + cs * ex - sn * ey,
                                st.pose[1] + sn * ex + cs * ey)
            if steps >= _PLAN_WALL:
                continue
            steps += _PLAN_SWITCH if side else 0  # the other side: that much better
            if steps >= fewest or _free_along(st.par, q, vx, vy, look, -1.0) < look:
                continue
            fewest, best = steps, sg * j
    if best:
        st.obst_side = 1 if best > 0 else -1
    return best, fewest < _PLAN_WALL + _PLAN_SWITCH


def _detour(st, ux, uy, d):
    """The detour from the way (ux, uy) in 15 deg steps, + to the left: the plan's choice
    if it has one; else the first, nearest first, free of kept points within avoid_radius
    over avoid_look (at most d, the waypoint's distance); if none is, the one blocked
    furthest ahead."""
    par = st.par
    look = d if d < par.avoid_look else par.avoid_look
    reach = look + par.avoid_radius
    sn, cs = hx_pose_sincos(st)
    q = []
    for ox, oy in st.obst + st.map:
        wx, wy = ox - st.pose[0], oy - st.pose[1]
        if wx * wx + wy * wy < reach * reach:
            q.append((cs * wx + sn * wy, cs * wy - sn * wx))
    if par.avoid_plan and st.plan_ok:
        j, ok = _planned(st, q, ux, uy, look, sn, cs)
        if ok:
            return j
    most, best = -1.0, 0
    for j in range(7):
        for side in range(2 if j else 1):
            sg = -st.obst_side if side else st.obst_side
            vx, vy = _turned(sg * j, ux, uy)
            free = _free_along(par, q, vx, vy, look, most)
            if free >= look:
                if j:
                    st.obst_side = sg
                return sg * j
            if free > most:  # past most it is neither free nor the best
                most, best = free, sg * j
    if best:
        st.obst_side = 1 if best > 0 else -1
    return best


def _pursue(st, ir, d):
    par = st.par
    tx, ty = _look_ahead(st)
    sn, cs = hx_pose_sincos(st)
    wx, wy = tx - st.pose[0], ty - st.pose[1]
    bx = cs * wx + sn * wy
    by = cs * wy - sn * wx
    j = 0
    if par.avoid_memory:  # the way round what it has seen: (bx, by) turned
        n = math.sqrt(bx * bx + by * by)
        j = _detour(st, bx / n, by / n, d) if n > 0.0 else 0
        if j:
            bx, by = _turned(j, bx, by)
    k = 1.0
    e = wrap(st.route_yaw0 - st.pose[2]) if par.nav_crab else hx_atan2(-bx, by)
    full = par.nav_heading_full
    if full > 0.0 and not par.nav_crab:
        k = _clamp((3.0 * full - (-e if e < 0.0 else e)) / (2.0 * full), 0.0, 1.0)
    if par.nav_slow > 0.0 and d < par.nav_slow:
        k *= _clamp(d / par.nav_slow, 0.25, 1.0)
    lim = _turn_limit(st)
    wz = _clamp(par.nav_turn * st.yaw_lim * e, -lim, lim)
    avoiding = False
    if par.avoid:
        avoiding, wz, k = _avoid(st, ir, wz, k)
    avoiding = avoiding or j != 0
    v = par.nav_speed * _gait_speed(st) * k
    if par.nav_crab:  # that speed towards the point, in the body frame
        n = math.sqrt(bx * bx + by * by)
        v = v / n if n > 0.0 else 0.0
        vx, vy = v * bx, v * by
        if avoiding:
            vx, vy = _sidestep(par, ir, vx, vy)
        _command(st, vx, vy, wz)
    else:
        _command(st, 0.0, v, wz)
    held = 0 if lim <= 0.0 else 1 if wz >= lim else 2 if wz <= -lim else 0
    return (FLAG_AVOID if avoiding else 0) | held, 1.0 if avoiding else k


def _turn_held(st, how):
    held = how in (1, 2)
    if not held or how != st.nav_sat_how:
        st.nav_turn_sat = 0
    if held:
        if st.nav_turn_sat:
            dth = wrap(st.pose[2] - st.nav_sat_yaw)
            st.nav_sat_turned += dth if how == 1 else -dth
        else:
            st.nav_sat_turned = 0.0  # a run's first step
        st.nav_turn_sat += 1
    st.nav_sat_how = how
    st.nav_sat_yaw = st.pose[2]


def _progress_window(st, d):
    st.nav_tw = 0.0
    st.nav_d0 = d
    st.nav_p0 = list(st.pose)
    st.nav_avoided = False


def _stalled(st):
    st.nav_tries += 1
    if st.nav_tries > st.par.stall_tries:
        st.nav_state = NAV_GAVE_UP
        _command(st, 0.0, 0.0, 0.0)
    else:
        n = math.sqrt(st.cmd[0] * st.cmd[0] + st.cmd[1] * st.cmd[1])
        st.nav_back = [st.cmd[0] / n, st.cmd[1] / n] if n > 0.0 else [0.0, 1.0]
        st.nav_state = NAV_BACKING
        st.nav_t = 0
        st.nav_turn_k = 0.5
    return FLAG_STALL


def hx_nav_step(st, ir):
    par = st.par
    if par.avoid_memory and st.nav_state in (NAV_GOING, NAV_WAVE, NAV_BACKING):
        _remember(st, ir)
    if st.nav_state == NAV_BACKING:
        ux, uy = st.nav_back
        a = 1.0 if st.nav_tries & 1 else -1.0
        v = 0.5 * par.nav_speed * _gait_speed(st)
        if par.nav_crab:  # against the way it walked, and across it
            _command(st, (a * uy - ux) * v, (-a * ux - uy) * v, 0.0)
        else:
            _command(st, a * v, -v, 0.0)
        st.nav_t += 1
        if st.nav_t >= _steps_of(st, par.stall_back / v if v > 0.0 else 0.0):
            st.nav_state = NAV_WAVE
            st.nav_t = 0
            st.nav_period = st.p
            st.nav_switch = 8  # hx_step switches the gait
        return 0
    if st.nav_state not in (NAV_GOING, NAV_WAVE):
        return 0
    d = _to_waypoint(st)
    if d <= par.nav_arrive:
        st.nav_turn_k = 1.0
        st.nav_turn_sat = 0
        st.route_i += 1
        if st.route_i == st.route_n:
            st.nav_state = NAV_ARRIVED
            _command(st, 0.0, 0.0, 0.0)
            return FLAG_WAYPOINT
        _progress_window(st, _to_waypoint(st))
        return FLAG_WAYPOINT
    if par.avoid_plan:
        st.plan_t -= 1
        if st.plan_t < 0 or st.plan_wp != st.route_i:
            st.plan_t, st.plan_wp = _PLAN_EVERY - 1, st.route_i
            if st.obst or st.map:
                _plan(st)
            else:
                st.plan_ok = False  # nothing seen: every way is free
    how, asked = _pursue(st, ir, d)
    _turn_held(st, how & 3)
    flags = how & FLAG_AVOID
    if st.nav_state == NAV_WAVE:
        st.nav_t += 1
        if st.nav_t >= 2 * 8 * 17:
            st.nav_switch = st.nav_period
            st.nav_state = NAV_GOING
            st.nav_turn_sat = 0
            _progress_window(st, d)
        return flags
    if flags and not par.avoid_memory:
        return flags  # no stall is judged while the reflex alone avoids
    if flags:
        st.nav_avoided = True
    if st.nav_turn_sat >= _steps_of(st, par.stall_turn_s):
        # held at its limit: it must have turned stall_progress of the turn asked
        lim = _turn_limit(st)
        if st.nav_sat_turned < par.stall_progress * lim * par.stall_turn_s:
            return flags | _stalled(st)
        st.nav_turn_sat = 0
    st.nav_tw += asked
    if st.nav_tw >= _steps_of(st, par.stall_window):
        want = par.stall_progress * par.nav_speed * _gait_speed(st) * par.stall_window
        if st.nav_avoided:  # going round something: any way walked or turned
            ex, ey = st.pose[0] - st.nav_p0[0], st.pose[1] - st.nav_p0[1]
            dth = wrap(st.pose[2] - st.nav_p0[2])
            got = math.sqrt(ex * ex + ey * ey) + (-dth if dth < 0.0 else dth) * st.foot_r
        else:
            got = st.nav_d0 - d
        if got < want:
            flags |= _stalled(st)
        _progress_window(st, d)
    return flags
