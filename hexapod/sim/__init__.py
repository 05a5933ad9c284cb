"""Rigid-body simulation of the robot on ODE (Debian's libode through ctypes).

The package's names load on first use (PEP 562), so that its modules that need no ODE
(terrain, regions: the command line's choices) import without libode's bindings."""

from importlib import import_module
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from .isolated import call_isolated
    from .ode import OdeError
    from .terrain import Terrain
    from .world import SimConfig, SimRobot

_WHERE = {
    "SimRobot": "world",
    "SimConfig": "world",
    "Terrain": "terrain",
    "OdeError": "ode",
    "call_isolated": "isolated",
}
__all__ = ["SimRobot", "SimConfig", "Terrain", "OdeError", "call_isolated"]


def __getattr__(name):
    if name not in _WHERE:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    return getattr(import_module(f".{_WHERE[name]}", __name__), name)
