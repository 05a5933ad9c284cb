"""The battery and the servos' supply (ours, docs/power.md): the pack's sag and charge,
the torque that follows the voltage, brownouts that leave a servo limp until its torque
is switched on again, and what the servo bus reports of it (present voltage, input
voltage error), as DynamixelSDK reads it."""

import math
import shutil

import numpy as np
import pytest

from hexapod import Params
from hexapod.bus import tables
from hexapod.bus.emulator import EmulatorProcess
from hexapod.bus.master import ServoBus
from hexapod.bus.sim_servos import SimServos
from hexapod.power import NORMAL, SAT, SITTING, WARNING, PowerGuard, PowerLimits, seated, standing
from hexapod.sim import SimConfig, SimRobot, Terrain
from hexapod.sim.battery import (
    BOARD_A,
    RX28_KT,
    RX28_STANDBY_A,
    V_TORQUE,
    Battery,
    Pack,
    open_circuit_v,
)
from hexapod.walks import Walk, run_walk

IDLE_A = 19 * RX28_STANDBY_A + BOARD_A


def test_the_pack_rests_at_its_cells_voltage_by_charge():
    assert open_circuit_v(4, 1.0) == pytest.approx(16.8)
    assert open_circuit_v(4, 0.0) == pytest.approx(4 * 3.27)
    assert open_circuit_v(3, 0.5) == pytest.approx(3 * 3.84)
    socs = np.linspace(0, 1, 101)
    assert np.all(np.diff([open_circuit_v(4, s) for s in socs]) >= 0)  # never rises as it drains


@pytest.mark.parametrize(
    "bad",
    [
        {"soc": 1.5},
        {"soc": math.nan},
        {"cells": 0},
        {"capacity_ah": 0.0},
        {"capacity_ah": math.nan},
        {"r_int_ohm": -0.1},
        {"brownout_v": math.nan},
    ],
)
def test_a_pack_that_cannot_be_is_refused(bad):
    with pytest.raises(ValueError, match="battery"):
        Pack(**bad)


def test_a_walk_on_a_pack_that_cannot_be_is_refused_before_it_runs():
    with pytest.raises(ValueError, match="battery state of charge"):
        Walk(config=SimConfig(battery=True, battery_soc=-0.1))
    with pytest.raises(ValueError, match="battery cells"):
        Walk(config=SimConfig(battery=True, battery_cells=0))


def test_the_draw_sags_the_pack_and_takes_its_charge():
    pack = Pack(soc=0.5, r_int_ohm=0.1, r_leg_ohm=0.2)
    b = Battery(pack)
    torques = np.zeros(19)
    torques[1] = 2 * RX28_KT  # one femur of the right front leg: 2 A more
    v = b.draw(torques, 0.02)
    current = IDLE_A + 2.0
    assert b.current == pytest.approx(current)
    assert b.soc == pytest.approx(0.5 - current * 0.02 / (3600 * 2.2))
    assert b.voltage == pytest.approx(open_circuit_v(4, b.soc) - current * 0.1)
    leg0 = 3 * RX28_STANDBY_A + 2.0
    assert v[:3] == pytest.approx(b.voltage - leg0 * 0.2)  # the loaded leg's branch
    assert v[3:18] == pytest.approx(b.voltage - 3 * RX28_STANDBY_A * 0.2)
    assert v[18] == b.voltage  # the backbone, on the board
    assert b.torque_scale() == pytest.approx(v / V_TORQUE)


def test_a_walk_on_a_battery_reports_it_and_without_one_nothing_changes(tmp_path):
    w = Walk(period=4, seconds=3.0, warmup=200, config=SimConfig(battery=True, battery_soc=0.3))
    log, m = run_walk(w)
    v, a, soc, cells = log["battery"].T
    assert (cells == 4).all() and (np.diff(soc) < 0).all()
    assert m["battery_min_v"] == v.min() < open_circuit_v(4, 0.3)
    assert m["battery_mean_a"] > 2 * IDLE_A  # a tripod carries its weight on its servos
    assert m["servo_resets"] == 0 and not m["fell"]
    assert m["battery_used_mah"] == pytest.approx(a.sum() * 0.02 / 3.6)
    plain, pm = run_walk(Walk(period=4, seconds=3.0, warmup=200))
    assert "battery" not in plain and "battery_min_v" not in pm


def brownout_robot():
    """A standing robot on a pack of 1.5 ohm (the default: 0.04) whose servos brown out
    below 14.5 V (the default: 7 V): taking the load of standing up sags it to 12.7 V;
    limp, the servos' standby current leaves it at 15.2 V."""
    robot = SimRobot(Params(), Terrain(), SimConfig(battery=True))
    robot.battery = Battery(Pack(r_int_ohm=1.5, brownout_v=14.5))
    return robot


