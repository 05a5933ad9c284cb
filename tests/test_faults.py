"""Faults, as an unlucky user and a hostile input meet them, with real processes: the
emulator in its own process on a pseudo-terminal, `hexapod bench` as a subprocess,
signals sent to its PID, the port pulled away. Whatever happens, the servos end with
their torque off (read back from the emulator) and the user sees no traceback."""

import json
import os
import shutil
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

import pytest

from hexapod.bus import calibration, tables
from hexapod.bus.emulator import Emulator, EmulatorProcess
from hexapod.bus.master import BusClosed, BusTimeout, ServoBus
from hexapod.reference import dxl

# the bus tests run alone (the serial marker): the bench pings with 20 ms timeouts and a
# loaded core makes a servo 'not answer'
SERIAL = pytest.mark.serial

HEXAPOD = [sys.executable, "-m", "hexapod.cli"]


@pytest.fixture(params=[1, 2], ids=["P1", "P2"])
def proto(request):
    return request.param


def powered(port, proto):
    """IDs of the 19 servos whose torque is on, read back over the bus."""
    tab = tables.TABLES[proto]
    with ServoBus(port, protocol=proto, timeout=0.05, retries=3) as bus:
        return [i for i in range(1, 20) if bus.read_int(i, tab.torque_enable)]


