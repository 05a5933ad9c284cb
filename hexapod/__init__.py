"""hexapod: adaptive locomotion controller for a six-legged robot (Chen et al. 2014).

`Controller` is the C core through its Cython binding, or the pure-Python
reference when HEXAPOD_PUREPYTHON=1.
"""
import os

from .outputs import RUN_FIELDS, StepOutput
from .params import GAITS, JOINTS, LEGS, NJOINTS, PMAX, Params

if os.environ.get("HEXAPOD_PUREPYTHON") == "1":
    from . import reference as core
else:
    from . import _core as core

Controller = core.Controller
IMPLEMENTATION = core.IMPLEMENTATION

__all__ = ["Controller", "IMPLEMENTATION", "Params", "StepOutput", "RUN_FIELDS", "GAITS",
           "LEGS", "JOINTS", "NJOINTS", "PMAX", "core"]
