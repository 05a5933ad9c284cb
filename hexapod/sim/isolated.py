"""Run a simulation in a child process, so that ODE aborting (its assertions and its
error handler end the process; they cannot be caught) costs the child, not the caller."""

import faulthandler
import multiprocessing

from .ode import OdeError


def _child(conn, fn, args, kwargs):
    faulthandler.disable()  # an ODE abort is expected here, not a crash report
    try:
        conn.send((True, fn(*args, **kwargs)))
    except BaseException as e:  # sent back and re-raised in the parent
        conn.send((False, e))
    finally:
        conn.close()


def call_isolated(fn, *args, **kwargs):
    """fn(*args, **kwargs) in a forked child; its result, its exception, or OdeError if
    the child died (ODE's own message is on stderr above)."""
    ctx = multiprocessing.get_context("fork")
    recv, send = ctx.Pipe(duplex=False)
    proc = ctx.Process(target=_child, args=(send, fn, args, kwargs))
    proc.start()
    send.close()
    try:
        ok, value = recv.recv()
    except EOFError:
        proc.join()
        raise OdeError(
            f"the simulation process died (exit code {proc.exitcode}): ODE "
            "aborted; its message is printed above"
        ) from None
    finally:
        recv.close()
    proc.join()
    if not ok:
        raise value
    return value
