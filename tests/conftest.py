import numpy as np
import pytest

from tests.builds import CORES, _core


def pytest_collection_modifyitems(config, items):
    """Without the extension, the tests that need it are skipped, with the reason."""
    if _core is None:
        skip = pytest.mark.skip(reason="the C extension is not built (make build)")
        for item in items:
            if "needs_c" in item.keywords:
                item.add_marker(skip)


@pytest.fixture(scope="session")
def walked():
    """run_walk with each distinct walk run once per session, for tests that ask different
    things of the same walk (a walk repeats to the bit: tests/test_golden_walks.py). The
    log and metrics are shared: read them, do not change them."""
    from hexapod.walks import run_walk

    done = {}

    def run(walk):
        key = repr(walk)
        if key not in done:
            done[key] = run_walk(walk)
        return done[key]

    return run


@pytest.fixture(params=list(CORES), ids=list(CORES), scope="session")
def core(request):
    """Each test taking `core` runs against the C binding and the reference."""
    if CORES[request.param] is None:
        pytest.skip("the C extension is not built (make build)")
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
            raise AssertionError(
                f"field {k!r} differs first at step {t}: {a[k][t]!r} vs {b[k][t]!r}"
            )


def command_schedule(draw, st, steps, speed, yaw_rate, most):
    """A hypothesis draw of set_command rows for Controller.run: up to `most` steps each
    given (vx, vy within +-speed m/s, a yaw rate within +-yaw_rate rad/s), NaN rows
    (no new command) elsewhere; st: hypothesis.strategies."""
    cmds = np.full((steps, 3), np.nan)
    for t, c in draw(
        st.dictionaries(
            st.integers(0, steps - 1),
            st.tuples(
                st.floats(-speed, speed), st.floats(-speed, speed), st.floats(-yaw_rate, yaw_rate)
            ),
            max_size=most,
        )
    ).items():
        cmds[t] = c
    return cmds
