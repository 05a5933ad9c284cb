"""The servo bus: the emulator against ROBOTIS' DynamixelSDK and against our ServoBus,
in both protocols; faults; the foot-sensor node's one table; BusRobot."""

import os
import re
import time
from pathlib import Path

import numpy as np
import pytest

from hexapod import Controller, Params
from hexapod.bus import calibration, tables
from hexapod.bus.emulator import Emulator, EmulatorProcess
from hexapod.bus.master import BusChecksumError, BusTimeout, ServoBus, ServoError
from hexapod.bus.robot import BusRobot
from hexapod.loop import control_loop

pytestmark = pytest.mark.serial  # reply timeouts and return delays measured: run alone

sdk = pytest.importorskip("dynamixel_sdk")
# The SDK's own default (16 ms latency timer, 34 ms per missing reply): on a loaded
# 2-core machine its 4 ms timeout with LATENCY_TIMER = 1 (as in bench/bus.py) is too
# tight for an emulator in another process.
sdk.port_handler.LATENCY_TIMER = 16
ROOT = Path(__file__).resolve().parent.parent


@pytest.fixture(params=[1, 2], ids=["P1", "P2"])
def emu(request):
    with Emulator(request.param) as em:
        yield em


@pytest.fixture(params=[1, 2], ids=["P1", "P2"])
def emu_process(request):
    """The SDK spins holding the GIL: give the emulator its own process."""
    with EmulatorProcess(request.param) as em:
        em.protocol = request.param
        yield em


def test_sdk_talks_to_the_emulator(emu_process):
    emu = emu_process
    proto, tab = emu.protocol, tables.TABLES[emu.protocol]
    port = sdk.PortHandler(emu.path)
    assert port.openPort()
    ph = sdk.PacketHandler(float(proto))
    try:
        model, comm, err = ph.ping(port, 1)
        assert comm == sdk.COMM_SUCCESS and err == 0 and model == tab.model
        _, comm, _ = ph.ping(port, 42)
        assert comm == sdk.COMM_RX_TIMEOUT
        val, comm, err = ph.read2ByteTxRx(port, 5, tab.model_number.addr)
        assert (val, comm, err) == (tab.model, 0, 0)
        assert ph.write1ByteTxRx(port, 5, tab.torque_enable.addr, 1) == (0, 0)
        gsw = sdk.GroupSyncWrite(port, ph, tab.goal_position.addr, tab.goal_position.size)
        for i in range(1, 20):
            gsw.addParam(i, list((tab.centre + 7 * i).to_bytes(tab.goal_position.size, "little")))
        assert gsw.txPacket() == sdk.COMM_SUCCESS
        # SYNC_WRITE has no reply: synchronise with a read before checking its effect
        val, comm, _ = ph.read2ByteTxRx(port, 9, tab.goal_position.addr)
        assert comm == 0 and val == tab.centre + 63
        gbr = sdk.GroupBulkRead(port, ph)
        gbr.addParam(3, tab.goal_position.addr, 2)
        gbr.addParam(tables.NODE_ID, tables.NODE_MODEL_NUMBER.addr, 2)
        if proto == 1:  # SDK bug: GroupBulkRead.txPacket passes an extra argument in P1
            gbr.makeParam()
            assert ph.bulkReadTx(port, gbr.param, 6) == 0 and gbr.rxPacket() == 0
        else:
            assert gbr.txRxPacket() == sdk.COMM_SUCCESS
        assert gbr.getData(3, tab.goal_position.addr, 2) == tab.centre + 21
        assert gbr.getData(tables.NODE_ID, tables.NODE_MODEL_NUMBER.addr, 2) == tables.NODE_MODEL
        if proto == 2:
            gsr = sdk.GroupSyncRead(port, ph, tab.goal_position.addr, 4)
            for i in (2, 4, 6):
                gsr.addParam(i)
            assert gsr.txRxPacket() == sdk.COMM_SUCCESS
            assert [gsr.getData(i, tab.goal_position.addr, 4) for i in (2, 4, 6)] == [
                tab.centre + 14,
                tab.centre + 28,
                tab.centre + 42,
            ]
    finally:
        port.closePort()


