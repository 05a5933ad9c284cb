"""The fixed-step pipeline and parameter checks: mirror of csrc/hx_ctrl.c."""
from ..params import (
    BODY_GAINS,
    DELAY_LEN,
    FLAG_CMD_SATURATED,
    FLAG_CPG_RESTART,
    FLAG_IK_CLAMPED,
    FLAG_SENSOR_REJECTED,
    MAX_DT,
    MAX_GAIN,
    MAX_LENGTH,
    MODEL_FORWARD,
    MODEL_IK,
    NJOINTS,
    NLEGS,
    PMAX,
    SWING_SEMICIRCLE,
    SWING_TENT,
    Params,
)
from .hx_body import hx_body_init, hx_body_level, hx_body_pivot, hx_body_set_period, hx_body_step
from .hx_cmd import hx_cmd_init, hx_cmd_set_period, hx_cmd_step
from .hx_cpg import hx_cpg_restart, hx_cpg_step
from .hx_force import hx_force_step
from .hx_ik import hx_fk, hx_ik_geom_init, hx_ik_solve
from .hx_math import is_finite
from .hx_nav import hx_nav_init, hx_nav_step
from .hx_pose import hx_pose_init, hx_pose_step
from .hx_post import hx_post_reset, hx_post_set_period, hx_post_signal, hx_post_step
from .hx_terrain import hx_terrain_init, hx_terrain_set_period, hx_terrain_step
from .hx_traj import hx_traj

NO_IR = (0.0,) * 6  # IR distances with nothing in range


class State:
    """hx_state: everything the controller remembers between steps."""

    def __init__(self, par):
        self.par = par
        self.h1 = [0.0] * (PMAX + 1)
        self.h2 = [0.0] * (PMAX + 1)
        self.dz = [0.0] * NLEGS


class Outputs:
    """hx_outputs of one step."""
    __slots__ = ("joints", "foot", "signal", "dz", "dz_level", "swing", "fb_state", "x1",
                 "x2", "mu", "command", "yaw_correction", "pose", "waypoint", "nav_state",
                 "terrain", "terrain_features", "period",
                 "flags", "ik_clamped",
                 "sensor_rejected")


def hx_params_default():
    return Params()


def _pos(v):
    return v > 0.0 and is_finite(v)


def _nonneg(v):
    return v >= 0.0 and is_finite(v)


def _length(v):
    return -MAX_LENGTH <= v <= MAX_LENGTH


def _gain(v):
    return 0.0 <= v <= MAX_GAIN


def hx_params_check(par):
    """True if the C core would accept par (the C check, not Params.validate)."""
    for v in (par.w11, par.w12, par.w21, par.w22, par.theta1, par.theta2, par.mu_init,
              par.hyst_offset, par.hyst_self, par.neutral_x, par.neutral_y, par.neutral_z,
              par.tc_min, par.tc_max, par.ctr_min, par.ctr_max, par.fti_min, par.fti_max,
              par.fwd_k1, par.fwd_k2, par.f_low, par.f_high, par.d_pre, par.dz_min,
              par.dz_max):
        if not is_finite(v):
            return False
    return (_pos(par.dt) and par.dt <= MAX_DT and _nonneg(par.cpg_rate) and par.mu_init < 0.0
            and _nonneg(par.hyst_gain) and _nonneg(par.hyst_steep)
            and par.tau >= 0 and par.tau_l >= 0 and par.tau_l + 2 * par.tau <= DELAY_LEN - 1
            and _nonneg(par.stride) and _nonneg(par.lift)
            and _nonneg(par.l1) and _pos(par.l2) and _pos(par.l3)
            and all(_length(v) for v in (par.stride, par.lift, par.l1, par.l2, par.l3,
                                         par.neutral_x, par.neutral_y, par.neutral_z,
                                         par.hip_x, par.hip_y))
            and par.tc_min <= par.tc_max and par.ctr_min <= par.ctr_max
            and par.fti_min <= par.fti_max
            and par.f_low <= par.f_high and _nonneg(par.r_fast) and _nonneg(par.r_slow)
            and par.dz_min <= 0.0 <= par.dz_max and _pos(par.gravity)
            and _pos(par.body_mass) and _nonneg(par.coxa_mass) and _nonneg(par.femur_mass)
            and _nonneg(par.tibia_mass) and _nonneg(par.foot_mass)
            and all(_gain(getattr(par, name)) for name in BODY_GAINS)
            and not (par.heading_hold and par.model != MODEL_IK)
            and not (par.level and not _pos(par.lift))
            and not (par.incline and par.model != MODEL_IK) and par.incline in (0, 1)
            and par.auto_gait in (0, 1) and 1 <= par.terrain_hold <= 1000
            and 1 <= par.terrain_settle <= 1000
            and all(1 <= getattr(par, g) <= PMAX
                    for g in ("gait_firm", "gait_gravel", "gait_grass", "gait_slope"))
            and par.latch_reset in (0, 1) and par.feedback in (0, 1)
            and par.heading_hold in (0, 1) and par.level in (0, 1) and par.pose in (0, 1)
            and par.nav in (0, 1) and not (par.nav and (not par.pose or par.model != MODEL_IK))
            and par.avoid in (0, 1) and not (par.avoid and not par.nav)
            and par.avoid_memory in (0, 1) and not (par.avoid_memory and not par.avoid)
            and par.avoid_plan in (0, 1) and not (par.avoid_plan and not par.avoid_memory)
            and par.avoid_stop < par.avoid_near <= par.avoid_clear
            and 0 <= par.stall_tries <= 1000
            and all(0.0 < v <= 2.0 for v in (par.pose_stride_x, par.pose_stride_y))
            and par.model in (MODEL_IK, MODEL_FORWARD)
            and par.swing_profile in (SWING_TENT, SWING_SEMICIRCLE))


