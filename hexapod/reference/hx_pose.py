"""Pose estimate, dead reckoning from the feet and the IMU's yaw (ours; docs/spec.md
section 14): mirror of csrc/hx_pose.c."""
from ..params import MAX_POSITION, NLEGS
from .hx_math import angle_ok, hx_sincos, is_finite, wrap


def hx_pose_init(st):
    st.pose = [0.0, 0.0, 0.0]
    st.pose_yaw_off = 0.0
    st.pose_imu = st.pose_fix_pending = False
    st.pose_fix = [0.0, 0.0, 0.0]
    st.pose_foot = [[0.0, 0.0] for _ in range(NLEGS)]
    st.pose_down = [False] * NLEGS


def hx_pose_sincos(st):
    """sin and cos of the estimate's yaw (the C keeps the last pair asked: the same bits)."""
    return hx_sincos(st.pose[2])


def _position_ok(v):
    return -MAX_POSITION <= v <= MAX_POSITION


def hx_set_pose_fix(st, x, y, yaw):
    """False (nothing changed) where the C core returns HX_EINVAL."""
    if not _position_ok(x) or not _position_ok(y) or not angle_ok(yaw):
        return False
    st.pose_fix = [x, y, wrap(yaw)]
    st.pose_fix_pending = True
    return True


def _body_foot(par, leg, foot):
    x = par.hip_x + foot[0]
    return [x if leg < 3 else -x, par.hip_y * float(1 - leg % 3) + foot[1]]


def _odometry(st, down, b):
    cx = cy = mx = my = num = den = dth = 0.0
    n = 0
    both = [down[leg] and st.pose_down[leg] for leg in range(NLEGS)]
    for leg in range(NLEGS):
        if both[leg]:
            cx += st.pose_foot[leg][0]
            cy += st.pose_foot[leg][1]
            mx += b[leg][0] - st.pose_foot[leg][0]
            my += b[leg][1] - st.pose_foot[leg][1]
            n += 1
    if not n:
        return 0.0, (0.0, 0.0)
    k = 1.0 / float(n)
    cx *= k
    cy *= k
    mx *= k
    my *= k
    if n >= 3:
        for leg in range(NLEGS):
            if both[leg]:
                qx, qy = st.pose_foot[leg][0] - cx, st.pose_foot[leg][1] - cy
                dx = b[leg][0] - st.pose_foot[leg][0] - mx
                dy = b[leg][1] - st.pose_foot[leg][1] - my
                num += qy * dx - qx * dy
                den += qx * qx + qy * qy
        if den > 0.0:
            dth = num / den
    return dth, (dth * cy - mx, -dth * cx - my)


def hx_pose_step(st, force, yaw, foot, swing):
    par = st.par
    imu = angle_ok(yaw)
    b = [_body_foot(par, leg, foot[leg]) for leg in range(NLEGS)]
    down = [
        not swing[leg] and is_finite(force[leg]) and force[leg] * st.inv_leg_load > par.f_low
        for leg in range(NLEGS)
    ]
    dth, t = _odometry(st, down, b)
    t = (t[0] * par.pose_stride_x, t[1] * par.pose_stride_y)
    if dth > 1.0 or dth < -1.0:
        dth = 1.0 if dth > 0.0 else -1.0
    s, c = hx_pose_sincos(st)
    st.pose[0] += c * t[0] - s * t[1]
    st.pose[1] += s * t[0] + c * t[1]
    if imu and not st.pose_imu:
        st.pose_yaw_off = wrap(st.pose[2] - wrap(yaw))
        st.pose_imu = True
    st.pose[2] = wrap(wrap(yaw) + st.pose_yaw_off if imu else st.pose[2] + dth)
    if st.pose_fix_pending:
        st.pose[:] = st.pose_fix
        if imu:
            st.pose_yaw_off = wrap(st.pose_fix[2] - wrap(yaw))
        st.pose_fix_pending = False
    st.pose_foot = b
    st.pose_down = down
