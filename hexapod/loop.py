"""The loop that joins a controller to a robot (hexapod.robot.Robot), and the log it
records.

Each control step: read sensors -> controller step -> write joint targets -> advance.
The log holds, per step, what went in and out and (for the simulation) the truth.
"""

import json
from dataclasses import asdict

import numpy as np
from tqdm import tqdm

from .params import NAV_ARRIVED, NAV_GAVE_UP, NLEGS
from .power import NORMAL, SAT, SITTING, WARNING, torque_all

# the log's integer columns (every other is float64; a boolean extra stays bool)
LOG_DTYPES = {
    "period": np.int32,
    "swing": np.int8,
    "fb_state": np.int8,
    "waypoint": np.int8,  # the navigator's: the waypoint walked to
    "nav_state": np.int8,  # NAV_OFF, NAV_GOING, NAV_ARRIVED
    "terrain": np.int8,  # TERRAIN_*
    "flags": np.uint8,
    "power_state": np.int8,  # hexapod.power: NORMAL, WARNING, SITTING, SAT
}
# the simulation's truth, NaN for real robots: body centre, feet, and for drawing the
# legs' joints and the two body halves' poses, all world frame
TRUTH_SHAPES = {"body": (3,), "feet": (NLEGS, 3), "skeleton": (NLEGS, 4, 3), "halves": (2, 3, 4)}


def _read_only_nan(shape):
    a = np.full(shape, np.nan)
    a.setflags(write=False)  # shared by every row of a robot without the truth
    return a


NO_TRUTH = {key: _read_only_nan(shape) for key, shape in TRUTH_SHAPES.items()}


class Stepper:
    """The control loop one step at a time (control_loop runs it; so does the live
    console): read sensors -> controller step -> write joint targets -> advance. For the
    first `blend` steps the targets sent move linearly from `start` (the robot's pose)
    to the controller's, so a controller that has already settled takes over smoothly.
    Every `pose_fix_every` steps (0: never) the controller's pose estimate gets the
    simulation's truth as an outside fix, as motion capture would give it. A `guard`
    (hexapod.power.PowerGuard) watches the supply: the slow gait under its warning level;
    under its critical level its sit-down replaces the controller's targets, and every
    servo's torque goes off once seated. `ground_gait` (an oracle that knows the ground:
    hexapod.walks.ground_gait) gives each step's period from the simulation's truth,
    set on the controller when it changes."""

    def __init__(
        self,
        controller,
        robot,
        blend=0,
        start=None,
        pose_fix_every=0,
        guard=None,
        ground_gait=None,
    ):
        self.controller, self.robot = controller, robot
        self.blend, self.start, self.pose_fix_every = blend, start, pose_fix_every
        self.guard, self.ground_gait = guard, ground_gait
        self.gait = None
        self.k = 0
        self.origin = None

    def step(self) -> dict:
        """One step; returns the log's row for it: {key: value}, the keys of
        control_loop's log in its order."""
        ctl, robot, k = self.controller, self.robot, self.k
        s = robot.read_sensors()
        if k == 0 and "body" in s.extra:
            self.origin = np.asarray(s.extra["body"][:2], float)
        if self.pose_fix_every and k and k % self.pose_fix_every == 0 and "body" in s.extra:
            ctl.set_pose_fix(*(s.extra["body"][:2] - self.origin), float(s.rpy[2]))
        if self.ground_gait is not None:
            p = self.ground_gait(s.extra["body"])  # None: off the terrain's surfaces
            if p is not None and p != self.gait:
                ctl.set_period(p)
                self.gait = p
        out = ctl.step(s.forces, *(float(v) for v in s.rpy), ir=s.ir)
        target = np.asarray(out.joints)
        if k < self.blend:
            a = (k + 1) / self.blend
            target = (1 - a) * self.start + a * target
        seated = False
        if self.guard is not None:
            target, seated = self._guarded(s, target)
        robot.write_targets(target)
        row = {
            "t": k * robot.dt,
            "period": out.period,
            "forces": s.forces,
            "rpy": s.rpy,
            "joints_measured": s.joints,
            "joints_target": target,
            "swing": out.swing,
            "fb_state": out.fb_state,
            "dz": out.dz,
            "dz_level": out.dz_level,
            "signal": out.signal,
            "yaw_correction": out.yaw_correction,
            "pose": out.pose,  # the controller's pose estimate: x, y (m), yaw (rad)
            "waypoint": out.waypoint,
            "nav_state": out.nav_state,
            "foot_target": out.foot,
            "flags": out.flags,
            "cpg": (out.x1, out.x2, out.mu),
            "command": out.command,  # velocity in effect: vx, vy (m/s), yaw rate (rad/s)
        }
        if ctl.params.auto_gait:  # the ground it sensed, and what it sensed it by
            row["terrain"] = out.terrain
            row["terrain_features"] = out.terrain_features
        row.update({key: s.extra.get(key, NO_TRUTH[key]) for key in TRUTH_SHAPES})
        if s.ir is not None:  # a robot with IR sensors: their distances (m, NaN: nothing)
            row["ir"] = s.ir
        row.update(s.extra)  # the truth, and what only some robots give (rays, collisions)
        if self.guard is not None:
            row["power_state"] = self.guard.state
        robot.advance()
        if seated:  # the body rests on its belly: every servo limp
            torque_all(robot, False)
        self.k += 1
        return row

    def _guarded(self, s, target):
        """The power guard's say on this step's targets; (targets, seated just now)."""
        g, before = self.guard, self.guard.state
        if before in (NORMAL, WARNING):
            supply = s.supply if s.supply is not None else float("nan")
            lost = bool(np.any(s.extra.get("servo_lost", False)))
            if g.update(supply, target, lost) == WARNING and before == NORMAL:
                self.controller.set_period(g.limits.slow_period)
        if g.state in (SITTING, SAT):
            return g.targets(), before != SAT and g.state == SAT
        return target, False