def _total_mass(par):
    return par.body_mass + NLEGS * (par.coxa_mass + par.femur_mass + par.tibia_mass
                                    + par.foot_mass)


def hx_init(par, period):
    """A fresh State, or None where the C core returns HX_EINVAL."""
    if not hx_params_check(par) or not 1 <= period <= PMAX:
        return None
    st = State(par)
    st.geom = hx_ik_geom_init(par)
    st.inv_leg_load = float(NLEGS) / (_total_mass(par) * par.gravity)
    q, _ = hx_ik_solve(par, st.geom, (par.neutral_x, par.neutral_y, par.neutral_z))
    st.ctr0 = q[1]
    st.fti0 = q[2]
    st.p = period
    hx_cpg_restart(st)
    hx_post_set_period(st)
    hx_post_reset(st)
    hx_cmd_init(st)
    hx_body_init(st)
    hx_pose_init(st)
    hx_nav_init(st)
    hx_terrain_init(st)
    return st


def hx_set_period(st, period):
    """False (state untouched) for an invalid period; restarts the CPG if it changes."""
    if not 1 <= period <= PMAX:
        return False
    if period != st.p:  # restart the CPG; latch, integrator and delay line go on
        st.p = period
        hx_cpg_restart(st)
        hx_post_set_period(st)
        hx_cmd_set_period(st)
        hx_body_set_period(st)
        hx_terrain_set_period(st)
    return True


def _clamp(v, lo, hi):
    return lo if v < lo else hi if v > hi else v


def _forward_model(st, s, z):
    par = st.par
    return (_clamp(par.fwd_k1 * s, par.tc_min, par.tc_max),
            _clamp(st.ctr0 + par.fwd_k2 * z, par.ctr_min, par.ctr_max),
            _clamp(st.fti0, par.fti_min, par.fti_max))


def hx_step(st, force, roll=0.0, pitch=0.0, yaw=0.0, ir=NO_IR):
    par = st.par
    out = Outputs()
    flags = 0
    clamped = rejected = 0
    joints = [0.0] * NJOINTS
    foot, signal, dzs, lzs, swings, fbs = [], [], [], [], [], []
    if hx_cpg_step(st):
        flags |= FLAG_CPG_RESTART
    hx_post_step(st, st.x1)
    if par.nav:  # the command first: heading hold's target follows it
        flags |= hx_nav_step(st, ir)
        if st.nav_switch:
            hx_set_period(st, st.nav_switch)
            st.nav_switch = 0
    flags |= hx_body_step(st, roll, pitch, yaw)
    hx_cmd_step(st)
    sig = [hx_post_signal(st, leg) for leg in range(NLEGS)]
    sw = [sig[leg] > st.sig_prev[leg] for leg in range(NLEGS)]  # swing while it rises
    if par.level:  # levelling pivots on this step's stance feet
        hx_body_pivot(st, sw)
    for leg in range(NLEGS):
        s = sig[leg]
        f = force[leg]
        swing = sw[leg]
        valid = is_finite(f) and f >= 0.0
        st.sig_prev[leg] = s
        if not valid:
            rejected |= 1 << leg
        ty, tz = hx_traj(par, s, swing)
        lz = hx_body_level(st, leg, swing)  # 0 with levelling off
        fbs.append(hx_force_step(st, leg, swing, valid, f, par.level and lz > 0.0))
        z = tz + (_clamp(st.dz[leg] + lz, par.dz_min, par.dz_max) if par.level else st.dz[leg])
        if par.model == MODEL_IK:
            half_x, half_y = st.half_stride[leg]
            ft = (par.neutral_x + ty * half_x, par.neutral_y + ty * half_y,
                  par.neutral_z + z * par.lift)
            if par.incline:  # the body uphill: the feet back under it (x mirrored left)
                sx = st.in_shift[0]
                ft = (ft[0] - (sx if leg < 3 else -sx), ft[1] - st.in_shift[1], ft[2])
            q, hit = hx_ik_solve(par, st.geom, ft)
            if hit:
                clamped |= 1 << leg
        else:
            q = _forward_model(st, s, z)
            ft = hx_fk(par, q)
        joints[3 * leg:3 * leg + 3] = q
        foot.append(ft)
        signal.append(s)
        dzs.append(st.dz[leg])
        lzs.append(lz)
        swings.append(int(swing))
    if clamped:
        flags |= FLAG_IK_CLAMPED
    if rejected:
        flags |= FLAG_SENSOR_REJECTED
    if st.cmd_sat:
        flags |= FLAG_CMD_SATURATED
    out.joints, out.foot, out.signal, out.dz, out.dz_level = joints, foot, signal, dzs, lzs
    out.swing, out.fb_state = swings, fbs
    out.x1, out.x2, out.mu, out.period = st.x1, st.x2, st.mu, st.p
    out.command = tuple(st.cmd_vel)
    out.yaw_correction = st.yaw_corr
    out.flags, out.ik_clamped, out.sensor_rejected = flags, clamped, rejected
    if par.pose:
        hx_pose_step(st, force, yaw, foot, swings)
    out.pose = tuple(st.pose)
    out.waypoint, out.nav_state = st.route_i, st.nav_state
    if par.auto_gait:  # last: a new gait starts with the next step
        p = hx_terrain_step(st, force, pitch, swings)
        if p:
            hx_set_period(st, p)
    out.terrain = st.tr_class
    out.terrain_features = tuple(st.tr_feat)
    return out
