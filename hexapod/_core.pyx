# cython: language_level=3, boundscheck=False, wraparound=False, initializedcheck=False
"""Cython binding of the C controller core (csrc/). Same API as hexapod.reference."""
from libc.math cimport isnan

from .controller_io import (NO_COMMAND_FORWARD, StepOutput, check_commands, check_forces,
                      check_imu, check_ir, check_obstacles, check_periods, check_route,
                      empty_run)
from .params import Params, check_period

IMPLEMENTATION = "c"

cdef extern from "hx_math.h":
    double hx_exp(double x)
    double hx_tanh(double x)
    double hx_sigmoid(double a)
    double hx_atan2(double y, double x)
    double hx_asin(double x)
    double hx_acos(double x)
    void hx_sincos(double x, double *s, double *c)
    double hx_sqrt(double x)
    double hx_div(double a, double b)

cdef extern from "hx.h":
    enum:
        HX_LEGS
        HX_NJOINTS
        HX_OK

    ctypedef struct hx_params:
        double dt
        double w11, w12, w21, w22
        double theta1, theta2
        double cpg_rate
        double mu_init
        double hyst_gain, hyst_offset
        double hyst_self, hyst_steep
        int latch_reset
        int tau, tau_l
        double stride, lift
        int swing_profile
        int model
        double l1, l2, l3
        double neutral_x, neutral_y, neutral_z
        double tc_min, tc_max, ctr_min, ctr_max, fti_min, fti_max
        double fwd_k1, fwd_k2
        int feedback
        double f_low, f_high
        double r_fast, r_slow
        double d_pre
        double dz_min, dz_max
        double gravity
        double body_length, body_width, body_height, body_mass
        double hip_x, hip_y
        double coxa_mass, femur_mass, tibia_mass, foot_mass
        double servo_torque, servo_speed, servo_range
        int servo_steps
        double foot_k, foot_c, foot_travel
        int heading_hold
        double heading_gain, heading_max
        int level
        double level_kp, level_ki
        double level_deadband, level_i_max
        double level_tau
        double level_max
        double level_rate
        int incline
        double incline_tau, incline_max
        int auto_gait
        double terrain_tilt, terrain_rough, terrain_bumpy, terrain_soft
        double terrain_calm4, terrain_calm5, terrain_calm6, terrain_calm8, terrain_calm9
        int terrain_hold, terrain_settle
        double terrain_turn
        int gait_firm, gait_gravel, gait_grass, gait_slope
        int pose
        double pose_stride_x, pose_stride_y
        int nav
        double nav_lookahead, nav_arrive, nav_slow
        double nav_speed
        double nav_turn, nav_turn_max
        double nav_heading_full
        int nav_crab
        double stall_window
        double stall_progress
        double stall_turn_s
        double stall_back
        int stall_tries
        int avoid
        double avoid_near
        double avoid_clear
        double avoid_stop
        double avoid_turn
        int avoid_memory
        double avoid_radius
        double avoid_look
        int avoid_plan

    ctypedef struct hx_inputs:
        double force[6]
        double roll, pitch, yaw
        double ir[6]

    ctypedef struct hx_outputs:
        double joints[19]
        double foot[6][3]
        double signal[6]
        double dz[6]
        double dz_level[6]
        int swing[6]
        int fb_state[6]
        double x1, x2, mu
        double command[3]
        double yaw_correction
        double pose[3]
        int waypoint
        int nav_state
        int terrain
        double terrain_features[3]
        int period
        unsigned flags, ik_clamped, sensor_rejected

    ctypedef struct hx_state:
        int p

    void hx_params_default(hx_params *par)
    int hx_init(hx_state *st, const hx_params *par, int period) nogil
    int hx_set_period(hx_state *st, int period) nogil
    int hx_set_command(hx_state *st, double vx, double vy, double wz) nogil
    int hx_set_pose_fix(hx_state *st, double x, double y, double yaw) nogil
    int hx_set_route(hx_state *st, const double *xy, int n) nogil
    int hx_set_obstacles(hx_state *st, const double *xy, int n) nogil
    void hx_step(hx_state *st, const hx_inputs *inp, hx_outputs *out) nogil
    unsigned hx_ik(const hx_params *par, const double foot[3], double q[3])
    void hx_fk(const hx_params *par, const double q[3], double foot[3])


