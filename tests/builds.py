"""The two builds of the core the tests hold to each other: the C extension (None where it
was never built: its tests are then skipped) and the pure-Python reference."""

from hexapod import reference

try:
    from hexapod import _core
except ImportError:  # a source tree never built: the reference alone
    _core = None

CORES = {"c": _core, "ref": reference}
