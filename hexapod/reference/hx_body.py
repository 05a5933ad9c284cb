"""Body-level feedback, heading hold, levelling and the inclination posture (ours;
docs/spec.md sections 11 and 15): mirror of csrc/hx_body.c."""
import math

from ..params import FLAG_IMU_REJECTED, NLEGS
from .hx_cmd import hx_stance_steps
from .hx_math import angle_ok, hx_sincos, wrap


def _clamp(v, lim):
    return lim if v > lim else -lim if v < -lim else v


def _deadband(e, d):
    return e - d if e > d else e + d if e < -d else 0.0


def hx_body_init(st):
    m = 0.0
    for leg in range(NLEGS):
        q = st.foot_x[leg] * st.foot_x[leg] + st.foot_y[leg] * st.foot_y[leg]
        if q > m:
            m = q
    st.dzl = [0.0] * NLEGS
    st.foot_r = math.sqrt(m)
    st.hh_latched = False
    st.hh_target = st.yaw_corr = 0.0
    st.lv_i = [0.0, 0.0]
    st.lv_u = [0.0, 0.0]
    st.lv_cx = st.lv_cy = 0.0
    st.inv_lift = 1.0 / st.par.lift if st.par.level else 0.0
    st.lv_a = st.par.dt / (st.par.level_tau + st.par.dt)
    st.lv_f = [0.0, 0.0]
    st.in_a = st.par.dt / (st.par.incline_tau + st.par.dt)
    st.in_f = [0.0, 0.0]
    st.in_shift = [0.0, 0.0]
    hx_body_set_period(st)


def hx_body_set_period(st):
    t = float(hx_stance_steps(st)) * st.par.dt * st.foot_r
    st.yaw_lim = st.par.stride / t if t > 0.0 else 0.0


def _heading(st, yaw):
    par = st.par
    rejected = 0 if angle_ok(yaw) else FLAG_IMU_REJECTED
    if st.hh_latched:
        st.hh_target = wrap(st.hh_target + (st.cmd[2] if st.cmd_on else 0.0) * par.dt)
    if not rejected:
        if not st.hh_latched:
            st.hh_target = wrap(yaw)
            st.hh_latched = True
        st.yaw_corr = _clamp(par.heading_gain * st.yaw_lim * wrap(st.hh_target - wrap(yaw)),
                             par.heading_max * st.yaw_lim)
    st.cmd_stale = True  # the goal follows the correction (hx_cmd_step)
    return rejected


def _level(st, roll, pitch):
    par = st.par
    if not angle_ok(roll) or not angle_ok(pitch):
        return FLAG_IMU_REJECTED
    e = [wrap(roll), wrap(pitch)]
    for i in range(2):
        if par.level_tau > 0.0:  # the IMU low-passed: a bounded loop bandwidth
            st.lv_f[i] += st.lv_a * (e[i] - st.lv_f[i])
            e[i] = st.lv_f[i]
        e[i] = _deadband(e[i], par.level_deadband)
        st.lv_i[i] = _clamp(st.lv_i[i] + par.level_ki * e[i] * par.dt, par.level_i_max)
        st.lv_u[i] = par.level_kp * e[i] + st.lv_i[i]
    return 0


def _incline(st, roll, pitch):
    par = st.par
    h = -par.neutral_z
    if not angle_ok(roll) or not angle_ok(pitch):
        return FLAG_IMU_REJECTED
    e = [wrap(roll), wrap(pitch)]
    for i in range(2):
        st.in_f[i] += st.in_a * (e[i] - st.in_f[i])
        s, c = hx_sincos(st.in_f[i])
        st.in_shift[i] = _clamp(h * s / c if c > 0.0 else 0.0, par.incline_max)
    st.in_shift[0] = -st.in_shift[0]
    return 0


def hx_body_pivot(st, swing):
    sx = sy = 0.0
    n = 0
    for leg in range(NLEGS):
        if not swing[leg]:
            sx += st.foot_x[leg]
            sy += st.foot_y[leg]
            n += 1
    st.lv_cx = sx / float(n) if n else 0.0
    st.lv_cy = sy / float(n) if n else 0.0


def hx_body_step(st, roll, pitch, yaw):
    rejected = 0
    if st.par.heading_hold:
        rejected |= _heading(st, yaw)
    if st.par.level:
        rejected |= _level(st, roll, pitch)
    if st.par.incline:
        rejected |= _incline(st, roll, pitch)
    return rejected


def hx_body_level(st, leg, swing):
    par = st.par
    if not par.level:
        return 0.0
    r = st.up
    if not swing and par.level_rate < r:
        r = par.level_rate
    goal = 0.0
    if not swing:
        goal = _clamp(((st.foot_y[leg] - st.lv_cy) * st.lv_u[1]
                       - (st.foot_x[leg] - st.lv_cx) * st.lv_u[0]) * st.inv_lift,
                      par.level_max)
    d = goal - st.dzl[leg]
    st.dzl[leg] = st.dzl[leg] + r if d > r else st.dzl[leg] - r if d < -r else goal
    return st.dzl[leg]