def test_servobus_against_the_emulator(emu):
    proto, tab = emu.protocol, tables.TABLES[emu.protocol]
    with ServoBus(emu.path, protocol=proto) as bus:
        assert bus.ping(1) == tab.model and bus.ping(tables.NODE_ID) == tables.NODE_MODEL
        assert [i for i, _ in bus.scan(range(0, 22))] == list(range(1, 20))
        bus.write_int(2, tab.torque_enable, 1)
        bus.write_int(2, tab.goal_position, tab.centre + 60)
        time.sleep(0.15)
        assert abs(bus.read_int(2, tab.present_position) - (tab.centre + 60)) <= 2
        bus.sync_write_int(tab.goal_position, {i: tab.centre - i for i in range(1, 20)})
        got = bus.bulk_read([(4, tab.goal_position.addr, 2), (tables.NODE_ID, 24, 18)])
        assert int.from_bytes(got[4], "little") == tab.centre - 4 and len(got[tables.NODE_ID]) == 18
        if proto == 2:
            r = bus.sync_read(tab.goal_position.addr, 4, [7, 8])
            assert {k: int.from_bytes(v, "little") for k, v in r.items()} == {
                7: tab.centre - 7,
                8: tab.centre - 8,
            }


@pytest.mark.parametrize("proto", [1, 2], ids=["P1", "P2"])
def test_a_master_that_waits_for_each_status_never_collides(proto):
    """On the half-duplex wire (statuses after the servos' return delay, overlapping
    talkers garbled) ServoBus's requests each wait for their status: nothing collides,
    and the broadcast reads' statuses come one after another."""
    tab = tables.TABLES[proto]
    with Emulator(proto, half_duplex=True) as em, ServoBus(em.path, protocol=proto) as bus:
        assert [i for i, _ in bus.scan(range(1, 20))] == list(range(1, 20))
        for i in range(1, 20):
            bus.write_int(i, tab.torque_enable, 1)
        bus.sync_write_int(tab.goal_position, {i: tab.centre - i for i in range(1, 20)})
        got = bus.bulk_read([(i, tab.goal_position.addr, 2) for i in (4, 5, 6)])
        assert [int.from_bytes(got[i], "little") for i in (4, 5, 6)] == [
            tab.centre - i for i in (4, 5, 6)
        ]
        if proto == 2:
            assert len(bus.sync_read(tab.goal_position.addr, 4, list(range(1, 20)))) == 19
        assert all(em.devices[i].get(tab.torque_enable) == 1 for i in range(1, 20))
    assert em.stats["garbled"] == 0


def test_foot_node_sensor_registers(emu):
    ir = [0.123, np.nan, 0.04, 0.3, np.inf, -1.0]  # m; NaN, inf, <= 0: nothing
    emu.node.sensors([1.0, -2.5, 0.0, np.nan, 650.0, 4.2], [0.1, -0.2, 3.0], ir)
    with ServoBus(emu.path, protocol=emu.protocol) as bus:
        f, rpy, seen = tables.decode_sensors(
            bus.read(tables.NODE_ID, tables.NODE_SENSORS.addr, tables.NODE_SENSORS.size)
        )
    assert np.allclose(f, [1.0, -2.5, 0.0, np.nan, np.nan, 4.2], equal_nan=True)  # 650: range
    assert np.allclose(rpy, [0.1, -0.2, 3.0])
    assert np.array_equal(seen, [0.123, np.nan, 0.04, 0.3, np.nan, np.nan], equal_nan=True)
    emu.node.sensors([0.0] * 6, [0.0] * 3)  # no IR sensors: nothing, read as None
    with ServoBus(emu.path, protocol=emu.protocol) as bus:
        raw = bus.read(tables.NODE_ID, tables.NODE_SENSORS.addr, tables.NODE_SENSORS.size)
    assert tables.decode_sensors(raw)[2] is None


