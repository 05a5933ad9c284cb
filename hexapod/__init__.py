"""hexapod: adaptive locomotion controller for a six-legged robot (Chen et al. 2014).

`Controller` is the C core through its Cython binding, or the pure-Python
reference when HEXAPOD_PUREPYTHON=1 (or, with a warning, when the extension is missing).
The simulation's names (simulate, Walk, SimRobot...) are imported when first used: they
load libode.
"""

import warnings

from ._select import IMPLEMENTATION, Controller
from .controller_io import RUN_FIELDS, StepOutput
from .params import GAITS, JOINTS, LEGS, NJOINTS, PMAX, Params

__version__ = "0.3.0"


def __getattr__(name):
    if name in ("simulate", "Result", "Walk"):
        from . import walks

        return getattr(walks, name)
    if name in ("SimRobot", "SimConfig", "Terrain"):
        from . import sim

        return getattr(sim, name)
    if name == "core":
        warnings.warn(
            "hexapod.core is deprecated: use hexapod.Controller and hexapod.IMPLEMENTATION",
            DeprecationWarning,
            stacklevel=2,
        )
        from ._select import core

        return core
    raise AttributeError(f"module 'hexapod' has no attribute {name!r}")


__all__ = [
    "__version__",
    "simulate",
    "Result",
    "Walk",
    "SimRobot",
    "SimConfig",
    "Terrain",
    "Controller",
    "IMPLEMENTATION",
    "Params",
    "StepOutput",
    "RUN_FIELDS",
    "GAITS",
    "LEGS",
    "JOINTS",
    "NJOINTS",
    "PMAX",
]
