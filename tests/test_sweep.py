"""Sweeps on Dask (docs/cli.md, "Sweeps"): the same metrics on one worker, two, and a
cluster of a scheduler and a worker started as their own processes; an ODE abort costs
its run only, and a rerun resumes; the grid and the paired statistics."""

import csv
import http.server
import json
import subprocess
import sys
import threading
import time
from pathlib import Path

import numpy as np
import pytest

from hexapod.cli import main
from hexapod.experiments.config import config_key, normalized_config
from hexapod.experiments.engine import Engine
from hexapod.experiments.paired import pair
from hexapod.experiments.sweep import Store, expand, parse_grid, run_sweep

GRID = {"period": [5], "terrain": ["rough", "smooth"], "seed": [1], "seconds": [2.0]}
DASK = Path(sys.executable).parent / "dask"


def test_grid_values_ranges_and_errors():
    g = parse_grid(
        ["seed=1..3,7", "terrain=rough,smooth", "feedback=on,0", "r_fast=0.05", "model=forward"]
    )
    assert g == {
        "seed": [1, 2, 3, 7],
        "terrain": ["rough", "smooth"],
        "feedback": [True, False],
        "r_fast": [0.05],
        "model": [1],
    }
    assert len(expand(g)) == 4 * 2 * 2
    for bad, says in (
        ("seed", "KEY=V1"),
        ("colour=red", "unknown key"),
        ("period=4.5", "not a valid int"),
        ("seed=5..1", "backwards"),
        ("r_fast=nan", "not a valid float"),
    ):
        with pytest.raises(ValueError, match=says):
            parse_grid([bad])


def test_a_run_has_one_key_however_it_is_spelt():
    assert config_key({"period": 5, "seed": "3", "feedback": "on"}) == config_key(
        {"feedback": True, "seed": 3.0, "period": "5"}
    )
    assert config_key({"period": 5}) != config_key({"period": 5, "seconds": 10})
    assert normalized_config({"period": 5})["seconds"] == 20.0
    assert config_key({"pose_stride": "1:0.95"}) == config_key({"pose_stride": "1.0:0.950"})


def start_cluster(tmp_path):
    """A scheduler and one worker as their own processes on the loopback."""
    sched_file = tmp_path / "scheduler.json"
    common = ["--no-dashboard"]
    sched = subprocess.Popen(
        [
            str(DASK),
            "scheduler",
            "--host",
            "127.0.0.1",
            "--port",
            "0",
            "--scheduler-file",
            str(sched_file),
            *common,
        ],
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
    )
    worker = subprocess.Popen(
        [
            str(DASK),
            "worker",
            "--scheduler-file",
            str(sched_file),
            "--nthreads",
            "1",
            "--nworkers",
            "1",
            *common,
        ],
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
    )
    deadline = time.monotonic() + 60
    while not sched_file.exists() and time.monotonic() < deadline:
        time.sleep(0.2)
    return sched, worker, json.loads(sched_file.read_text())["address"]


def stop(*procs):
    for p in procs:
        p.terminate()
    for p in procs:
        try:
            p.wait(timeout=20)
        except subprocess.TimeoutExpired:
            p.kill()
            p.wait()


def test_metrics_identical_on_one_two_workers_and_a_cluster(tmp_path):
    configs = expand(GRID)
    results = []
    for workers in (1, 2):
        with Engine(workers=workers) as e:
            results.append(run_sweep(configs, e)["runs"])
    sched, worker, address = start_cluster(tmp_path)
    try:
        with Engine(scheduler=address) as e:
            deadline = time.monotonic() + 60
            while e.nworkers < 1 and time.monotonic() < deadline:
                time.sleep(0.2)
            assert e.nworkers == 1
            results.append(run_sweep(configs, e)["runs"])
        assert worker.poll() is None and sched.poll() is None
    finally:
        stop(worker, sched)
    assert [len(r) for r in results] == [2, 2, 2]
    assert results[0] == results[1] == results[2]  # every float of every metric
    assert results[0][0]["metrics"] != results[0][1]["metrics"]


def test_a_busy_dashboard_port_is_not_warned_about():
    """The dashboard is off: a local cluster serves its HTTP routes on a free port, so
    another program on 8787 (a second sweep, a notebook's cluster) is no news."""
    import socket
    import warnings

    busy = socket.socket()
    busy.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
    try:
        busy.bind(("", 8787))
        busy.listen()
    except OSError:
        pass  # something already holds it: the same condition
    try:
        with warnings.catch_warnings(record=True) as seen:
            warnings.simplefilter("always")
            with Engine(workers=1) as e:
                assert e.nworkers == 1
    finally:
        busy.close()
    assert not [w for w in seen if "8787" in str(w.message)], [str(w.message) for w in seen]


