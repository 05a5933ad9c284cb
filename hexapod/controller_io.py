"""What one controller step produces, and the arrays a batch run fills.

Both controller implementations (C binding and reference) return these, so a
test can compare them field by field.
"""

from dataclasses import dataclass

import numpy as np

from .params import MAP_MAX, MAX_POSITION, MODEL_IK, NJOINTS, NLEGS, ROUTE_MAX, check_period

NO_COMMAND_FORWARD = (
    "the forward model takes no velocity command: it has no Cartesian "
    "trajectory (use model=Model.IK)"
)

# field -> (per-step shape, dtype) of a batch run's arrays
RUN_FIELDS = {
    "joints": ((NJOINTS,), np.float64),
    "foot": ((NLEGS, 3), np.float64),
    "signal": ((NLEGS,), np.float64),
    "dz": ((NLEGS,), np.float64),
    "dz_level": ((NLEGS,), np.float64),
    "swing": ((NLEGS,), np.int8),
    "fb_state": ((NLEGS,), np.int8),
    "x1": ((), np.float64),
    "x2": ((), np.float64),
    "mu": ((), np.float64),
    "command": ((3,), np.float64),
    "yaw_correction": ((), np.float64),
    "pose": ((3,), np.float64),
    "waypoint": ((), np.int8),
    "nav_state": ((), np.int8),
    "terrain": ((), np.int8),
    "terrain_features": ((3,), np.float64),
    "period": ((), np.int32),
    "flags": ((), np.uint8),
    "ik_clamped": ((), np.uint8),
    "sensor_rejected": ((), np.uint8),
}


@dataclass(frozen=True)
class StepOutput:
    """One controller step's outputs (both builds)."""

    joints: tuple  # 19 joint targets, rad (backbone last, held at 0)
    foot: tuple  # 6 foot targets (x, y, z) in the leg frames, m
    signal: tuple  # 6 leg signals after the delay line
    dz: tuple  # 6 force-feedback offsets, units of lift
    swing: tuple  # 6 flags, 1 = swing
    fb_state: tuple  # 6 feedback states, 0 none, 1-4 = S1-S4
    x1: float
    x2: float
    mu: float
    command: tuple  # velocity in effect (vx, vy, yaw rate): m/s, m/s, rad/s
    period: int
    flags: int  # FLAG_* bits
    ik_clamped: int  # bit i: leg i clamped
    sensor_rejected: int  # bit i: leg i's reading rejected
    dz_level: tuple  # 6 levelling offsets, units of lift (0 with levelling off)
    yaw_correction: float  # heading hold's share of command[2], rad/s (0 with it off)
    pose: tuple = (0.0, 0.0, 0.0)  # estimated x, y (m, world), yaw (rad); 0s with it off
    waypoint: int = 0  # the route's waypoint being walked to (its length: all reached)
    nav_state: int = 0  # NAV_OFF, NAV_GOING, NAV_ARRIVED
    terrain: int = 0  # TERRAIN_*: the ground sensed (auto gait; 0: none yet, or it is off)
    terrain_features: tuple = (0.0, 0.0, 0.0)  # the last cycle's tilt, rocking, irregularity


def empty_run(n):
    """Zeroed arrays for an n-step batch run, one per RUN_FIELDS entry."""
    return {k: np.zeros((n,) + shape, dtype) for k, (shape, dtype) in RUN_FIELDS.items()}


def check_forces(forces):
    """forces as a float64 array of shape (n, 6), or ValueError."""
    a = np.asarray(forces, dtype=np.float64)
    if a.ndim != 2 or a.shape[1] != NLEGS:
        raise ValueError(f"forces must have shape (n, {NLEGS}), got {a.shape}")
    return np.ascontiguousarray(a)


