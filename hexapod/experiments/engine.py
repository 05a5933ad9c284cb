"""Where runs run: dask.distributed, on a LocalCluster of worker processes (one thread
each, one per core) or on a cluster started with `dask scheduler` / `dask worker`.

Why Dask and not our own pool: it already schedules across processes and machines, restarts
a worker that died (an ODE abort ends its process: it cannot be caught), and reports the
task it was running, which is what a sweep of hundreds of walks needs."""

import logging
import multiprocessing
import os
import signal
import tempfile
import threading
import time
from contextlib import contextmanager
from pathlib import Path
from typing import Any

from tqdm import tqdm

from ..bus.signals import SIGNALS, record, stopping, take
from .config import config_key, normalized_config, run_config

RETRIES = 2  # for a run lost with a worker that another run killed
CONNECT_S = 10.0  # the whole connection to a scheduler: TCP, then Dask's handshake
POLL_S = 0.05  # how often the waits look for a finished run (and a signal)


class EngineError(RuntimeError):
    """The cluster could not be reached or started."""


class SchedulerUnreachable(EngineError):
    """No Dask scheduler answered at the address given."""


def connect(address, seconds=None):
    """A distributed.Client of the scheduler at `address`, within `seconds` (default
    CONNECT_S) of wall clock for the whole connection. Client's own timeout covers the TCP
    connect but not Dask's handshake (dask/distributed#8071): a server that accepts and
    says nothing (an HTTP server, the dashboard's port 8787 for the scheduler's 8786)
    would hang it for good, so the client is made in a thread that is given up on."""
    from distributed import Client

    seconds = CONNECT_S if seconds is None else seconds
    made: dict = {}

    def make():
        try:
            made["client"] = Client(address, timeout=f"{seconds}s")
        except Exception as e:  # reported below
            made["error"] = e

    t = threading.Thread(target=make, name="dask-connect", daemon=True)
    t.start()
    t.join(seconds + 1.0)
    if "client" in made:
        return made["client"]
    why = made.get("error") or f"no answer within {seconds:g} s"
    raise SchedulerUnreachable(
        f"no Dask scheduler at {address}: {why} (is it the scheduler's address, port 8786 "
        "by default, not the dashboard's 8787?)"
    )