def test_the_node_answers_writes_only_once_told_to(emu):
    """Status return level 1 from power-on (docs/bus.md): a write to the node gets no
    status; with level 2 written, the next write gets one."""
    import select

    from hexapod import dxl

    fd = os.open(emu.path, os.O_RDWR | os.O_NOCTTY)

    def write_and_listen(item, value):
        os.write(fd, dxl.write(emu.protocol, tables.NODE_ID, item.addr, bytes([value])))
        got = b""
        while select.select([fd], [], [], 0.3)[0]:
            got += os.read(fd, 256)
        return got

    status = dxl.encode_status(emu.protocol, tables.NODE_ID, 0, b"")
    try:
        assert write_and_listen(tables.NODE_RETURN_DELAY, 0) == b""
        write_and_listen(tables.NODE_STATUS_RETURN_LEVEL, 2)
        assert write_and_listen(tables.NODE_RETURN_DELAY, 0) == status
    finally:
        os.close(fd)


def test_missing_servo_times_out_within_the_timeout(emu):
    emu.faults.missing.add(3)
    with ServoBus(emu.path, protocol=emu.protocol, timeout=0.03, retries=1) as bus:
        t0 = time.monotonic()
        with pytest.raises(BusTimeout, match=r"\[3\]"):
            bus.read(3, 0, 2)
        assert time.monotonic() - t0 < 2 * 0.03 + 0.25  # 2 attempts, margin for a busy host
        assert bus.ping(4) == tables.TABLES[emu.protocol].model  # the bus goes on


def test_corrupted_reply_is_detected_and_retried(emu):
    with ServoBus(emu.path, protocol=emu.protocol, retries=2) as bus:
        emu.faults.corrupt_next = 1
        assert bus.read(1, 0, 2)  # second attempt succeeds
        assert bus.stats["retries"] == 1 and emu.stats["corrupted"] == 1
        emu.faults.corrupt_next = 3
        with pytest.raises(BusChecksumError):
            bus.read(1, 0, 2)


def test_servo_errors_are_named(emu):
    proto, tab = emu.protocol, tables.TABLES[emu.protocol]
    with ServoBus(emu.path, protocol=proto) as bus:
        emu.faults.errors[5] = 1 << 2 if proto == 1 else 1 << 5  # overheating / overload
        with pytest.raises(ServoError) as e:
            bus.read(5, 0, 2)
        assert e.value.names == (["overheating"] if proto == 1 else ["hardware alert"])
        del emu.faults.errors[5]
        if proto == 2:  # the alert's cause stays in the hardware error status register
            assert bus.read_int(5, tab.hardware_error) == 1 << 5
            assert tables.P2_HARDWARE[5] == "overload"
        if proto == 1:  # an out-of-range goal: angle limit
            bus.write_int(6, tab.limit_high, 800)
            with pytest.raises(ServoError, match="angle limit"):
                bus.write_int(6, tab.goal_position, 900)


def test_emulator_survives_garbage(emu):
    rng = np.random.default_rng(0)
    fd = os.open(emu.path, os.O_RDWR | os.O_NOCTTY)
    try:
        for _ in range(50):
            os.write(fd, rng.integers(0, 256, 200, dtype=np.uint8).tobytes())
            os.write(fd, b"\xff\xff\xfd\x00\x01\xff\xff" + b"\xff" * 50)
    finally:
        os.close(fd)
    time.sleep(0.1)
    with ServoBus(emu.path, protocol=emu.protocol) as bus:
        assert bus.ping(1) == tables.TABLES[emu.protocol].model
    assert emu._thread.is_alive()


def test_node_table_has_one_definition():
    h = (ROOT / "csrc" / "footnode.h").read_text()

    def define(name):
        return int(re.search(rf"#define {name} (0x[0-9A-Fa-f]+|\d+)", h).group(1), 0)

    assert define("NODE_ID") == tables.NODE_ID and define("NODE_MODEL") == tables.NODE_MODEL
    assert define("NODE_ADDR_FORCES") == tables.NODE_FORCES.addr
    assert define("NODE_ADDR_RPY") == tables.NODE_RPY.addr
    assert define("NODE_ADDR_IR") == tables.NODE_IR.addr
    assert define("NODE_IR_NONE") == tables.IR_NONE
    assert define("NODE_SENSORS_LEN") == tables.NODE_SENSORS.size
    assert define("NODE_SIZE") == tables.NODE_SIZE
    assert define("NODE_STATUS_RETURN_DEFAULT") == tables.NODE_STATUS_RETURN_DEFAULT
    assert int(re.search(r"#define NODE_FORCE_NONE \((-\d+)\)", h).group(1)) == tables.FORCE_NONE
    assert float(re.search(r"#define NODE_FORCE_UNIT (\S+)", h).group(1)) == tables.FORCE_UNIT
    assert int(re.search(r"#define NODE_ANGLE_NONE \((-\d+)\)", h).group(1)) == tables.ANGLE_NONE
    assert float(re.search(r"#define NODE_ANGLE_UNIT (\S+)", h).group(1)) == tables.ANGLE_UNIT
    for name, item in [
        ("MODEL_NUMBER", tables.NODE_MODEL_NUMBER),
        ("FIRMWARE_VERSION", tables.NODE_FIRMWARE_VERSION),
        ("ID", tables.NODE_ID_ITEM),
        ("BAUD_RATE", tables.NODE_BAUD_RATE),
        ("RETURN_DELAY", tables.NODE_RETURN_DELAY),
        ("STATUS_RETURN_LEVEL", tables.NODE_STATUS_RETURN_LEVEL),
    ]:
        assert define(f"NODE_ADDR_{name}") == item.addr