def test_an_ode_abort_costs_one_run_and_a_rerun_resumes(tmp_path, capsys):
    """One worker: the run after an abort is queued on the worker that dies, and must
    still come through (resubmitted: its own worker died without an ODE message)."""
    argv = [
        "sweep",
        "--grid",
        "period=5",
        "--grid",
        "seed=1..2",
        "--grid",
        "inject=none,ode-abort",
        "--seconds",
        "2",
        "--workers",
        "1",
        "--out",
        str(tmp_path),
        "--json",
    ]
    assert main(argv) == 1
    first = json.loads(capsys.readouterr().out)["results"]
    assert [r["seed"] for r in first["runs"]] == [1, 2]
    assert [(f["seed"], f["inject"]) for f in first["failed"]] == [
        (1, "ode-abort"),
        (2, "ode-abort"),
    ]
    assert all("injected abort" in f["error"] for f in first["failed"])
    assert main(argv) == 1
    again = json.loads(capsys.readouterr().out)["results"]
    assert again["skipped"] == 2 and again["runs"] == first["runs"]
    assert len(again["failed"]) == 2
    lines = (tmp_path / "runs.csv").read_text().splitlines()
    assert len(lines) == 3 and lines[0].startswith("period,seconds,terrain,seed,inject")
    assert [row["seconds"] for row in csv.DictReader(lines)] == ["2.0", "2.0"]  # the setting
    assert {r["seconds"] for r in first["runs"]} == {2.0}
    assert len((tmp_path / "runs.jsonl").read_text().splitlines()) == 2  # not run twice


def test_a_cut_line_is_run_again(tmp_path):
    s = Store(str(tmp_path))
    s.add(normalized_config({"seed": 1}), {"speed_m_s": 0.1})
    with open(tmp_path / "runs.jsonl", "a") as f:
        f.write('{"key": "abc", "config": {"se')  # the machine died mid-write
    again = Store(str(tmp_path))
    assert list(again.done) == [config_key({"seed": 1})] and again.unreadable == 1


def test_a_torn_line_never_swallows_the_next_run(tmp_path):
    """The run finished after a torn write is appended on a line of its own: the next
    resume reads it (before, it was glued to the fragment and ran again)."""
    Store(str(tmp_path)).add(normalized_config({"seed": 1}), {"speed_m_s": 0.1})
    with open(tmp_path / "runs.jsonl", "ab") as f:
        f.write(b'{"key": "abc", "con')  # a full disk, mid-write
    Store(str(tmp_path)).add(normalized_config({"seed": 2}), {"speed_m_s": 0.2})
    resumed = Store(str(tmp_path))
    assert set(resumed.done) == {config_key({"seed": 1}), config_key({"seed": 2})}
    assert resumed.unreadable == 1
    assert resumed.done[config_key({"seed": 2})]["metrics"] == {"speed_m_s": 0.2}


@pytest.mark.parametrize(
    "junk",
    [
        b"[1, 2]",
        b"null",
        b'{"key": "k", "config": {}}',
        b'{"key": "k", "config": {}, "metrics": "fast"}',
        b'{"key": 3, "config": {}, "metrics": {}}',
        b"\xff\xfe\x00garbage",
        b"\x80" * 40,
    ],
    ids=["list", "null", "no metrics", "metrics a string", "key a number", "not utf-8", "bytes"],
)
def test_a_wrong_line_is_skipped_and_counted_never_fatal(tmp_path, junk):
    Store(str(tmp_path)).add(normalized_config({"seed": 1}), {"speed_m_s": 0.1})
    with open(tmp_path / "runs.jsonl", "ab") as f:
        f.write(junk + b"\n")
    Store(str(tmp_path)).add(normalized_config({"seed": 2}), {"speed_m_s": 0.2})
    resumed = Store(str(tmp_path))
    assert set(resumed.done) == {config_key({"seed": 1}), config_key({"seed": 2})}
    assert resumed.unreadable == 1


