"""Body velocity command, steering (docs/spec.md section 10): mirror of csrc/hx_cmd.c."""
import math

from ..params import MAX_SPEED, MODEL_IK, NLEGS
from .hx_math import is_finite


def hx_stance_steps(st):
    n = (st.p - 1) * (2 * st.p + 1)  # p = 1 has none
    return 1 if n < 1 else n


# The neutral feet are mirrored: leg i and leg i + 3 share their y, their x are x0 and
# -x0, so the three x parts and two y parts of d_i are each computed once (as the C).


def _max_leg_sq(st, D):
    m = 0.0
    r = D[2] * st.foot_x[0]
    dx = [D[0] - D[2] * st.foot_y[i] for i in range(3)]
    dx2 = [d * d for d in dx]
    dy2 = [(D[1] + r) * (D[1] + r), (D[1] - r) * (D[1] - r)]  # the right legs, the left
    for side in range(2):
        for i in range(3):
            q = dx2[i] + dy2[side]
            if q > m:
                m = q
    return m


def _leg_strides(st):
    D = st.cmd_stride
    r = D[2] * st.foot_x[0]
    hy = (0.5 * (D[1] + r), 0.5 * (D[1] - r))
    hx = [0.5 * (D[0] - D[2] * st.foot_y[i]) for i in range(3)]
    # leg frame: x mirrored on the left (0.5 (-dx), exactly)
    st.half_stride = [(hx[i], hy[0]) for i in range(3)] + [(-hx[i], hy[1]) for i in range(3)]


def _velocity(st):
    t = float(hx_stance_steps(st)) * st.par.dt
    st.cmd_vel = [v / t for v in st.cmd_stride]


def _fit(st, lim):
    m = _max_leg_sq(st, st.cmd_goal)
    if not m > lim * lim:
        return False
    k = lim / math.sqrt(m)
    st.cmd_goal = [g * k for g in st.cmd_goal]
    return True


def _cmd_goal(st):
    """The stride the command asks for at the current period (the paper's stride if no
    command is set), scaled to the legs' reach; with heading hold the stride gets
    1 - min(heading_max, 1) of the reach and the yaw-rate correction the rest. Computed
    once a step at most, in hx_cmd_step, after its inputs changed (cmd_stale)."""
    par = st.par
    t = float(hx_stance_steps(st)) * par.dt
    r = par.stride
    st.cmd_goal = [c * t for c in st.cmd] if st.cmd_on else [0.0, r, 0.0]
    lim = r * (1.0 - (par.heading_max if par.heading_max < 1.0 else 1.0)) if par.heading_hold else r
    scaled = _fit(st, lim)
    st.cmd_sat = st.cmd_clamped or (scaled and st.cmd_on)
    if par.heading_hold:
        st.cmd_goal[2] += st.yaw_corr * t
        if _fit(st, r):
            st.cmd_sat = True


def hx_cmd_init(st):
    par = st.par
    x = par.hip_x + par.neutral_x
    st.foot_x = [x if leg < 3 else -x for leg in range(NLEGS)]
    st.foot_y = [par.hip_y * float(1 - leg % 3) + par.neutral_y for leg in range(NLEGS)]
    st.cmd_on = st.cmd_clamped = st.cmd_sat = st.cmd_stale = False
    st.cmd = [0.0, 0.0, 0.0]
    st.cmd_stride = [0.0, par.stride, 0.0]
    st.cmd_goal = list(st.cmd_stride)
    _leg_strides(st)
    _velocity(st)


def hx_cmd_set_period(st):
    if st.cmd_on:
        st.cmd_stale = True
    _velocity(st)


def hx_set_command(st, vx, vy, wz):
    """False (command kept) if not finite or with the forward model."""
    c = [vx, vy, wz]
    if not (is_finite(vx) and is_finite(vy) and is_finite(wz)) or st.par.model != MODEL_IK:
        return False
    st.cmd_clamped = False
    for i in range(3):
        if c[i] > MAX_SPEED or c[i] < -MAX_SPEED:
            c[i] = MAX_SPEED if c[i] > 0.0 else -MAX_SPEED
            st.cmd_clamped = True
    st.cmd = c
    st.cmd_on = True
    st.cmd_stale = True
    return True


def hx_cmd_step(st):
    if st.cmd_stale:
        st.cmd_stale = False
        _cmd_goal(st)
    e = [g - s for g, s in zip(st.cmd_goal, st.cmd_stride)]
    if e[0] == 0.0 and e[1] == 0.0 and e[2] == 0.0:
        return
    lim = st.par.stride / float(hx_stance_steps(st))  # one stance step's motion
    m = _max_leg_sq(st, e)
    if m > lim * lim:
        k = lim / math.sqrt(m)
        st.cmd_stride = [s + k * d for s, d in zip(st.cmd_stride, e)]
    else:
        st.cmd_stride = list(st.cmd_goal)
    _leg_strides(st)
    _velocity(st)
