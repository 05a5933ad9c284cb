"""hexapod: adaptive locomotion controller for a six-legged robot (Chen et al. 2014).

`Controller` is the C core through its Cython binding, or the pure-Python
reference when HEXAPOD_PUREPYTHON=1 (or, with a warning, when the extension is missing).
"""
from ._select import c_extension
from .outputs import RUN_FIELDS, StepOutput
from .params import GAITS, JOINTS, LEGS, NJOINTS, PMAX, Params

__version__ = "0.2.0"

core = c_extension()
if core is None:
    from . import reference as core

Controller = core.Controller
IMPLEMENTATION = core.IMPLEMENTATION


def __getattr__(name):
    """The simulation's public names, imported when first used (they load libode)."""
    if name in ("simulate", "Result", "Walk"):
        from .sim import walk
        return getattr(walk, name)
    if name in ("SimRobot", "SimConfig", "Terrain"):
        from . import sim
        return getattr(sim, name)
    raise AttributeError(f"module 'hexapod' has no attribute {name!r}")


__all__ = ["__version__", "simulate", "Result", "Walk", "SimRobot", "SimConfig", "Terrain",
           "Controller", "IMPLEMENTATION", "Params", "StepOutput", "RUN_FIELDS", "GAITS",
           "LEGS", "JOINTS", "NJOINTS", "PMAX", "core"]