def test_calibration_roundtrip_and_limits(tmp_path):
    cal = calibration.default(1)
    cal.save(tmp_path / "cal.json")
    assert calibration.Calibration.load(tmp_path / "cal.json") == cal
    ticks, clamped = cal.to_ticks([0.0] * 18 + [5.0])
    assert ticks[:18] == [512] * 18 and clamped == 1
    with pytest.raises(ValueError):
        cal.to_ticks([np.nan] * 19)
    (tmp_path / "bad.json").write_text('{"protocol": 1}')
    with pytest.raises(ValueError):
        calibration.Calibration.load(tmp_path / "bad.json")


def test_busrobot_runs_the_controller_and_leaves_torque_off(emu):
    tab = tables.TABLES[emu.protocol]
    load = Params().total_mass * Params().gravity / 6
    emu.node.sensors([load] * 6, [0.0, 0.0, 0.0])
    bus = ServoBus(emu.path, protocol=emu.protocol)
    robot = BusRobot(bus, calibration.default(emu.protocol), realtime=False)
    robot.start(ramp_s=0.05)
    assert all(d.get(tab.torque_enable) for i, d in emu.devices.items() if i != tables.NODE_ID)
    ctl = Controller(Params(), 4)
    interrupted = False
    try:
        steps = 0
        log = control_loop(ctl, robot, 60, progress=False)
        steps = len(log["t"])
        raise KeyboardInterrupt  # as Ctrl-C would
    except KeyboardInterrupt:
        interrupted = True
    finally:
        robot.close()
    assert interrupted and steps == 60
    time.sleep(0.05)
    assert not any(d.get(tab.torque_enable) for i, d in emu.devices.items() if i != tables.NODE_ID)
    assert np.allclose(log["forces"][1:], load, atol=0.01)  # the node's readings came through
    sent = [emu.devices[i].get(tab.goal_position) for i in range(1, 19)]
    want, _ = robot.cal.to_ticks(log["joints_target"][-1])
    assert sent == want[:18]
    bus.close()


def test_noisy_bus_never_hangs(emu):
    """Random corruption anywhere (header, length, data) and dropped replies: every
    call returns or raises a BusError within its bounded time."""
    from hexapod.bus.master import BusError

    emu.faults.corrupt_rate, emu.faults.drop_rate = 0.3, 0.1
    ok = failed = 0
    with ServoBus(emu.path, protocol=emu.protocol, timeout=0.02, retries=3) as bus:
        t0 = time.monotonic()
        for k in range(100):
            try:
                bus.read(1 + k % 19, 0, 2)
                ok += 1
            except BusError:
                failed += 1
        elapsed = time.monotonic() - t0
    assert ok + failed == 100 and ok > 80
    assert elapsed < 100 * 4 * 0.02 + 1.0


def test_echoing_adapter():
    with Emulator(1, echo=True) as em:
        with ServoBus(em.path, protocol=1, echo=True) as bus:
            assert bus.ping(7) == tables.RX28.model and len(bus.read(7, 36, 2)) == 2
            bus.write_int(7, tables.RX28.torque_enable, 1)
        with ServoBus(em.path, protocol=1, timeout=0.02, retries=0) as bus:
            # without the option the master still knows its own request when it hears it
            # (FF FF 07 02 01 would read as servo 7 reporting "input voltage")
            assert bus.ping(7) == tables.RX28.model and len(bus.read(7, 36, 2)) == 2
            assert bus.stats["echoes"] == 3 and bus.stats["retries"] == 0


