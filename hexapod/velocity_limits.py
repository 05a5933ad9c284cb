"""What a body velocity command can ask of a gait (docs/spec.md section 10): the stance
duration, and the largest forward/sideways speed and yaw rate the legs reach, from the
same geometry the core uses (hx_cmd.c). Commands beyond them are scaled down uniformly
and flagged (FLAG_CMD_SATURATED)."""

import math

from .params import Params


def stance_time(params: Params, period: int) -> float:
    """s of stance per gait cycle: (p - 1)(2p + 1) steps (at least one)."""
    return max(1, (period - 1) * (2 * period + 1)) * params.dt


def neutral_radius(params: Params) -> float:
    """Distance of the furthest neutral foot from the body centre, m."""
    return math.hypot(params.hip_x + params.neutral_x, abs(params.hip_y) + abs(params.neutral_y))


def command_limits(params: Params, period: int) -> dict:
    """The largest command of each kind alone: speed (any direction of translation, m/s)
    and yaw rate (turning in place, rad/s), where the furthest leg's stride is the paper's
    `stride`."""
    t = stance_time(params, period)
    return {
        "speed_m_s": params.stride / t,
        "yaw_rate_rad_s": params.stride / (neutral_radius(params) * t),
    }
