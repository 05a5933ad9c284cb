import numpy as np
import pytest

from hexapod import _core, reference

CORES = {"c": _core, "ref": reference}


@pytest.fixture(params=list(CORES), ids=list(CORES), scope="session")
def core(request):
    """Each test taking `core` runs against the C binding and the reference."""
    return CORES[request.param]


def bits(a):
    """64-bit patterns of a float array (NaN-safe, -0.0 != 0.0), else the array itself."""
    a = np.asarray(a)
    return a.view(np.uint64) if a.dtype == np.float64 else a


def assert_runs_identical(a, b):
    assert a.keys() == b.keys()
    for k in a:
        x, y = bits(a[k]), bits(b[k])
        if not np.array_equal(x, y):
            t = int(np.argwhere(x != y)[0][0])
            raise AssertionError(f"field {k!r} differs first at step {t}: "
                                 f"{a[k][t]!r} vs {b[k][t]!r}")
