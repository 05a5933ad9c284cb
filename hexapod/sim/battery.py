"""The robot's battery and its servos' supply (ours, beyond the paper; docs/power.md).

A LiPo pack: the open-circuit voltage by state of charge, an internal resistance, a
capacity; each leg's servos on their own branch of the wiring, with its resistance. The
current is each servo's standby draw plus its motor's: a DC motor's current is its
torque over its torque constant, here the RX-28's stall figures at the output shaft
(3.7 N m at 1.9 A, ROBOTIS e-manual). A servo's torque limit scales with its supply
voltage (stall torque is proportional to voltage); below `brownout_v` its controller
resets (torque off, its RAM table to defaults), as reported of Dynamixel hexapods on a
sagging pack.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..params import NJOINTS, NLEGS

# resting voltage of a LiPo cell by state of charge, 0 to 100 % in steps of 5 %: the
# table commonly published for RC packs (not measured here)
CELL_OCV = (
    3.27, 3.61, 3.69, 3.71, 3.73, 3.75, 3.77, 3.79, 3.80, 3.82, 3.84,
    3.85, 3.87, 3.91, 3.95, 3.98, 4.02, 4.08, 4.11, 4.15, 4.20,
)  # fmt: skip
RX28_KT = 3.7 / 1.9  # N m per A at the output shaft (stall: 3.7 N m at 18.5 V, 1.9 A)
RX28_STANDBY_A = 0.05  # per servo (e-manual)
BOARD_A = 0.1  # the controller board and the foot-sensor node (ours: an estimate)
V_TORQUE = 14.8  # V at which Params.servo_torque is taken: the RX-28's recommended supply


@dataclass(frozen=True)
class Pack:
    """A battery pack and its wiring. cells: in series (4S: 14.8 V nominal, in the RX-28's
    12-18.5 V; a 3S pack, 11.1 V, is below it); capacity_ah; r_int_ohm: the pack's
    internal resistance (20-60 mOhm for a 2-5 Ah pack); r_leg_ohm: each leg's branch of
    the wiring from the distribution board (connectors and the daisy chain); soc: the
    state of charge at the start, 0..1; brownout_v: the supply below which a servo's
    controller resets (ours: its logic regulator's drop-out)."""

    cells: int = 4
    capacity_ah: float = 2.2
    r_int_ohm: float = 0.04
    r_leg_ohm: float = 0.05
    soc: float = 1.0
    brownout_v: float = 7.0

    def __post_init__(self):
        if not 1 <= self.cells <= 12:
            raise ValueError(f"battery cells {self.cells}: 1 to 12 in series")
        for name in ("capacity_ah", "brownout_v"):
            if not getattr(self, name) > 0:
                raise ValueError(f"battery {name} must be > 0")
        for name in ("r_int_ohm", "r_leg_ohm"):
            if not getattr(self, name) >= 0:
                raise ValueError(f"battery {name} must be >= 0")
        if not 0.0 <= self.soc <= 1.0:
            raise ValueError(f"battery state of charge {self.soc!r}: 0 to 1")


def open_circuit_v(cells: int, soc: float) -> float:
    """The pack's resting voltage at a state of charge (0..1), V."""
    return cells * float(np.interp(soc, np.linspace(0.0, 1.0, len(CELL_OCV)), CELL_OCV))


class Battery:
    """The pack as the simulation draws on it, a control step at a time: `draw(torques,
    dt)` takes the 19 servos' torques (N m) of the step, returns each servo's supply
    voltage, and keeps the pack's terminal voltage, current and charge."""

    def __init__(self, pack: Pack):
        self.pack = pack
        self.soc = pack.soc
        self.current = 0.0
        self.voltage = open_circuit_v(pack.cells, pack.soc)
        self.servo_v = np.full(NJOINTS, self.voltage)
        self.r_ohm = pack.r_int_ohm  # the pack's series resistance, sag() raises it

    def sag(self, ohm: float) -> None:
        """`ohm` more in series from now on: a failing cell, a loose connector (the fault
        battery-sag)."""
        self.r_ohm += ohm

    def draw(self, torques, dt: float) -> np.ndarray:
        p = self.pack
        motor = np.abs(np.asarray(torques, float)) / RX28_KT + RX28_STANDBY_A
        legs = motor[: 3 * NLEGS].reshape(NLEGS, 3).sum(axis=1)
        self.current = float(motor.sum() + BOARD_A)
        self.soc = max(0.0, self.soc - self.current * dt / (3600.0 * p.capacity_ah))
        self.voltage = max(0.0, open_circuit_v(p.cells, self.soc) - self.current * self.r_ohm)
        branch = np.append(np.repeat(legs * p.r_leg_ohm, 3), 0.0)  # the backbone: on the board
        self.servo_v = np.maximum(0.0, self.voltage - branch)
        return self.servo_v

    def torque_scale(self) -> np.ndarray:
        """Each servo's torque limit as a share of Params.servo_torque's (taken at 14.8 V)."""
        return self.servo_v / V_TORQUE