def check_commands(commands, n, model):
    """A per-step float64 (n, 3) command array, or None: each row (vx, vy, yaw_rate) in
    m/s, m/s, rad/s, or all NaN for "no new command this step"; ValueError otherwise."""
    if commands is None:
        return None
    a = np.ascontiguousarray(commands, dtype=np.float64)
    if a.shape != (n, 3):
        raise ValueError(f"commands must have shape ({n}, 3), got {a.shape}")
    keep = np.isnan(a).all(axis=1)
    bad = ~keep & ~np.isfinite(a).all(axis=1)
    if bad.any():
        raise ValueError(
            f"commands row {int(np.argmax(bad))} is not finite (a row of NaN means no new command)"
        )
    if model != MODEL_IK and not keep.all():
        raise ValueError(NO_COMMAND_FORWARD)
    return a


def _check_points(points, lo, hi, noun, what):
    """(x, y) points as the flat [x0, y0, x1, y1, ...] both builds give the core: lo to
    hi of them, each coordinate finite and within MAX_POSITION; or a ValueError naming
    the noun ("a route") and what its points are ("waypoints")."""
    try:
        xy = np.asarray(points, dtype=np.float64)
    except (TypeError, ValueError):
        raise ValueError(f"{noun} is a sequence of (x, y) {what} in metres") from None
    if xy.size == 0:
        xy = xy.reshape(0, 2)  # none: the count below says whether that may be
    if xy.ndim != 2 or xy.shape[1] != 2 or not lo <= len(xy) <= hi:
        raise ValueError(f"{noun} is {lo} to {hi} (x, y) {what}, got shape {xy.shape}")
    if not (np.abs(xy) <= MAX_POSITION).all():  # NaN fails too
        raise ValueError(f"{noun}'s {what} must be finite and within {MAX_POSITION:g} m")
    return xy.ravel().tolist()


def check_route(waypoints, params):
    """A route as the flat [x0, y0, x1, y1, ...] both builds give the core, or a
    ValueError saying what is wrong with it."""
    if not params.nav:
        raise ValueError("a route needs the navigator: Params(nav=True, pose=True)")
    return _check_points(waypoints, 1, ROUTE_MAX, "a route", "waypoints")


def check_obstacles(points, params):
    """A map's points as the flat [x0, y0, x1, y1, ...] both builds give the core, or a
    ValueError saying what is wrong with them."""
    if not params.avoid_memory:
        raise ValueError("a map is kept by the avoidance's memory: Params(avoid_memory=True)")
    return _check_points(points, 0, MAP_MAX, "a map", "points")


def check_imu(imu, n):
    """A per-step float64 (n, 3) array of IMU roll, pitch, yaw (rad; zeros if None), or
    ValueError. Any value may be a non-reading (NaN, inf): the core rejects and flags it."""
    if imu is None:
        return np.zeros((n, 3))
    a = np.ascontiguousarray(imu, dtype=np.float64)
    if a.shape != (n, 3):
        raise ValueError(f"imu must have shape ({n}, 3), got {a.shape}")
    return a


def check_ir(ir, n):
    """A per-step float64 (n, 6) array of IR distances (m; zeros, nothing in range, if
    None), or ValueError. Any value may be a non-reading (NaN, inf, <= 0): nothing."""
    if ir is None:
        return np.zeros((n, NLEGS))
    a = np.ascontiguousarray(ir, dtype=np.float64)
    if a.shape != (n, NLEGS):
        raise ValueError(f"ir must have shape ({n}, {NLEGS}), got {a.shape}")
    return a


def check_periods(periods, n, current):
    """A per-step int32 period array of length n (all `current` if None), or ValueError."""
    if periods is None:
        return np.full(n, current, np.int32)
    a = np.asarray(periods)
    if a.shape != (n,):
        raise ValueError(f"periods must have shape ({n},), got {a.shape}")
    if a.dtype.kind not in "iu":
        raise ValueError("periods must be integers")
    for p in np.unique(a):
        check_period(int(p))
    return a.astype(np.int32)