def start_bench(port, proto, *extra):
    p = subprocess.Popen(
        HEXAPOD
        + [
            "bench",
            "--port",
            port,
            "--protocol",
            str(proto),
            "--seconds",
            "60",
            "--ramp",
            "0.2",
            *extra,
        ],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    line = p.stderr.readline()  # "torque on (ramp ...)" once every servo answered
    assert line.startswith("torque on"), line + p.stderr.read()
    time.sleep(0.6)  # the ramp is done: the controller is walking
    return p


def finish(p):
    out, err = p.communicate(timeout=20)
    assert "Traceback" not in err, err
    return p.returncode, err


@SERIAL
@pytest.mark.parametrize(
    "how", ["SIGTERM", "SIGHUP", "double SIGINT", "SIGINT, then SIGINT during the clean-up"]
)
def test_bench_ends_with_every_servo_off_on_any_signal(proto, how):
    with EmulatorProcess(proto) as em:
        p = start_bench(em.path, proto)
        assert len(powered_while_running(em, p)) == 19
        if how == "double SIGINT":  # microseconds apart
            os.kill(p.pid, signal.SIGINT)
            os.kill(p.pid, signal.SIGINT)
            sig = signal.SIGINT
        elif how.startswith("SIGINT, then"):
            os.kill(p.pid, signal.SIGINT)
            time.sleep(0.01)  # inside the pause between the two torque-off broadcasts
            os.kill(p.pid, signal.SIGINT)
            sig = signal.SIGINT
        else:
            sig = getattr(signal, how)
            os.kill(p.pid, sig)
        code, err = finish(p)
        assert code == 128 + sig, err
        assert f"stopped by {signal.Signals(sig).name}" in err
        assert "torque off, verified on all 19 servos" in err
        assert powered(em.path, proto) == []


def powered_while_running(em, p):
    """The torque state the bench left on (it is running: its traffic and ours share the
    line, so read after stopping it with SIGSTOP and resume it)."""
    p.send_signal(signal.SIGSTOP)
    try:
        time.sleep(0.05)
        return powered(em.path, em.protocol)
    finally:
        p.send_signal(signal.SIGCONT)


@SERIAL
def test_bench_survives_an_unplugged_adapter(proto, tmp_path):
    """The port dies mid-walk (the adapter out and back in, under the same link name, as
    udev's /dev/serial/by-id): bench says so in one line, opens the port again, turns
    every servo off and verifies it."""
    link = str(tmp_path / "ttyHEX")
    with EmulatorProcess(proto, link=link) as em:
        p = start_bench(link, proto)
        em.unplug()
        code, err = finish(p)
        assert code == 1
        assert "error: port lost" in err and "torque off, verified on all 19 servos" in err
        assert powered(link, proto) == []


@SERIAL
def test_bench_port_gone_for_good(proto, tmp_path):
    """The adapter out for good: its link goes with it (udev), then the port dies. (By
    the bare /dev/pts path, another test's emulator could get the same number and
    answer for it.)"""
    link = tmp_path / "ttyHEX"
    with EmulatorProcess(proto, link=link) as em:
        p = start_bench(str(link), proto)
        link.unlink()
        em.proc.kill()
        code, err = finish(p)
    assert code == 1
    lines = err.strip().splitlines()
    assert lines[0].startswith("error: port lost")
    assert "not verified: servo(s) [1, 2" in lines[-1]


@SERIAL
def test_bench_fails_when_most_servo_reads_fail():
    """Servos that answered at the start fall silent (their reply line broken, they still
    listen): the run is a failure, said so, the torque-off reaches them, and bench says
    it could not verify it."""
    with Emulator(1) as em:
        p = subprocess.Popen(
            HEXAPOD + ["bench", "--port", em.path, "--seconds", "1", "--ramp", "0"],
            stdout=subprocess.PIPE,
            stderr=subprocess.PIPE,
            text=True,
        )
        assert p.stderr.readline().startswith("torque on")
        em.faults.missing = set(range(1, 20))
        code, err = finish(p)
        em.faults.missing = set()
        assert code == 1 and "servo reads failed" in err, err
        assert "not verified: servo(s) [1, 2, 3" in err
        assert powered(em.path, 1) == []


@SERIAL
def test_bench_on_the_wrong_protocol_fails_before_torque():
    with EmulatorProcess(1) as em:
        r = subprocess.run(
            HEXAPOD + ["bench", "--port", em.path, "--protocol", "2", "--seconds", "2"],
            capture_output=True,
            text=True,
            timeout=30,
        )
        assert r.returncode == 1 and "Traceback" not in r.stderr
        assert "do not answer (protocol 2" in r.stderr
        assert "torque on" not in r.stderr
        assert powered(em.path, 1) == []


@SERIAL
def test_bus_scan_keeps_what_it_found_when_the_port_goes():
    with EmulatorProcess(1) as em:
        p = subprocess.Popen(
            HEXAPOD + ["bus", "scan", "--port", em.path, "--timeout", "0.05", "--last", "120"],
            stdout=subprocess.PIPE,
            stderr=subprocess.PIPE,
            text=True,
        )
        first = [p.stdout.readline() for _ in range(19)]  # IDs 1..19 answer at once
        em.proc.kill()
        out, err = p.communicate(timeout=30)
    assert p.returncode == 1 and "Traceback" not in err
    assert [int(line.split()[1]) for line in first] == list(range(1, 20))
    assert "port is gone" in err and "device(s) found before" in err


# --- the master ---------------------------------------------------------------------
@SERIAL
def test_two_programs_on_one_port_do_not_crash_the_master(proto):
    """The other program takes some of our replies: we see timeouts, never a crash."""
    with EmulatorProcess(proto) as em:
        errors = []

        def client():
            try:
                with ServoBus(em.path, protocol=proto, timeout=0.01, retries=0) as bus:
                    for _ in range(150):
                        try:
                            bus.ping(3)
                        except BusTimeout:
                            pass
            except Exception as e:  # noqa: BLE001 - what the test is about
                errors.append(repr(e))

        threads = [threading.Thread(target=client) for _ in range(2)]
        for t in threads:
            t.start()
        for t in threads:
            t.join()
        assert errors == []


@SERIAL
def test_master_rejects_what_cannot_work(proto):
    with Emulator(proto) as em:
        for bad in (float("nan"), float("inf"), 0, -1):
            with pytest.raises(ValueError, match="timeout"):
                ServoBus(em.path, protocol=proto, timeout=bad)
        with ServoBus(em.path, protocol=proto, timeout=0.02) as bus:
            if proto == 2:
                with pytest.raises(ValueError, match="repeat"):
                    bus.sync_read(tables.XM430.present_position.addr, 4, [3, 3])
            # the foot-sensor node never answers writes: no wait for a status
            t0 = time.monotonic()
            bus.write_int(tables.NODE_ID, tables.NODE_RETURN_DELAY, 3)
            assert time.monotonic() - t0 < 0.015
            assert bus.read_int(tables.NODE_ID, tables.NODE_RETURN_DELAY) == 3
            assert bus.stats["timeouts"] == 0
    cal = calibration.default(proto)
    joints = list(cal.joints)
    joints[4] = joints[4].__class__(**{**joints[4].__dict__, "servo_id": tables.NODE_ID})
    with pytest.raises(ValueError, match="foot-sensor node"):
        calibration.Calibration(proto, tuple(joints))


@SERIAL
def test_lost_port_is_bus_closed_from_every_call(proto):
    em = Emulator(proto).start()
    bus = ServoBus(em.path, protocol=proto)
    assert bus.ping(1) is not None
    em.stop()
    tab = tables.TABLES[proto]
    for call in (
        lambda: bus.ping(1),
        lambda: bus.read(1, 0, 2),
        lambda: bus.write(dxl.BROADCAST, tab.torque_enable.addr, b"\0"),
        lambda: bus.sync_write_int(tab.goal_position, {1: tab.centre}),
        lambda: list(bus.scan(range(3))),
    ):
        with pytest.raises(BusClosed):
            call()
    bus.close()


# --- the emulator -------------------------------------------------------------------
def raw(em, data, wait=0.1):
    """Write bytes to the emulator's port as one write; what came back."""
    import select

    fd = os.open(em.path, os.O_RDWR | os.O_NOCTTY | os.O_NONBLOCK)
    try:
        import tty

        tty.setraw(fd)
        os.write(fd, data)
        got, deadline = b"", time.monotonic() + wait
        while time.monotonic() < deadline:
            if select.select([fd], [], [], 0.01)[0]:
                got += os.read(fd, 4096)
        return got
    finally:
        os.close(fd)


@SERIAL
def test_emulator_serves_each_packet_of_a_write_on_its_own(proto):
    """A short READ and a short WRITE get the protocol's error status; the good PING in
    the same write is answered all the same."""
    P2 = proto == 2
    short_read = dxl.encode(proto, 4, dxl.READ, b"\x24")  # address, no length
    short_write = dxl.encode(proto, 5, dxl.WRITE, b"\x18" + (b"\x00" if P2 else b""))
    with Emulator(proto) as em:
        got = dxl.Decoder(proto).feed(raw(em, short_read + short_write + dxl.ping(proto, 6)))
    by_id = {p.id: p for p in got}
    assert sorted(by_id) == [4, 5, 6]
    for i in (4, 5):
        err = by_id[i].error if P2 else by_id[i].inst
        assert err == (5 if P2 else 1 << 6), tables.error_names(proto, err)  # length / instruction
    assert (by_id[6].error if P2 else by_id[6].inst) == 0


@SERIAL
def test_a_stray_header_costs_no_reply(proto):
    """A client leaves half a header behind (it announces a long packet); the next client
    is answered from its first request on: the emulator's decoder drops bytes that
    silence separates from the rest."""
    stray = b"\xff\xff\x05\xff" if proto == 1 else b"\xff\xff\xfd\x00\x05\xe0\x01"
    with Emulator(proto) as em:
        raw(em, stray, wait=0.0)
        time.sleep(0.03)
        with ServoBus(em.path, protocol=proto, timeout=0.02, retries=0) as bus:
            for _ in range(40):
                assert len(bus.read(7, tables.TABLES[proto].present_position.addr, 2)) == 2
        assert em.decoder.gaps == 1


# --- the command line ---------------------------------------------------------------
BAD = [
    (["bus", "scan", "--port", "/dev/null", "--timeout", "0"], "--timeout"),
    (["bus", "scan", "--port", "/dev/null", "--timeout", "nan"], "--timeout"),
    (["bus", "scan", "--port", "/dev/null", "--timeout", "inf"], "--timeout"),
    (["bus", "scan", "--port", "/dev/null", "--first", "-1"], "--first"),
    (["bus", "scan", "--port", "/dev/null", "--last", "255"], "--last"),
    (["bus", "scan", "--port", "/dev/null", "--first", "9", "--last", "3"], "--first 9"),
    (["bench", "--port", "/dev/null", "--seconds", "-1"], "--seconds"),
    (["bench", "--port", "/dev/null", "--seconds", "nan"], "--seconds"),
    (["bench", "--port", "/dev/null", "--seconds", "inf"], "--seconds"),
    (["bench", "--port", "/dev/null", "--ramp", "-1"], "--ramp"),
    (["gaits", "--steps", "0"], "--steps"),
    (["gaits", "--steps", "1e8"], "--steps"),
    (["gaits", "--period", "13"], "--period"),
    (["walk", "--seconds", "inf"], "--seconds"),
    (["walk", "--terrain", "rough", "--seed", "-1"], "--seed"),
    (["walk", "--seconds", "x"], "--seconds"),
    (["experiment", "gaits", "--seeds", "0"], "--seeds"),
    (["firmware", "run", "--ticks", "0"], "--ticks"),
    (["emulate", "--baud", "0"], "--baud"),
]


def exit_code(argv):
    """What `hexapod argv` exits with (argparse exits, the commands return)."""
    from hexapod.cli import main

    try:
        return main(argv)
    except SystemExit as e:
        return e.code


@pytest.mark.parametrize("argv,names", BAD, ids=[" ".join(a) for a, _ in BAD])
def test_bad_arguments_one_line_exit_2(argv, names, capsys):
    assert exit_code(argv) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and names in err[0] and "error" in err[0], err


def test_walk_out_is_checked_before_the_walk(tmp_path, capsys, monkeypatch):
    import hexapod.walks
    from hexapod.cli import main

    def walked(*args, **kw):
        raise AssertionError("the walk ran before its --out was checked")

    monkeypatch.setattr(hexapod.walks, "run_walk", walked)  # refused before, not after
    f = tmp_path / "a-file"
    f.write_text("")
    assert main(["walk", "--seconds", "20", "--out", str(f)]) == 2
    assert "is not a directory" in capsys.readouterr().err


def bad_calibrations(tmp_path):
    good = json.loads(
        json.dumps({"protocol": 1, "joints": [j.__dict__ for j in calibration.default(1).joints]})
    )

    def variant(name, edit):
        d = json.loads(json.dumps(good))
        edit(d)
        path = tmp_path / f"{name}.json"
        path.write_text(json.dumps(d))
        return name, path

    truncated = tmp_path / "truncated.json"
    truncated.write_text(json.dumps(good)[:200])
    return [
        ("missing", tmp_path / "nope.json"),
        ("truncated", truncated),
        variant("inverted", lambda d: d["joints"][3].update(lo=1.0, hi=-1.0)),
        variant("missing joints", lambda d: d["joints"].pop(5)),
        variant("NaN", lambda d: d["joints"][0].update(hi=float("nan"))),
        variant("string", lambda d: d["joints"][2].update(zero="512")),
        variant("duplicate IDs", lambda d: d["joints"][1].update(servo_id=1)),
        variant("sensor node ID", lambda d: d["joints"][1].update(servo_id=100)),
        variant("swapped", lambda d: d["joints"].insert(0, d["joints"].pop(1))),
        variant("not a map", lambda d: d.update(joints=[1, 2])),
        variant("wrong protocol", lambda d: d.update(protocol=2)),
    ]


def test_bad_calibration_files_one_line_exit_2(tmp_path, capsys):
    from hexapod.cli import main

    for name, path in bad_calibrations(tmp_path):
        code = main(["bench", "--port", "/dev/null", "--calibration", str(path)])
        err = capsys.readouterr().err.strip().splitlines()
        assert code == 2 and len(err) == 1 and "--calibration" in err[0], (name, err)


def cpu_seconds(pid):
    """User + system CPU time of a running process (Linux /proc)."""
    fields = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")


def test_broken_pipe_and_ctrl_c_print_no_traceback():
    r = subprocess.run(
        " ".join(HEXAPOD) + " gaits --period 4 --out '' | head -1",
        shell=True,
        capture_output=True,
        text=True,
        timeout=60,
    )
    assert r.stderr == "" and r.stdout.startswith("p = 4"), (r.stdout, r.stderr)
    # SIGINT as a terminal gives it: a suite started in the background (`nohup ... &`)
    # runs with SIGINT ignored, and a child would inherit that and never see the signal
    p = subprocess.Popen(
        HEXAPOD + ["walk", "--seconds", "60", "--out", ""],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL),
    )
    # the signal once the walk is under way: after 2 s of the child's own CPU time (its
    # start-up takes under 1 s), not after a wall-clock guess a loaded machine can beat
    deadline = time.monotonic() + 60
    while cpu_seconds(p.pid) < 2.0 and time.monotonic() < deadline:
        time.sleep(0.1)
    p.send_signal(signal.SIGINT)
    out, err = p.communicate(timeout=30)
    assert p.returncode == 130 and err.strip().splitlines()[-1] == "interrupted", (
        p.returncode,
        err,
    )
    assert "Traceback" not in err


