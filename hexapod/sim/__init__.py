"""Rigid-body simulation of the robot on ODE (Debian's libode through ctypes)."""
from .ode import OdeError
from .terrain import Terrain
from .world import SimConfig, SimRobot

__all__ = ["SimRobot", "SimConfig", "Terrain", "OdeError"]