def test_paired_differences_interval_and_sign_count():
    rng = np.random.default_rng(5)
    runs = []
    for s in range(20):
        base = rng.normal(1.0, 0.5)
        for fb, shift in ((0, 0.0), (1, -0.3)):
            runs.append(
                {
                    "config": {"period": 5, "seed": s, "feedback": fb},
                    "metrics": {
                        "roll_rms_deg": base + shift + rng.normal(0, 0.05),
                        "heading_drift_deg": (-1) ** s * (10 + 5 * fb),
                    },
                }
            )
    (p,) = pair(runs, "feedback")
    roll = p["metrics"]["roll_rms_deg"]
    assert p["group"] == {"period": 5} and p["base"] == 0 and p["other"] == 1
    assert roll["mean"] == pytest.approx(-0.3, abs=0.03)
    assert roll["ci95"][0] < -0.3 < roll["ci95"][1] and roll["ci95"][1] - roll["ci95"][0] < 0.1
    assert roll["improved"] == 20  # lower is better, every seed
    drift = p["metrics"]["heading_drift_deg"]  # compared by magnitude
    assert drift["mean"] == pytest.approx(5.0) and drift["improved"] == 0


def test_sweep_usage_errors(capsys):
    assert main(["sweep", "--grid", "colour=red"]) == 2
    assert main(["sweep", "--grid", "seed=1,2", "--pair", "feedback"]) == 2
    assert main(["sweep", "--grid", "stride=-1"]) == 2
    err = capsys.readouterr().err.splitlines()
    assert "unknown key 'colour'" in err[0]
    assert "--pair feedback: not a key of the grid" in err[1]
    assert "stride" in err[2]


@pytest.mark.parametrize(
    "grid, says",
    [
        (["seconds=1"], "at least 2 s"),
        (["seconds=1e6"], "up to 3600 s"),
        (["period=0"], "period"),
        (["period=13"], "period"),
        (["stepper=fast"], "stepper"),
        (["physics_dt=0"], "invalid simulation settings"),
        (["mu=-1"], "invalid simulation settings"),
        (["model=forward", "vx=0.05"], "forward model takes no velocity command"),
        (["controller=firmware", "feedback=0"], "image's parameters"),
        (["seed=1..1000000"], "1,000,000 runs, more than --max-runs 10,000"),
        (["pose_stride=0.9"], "X:Y expected"),
        (["pose_stride=0.9:0.9", "pose_stride_x=1"], "give one or the other"),
        (["pose_stride=3:1", "pose=1"], "pose_stride_x must be in (0, 2]"),
    ],
)
def test_every_run_is_checked_before_any_work(capsys, monkeypatch, grid, says):
    """Each run by the walk's own rules, and the grid's size, before a cluster starts:
    exit 2 with the reason (these used to start the cluster and fail every run, exit 1,
    or validate for minutes and submit a million tasks)."""
    monkeypatch.setattr(Engine, "__enter__", lambda self: pytest.fail("a cluster was started"))
    argv = ["sweep", "--out", ""] + [a for g in grid for a in ("--grid", g)]
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert says in err and err.count("\n") == 1, err


def test_pairing_on_one_value_is_refused_up_front(capsys):
    assert main(["sweep", "--grid", "seed=1,2", "--grid", "feedback=1", "--pair", "feedback"]) == 2
    assert "gives it one value" in capsys.readouterr().err


def test_a_scheduler_address_that_is_no_scheduler_fails_in_bounded_time(monkeypatch, capsys):
    """An HTTP server on the loopback (the slip of giving the dashboard's port): the sweep
    gives up within its bound (10 s; 1 s injected here) with one line naming the address,
    exit 2 (it hung for good: Dask's handshake waits without a timeout)."""
    from hexapod.experiments import engine

    monkeypatch.setattr(engine, "CONNECT_S", 1.0)

    class Quiet(http.server.BaseHTTPRequestHandler):
        def log_message(self, *args):
            pass

    server = http.server.ThreadingHTTPServer(("127.0.0.1", 0), Quiet)
    threading.Thread(target=server.serve_forever, daemon=True).start()
    address = f"tcp://127.0.0.1:{server.server_address[1]}"
    try:
        t0 = time.monotonic()
        code = main(["sweep", "--grid", "seed=1", "--scheduler", address, "--out", ""])
        took = time.monotonic() - t0
    finally:
        server.shutdown()
    err = capsys.readouterr().err
    errors = [line for line in err.splitlines() if "error" in line]
    assert code == 2 and len(errors) == 1, err
    assert address in errors[0] and "8787" in errors[0] and "within 1 s" in errors[0]
    assert took < 10


def test_no_metric_shares_a_name_with_a_setting():
    """runs.csv and the --json rows put a run's settings and metrics side by side: a
    metric named like a key (the window's length was `seconds`) overwrote the setting.
    The names are the recorded walks' (test_golden_walks holds them to the live ones)."""
    from hexapod.experiments.config import KEYS

    record = json.loads((Path(__file__).parent / "golden" / "walks.json").read_text())
    names = {k for case in record.values() for k in case["metrics"]}
    assert "forward_distance_m" in names and sorted(names & set(KEYS)) == []