def store(log: dict, k: int, steps: int, row: dict) -> None:
    """Row k of a log of `steps` rows, its arrays made at the first row that has them."""
    for key, value in row.items():
        if key not in log:
            shape = (steps, *np.shape(value))
            if isinstance(value, bool | np.bool_):
                log[key] = np.zeros(shape, bool)
            elif key in LOG_DTYPES:
                log[key] = np.zeros(shape, LOG_DTYPES[key])
            else:
                log[key] = np.full(shape, np.nan)
        log[key][k] = value


def control_loop(
    controller,
    robot,
    steps,
    schedule=None,
    progress=False,
    label="walk",
    blend=0,
    start=None,
    commands=None,
    pose_fix_every=0,
    log=None,
    guard=None,
    ground_gait=None,
    linger=None,
):
    """Run `steps` control steps (Stepper); schedule is {step: period} for gait
    switches, commands {step: (vx, vy, yaw_rate)} for velocity commands (m/s, m/s,
    rad/s); linger: stop that many steps after the navigator has arrived or given up
    (None: run them all). Returns the log: a dict of numpy arrays, one row per step,
    filled in `log` if given, so that a caller keeps the steps done when a step raises
    (the rows not reached have t = NaN: steps_done); stopped early, the rows reached."""
    schedule = dict(schedule or {})
    commands = dict(commands or {})
    stepper = Stepper(controller, robot, blend, start, pose_fix_every, guard, ground_gait)
    log = {} if log is None else log
    # progress: None = a bar when stderr is a terminal, True always, False never
    bar = tqdm(
        total=steps,
        desc=label,
        unit="step",
        leave=False,
        disable=None if progress is None else not progress,
    )
    end = steps
    for k in range(steps):
        if k in schedule:
            controller.set_period(schedule[k])
        if k in commands:
            controller.set_command(*commands[k])
        row = stepper.step()
        store(log, k, steps, row)
        bar.update()
        if linger is not None and end == steps and row["nav_state"] in (NAV_ARRIVED, NAV_GAVE_UP):
            end = min(steps, k + 1 + linger)
        if k + 1 == end:
            break
    bar.close()
    if end < steps:
        for key in log:
            log[key] = log[key][:end]
    return log


def steps_done(log: dict) -> dict:
    """The rows of a control_loop log that were reached (all, once it has returned)."""
    if "t" not in log:
        return {}
    done = np.isfinite(log["t"])
    return {k: v[done] for k, v in log.items()}


def save_log(path, log, meta):
    """The full log as .npz, with the run's settings as a JSON string."""
    np.savez_compressed(path, meta=json.dumps(meta, default=jsonable), **log)


def jsonable(o):
    """json.dumps's default for dataclasses and numpy scalars."""
    if hasattr(o, "__dataclass_fields__"):
        return asdict(o)
    if isinstance(o, np.generic):
        return o.item()
    raise TypeError(type(o))
