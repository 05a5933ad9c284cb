"""Pure-Python reference of the controller core, bit-identical to csrc/.

Modules mirror csrc/ file for file (hx_math, hx_cpg, hx_post, hx_traj, hx_ik,
hx_force, hx_ctrl). This package adds the same high-level API as the C binding.
"""
import math

from ..controller_io import (
    NO_COMMAND_FORWARD,
    StepOutput,
    check_commands,
    check_forces,
    check_imu,
    check_ir,
    check_obstacles,
    check_periods,
    check_route,
    empty_run,
)
from ..params import Params, check_period
from . import hx_ik as _ik
from . import hx_math as _m
from .hx_cmd import hx_set_command
from .hx_ctrl import NLEGS, hx_init, hx_params_default, hx_set_period, hx_step
from .hx_nav import hx_set_obstacles, hx_set_route
from .hx_pose import hx_set_pose_fix

IMPLEMENTATION = "reference"


def _init(params, period):
    st = hx_init(params.validate(), check_period(period))
    if st is None:  # Params.validate is stricter than the core's check
        raise ValueError("parameters rejected by the core")
    return st


class Controller:
    """The locomotion controller: step(forces) -> StepOutput, or run() for a batch."""

    def __init__(self, params=None, period=4):
        """params: a Params (default Params()); period: the CPG period 1..12 (4 tripod,
        5 tetrapod, 6 transition, 8/9 wave). ValueError if the core refuses params."""
        self.params = params if params is not None else Params()
        self._initial_period = check_period(period)
        self._st = _init(self.params, self._initial_period)

    @property
    def period(self):
        """The current CPG period."""
        return self._st.p

    def reset(self):
        """Back to the state after construction (CPG, latch, delay line, feedback)."""
        self._st = _init(self.params, self._initial_period)

    def set_period(self, p):
        """Change the gait: restarts the CPG, keeps latch, integrator and delay line
        (docs/spec.md section 2); the current period again changes nothing."""
        hx_set_period(self._st, check_period(p))

    def set_command(self, vx, vy, yaw_rate):
        """Walk at (vx, vy) m/s in the body frame (x right, y forward) turning at yaw_rate
        rad/s (docs/spec.md section 10). Reached through a rate limit; scaled down to what
        the legs reach (FLAG_CMD_SATURATED). ValueError (command kept) if not finite or
        with the forward model. Until the first command: the paper's fixed stride."""
        c = [float(vx), float(vy), float(yaw_rate)]
        if not hx_set_command(self._st, *c):
            raise ValueError(NO_COMMAND_FORWARD if self.params.model != 0
                             else f"command must be finite, got {tuple(c)}")

    def set_pose_fix(self, x, y, yaw):
        """Replace the pose estimate with (x, y, yaw) (m, m, rad, world frame) from
        outside (GPS, motion capture) at the next step (docs/spec.md section 14).
        ValueError (nothing changed) for |x|, |y| > 1e6 m, |yaw| > 2 pi or NaN."""
        f = (float(x), float(y), float(yaw))
        if not hx_set_pose_fix(self._st, *f):
            raise ValueError(f"pose fix must be |x|, |y| <= 1e6 m and |yaw| <= 2 pi, got {f}")

    def set_route(self, waypoints):
        """Walk to each (x, y) of waypoints in turn (m, world frame: the start at the
        origin facing +y), from where the pose estimate stands now; at the last one,
        stand (docs/spec.md section 14). Needs Params(nav=True, pose=True). ValueError
        (nothing changed) for 0 or more than 16 waypoints, or a coordinate NaN or beyond
        1e6 m."""
        if not hx_set_route(self._st, check_route(waypoints, self.params)):
            raise ValueError("route refused by the core")

    def set_obstacles(self, points):
        """Points (x, y) on obstacles known in advance (m, world frame: walls, furniture),
        kept by the avoidance beside what its IR sensors see, for good; [] forgets them
        (docs/spec.md section 14). Needs Params(avoid_memory=True). ValueError (nothing
        changed) for more than 32 points, or a coordinate NaN or beyond 1e6 m."""
        if not hx_set_obstacles(self._st, check_obstacles(points, self.params)):
            raise ValueError("map refused by the core")

    def step(self, forces, roll=0.0, pitch=0.0, yaw=0.0, ir=None):
        """One 20 ms step: six foot forces (N; NaN, infinite or negative = no reading),
        the IMU's roll, pitch and yaw (rad; used only by the body-level feedback, ours:
        docs/spec.md section 11) and six IR distances (m; NaN, infinite or <= 0 = nothing
        in range; None: nothing; used only by avoidance, ours: section 14) in, a
        StepOutput out (19 joint targets in rad, foot targets, leg signals, flags:
        controller_io.py)."""
        f = [float(v) for v in forces]
        if len(f) != NLEGS:
            raise ValueError(f"forces must have {NLEGS} values, got {len(f)}")
        d = check_ir(None if ir is None else [ir], 1)[0].tolist()
        o = hx_step(self._st, f, float(roll), float(pitch), float(yaw), d)
        return StepOutput(tuple(o.joints), tuple(map(tuple, o.foot)), tuple(o.signal),
                          tuple(o.dz), tuple(o.swing), tuple(o.fb_state), o.x1, o.x2, o.mu,
                          o.command, o.period, o.flags, o.ik_clamped, o.sensor_rejected,
                          tuple(o.dz_level), o.yaw_correction, tuple(o.pose), o.waypoint,
                          o.nav_state, o.terrain, tuple(o.terrain_features))

    def run(self, forces, periods=None, commands=None, imu=None, ir=None):
        """Step through forces[n, 6] (N), with periods[n] (a gait schedule; None: the
        period the controller has, and any it sets itself), commands[n, 3]
        (set_command's arguments per step; a row of NaN = no new command), imu[n, 3]
        (roll, pitch, yaw, rad; zeros if None) and ir[n, 6] (m; nothing if None) if
        given; a dict of numpy arrays, one row per step, the fields of
        controller_io.RUN_FIELDS."""
        forces = check_forces(forces)
        n = len(forces)
        scheduled = periods is not None  # else the controller's own (auto gait)
        periods = check_periods(periods, n, self.period)
        commands = check_commands(commands, n, self.params.model)
        imu = check_imu(imu, n)
        ir = check_ir(ir, n)
        out = empty_run(n)
        for t in range(n):
            if scheduled:
                hx_set_period(self._st, int(periods[t]))
            if commands is not None and not math.isnan(commands[t, 0]):
                hx_set_command(self._st, *commands[t].tolist())
            roll, pitch, yaw = imu[t].tolist()
            o = hx_step(self._st, forces[t].tolist(), roll, pitch, yaw, ir[t].tolist())
            out["joints"][t] = o.joints
            out["foot"][t] = o.foot
            for k in ("signal", "dz", "dz_level", "swing", "fb_state"):
                out[k][t] = getattr(o, k)
            for k in ("x1", "x2", "mu", "command", "yaw_correction", "pose", "waypoint",
                      "nav_state", "terrain", "terrain_features", "period", "flags",
                      "ik_clamped", "sensor_rejected"):
                out[k][t] = getattr(o, k)
        return out


def ik(params, foot):
    """(joint angles, clamped) for a foot point in the leg frame."""
    q, hit = _ik.hx_ik(params, tuple(float(v) for v in foot))
    return q, bool(hit)


def fk(params, q):
    return _ik.hx_fk(params, tuple(float(v) for v in q))


def params_default():
    return hx_params_default().as_dict()


exp, tanh, sigmoid, atan2, asin, acos, sincos = (
    _m.hx_exp, _m.hx_tanh, _m.hx_sigmoid, _m.hx_atan2, _m.hx_asin, _m.hx_acos, _m.hx_sincos)

__all__ = ["Controller", "ik", "fk", "params_default", "exp", "tanh", "sigmoid", "atan2",
           "asin", "acos", "sincos", "IMPLEMENTATION"]