def test_status_return_level(emu):
    tab = tables.TABLES[emu.protocol]
    with ServoBus(emu.path, protocol=emu.protocol, timeout=0.02, retries=0) as bus:
        bus.status_return_level = 1
        bus.write_int(3, tab.status_return_level, 1)  # answer PING and READ only
        bus.write_int(3, tab.torque_enable, 1)  # no wait for a status that never comes
        assert bus.read_int(3, tab.torque_enable) == 1
        bus.status_return_level = 2
        with pytest.raises(BusTimeout):  # a master expecting a status waits in vain
            bus.write_int(3, tab.torque_enable, 0)
        bus.status_return_level = 1
        bus.write_int(3, tab.status_return_level, 0)  # PING only
        with pytest.raises(BusTimeout):
            bus.read(3, 0, 2)
        assert bus.ping(3) == (tab.model if emu.protocol == 2 else None)  # P1: no model read


def test_a_late_reply_cannot_answer_the_next_request(emu):
    """A status that arrives after its request gave up (a slow servo, a retry) sits in
    the input; the master flushes it before the next request, so that request gets its
    own answer, not the stale one."""
    from hexapod.reference import dxl as R

    tab = tables.TABLES[emu.protocol]
    stale = R.encode_status(emu.protocol, 3, 0, (777).to_bytes(tab.present_position.size, "little"))
    with ServoBus(emu.path, protocol=emu.protocol, timeout=0.05, retries=0) as bus:
        real = bus.read_int(3, tab.present_position)
        assert real != 777
        os.write(emu.master, stale)  # the servo's late reply, already in our input
        time.sleep(0.05)
        assert bus.read_int(3, tab.present_position) == real


def test_a_missing_servo_costs_exactly_its_attempts(emu):
    """(retries + 1) x timeout: not less (a reply could still come), not twice that
    (the margin above is 250 ms, for a busy machine)."""
    with ServoBus(emu.path, protocol=emu.protocol, timeout=0.2, retries=1) as bus:
        t0 = time.monotonic()
        with pytest.raises(BusTimeout):
            bus.ping(42)
        elapsed = time.monotonic() - t0
        assert bus.stats["retries"] == 1 and bus.stats["sent"] == 2
    assert 0.4 <= elapsed < 0.65


def test_return_delay_is_in_2_us_units(emu):
    """Return delay 250 (RX-28 / XM430 units of 2 us) holds each reply 0.5 ms; 0 none.
    The waits are recorded, not timed (medians of round trips failed on a noisy machine:
    0.03 to 1.5 ms measured for the same 0.5)."""
    tab = tables.TABLES[emu.protocol]
    waits = []
    emu.sleep = waits.append
    with ServoBus(emu.path, protocol=emu.protocol, timeout=0.05) as bus:
        bus.write_int(5, tab.return_delay, 250)
        waits.clear()  # the write's own reply went out at the old delay
        for _ in range(3):
            bus.read(5, tab.present_position.addr, 2)
        assert waits == [pytest.approx(0.5e-3, rel=1e-12)] * 3
        bus.write_int(5, tab.return_delay, 0)
        waits.clear()
        bus.read(5, tab.present_position.addr, 2)
    assert waits == []


def test_calibration_sign_and_zero():
    """A joint mounted the other way round (sign -1) with its zero off centre: ticks
    and back, both directions."""
    cal = calibration.default(1)
    j = cal.joints[4]
    flipped = calibration.Joint(j.name, j.servo_id, 600, -1, j.lo, j.hi)
    cal = calibration.Calibration(1, cal.joints[:4] + (flipped,) + cal.joints[5:])
    k = tables.RX28.ticks_per_rad()
    ticks, _ = cal.to_ticks([0.0] * 4 + [0.3] + [0.0] * 14)
    assert ticks[4] == round(600 - 0.3 * k)
    assert cal.to_rad(j.servo_id, ticks[4]) == pytest.approx(0.3, abs=0.5 / k)