def qemu_running(marker):
    """PIDs of qemu-system-arm processes whose command line holds `marker`."""
    pids = []
    for d in os.listdir("/proc"):
        try:
            cmd = open(f"/proc/{d}/cmdline", "rb").read().split(b"\0")
        except OSError:  # not a process, or gone
            continue
        if cmd and cmd[0].endswith(b"qemu-system-arm") and any(marker in a for a in cmd):
            pids.append(int(d))
    return pids


@pytest.mark.skipif(
    shutil.which("arm-none-eabi-gcc") is None or shutil.which("qemu-system-arm") is None,
    reason="needs gcc-arm-none-eabi and qemu-system-arm (.ci/run installs them)",
)
@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGTERM, signal.SIGHUP], ids=str)
def test_a_firmware_walk_leaves_no_qemu_behind(sig):
    """However the command ends, QEMU ends with it (it used to live on, reparented to
    init, after Ctrl-C; after SIGTERM until its time limit)."""
    seconds = {signal.SIGINT: 41, signal.SIGTERM: 43, signal.SIGHUP: 47}[sig]
    marker = f"-t{seconds * 50}-fil".encode()  # this walk's image, no other test's
    p = subprocess.Popen(
        HEXAPOD + ["walk", "--controller", "firmware", "--seconds", str(seconds), "--out", ""],
        stdout=subprocess.DEVNULL,
        stderr=subprocess.PIPE,
        text=True,
        preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL),
    )
    deadline = time.monotonic() + 90  # the image is built first
    while not qemu_running(marker) and p.poll() is None and time.monotonic() < deadline:
        time.sleep(0.1)
    assert qemu_running(marker), "QEMU never started"
    p.send_signal(sig)
    _, err = p.communicate(timeout=30)
    assert p.returncode == 128 + sig and "Traceback" not in err, (p.returncode, err)
    deadline = time.monotonic() + 5
    while qemu_running(marker) and time.monotonic() < deadline:
        time.sleep(0.1)
    assert qemu_running(marker) == []


