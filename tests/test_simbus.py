"""The simulated robot on the servo bus (docs/bus.md): lockstep (one control period per
goal SYNC_WRITE, nothing by wall time), the host controller walking it over the bus as far
as over the direct loop, faults seen in the simulation, and DynamixelSDK reading it."""

import time
from contextlib import contextmanager

import numpy as np
import pytest

from hexapod import Params
from hexapod.bus import tables
from hexapod.bus.emulator import EmulatorProcess
from hexapod.bus.master import BusTimeout, ServoBus
from hexapod.bus.sim_servos import SimServos
from hexapod.sim import SimRobot, Terrain
from hexapod.walks import Walk, run_walk

P = Params()
CARRIED = (P.total_mass - 6 * P.foot_mass) * P.gravity
TAB = tables.TABLES[1]


@contextmanager
def on_the_bus():
    """(sim, bus, goals): the standing robot on a SimServos, torque on, its goals."""
    robot = SimRobot(P, Terrain())
    sim = SimServos(robot).start()
    try:
        with ServoBus(sim.path, timeout=0.5) as bus:
            bus.sync_write_int(TAB.torque_enable, dict.fromkeys(range(1, 20), 1))
            yield sim, bus, {i: sim.devices[i].get(TAB.goal_position) for i in range(1, 20)}
    finally:
        sim.stop()
        robot.close()


def drive(delay_s, cycles=40):
    """Goals swinging one joint, with a pause of delay_s before each cycle; the truth."""
    with on_the_bus() as (sim, bus, goals):
        for k in range(cycles):
            time.sleep(delay_s)
            goals[2] = 560 + (k % 10) * 4
            bus.sync_write_int(TAB.goal_position, goals)
            bus.read(
                tables.NODE_ID, tables.NODE_SENSORS.addr, tables.NODE_SENSORS.size
            )  # reads: no step
            bus.read_int(5, TAB.present_position)
        assert sim.frames == cycles
        return sim.truth_log()


def test_lockstep_a_slow_master_walks_the_same_walk():
    fast, slow = drive(0.0), drive(0.03)
    for k in ("body", "joints", "forces"):
        assert np.array_equal(fast[k], slow[k]), k
    assert np.ptp(fast["joints"][:, 1]) > 0.05  # the goals moved the simulated joint


def test_standing_on_the_bus_the_node_reports_the_weight():
    """Frame 0 is the robot as built (springs unloaded); 50 cycles later it stands."""
    with on_the_bus() as (sim, bus, goals):
        for _ in range(50):  # one second standing
            bus.sync_write_int(TAB.goal_position, goals)
        seen = [
            bus.read(tables.NODE_ID, tables.NODE_SENSORS.addr, tables.NODE_SENSORS.size)
            for _ in range(3)
        ]  # reads alone do not move time: the same answers
        assert seen[0] == seen[1] == seen[2] and sim.frames == 50
        f, rpy, ir = tables.decode_sensors(seen[0])
        assert ir is None  # no obstacles: no IR sensors in the simulation
        assert sum(f) == pytest.approx(CARRIED, rel=0.02) and max(map(abs, rpy)) < 0.01
        pos = bus.read_int(2, TAB.present_position)
        assert abs(pos - 512 - sim.robot.targets[1] * TAB.ticks_per_rad()) <= 1


def test_over_the_bus_walks_as_far_as_the_direct_loop(walked):
    """The walks of tests/golden_walks.py's host-flat-p4 and bus-flat-p4 cases."""
    host = walked(Walk(period=4, seconds=3.0))[1]
    log, bus = walked(Walk(period=4, seconds=3.0, controller="bus"))
    assert bus["forward_distance_m"] == pytest.approx(host["forward_distance_m"], rel=0.03)
    assert bus["bus"]["frames"] == 150 and bus["bus"]["master_timeouts"] == 0
    assert bus["bus"]["packets"] >= 3 * 150 and not bus["fell"]


