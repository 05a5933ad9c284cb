"""Rigid-body simulation of the robot on ODE (Debian's libode through ctypes)."""

from .isolated import call_isolated
from .ode import OdeError
from .terrain import Terrain
from .world import SimConfig, SimRobot

__all__ = ["SimRobot", "SimConfig", "Terrain", "OdeError", "call_isolated"]