class Engine:
    """A Dask client for the life of a `with` block: `Engine(workers=2)` starts a local
    cluster, `Engine(scheduler="tcp://host:8786")` joins a running one."""

    def __init__(self, workers=None, scheduler=None):
        self.workers, self.scheduler = workers, scheduler
        self.client: Any = None  # a distributed.Client while in the block
        self.cluster: Any = None
        self._messages = tempfile.TemporaryDirectory(prefix="hexapod-ode-")

    def __enter__(self):
        try:
            if self.scheduler:
                self.client = connect(self.scheduler)
            else:
                with _signals_at_safe_points():
                    self._start_local()
        except (OSError, TimeoutError) as e:
            self.close()
            where = self.scheduler or "a local cluster"
            raise EngineError(f"cannot use {where}: {e}") from None
        except BaseException:
            self.close(abandon=True)
            raise
        return self

    def _start_local(self):
        import dask
        from distributed import Client, LocalCluster

        # a worker killed by ODE leaves its semaphores to multiprocessing's tracker, which
        # would warn about them at exit: expected, not news
        os.environ.setdefault("PYTHONWARNINGS", "ignore:resource_tracker:UserWarning")
        # quiet through the close too (silence_logs below gives the old level back first):
        # a close after a signal kills busy workers, which the scheduler would log
        logging.getLogger("distributed").setLevel(logging.CRITICAL)
        # one task at a time per worker (saturation 1), so that a worker's death takes only
        # the run that killed it; and that run fails at once: a walk that aborted ODE would
        # abort it again on every retry
        with dask.config.set(
            {
                "distributed.scheduler.allowed-failures": 0,
                "distributed.scheduler.worker-saturation": 1.0,
            }
        ):
            self.cluster = LocalCluster(
                n_workers=self.workers or os.cpu_count() or 1,
                threads_per_worker=1,
                processes=True,
                dashboard_address=None,
                # the scheduler serves HTTP (health, metrics) even without the dashboard,
                # on 8787 by default: a free local port instead, so that a busy 8787 is
                # not warned about
                scheduler_kwargs={"dashboard": False, "dashboard_address": "127.0.0.1:0"},
                silence_logs=logging.CRITICAL,
            )
        self.client = Client(self.cluster)

    def __exit__(self, exc_type, *exc):
        self.close(abandon=exc_type is not None)

    def close(self, abandon=False):
        """Close the client and the local cluster. abandon: the runs in flight are not
        wanted (an error or a signal ends the command), so the local workers are killed
        first: a worker busy in a walk held the cluster's close up by its timeouts (5 s on
        an idle machine; once in CI, loaded, over a minute). A QEMU under a worker dies
        with it (PR_SET_PDEATHSIG, hexapod.firmware.qemu)."""
        with _signals_at_safe_points(raise_after=not abandon):
            nannies = list(self.cluster.workers.values()) if self.cluster is not None else []
            ours = {n.pid for n in nannies}
            if abandon:
                for nanny in nannies:
                    nanny.close_gracefully()  # else a nanny restarts its dead worker
                    _kill(nanny.pid)
            for c in (self.client, self.cluster):
                if c is not None:
                    c.close()
            self.client = self.cluster = None
            for p in multiprocessing.active_children():  # none of ours should be left
                if p.pid in ours:
                    _kill(p.pid)
            self._messages.cleanup()

    @property
    def nworkers(self):
        return len(self.client.scheduler_info()["workers"])

    def call(self, fn, *args):
        """fn(*args) on a worker (a walk whose log is wanted: an abort costs the worker)."""
        fut = self.client.submit(fn, *args, pure=False)
        with _signals_at_safe_points() as check:
            while not fut.done():
                check()
                time.sleep(POLL_S)
            return fut.result()

    def run(self, configs, label="runs", on_done=None):
        """Run every config; [(config, metrics or None, error or None)] in their order.
        on_done(config, metrics, error) is called as each finishes (to save it at once).
        A run that failed (its worker died, or it raised) is reported, never raised."""
        from distributed import as_completed

        configs = [normalized_config(c) for c in configs]
        out = [None] * len(configs)
        if not configs:
            return out
        futures = {}

        def submit(i, attempt=0):
            log = str(Path(self._messages.name) / f"{config_key(configs[i])}.log")
            fut = self.client.submit(
                run_config,
                configs[i],
                log,
                pure=False,
                key=f"walk-{config_key(configs[i])}-{i}-{attempt}",
            )
            futures[fut] = (i, log, attempt)
            return fut

        failed = 0
        with (
            _signals_at_safe_points() as check,
            tqdm(total=len(configs), desc=label, unit="run", leave=False, disable=None) as bar,
        ):
            pending = as_completed([submit(i) for i in range(len(configs))])
            for fut in _finished(pending, check):
                i, log, attempt = futures.pop(fut)
                metrics = error = None
                try:
                    metrics = fut.result()
                except Exception as e:  # noqa: BLE001  a failed run is data, not a crash
                    if _innocent(e, log) and attempt < RETRIES:
                        pending.add(submit(i, attempt + 1))  # lost with another's worker
                        continue
                    error = _describe(e, log)
                    failed += 1
                    bar.set_postfix(failed=failed)
                out[i] = (configs[i], metrics, error)
                if on_done is not None:
                    on_done(*out[i])
                bar.update()
        return out


@contextmanager
def _signals_at_safe_points(raise_after=True):
    """SIGINT, SIGTERM and SIGHUP are noted while Dask's client runs and raised only where
    we `check()` (and, with raise_after, at the end): an exception raised at a random
    point inside the client (a lock taken, a future half made) could leave it in a state
    its close does not expect. Only the main thread takes signals; elsewhere this does
    nothing."""

    def check():  # also a signal whose exception was lost before (hexapod.bus.signals)
        signum = take()
        if signum is not None:
            raise stopping(signum)

    if threading.current_thread() is not threading.main_thread():
        yield check
        return
    old = {s: signal.signal(s, lambda signum, frame: record(signum)) for s in SIGNALS}
    try:
        yield check
    finally:
        for s, h in old.items():
            signal.signal(s, h if h is not None else signal.SIG_DFL)
    if raise_after:
        check()


def _finished(pending, check):
    """The futures of an as_completed as they finish, looking for a signal between."""
    while not pending.is_empty():
        check()
        batch = pending.next_batch(block=False)
        if not batch:
            time.sleep(POLL_S)
        yield from batch


def _kill(pid):
    if pid:
        try:
            os.kill(pid, signal.SIGKILL)
        except ProcessLookupError:
            pass


def _innocent(e, log):
    """A run whose worker died without ODE saying a word: most likely it was only queued
    on a worker that another run's abort killed."""
    from distributed import KilledWorker

    return isinstance(e, KilledWorker) and not os.path.exists(log)


def _describe(e, log):
    """One line for a failed run: what ODE said if it said anything, else the error."""
    from distributed import KilledWorker

    said = Path(log).read_text().strip().splitlines() if os.path.exists(log) else []
    if isinstance(e, KilledWorker):
        return "its worker died (ODE aborted?)" + (
            f": {said[-1]}"
            if said
            else ": no ODE message reached this machine; see the worker's log"
        )
    return f"{type(e).__name__}: {e}"
