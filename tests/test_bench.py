"""The bench's safety sequence as a library call (hexapod.bus.bench.run_bench), on the
emulated bus in this process: it walks and ends with every servo's torque read back off;
a servo that does not answer stops it before any torque goes on. The same sequence under
signals and lost ports, as a command, is tests/test_faults.py's."""

import numpy as np
import pytest

from hexapod.bus import calibration, tables
from hexapod.bus.bench import run_bench
from hexapod.bus.emulator import Emulator, Faults
from hexapod.bus.master import ServoBus

pytestmark = pytest.mark.serial  # the servos are pinged with a 20 ms timeout


def bench(faults=None, seconds=0.3):
    lines = []
    with Emulator(1, faults=faults) as emu:
        bus = ServoBus(emu.path, protocol=1, timeout=0.02)
        report = run_bench(bus, calibration.default(1), 4, seconds, 0.0, say=lines.append)
        torque = [emu.devices[i].get(tables.RX28.torque_enable) for i in range(1, 20)]
    return report, lines, torque


def test_a_bench_run_walks_and_ends_with_the_torque_verified_off():
    report, lines, torque = bench()
    assert report.ok and report.signum is None and report.exit_code == 0
    assert report.torque.safe and len(report.torque.off) == 19
    assert torque == [0] * 19  # the emulated servos themselves
    assert lines[0].startswith("torque on") and "15 ticks" in lines[1]
    assert lines[-1] == "torque off, verified on all 19 servos"


def test_a_missing_servo_stops_the_bench_before_any_torque():
    report, lines, torque = bench(Faults(missing={7}))
    assert not report.ok and report.exit_code == 1
    assert not any(line.startswith("torque on") for line in lines)
    assert "servo(s) [7] do not answer" in lines[0]
    assert report.torque.unknown == [7] and torque == [0] * 19


@pytest.mark.parametrize("missing", [None, {7}])
def test_the_bench_log_holds_what_was_walked_however_it_ended(tmp_path, missing):
    """walked to the end: every step; stopped before the first (a servo missing): an
    MCAP file all the same, with the bus's counts and how it ended."""
    import json

    from mcap.reader import make_reader

    from hexapod.mcap_log import read_log

    path = str(tmp_path / "bench.mcap")
    lines = []
    with Emulator(1, faults=Faults(missing=missing) if missing else None) as emu:
        bus = ServoBus(emu.path, protocol=1, timeout=0.02)
        report = run_bench(
            bus, calibration.default(1), 4, 0.3, 0.0, say=lines.append, log_path=path
        )
    log, meta = read_log(path)
    assert meta == {"bench": {"period": 4, "seconds": 0.3}}
    with open(path, "rb") as f:
        [(_, _, message)] = list(make_reader(f).iter_messages(topics=["/bench"]))
    record = json.loads(message.data)
    assert record["ok"] == report.ok and record["bus"]["sent"] > 0
    if missing:
        assert log == {} and lines[-1] == f"log: {path} (0 steps)"
    else:
        assert len(log["t"]) == 15 and log["joints_measured"].shape == (15, 19)
        # the first step comes before the first reading (NaN: none); no truth on servos
        assert np.isfinite(log["forces"][1:]).all() and np.isnan(log["body"]).all()


def test_a_servo_that_restarts_on_the_bench_is_found_and_its_torque_switched_on_again():
    """Servo 5 restarts (a brownout: torque off, RAM defaults) 0.4 s into the run: the
    master's reads of half the servos a tick find it torque-off within two ticks and
    switch it on; the run is good (exit 0), says so, and ends with every torque off,
    verified."""
    report, lines, torque = bench(Faults(brownouts={5: 0.4}), seconds=1.5)
    assert report.ok and report.exit_code == 0
    assert "servos restarted (a brownout?), torque on again: [5]" in lines[1]
    assert lines[-1] == "torque off, verified on all 19 servos" and torque == [0] * 19


def test_a_servo_reset_to_factory_id_on_the_bench_is_lost_and_the_run_fails():
    """Servo 5 comes back as ID 1 at 57600 baud 0.4 s into the run (its EEPROM reset by
    a brownout): silent on the bus, its leg limp. The run fails (exit 1) and says which
    servo stopped answering; every other servo's torque off, verified; 5's not."""
    report, lines, torque = bench(Faults(resets={5: 0.4}), seconds=1.0)
    assert not report.ok and report.exit_code == 1
    assert any("error: servo(s) [5] stopped answering" in line for line in lines)
    assert report.torque.unknown == [5] and len(report.torque.off) == 18
    assert torque == [0] * 19  # the reset left it off