def descendants(pid):
    """PIDs of every process below pid (Linux /proc)."""
    parents = {}
    for d in filter(str.isdigit, os.listdir("/proc")):
        try:
            stat = Path(f"/proc/{d}/stat").read_text()
        except OSError:  # not a process, or gone
            continue
        parents[int(d)] = int(stat.rsplit(")", 1)[1].split()[1])
    out, todo = [], [pid]
    while todo:
        parent = todo.pop()
        kids = [c for c, ppid in parents.items() if ppid == parent]
        out += kids
        todo += kids
    return out


def alive(pid):
    try:
        return Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0] != "Z"
    except OSError:
        return False


@pytest.mark.parametrize(
    "argv",
    [
        ["sweep", "--grid", "seed=1..4", "--seconds", "40", "--out", ""],
        ["experiment", "feedback-rough", "--seeds", "3", "--seconds", "40"],
    ],
    ids=["sweep", "experiment"],
)
@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGTERM, signal.SIGHUP], ids=str)
def test_a_cluster_command_leaves_no_worker_behind(argv, sig, tmp_path):
    """A sweep or an experiment on its local Dask cluster: whatever ends the command,
    its worker processes (and their nanny and the scheduler's helpers) end with it."""
    out = [] if "--out" in argv else ["--out", str(tmp_path)]
    p = subprocess.Popen(
        HEXAPOD + argv + out + ["--workers", "2"],
        stdout=subprocess.DEVNULL,
        stderr=subprocess.PIPE,
        text=True,
        preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL),
    )
    deadline = time.monotonic() + 60  # workers up and walking: each has used CPU time
    kids = []
    while p.poll() is None and time.monotonic() < deadline:
        kids = descendants(p.pid)
        if len(kids) >= 2 and sum(cpu_seconds(k) for k in kids if alive(k)) > 3.0:
            break
        time.sleep(0.2)
    assert len(kids) >= 2, f"no workers started: {kids}"
    p.send_signal(sig)
    _, err = p.communicate(timeout=60)
    assert p.returncode == 128 + sig and "Traceback" not in err, (p.returncode, err)
    deadline = time.monotonic() + 10
    while any(alive(k) for k in kids) and time.monotonic() < deadline:
        time.sleep(0.1)
    assert [k for k in kids if alive(k)] == []


