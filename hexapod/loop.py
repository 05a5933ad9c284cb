"""The loop that joins a controller to a robot (hexapod.robot.Robot), and the log it
records.

Each control step: read sensors -> controller step -> write joint targets -> advance.
The log holds, per step, what went in and out and (for the simulation) the truth.
"""

import json
from dataclasses import asdict

import numpy as np
from tqdm import tqdm

from .params import NJOINTS, NLEGS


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
):
    """Run `steps` control steps; schedule is {step: period} for gait switches, commands
    {step: (vx, vy, yaw_rate)} for velocity commands (m/s, m/s, rad/s). For the first
    `blend` steps the targets sent move linearly from `start` (the robot's pose) to the
    controller's, so a controller that has already settled takes over smoothly. Every
    `pose_fix_every` steps (0: never) the controller's pose estimate gets the
    simulation's truth as an outside fix, as motion capture would give it.
    Returns the log: a dict of numpy arrays, one row per step."""
    schedule = dict(schedule or {})
    commands = dict(commands or {})
    log = {
        "t": np.zeros(steps),
        "period": np.zeros(steps, np.int32),
        "forces": np.zeros((steps, NLEGS)),
        "rpy": np.zeros((steps, 3)),
        "joints_measured": np.zeros((steps, NJOINTS)),
        "joints_target": np.zeros((steps, NJOINTS)),
        "swing": np.zeros((steps, NLEGS), np.int8),
        "fb_state": np.zeros((steps, NLEGS), np.int8),
        "dz": np.zeros((steps, NLEGS)),
        "dz_level": np.zeros((steps, NLEGS)),
        "signal": np.zeros((steps, NLEGS)),
        "yaw_correction": np.zeros(steps),
        "pose": np.zeros((steps, 3)),  # the controller's pose estimate: x, y (m), yaw (rad)
        "waypoint": np.zeros(steps, np.int8),  # the navigator's: the waypoint walked to
        "nav_state": np.zeros(steps, np.int8),  # NAV_OFF, NAV_GOING, NAV_ARRIVED
        "foot_target": np.zeros((steps, NLEGS, 3)),
        "flags": np.zeros(steps, np.uint8),
        "cpg": np.zeros((steps, 3)),  # x1, x2, mu
        "command": np.zeros((steps, 3)),  # velocity in effect: vx, vy (m/s), yaw rate (rad/s)
        # the simulation's truth (NaN for real robots): body centre, feet, and for
        # drawing the legs' joints and the two body halves' poses, all world frame
        "body": np.full((steps, 3), np.nan),
        "feet": np.full((steps, NLEGS, 3), np.nan),
        "skeleton": np.full((steps, NLEGS, 4, 3), np.nan),
        "halves": np.full((steps, 2, 3, 4), np.nan),
    }
    # progress: None = a bar when stderr is a terminal, True always, False never
    bar = tqdm(
        total=steps,
        desc=label,
        unit="step",
        leave=False,
        disable=None if progress is None else not progress,
    )
    for k in range(steps):
        if k in schedule:
            controller.set_period(schedule[k])
        if k in commands:
            controller.set_command(*commands[k])
        s = robot.read_sensors()
        if k == 0 and "body" in s.extra:
            origin = np.asarray(s.extra["body"][:2], float)
        if pose_fix_every and k and k % pose_fix_every == 0 and "body" in s.extra:
            controller.set_pose_fix(*(s.extra["body"][:2] - origin), float(s.rpy[2]))
        out = controller.step(s.forces, *(float(v) for v in s.rpy), ir=s.ir)
        target = np.asarray(out.joints)
        if k < blend:
            a = (k + 1) / blend
            target = (1 - a) * start + a * target
        robot.write_targets(target)
        log["t"][k] = k * robot.dt
        log["period"][k] = out.period
        log["forces"][k] = s.forces
        log["rpy"][k] = s.rpy
        log["joints_measured"][k] = s.joints
        log["joints_target"][k] = target
        log["swing"][k] = out.swing
        log["fb_state"][k] = out.fb_state
        log["dz"][k] = out.dz
        log["dz_level"][k] = out.dz_level
        log["yaw_correction"][k] = out.yaw_correction
        log["pose"][k] = out.pose
        log["waypoint"][k] = out.waypoint
        log["nav_state"][k] = out.nav_state
        log["signal"][k] = out.signal
        log["foot_target"][k] = out.foot
        log["flags"][k] = out.flags
        log["cpg"][k] = out.x1, out.x2, out.mu
        log["command"][k] = out.command
        if s.ir is not None:  # a robot with IR sensors: their distances (m, NaN: nothing)
            log.setdefault("ir", np.full((steps, NLEGS), np.nan))[k] = s.ir
        for key, value in s.extra.items():
            if key not in log:  # what only some robots give: the IR rays, collisions
                shape = (steps, *np.shape(value))
                log[key] = (
                    np.zeros(shape, bool) if isinstance(value, bool) else np.full(shape, np.nan)
                )
            log[key][k] = value
        robot.advance()
        bar.update()
    bar.close()
    return log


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