def test_an_overheating_servo_goes_limp_in_the_simulation():
    """BusRobot cuts the torque of the servo that reports overheating (RF femur, ID 2):
    the simulated joint no longer follows its target, the RF foot carries little."""
    log, m = run_walk(Walk(period=5, seconds=4, controller="bus", faults={"overheat": [2]}))
    lag = np.degrees(np.abs(log["joints_target"] - log["joints_sim"])[100:]).mean(axis=0)
    assert lag[1] > 30 and np.delete(lag, 1).max() < 5  # measured: 77 deg, others <= 2.7
    assert m["duty_factor"][0] < 0.5 < min(m["duty_factor"][1:])  # 0.35; 0.82 unharmed
    assert not m["fell"]


def test_a_silent_sensor_node_flags_every_reading(monkeypatch):
    monkeypatch.setattr("hexapod.walks.bus.REPLY_TIMEOUT_S", 0.005)  # the node's cost, 10x less
    log, m = run_walk(Walk(period=5, seconds=1.6, controller="bus", faults={"node-silent": True}))
    assert np.isnan(log["forces"]).all()
    assert (log["flags"] & 2).all()  # FLAG_SENSOR_REJECTED, every step
    assert m["bus"]["master_timeouts"] >= len(log["t"]) and not m["fell"]


@pytest.mark.serial  # a separate process's replies, on a timeout
def test_emulate_sim_keeps_the_gap_rule_for_its_clients():
    """A stray partial header, then pings: every ping is answered (without the gap rule
    the header swallowed the packets after it: 42 of 50 went unanswered)."""
    with EmulatorProcess(1, args=["--sim"]) as emu:
        with ServoBus(emu.path, protocol=1, timeout=0.05, retries=0) as bus:
            bus.ser.write(b"\xff\xff\x03")  # a header, an ID, then nothing
            time.sleep(0.05)  # well past the gap
            answered = 0
            for _ in range(50):
                try:
                    bus.ping(3)
                    answered += 1
                except BusTimeout:
                    pass
    assert answered == 50


@pytest.mark.serial  # a separate process's replies, on a timeout
def test_sdk_reads_the_simulated_robot():
    sdk = pytest.importorskip("dynamixel_sdk")
    tab = TAB
    with EmulatorProcess(1, args=["--sim"]) as emu:
        port = sdk.PortHandler(emu.path)
        assert port.openPort()
        ph = sdk.PacketHandler(1.0)
        try:
            pos = [ph.read2ByteTxRx(port, i, tab.present_position.addr) for i in range(1, 20)]
            assert all(comm == 0 and err == 0 for _, comm, err in pos)
            robot_pose = SimRobot(P, Terrain())
            want = 512 + robot_pose.offset * tab.ticks_per_rad()
            robot_pose.close()
            assert np.abs(np.array([p for p, _, _ in pos]) - want).max() <= 2
            torque = sdk.GroupSyncWrite(port, ph, tab.torque_enable.addr, 1)
            goals = sdk.GroupSyncWrite(port, ph, tab.goal_position.addr, 2)
            for i, (p, _, _) in enumerate(pos, 1):
                torque.addParam(i, [1])
                goals.addParam(i, list(p.to_bytes(2, "little")))
            assert torque.txPacket() == sdk.COMM_SUCCESS
            for _ in range(50):  # the SDK's control cycles move the simulation: 1 s
                assert goals.txPacket() == sdk.COMM_SUCCESS
            for _ in range(100):  # the SDK's short timeout: the 50 cycles take a while
                data, comm, err = ph.readTxRx(port, tables.NODE_ID, tables.NODE_FORCES.addr, 12)
                if comm == sdk.COMM_SUCCESS:
                    break
            assert comm == 0 and err == 0
            forces = np.frombuffer(bytes(data), "<i2") * 0.01
            assert forces.sum() == pytest.approx(CARRIED, rel=0.05)
        finally:
            port.closePort()