def test_a_pack_too_weak_for_the_load_browns_the_servos_out_and_they_stay_limp():
    with brownout_robot() as robot:
        z0 = robot.body_position()[2]
        resets = np.zeros(19, int)
        for _ in range(100):
            robot.write_targets(robot.offset)
            robot.advance()
            resets += robot.reset_now
        # every servo restarts once, with its torque off, and the robot sinks onto its belly
        assert (resets == 1).all() and not robot.torque_on.any()
        assert robot.battery.current == pytest.approx(IDLE_A, abs=1e-3)
        assert robot.battery.voltage > 14.5
        assert robot.body_position()[2] < z0 - 0.03


def test_on_the_bus_a_brownout_is_a_servo_restarted_and_torque_on_brings_it_back():
    tab = tables.TABLES[1]
    with brownout_robot() as robot:
        sim = SimServos(robot).start()
        try:
            with ServoBus(sim.path, timeout=0.5) as bus:
                bus.sync_write_int(tab.torque_enable, dict.fromkeys(range(1, 20), 1))
                goals = {i: sim.devices[i].get(tab.goal_position) for i in range(1, 20)}
                for _ in range(20):
                    bus.sync_write_int(tab.goal_position, goals)
                    bus.read_int(1, tab.present_position)  # the cycle is done
                assert [bus.read_int(i, tab.torque_enable) for i in range(1, 20)] == [0] * 19
                robot.battery = Battery(Pack())  # a fresh pack
                bus.sync_write_int(tab.torque_enable, dict.fromkeys(range(1, 20), 1))
                bus.sync_write_int(tab.goal_position, goals)
                bus.read_int(1, tab.present_position)
                assert robot.torque_on.all()
                volts = bus.read_int(1, tab.present_voltage)
                assert volts == round(10 * sim.truth[-1]["servo_v"][0]) > 160
        finally:
            sim.stop()


@pytest.mark.serial  # a separate process's replies, on a timeout
@pytest.mark.parametrize("protocol", [1, 2])
def test_the_sdk_reads_present_voltage_and_the_input_voltage_error(protocol):
    """A full 4S pack: 16.8 V, within an RX-28's 12-18.5 V, above an XM430's 10-14.8 V,
    which flags its input voltage error (the alert bit; hardware error status bit 0)."""
    sdk = pytest.importorskip("dynamixel_sdk")
    tab = tables.TABLES[protocol]
    with EmulatorProcess(protocol, args=["--sim", "--battery"]) as emu:
        port = sdk.PortHandler(emu.path)
        assert port.openPort()
        ph = sdk.PacketHandler(float(protocol))
        try:
            read = ph.read1ByteTxRx if tab.present_voltage.size == 1 else ph.read2ByteTxRx
            for i in (1, 10, 19):
                volts, comm, err = read(port, i, tab.present_voltage.addr)
                assert comm == sdk.COMM_SUCCESS
                assert 166 <= volts <= 168  # 16.8 V less the standby draw's sag
                if protocol == 1:
                    assert err == 0
                else:
                    assert err & 0x80  # the alert bit
                    hw, comm, _ = ph.read1ByteTxRx(port, i, tab.hardware_error.addr)
                    assert comm == sdk.COMM_SUCCESS and hw & 1
        finally:
            port.closePort()


