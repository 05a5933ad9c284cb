"""The robot interface: what the control loop (hexapod.loop) needs from a robot,
simulated or real.

A robot reads sensors, takes joint targets and advances one control step. The ODE
simulation implements it (hexapod.sim.SimRobot), and so does the servo bus
(hexapod.bus.robot.BusRobot).
"""

from abc import ABC, abstractmethod
from dataclasses import dataclass, field

import numpy as np


@dataclass
class Sensors:
    """What a robot's sensors read in one step."""

    forces: np.ndarray  # six foot forces, N (NaN = no reading)
    rpy: np.ndarray  # IMU roll, pitch, yaw, rad
    joints: np.ndarray  # 19 measured joint angles, rad
    ir: np.ndarray | None = None  # six IR distances, m (NaN: nothing in range); None: no IR
    supply: float | None = None  # the lowest servo supply, V (NaN: no reading); None: unsensed
    extra: dict = field(default_factory=dict)  # the robot's own truth (sim: body pose...)


class Robot(ABC):
    """The interface the control loop drives: the simulation and the servo bus implement
    it."""

    dt: float  # control step, s

    @abstractmethod
    def read_sensors(self) -> Sensors:
        """The sensor state now."""

    @abstractmethod
    def write_targets(self, joints) -> None:
        """19 joint targets, rad; rejects NaN or out-of-range values with ValueError."""

    @abstractmethod
    def advance(self) -> None:
        """Let one control step of time pass."""

    def set_torque(self, joint: int, on: bool) -> None:
        """A servo's torque on or off (the power guard's sit-down ends with all off)."""
        raise NotImplementedError(f"{type(self).__name__} cannot switch a servo's torque")

    def close(self) -> object:
        """Release the robot (torque off, free the world); what it returns, if anything,
        is the robot's own report (BusRobot: the torque-off's)."""
        return None

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()
