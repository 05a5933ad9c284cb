"""The power guard (ours, beyond the paper; docs/power.md): the control loop watching the
servos' supply. Under the warning level a flag and the slow wave gait (five feet carry
the robot: the least torque, so the least current, per servo); under the critical level
a controlled sit-down (all feet down, the body lowered, then every servo's torque off)
before anything browns out; the same sit-down at once when a servo is lost (it stopped
answering: a leg that cannot be restored). A level counts once the supply has stayed
under it for `hold_s` (a stride's sag is not a flat pack); a pack does not recover, so
neither does the guard.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .params import NJOINTS, NLEGS, Params
from .reference import ik

NORMAL, WARNING, SITTING, SAT = range(4)  # the log's power_state
SEAT_Z = -0.03  # m, the feet under the hips when sitting: the body 4 cm up, its belly 1.5


@dataclass(frozen=True)
class PowerLimits:
    """cells: the pack's, in series; warning_v, critical_v: per cell, under load; hold_s:
    under a level this long before it counts; sit_s: the sit-down's length; slow_period:
    the gait under the warning level. The firmware's guard is built from them
    (hexapod.firmware.fil.guard_defs)."""

    cells: int = 4
    warning_v: float = 3.6
    critical_v: float = 3.4
    hold_s: float = 0.5
    sit_s: float = 1.5
    slow_period: int = 9

    def __post_init__(self):
        if not 1 <= self.cells <= 12:
            raise ValueError(f"power guard cells {self.cells}: 1 to 12")
        if not 0 < self.critical_v < self.warning_v:
            raise ValueError("power guard levels: 0 < critical_v < warning_v")
        if not (self.hold_s >= 0 and self.sit_s > 0):
            raise ValueError("power guard hold_s >= 0 and sit_s > 0")


def ticks(limits: PowerLimits, dt: float) -> tuple[int, int]:
    """(hold, sit-down) in control steps."""
    return max(1, math.ceil(limits.hold_s / dt)), max(3, round(limits.sit_s / dt))


def seated(par: Params) -> np.ndarray:
    """The 19 joint angles of the robot sitting: every foot under its hip's neutral
    point, SEAT_Z below the hips; the backbone straight."""
    q, _ = ik(par, (par.neutral_x, par.neutral_y, SEAT_Z))
    return np.append(np.tile(q, NLEGS), 0.0)


def standing(par: Params) -> np.ndarray:
    """The 19 joint angles of the neutral stance (every foot down)."""
    q, _ = ik(par, (par.neutral_x, par.neutral_y, par.neutral_z))
    return np.append(np.tile(q, NLEGS), 0.0)


class PowerGuard:
    """Fed each step's supply reading (the lowest servo's, V; NaN: no reading, which
    changes nothing) by the control loop; says the state and, while sitting down, the
    joint targets that replace the controller's."""

    def __init__(self, limits: PowerLimits, par: Params):
        self.limits = limits
        self.hold, self.sit_steps = ticks(limits, par.dt)
        self.state = NORMAL
        self.warnings = 0  # times the warning level was reached
        self._below = [0, 0]  # steps under the warning, the critical level, in a row
        self._sit = 0  # steps into the sit-down
        self._from: np.ndarray | None = None
        self._stand, self._seat = standing(par), seated(par)

    def update(self, supply: float, targets: np.ndarray, lost: bool = False) -> int:
        """One step's reading, the controller's targets and whether a servo was lost
        (stopped answering: its leg limp, so the robot sits down at once); returns the
        new state."""
        lim, hold = self.limits, self.hold
        if math.isfinite(supply):
            for i, level in enumerate((lim.warning_v, lim.critical_v)):
                under = supply < lim.cells * level
                self._below[i] = self._below[i] + 1 if under else 0
        if self.state == NORMAL and self._below[0] >= hold:
            self.state = WARNING
            self.warnings += 1
        if self.state in (NORMAL, WARNING) and (self._below[1] >= hold or lost):
            self.state, self._from = SITTING, np.array(targets, float)
        return self.state

    def targets(self) -> np.ndarray:
        """While sitting down: the feet down (the neutral stance) over the first third,
        then the body lowered to the seat; once seated, SAT."""
        assert self._from is not None
        n = self.sit_steps
        self._sit += 1
        k = min(self._sit, n)
        first = n // 3
        if k <= first:
            a = k / first
            q = (1 - a) * self._from + a * self._stand
        else:
            a = (k - first) / (n - first)
            q = (1 - a) * self._stand + a * self._seat
        if k == n:
            self.state = SAT
        return q


def torque_all(robot, on: bool) -> None:
    """Every servo's torque on or off (a robot that can: the simulation's)."""
    for j in range(NJOINTS):
        robot.set_torque(j, on)