cdef void flat_into(double *buf, list xy):
    """A checked flat list of coordinates into the C buffer (sized for it by the caller)."""
    cdef Py_ssize_t i
    for i in range(len(xy)):
        buf[i] = xy[i]


cdef hx_params to_c(params) except *:
    cdef hx_params par = params.validate().as_dict()
    return par


cdef class Controller:
    """The locomotion controller: step(forces) -> StepOutput, or run() for a batch."""
    cdef hx_state st
    cdef hx_params par
    cdef int initial_period
    cdef readonly object params

    def __init__(self, params=None, period=4):
        """params: a Params (default Params()); period: the CPG period 1..12 (4 tripod,
        5 tetrapod, 6 transition, 8/9 wave). ValueError if the core refuses params."""
        self.params = params if params is not None else Params()
        self.par = to_c(self.params)
        self.initial_period = check_period(period)
        self.reset()

    @property
    def period(self):
        """The current CPG period."""
        return self.st.p

    def reset(self):
        """Back to the state after construction (CPG, latch, delay line, feedback)."""
        if hx_init(&self.st, &self.par, self.initial_period) != HX_OK:
            raise ValueError("parameters rejected by the core")

    def set_period(self, p):
        """Change the gait: restarts the CPG, keeps latch, integrator and delay line
        (docs/spec.md section 2); the current period again changes nothing."""
        hx_set_period(&self.st, check_period(p))

    def set_command(self, vx, vy, yaw_rate):
        """Walk at (vx, vy) m/s in the body frame (x right, y forward) turning at yaw_rate
        rad/s (docs/spec.md section 10). Reached through a rate limit; scaled down to what
        the legs reach (FLAG_CMD_SATURATED). ValueError (command kept) if not finite or
        with the forward model. Until the first command: the paper's fixed stride."""
        c = (float(vx), float(vy), float(yaw_rate))
        if hx_set_command(&self.st, c[0], c[1], c[2]) != HX_OK:
            raise ValueError(NO_COMMAND_FORWARD if self.par.model != 0
                             else f"command must be finite, got {c}")

    def set_pose_fix(self, x, y, yaw):
        """Replace the pose estimate with (x, y, yaw) (m, m, rad, world frame) from
        outside (GPS, motion capture) at the next step (docs/spec.md section 14).
        ValueError (nothing changed) for |x|, |y| > 1e6 m, |yaw| > 2 pi or NaN."""
        f = (float(x), float(y), float(yaw))
        if hx_set_pose_fix(&self.st, f[0], f[1], f[2]) != HX_OK:
            raise ValueError(f"pose fix must be |x|, |y| <= 1e6 m and |yaw| <= 2 pi, got {f}")

    def set_route(self, waypoints):
        """Walk to each (x, y) of waypoints in turn (m, world frame: the start at the
        origin facing +y), from where the pose estimate stands now; at the last one,
        stand (docs/spec.md section 14). Needs Params(nav=True, pose=True). ValueError
        (nothing changed) for 0 or more than 16 waypoints, or a coordinate NaN or beyond
        1e6 m."""
        xy = check_route(waypoints, self.params)
        cdef double buf[32]
        flat_into(buf, xy)
        if hx_set_route(&self.st, buf, len(xy) // 2) != HX_OK:
            raise ValueError("route refused by the core")

    def set_obstacles(self, points):
        """Points (x, y) on obstacles known in advance (m, world frame: walls, furniture),
        kept by the avoidance beside what its IR sensors see, for good; [] forgets them
        (docs/spec.md section 14). Needs Params(avoid_memory=True). ValueError (nothing
        changed) for more than 32 points, or a coordinate NaN or beyond 1e6 m."""
        xy = check_obstacles(points, self.params)
        cdef double buf[64]
        flat_into(buf, xy)
        if hx_set_obstacles(&self.st, buf, len(xy) // 2) != HX_OK:
            raise ValueError("map refused by the core")

    def step(self, forces, roll=0.0, pitch=0.0, yaw=0.0, ir=None):
        """One 20 ms step: six foot forces (N; NaN, infinite or negative = no reading),
        the IMU's roll, pitch and yaw (rad; used only by the body-level feedback, ours:
        docs/spec.md section 11) and six IR distances (m; NaN, infinite or <= 0 = nothing
        in range; None: nothing; used only by avoidance, ours: section 14) in, a
        StepOutput out (19 joint targets in rad, foot targets, leg signals, flags:
        controller_io.py)."""
        cdef hx_inputs inp
        cdef hx_outputs out
        cdef int i
        f = [float(v) for v in forces]
        if len(f) != HX_LEGS:
            raise ValueError(f"forces must have {HX_LEGS} values, got {len(f)}")
        for i in range(HX_LEGS):
            inp.force[i] = f[i]
        inp.roll = roll
        inp.pitch = pitch
        inp.yaw = yaw
        d = check_ir(None if ir is None else [ir], 1)
        for i in range(HX_LEGS):
            inp.ir[i] = d[0, i]
        hx_step(&self.st, &inp, &out)
        return StepOutput(
            tuple([out.joints[i] for i in range(HX_NJOINTS)]),
            tuple([(out.foot[i][0], out.foot[i][1], out.foot[i][2]) for i in range(HX_LEGS)]),
            tuple([out.signal[i] for i in range(HX_LEGS)]),
            tuple([out.dz[i] for i in range(HX_LEGS)]),
            tuple([out.swing[i] for i in range(HX_LEGS)]),
            tuple([out.fb_state[i] for i in range(HX_LEGS)]),
            out.x1, out.x2, out.mu, (out.command[0], out.command[1], out.command[2]),
            out.period, out.flags, out.ik_clamped, out.sensor_rejected,
            tuple([out.dz_level[i] for i in range(HX_LEGS)]), out.yaw_correction,
            (out.pose[0], out.pose[1], out.pose[2]), out.waypoint, out.nav_state,
            out.terrain,
            (out.terrain_features[0], out.terrain_features[1], out.terrain_features[2]))

    def run(self, forces, periods=None, commands=None, imu=None, ir=None):
        """Step through forces[n, 6] (N), with periods[n] (a gait schedule; None: the
        period the controller has, and any it sets itself),
        commands[n, 3] (set_command's arguments per step; a row of NaN = no new command),
        imu[n, 3] (roll, pitch, yaw, rad; zeros if None) and ir[n, 6] (m; nothing if
        None) if given; a dict of numpy arrays, one row per step, the fields of
        controller_io.RUN_FIELDS."""
        fa = check_forces(forces)
        cdef Py_ssize_t n = fa.shape[0]
        pa = check_periods(periods, n, self.st.p)
        cdef bint has_per = periods is not None  # else the controller's own (auto gait)
        ca = check_commands(commands, n, self.par.model)
        ia = check_imu(imu, n)
        ra = check_ir(ir, n)
        if n == 0:
            return empty_run(0)
        res = empty_run(n)
        cdef const double[:, ::1] F = fa
        cdef const int[::1] P = pa
        cdef bint has_cmd = ca is not None
        cdef const double[:, ::1] CM = ca if has_cmd else fa
        cdef const double[:, ::1] IM = ia
        cdef const double[:, ::1] IR = ra
        cdef double[:, ::1] LZ = res["dz_level"]
        cdef double[::1] YC = res["yaw_correction"]
        cdef double[:, ::1] CO = res["command"]
        cdef double[:, ::1] PO = res["pose"]
        cdef signed char[::1] WP = res["waypoint"], NS = res["nav_state"]
        cdef signed char[::1] TR = res["terrain"]
        cdef double[:, ::1] TF = res["terrain_features"]
        cdef double[:, ::1] J = res["joints"]
        cdef double[:, :, ::1] FT = res["foot"]
        cdef double[:, ::1] SG = res["signal"]
        cdef double[:, ::1] DZ = res["dz"]
        cdef signed char[:, ::1] SW = res["swing"]
        cdef signed char[:, ::1] FB = res["fb_state"]
        cdef double[::1] X1 = res["x1"], X2 = res["x2"], MU = res["mu"]
        cdef int[::1] PER = res["period"]
        cdef unsigned char[::1] FL = res["flags"], CL = res["ik_clamped"]
        cdef unsigned char[::1] RJ = res["sensor_rejected"]
        cdef hx_inputs inp
        cdef hx_outputs out
        cdef Py_ssize_t t
        cdef int i, j
        with nogil:
            for t in range(n):
                if has_per:
                    hx_set_period(&self.st, P[t])
                if has_cmd and not isnan(CM[t, 0]):
                    hx_set_command(&self.st, CM[t, 0], CM[t, 1], CM[t, 2])
                for i in range(HX_LEGS):
                    inp.force[i] = F[t, i]
                inp.roll = IM[t, 0]
                inp.pitch = IM[t, 1]
                inp.yaw = IM[t, 2]
                for i in range(HX_LEGS):
                    inp.ir[i] = IR[t, i]
                hx_step(&self.st, &inp, &out)
                for i in range(HX_NJOINTS):
                    J[t, i] = out.joints[i]
                for i in range(HX_LEGS):
                    for j in range(3):
                        FT[t, i, j] = out.foot[i][j]
                    SG[t, i] = out.signal[i]
                    DZ[t, i] = out.dz[i]
                    LZ[t, i] = out.dz_level[i]
                    SW[t, i] = <signed char>out.swing[i]
                    FB[t, i] = <signed char>out.fb_state[i]
                X1[t] = out.x1
                X2[t] = out.x2
                MU[t] = out.mu
                YC[t] = out.yaw_correction
                for j in range(3):
                    CO[t, j] = out.command[j]
                    PO[t, j] = out.pose[j]
                PER[t] = out.period
                WP[t] = <signed char>out.waypoint
                NS[t] = <signed char>out.nav_state
                TR[t] = <signed char>out.terrain
                for j in range(3):
                    TF[t, j] = out.terrain_features[j]
                FL[t] = <unsigned char>out.flags
                CL[t] = <unsigned char>out.ik_clamped
                RJ[t] = <unsigned char>out.sensor_rejected
        return res


def ik(params, foot):
    """(joint angles, clamped) for a foot point in the leg frame."""
    cdef hx_params par = to_c(params)
    cdef double a[3]
    cdef double q[3]
    a[0], a[1], a[2] = [float(v) for v in foot]
    hit = hx_ik(&par, a, q)
    return (q[0], q[1], q[2]), bool(hit)


def fk(params, q):
    cdef hx_params par = to_c(params)
    cdef double a[3]
    cdef double f[3]
    a[0], a[1], a[2] = [float(v) for v in q]
    hx_fk(&par, a, f)
    return (f[0], f[1], f[2])


def params_default():
    """The C core's defaults, as a dict of hx_params fields."""
    cdef hx_params par
    hx_params_default(&par)
    return par


def exp(double x):
    return hx_exp(x)


def tanh(double x):
    return hx_tanh(x)


def sigmoid(double a):
    return hx_sigmoid(a)


def sqrt(double x):
    return hx_sqrt(x)


def div(double a, double b):
    return hx_div(a, b)


def atan2(double y, double x):
    return hx_atan2(y, x)


def asin(double x):
    return hx_asin(x)


def acos(double x):
    return hx_acos(x)


def sincos(double x):
    cdef double s, c
    hx_sincos(x, &s, &c)
    return s, c


include "_dxl.pxi"