# --- the power guard (hexapod.power) --------------------------------------------------------
def test_the_guard_acts_on_a_level_held_not_on_a_dip_nor_on_no_reading():
    par = Params()
    g = PowerGuard(PowerLimits(), par)  # 4 cells: warning 14.4 V, critical 13.6 V
    q = np.zeros(19)
    hold = round(0.5 / par.dt)
    for _ in range(hold - 1):
        assert g.update(13.0, q) == NORMAL  # under both, not for long enough yet
    assert g.update(float("nan"), q) == NORMAL  # no reading: nothing changes
    assert g.update(16.0, q) == NORMAL  # back up: the count starts again
    for _ in range(hold - 1):
        g.update(14.0, q)
    assert g.update(14.0, q) == WARNING and g.warnings == 1
    for _ in range(hold):
        g.update(16.0, q)
    assert g.state == WARNING  # a pack does not recover
    for _ in range(hold - 1):
        g.update(13.5, q)
    assert g.state == WARNING
    assert g.update(13.5, q) == SITTING
    n = round(1.5 / par.dt)
    path = [g.targets() for _ in range(n)]
    assert g.state == SAT
    assert np.allclose(path[n // 3 - 1], standing(par)) and np.allclose(path[-1], seated(par))
    assert np.abs(np.diff(path, axis=0)).max() < 0.1  # no jump: 1.5 s, in steps of 20 ms


@pytest.mark.parametrize(
    "bad", [{"cells": 0}, {"critical_v": 3.7}, {"critical_v": 0.0}, {"sit_s": 0.0}]
)
def test_guard_limits_that_cannot_be_are_refused(bad):
    with pytest.raises(ValueError, match="power guard"):
        PowerLimits(**bad)


def test_a_walk_on_an_almost_flat_pack_slows_then_sits_down_without_falling():
    """2 % charge, tetrapod: the warning at once (the slow wave), the critical level under
    the wave's load, the sit-down, every servo limp on the belly; not a fall."""
    w = Walk(
        period=5,
        seconds=6.0,
        warmup=200,
        config=SimConfig(battery=True, battery_soc=0.02),
        power_guard=True,
    )
    log, m = run_walk(w)
    state = log["power_state"]
    assert (np.diff(state) >= 0).all() and state[-1] == SAT
    warned = np.flatnonzero(state >= WARNING)[0]
    assert log["period"][warned + 1] == 9  # the slow wave from the next step
    assert m["power_warnings"] == 1 and m["sat_down"] and not m["fell"]
    assert m["battery_min_v"] > 7.0 and m["servo_resets"] == 0
    body_z = log["body"][-1, 2]
    assert body_z < 0.03  # on its belly (25 mm: half the body's height)
    assert abs(np.degrees(log["rpy"][-1, :2])).max() < 5  # level
    # the last targets are the seat, and the torque is off: the motors draw nothing
    assert np.allclose(log["joints_target"][-1], seated(Params()))
    assert log["battery"][-1, 1] == pytest.approx(IDLE_A)


def test_the_guard_needs_the_battery():
    with pytest.raises(ValueError, match="needs one"):
        Walk(power_guard=True)


FIRMWARE = pytest.mark.skipif(
    shutil.which("arm-none-eabi-gcc") is None or shutil.which("qemu-system-arm") is None,
    reason="needs gcc-arm-none-eabi and qemu-system-arm (.ci/run installs them)",
)


@FIRMWARE
def test_over_the_bus_and_under_the_firmware_the_pack_is_the_same_to_the_bit():
    """The battery is the simulation's: the bus and the firmware, sending the same goals,
    draw the same current from it and log the same pack."""
    config = SimConfig(battery=True, battery_soc=0.4)
    bus, fw = (
        run_walk(Walk(period=5, seconds=2.0, warmup=200, config=config, controller=c))
        for c in ("bus", "firmware")
    )
    assert np.array_equal(bus[0]["goals"], fw[0]["goals"])
    assert np.array_equal(bus[0]["battery"], fw[0]["battery"])
    assert bus[1]["battery_min_v"] == fw[1]["battery_min_v"] < open_circuit_v(4, 0.4)


def test_on_the_bus_a_servo_that_restarts_is_found_and_its_leg_restored():
    """`--fault brownout=5@1.0`: servo 5 (RM's femur) restarts at 1 s, its torque off. The
    master reads half the servos a cycle (RX-28: torque enable to present voltage in one
    READ each): it finds it within two cycles and switches its torque on again."""
    log, m = run_walk(
        Walk(period=5, seconds=3.0, warmup=200, controller="bus", faults={"brownout": [[5, 1.0]]})
    )
    assert m["servo_resets_detected"] == 1 and not m["fell"]
    (k,), (joint,) = np.nonzero(log["servo_restored"])
    assert joint == 4 and 1.0 <= log["t"][k] <= 1.0 + 2 * 0.02
    assert m["bus"]["errors"] == 0


def test_on_the_bus_the_guard_reads_the_servos_voltage_and_sits_the_robot_down():
    w = Walk(
        period=5,
        seconds=6.0,
        warmup=200,
        controller="bus",
        config=SimConfig(battery=True, battery_soc=0.02),
        power_guard=True,
    )
    log, m = run_walk(w)
    assert m["power_warnings"] == 1 and m["sat_down"] and not m["fell"]
    assert m["servo_resets_detected"] == 0  # the torque it cut is not a restart
    assert log["battery"][-1, 1] == pytest.approx(IDLE_A)  # every servo limp


@FIRMWARE
def test_the_firmware_finds_a_restarted_servo_at_the_tick_the_bus_master_does():
    """servo 5 restarts at 1 s: the firmware reads it torque-off in the same tick as
    BusRobot, switches it on again and says so; the two walks stay the same goals
    to the bit, restart and all; its supply line says the pack's voltage."""
    faults = {"brownout": [[5, 1.0]]}
    config = SimConfig(battery=True, battery_soc=0.4)
    (bus, mb), (fw, mf) = (
        run_walk(
            Walk(period=5, seconds=2.5, warmup=200, controller=c, faults=faults, config=config)
        )
        for c in ("bus", "firmware")
    )
    assert np.array_equal(bus["goals"], fw["goals"])
    assert mb["servo_resets_detected"] == 1
    assert "R servo 5 restarted: torque on" in mf["firmware"]
    volts = [int(line.split()[1]) for line in mf["firmware"] if line.startswith("V ")]
    assert volts and all(140 <= v <= 160 for v in volts)  # 4S at 40 %: about 15 V


@FIRMWARE
def test_the_firmware_guard_sits_down_as_the_bus_master_does():
    """2 % charge: the firmware's guard (HX_GUARD, main.c) reads the same supply as
    BusRobot, slows, sits down and cuts every servo's torque at the same ticks: the two
    walks send the same goals to the bit; the firmware says each step."""
    config = SimConfig(battery=True, battery_soc=0.02)
    (bus, mb), (fw, mf) = (
        run_walk(
            Walk(period=5, seconds=5.0, warmup=200, controller=c, config=config, power_guard=True)
        )
        for c in ("bus", "firmware")
    )
    assert np.array_equal(bus["goals"], fw["goals"])
    assert np.array_equal(bus["power_state"], fw["power_state"]) and fw["power_state"][-1] == SAT
    assert mf["sat_down"] and not mf["fell"] and mf["power_warnings"] == 1
    said = [line.split(":")[0] for line in mf["firmware"] if line.startswith("P ")]
    assert said == ["P warning", "P critical", "P seated"]
    assert fw["battery"][-1, 1] == pytest.approx(IDLE_A)  # every servo limp


@FIRMWARE
@pytest.mark.parametrize("guard", [False, True])
def test_a_servo_reset_to_factory_id_is_found_within_two_cycles(guard):
    """`--fault factory-reset=5@1.0`: servo 5 comes back as ID 1 at 57600 baud, silent
    on the 1 Mbps bus, its leg limp. The bus master and the firmware find it lost (no
    reply, asked again) within two cycles at the same tick; with the guard the robot
    sits down at once, without falling; the two walks the same goals to the bit."""
    faults = {"factory-reset": [[5, 1.0]]}
    config = SimConfig(battery=guard)
    (bus, mb), (fw, mf) = (
        run_walk(
            Walk(
                period=5,
                seconds=3.0,
                warmup=200,
                controller=c,
                faults=faults,
                config=config,
                power_guard=guard,
            )
        )
        for c in ("bus", "firmware")
    )
    assert np.array_equal(bus["goals"], fw["goals"])
    for log in (bus, fw):
        (k,), (joint,) = np.nonzero(log["servo_lost"])
        assert joint == 4 and 1.0 <= log["t"][k] <= 1.0 + 2 * 0.02
    assert "L servo 5 lost" in mf["firmware"]
    assert mb["servos_lost"] == mf["servos_lost"] == 1
    if guard:
        assert mb["sat_down"] and mf["sat_down"] and not mb["fell"]
        assert "P servo lost: sitting down" in mf["firmware"]


@FIRMWARE
def test_a_pack_that_sags_at_once_sits_the_robot_down_bus_and_firmware_alike():
    """`--fault battery-sag=0.4@1.0` on a half-full pack: 0.4 ohm more in series at 1 s
    (a failing cell, a loose connector), the tripod's current takes the supply under the
    critical level; both guards sit the robot down at the same ticks, no fall."""
    config = SimConfig(battery=True, battery_soc=0.5)
    faults = {"battery-sag": [[0.4, 1.0]]}
    (bus, mb), (fw, mf) = (
        run_walk(
            Walk(
                period=4,
                seconds=4.0,
                warmup=200,
                controller=c,
                faults=faults,
                config=config,
                power_guard=True,
            )
        )
        for c in ("bus", "firmware")
    )
    assert np.array_equal(bus["goals"], fw["goals"])
    assert mb["sat_down"] and mf["sat_down"] and not mb["fell"]
    began = np.flatnonzero(bus["power_state"] >= SITTING)[0] * 0.02
    assert 1.0 < began < 2.0 and bus["battery"][45, 0] > 15.0  # full voltage before it
    assert mb["battery_min_v"] < 13.6


def test_a_sag_needs_the_battery_and_sane_values():
    with pytest.raises(ValueError, match="needs the battery"):
        Walk(controller="bus", faults={"battery-sag": [[0.4, 1.0]]})
    for bad in ([[0.0, 1.0]], [[0.4, -1.0]], [[1e9, 1.0]]):
        with pytest.raises(ValueError, match="battery-sag"):
            Walk(controller="bus", faults={"battery-sag": bad}, config=SimConfig(battery=True))