def test_debug_shows_the_traceback(monkeypatch, capsys):
    """An unexpected error: one line, or with HEXAPOD_DEBUG=1 (or --debug) the exception."""
    from hexapod import cli
    from hexapod.cli import gaits

    def broken(args):
        raise RuntimeError("something unforeseen")

    monkeypatch.setattr(gaits, "cmd_gaits", broken)
    assert cli.main(["gaits"]) == 1
    assert capsys.readouterr().err == (
        "hexapod gaits: error: something unforeseen (--debug shows the traceback)\n"
    )
    with pytest.raises(RuntimeError):
        cli.main(["--debug", "gaits"])
    monkeypatch.setenv("HEXAPOD_DEBUG", "1")
    with pytest.raises(RuntimeError):
        cli.main(["gaits"])


def test_firmware_without_tools_says_what_is_missing():
    r = subprocess.run(
        HEXAPOD + ["firmware", "size"],
        capture_output=True,
        text=True,
        env={**os.environ, "PATH": "/nonexistent"},
        timeout=60,
    )
    assert r.returncode == 1 and r.stderr.strip() == (
        "error: `make` not found: install make (and gcc-arm-none-eabi for the boards)"
    )


@pytest.mark.filterwarnings("ignore::pytest.PytestUnraisableExceptionWarning")  # the point
def test_a_signal_whose_exception_was_swallowed_still_ends_the_command(monkeypatch, capsys):
    """A signal handler's exception raised inside a garbage-collector callback is printed
    and dropped by Python (seen in CI: dask.distributed's gc callback ate a SIGTERM and
    the experiment ran on). The handler records it too: the command ends as stopped."""
    import gc

    from hexapod import cli
    from hexapod.cli import gaits

    def swallowed(phase, info):
        if phase == "start":
            cli._stop(signal.SIGTERM, None)  # the handler, run inside the callback

    def command(args):
        gc.callbacks.append(swallowed)
        try:
            gc.collect()  # "Exception ignored in ...": the Stopped is lost here
        finally:
            gc.callbacks.remove(swallowed)
        return 0

    monkeypatch.setattr(gaits, "cmd_gaits", command)
    assert cli.main(["gaits"]) == 128 + signal.SIGTERM
    assert capsys.readouterr().err.endswith("hexapod gaits: stopped by SIGTERM\n")


def test_the_engine_acts_on_a_signal_recorded_before_it_waited():
    from hexapod.bus.signals import Stopped, record
    from hexapod.experiments.engine import _signals_at_safe_points

    record(signal.SIGHUP)
    with pytest.raises(Stopped), _signals_at_safe_points() as check:
        check()
