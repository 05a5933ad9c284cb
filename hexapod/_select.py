"""Which implementation backs the public API: the C core through its binding, or the
pure-Python reference (HEXAPOD_PUREPYTHON=1, or, with one warning, when the extension
is missing: a source tree that was never built, a platform without a compiler). Chosen
once, here, for every module that needs a controller or the codec."""

import os
import warnings

from . import reference


def _c_extension():
    """The compiled module hexapod._core, or None where the reference must serve."""
    if os.environ.get("HEXAPOD_PUREPYTHON") == "1":
        return None
    try:
        from . import _core
    except ImportError as e:
        warnings.warn(
            f"hexapod: the C extension is not available ({e}); using the "
            "pure-Python reference (the same results, about 100x slower). "
            "Build it with `make build` or `pip install .`.",
            RuntimeWarning,
            stacklevel=4,
        )
        return None
    return _core


core = _c_extension() or reference  # the chosen implementation (a module)
Controller = core.Controller
IMPLEMENTATION = core.IMPLEMENTATION
