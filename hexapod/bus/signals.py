"""Signals for anything that powers servos: SIGINT, SIGTERM and SIGHUP all end the run
the same way (an exception in the main thread, so the torque-off in its `finally` runs),
and once the clean-up has begun, further signals are ignored: none can interrupt it (a
second Ctrl-C, a service manager's repeated SIGTERM)."""

import signal

SIGNALS = (signal.SIGINT, signal.SIGTERM, signal.SIGHUP)
# Signals received and not yet acted on. An exception raised by a signal's handler is
# lost when the handler happens to run inside a garbage-collector callback or a __del__
# (Python prints "Exception ignored in ..." and goes on): seen once in CI, a SIGTERM
# swallowed by dask.distributed's gc callback and the command running on. So a handler
# also records the signal, and code that waits looks here (take()).
_pending: list[int] = []


def record(signum):
    _pending.append(signum)


def take():
    """The first signal recorded and not acted on (all of them now acted on), or None."""
    first = _pending[0] if _pending else None
    _pending.clear()
    return first


def stopping(signum):
    """The exception a signal ends a run with: KeyboardInterrupt for SIGINT, else Stopped."""
    return KeyboardInterrupt() if signum == signal.SIGINT else Stopped(signum)


class Stopped(BaseException):
    """A signal asked the run to end (BaseException, like KeyboardInterrupt: an
    `except Exception` on the way cannot swallow it)."""

    def __init__(self, signum):
        self.signum = signum
        self.name = signal.Signals(signum).name
        super().__init__(f"stopped by {self.name}")


class StopOnSignal:
    """with StopOnSignal() as stop: ... run ... ; stop.hold() before cleaning up."""

    def __init__(self):
        self.holding = False
        self._old = {}

    def _handler(self, signum, frame):
        if not self.holding:
            self.holding = True  # from here on: ignored, never raised
            raise Stopped(signum)

    def hold(self):
        """From now on signals are ignored, not raised: the clean-up runs to its end."""
        self.holding = True

    def __enter__(self):
        for s in SIGNALS:
            self._old[s] = signal.signal(s, self._handler)
        return self

    def __exit__(self, *exc):
        self.holding = True
        for s, h in self._old.items():
            signal.signal(s, h)
        return False
