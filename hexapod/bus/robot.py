"""BusRobot: the robot-backend interface over the servo bus. Per tick: one SYNC_WRITE of
all goals, one READ of the foot-sensor node, the state of half the servos (the odd IDs,
then the even: every servo every two ticks); then wait for the next tick. check() finds
who answers, start() ramps the torque up, close() turns every servo off and reads back
that it is (on a lost port, after opening it again where it comes back)."""

from __future__ import annotations

import math
import time
from dataclasses import dataclass

import numpy as np

from .. import dxl
from ..params import NJOINTS, Params
from ..robot import Robot, Sensors
from . import tables
from .master import BusClosed, BusError, ServoError

PROBE_TICKS = NJOINTS  # a lost servo is asked again once in so many ticks (one at a time)


@dataclass
class TorqueReport:
    """What close() could verify: servos read back with torque off / still on / not read."""

    off: list
    on: list
    unknown: list
    error: str = ""  # why some could not be read (a lost port), or ""

    @property
    def safe(self):
        """True when every servo was read back with its torque off."""
        return not self.on and not self.unknown

    def __str__(self):
        if self.safe:
            return f"torque off, verified on all {len(self.off)} servos"
        parts = [f"torque off on {len(self.off)}"]
        if self.on:
            parts.append(f"STILL ON: servo(s) {self.on}")
        if self.unknown:
            parts.append(f"not verified: servo(s) {self.unknown}")
        return ", ".join(parts) + (f" ({self.error})" if self.error else "")


class BusRobot(Robot):
    """The robot backend over a ServoBus and a joint map (module docstring)."""

    def __init__(self, bus, calibration, params=None, realtime=True):
        if bus.protocol != calibration.protocol:
            raise ValueError("bus and calibration speak different protocols")
        self.bus, self.cal = bus, calibration
        self.par = params if params is not None else Params()
        self.dt = self.par.dt
        self.realtime = realtime
        self.tab = calibration.table
        self.ids = [j.servo_id for j in calibration.joints]
        self.joints = np.full(NJOINTS, np.nan)  # last measured, every two ticks
        self.forces = np.full(6, np.nan)
        self.rpy = np.zeros(3)
        self.ir: np.ndarray | None = None  # IR distances, m (None: nothing seen)
        self.faults = {}  # servo id -> last error names
        self.protected: set = set()  # servo ids whose torque we cut: not restarts
        self.clamped = 0
        self.reads = self.read_failures = 0  # servo state reads
        self.volts = np.full(NJOINTS, np.nan)  # last present voltage read, V
        self.torque_expected = False  # from start() on: a servo read with it off restarted
        self.restored: list = []  # servo ids found restarted, their torque on again
        self.lost: list = []  # servo ids that stopped answering (the master's tries)
        self._restored_now = np.zeros(NJOINTS, bool)
        self._lost_now = np.zeros(NJOINTS, bool)
        self._tick = 0  # ticks polled: the half read is tick % 2 (the odd IDs first)
        self._probe = 0  # the lost servo last asked again
        self._next = time.monotonic()

    def check(self) -> list[int]:
        """The servo IDs of the joint map that do not answer a PING (before any torque
        goes on: a wrong protocol, baud or ID shows here, not as a limp robot)."""
        missing = []
        for ident in self.ids:
            try:
                self.bus.ping(ident)
            except (BusClosed, ServoError):
                raise
            except BusError:
                missing.append(ident)
        return missing

    def start(self, ramp_s: float = 1.0) -> None:
        """Torque on with a ramp of the torque limit from 0 to full."""
        tab = self.tab
        self.bus.sync_write_int(tab.torque_limit, dict.fromkeys(self.ids, 0))
        self.bus.sync_write_int(tab.torque_enable, dict.fromkeys(self.ids, 1))
        steps = max(1, int(ramp_s / 0.05))
        for k in range(1, steps + 1):
            self.bus.sync_write_int(
                tab.torque_limit, dict.fromkeys(self.ids, tab.torque_max * k // steps)
            )
            time.sleep(ramp_s / steps)
        self.torque_expected = True
        self._next = time.monotonic()

    def write_targets(self, joints):
        """All 19 goals in one SYNC_WRITE, clamped to the joint limits."""
        ticks, clamped = self.cal.to_ticks(np.asarray(joints, float))
        self.clamped += clamped
        self.bus.sync_write_int(self.tab.goal_position, dict(zip(self.ids, ticks)))

    def _poll(self):
        self._read_node()
        half = self._tick % 2
        self._restored_now[:] = False
        self._lost_now[:] = False
        for k in range(half, len(self.ids), 2):
            if self.ids[k] not in self.lost:
                self._check(k)
        if self.lost and self._tick % PROBE_TICKS == 0:  # a lost servo may come back
            after = [i for i in sorted(self.lost) if i > self._probe]
            self._probe = (after or sorted(self.lost))[0]
            self._check(self.ids.index(self._probe))
        self._tick += 1

    def _read_node(self):
        try:
            raw = self.bus.read(tables.NODE_ID, tables.NODE_SENSORS.addr, tables.NODE_SENSORS.size)
            f, rpy, ir = tables.decode_sensors(raw)
            self.forces, self.rpy = np.array(f), np.array(rpy)
            self.ir = None if ir is None else np.array(ir)
        except BusError:  # no reading: the controller flags it
            self.forces, self.rpy, self.ir = np.full(6, np.nan), np.full(3, np.nan), None

    def _check(self, k):
        """Joint k's servo: its state; a restart found (torque on again), a fault
        protected, a servo that does not answer (the master asks three times) lost."""
        ident = self.ids[k]
        self.reads += 1
        try:
            pos, volts, on = self._state(ident)
        except ServoError as e:  # it answered, with an error: no state to use
            if ident in self.lost:
                self.lost.remove(ident)
            self._fault(ident, e)
            return
        except BusClosed:
            raise
        except BusError:
            self.read_failures += 1
            self.joints[k] = np.nan
            if ident not in self.lost:
                self.lost.append(ident)
                self._lost_now[k] = True
            return
        self.joints[k] = self.cal.to_rad(ident, pos)
        self.volts[k] = volts / 10.0
        self.faults.pop(ident, None)
        if ident in self.lost:  # it answers again
            self.lost.remove(ident)
        if self.torque_expected and not on and ident not in self.protected:
            # its controller restarted (a brownout): torque on again, the goals follow
            self.bus.write_int(ident, self.tab.torque_enable, 1)
            self.restored.append(ident)
            self._restored_now[k] = True

    def _fault(self, ident, e):
        self.faults[ident] = e.names
        if {"overheating", "overload", "hardware alert"} & set(e.names):
            self.protected.add(ident)
            try:
                self.bus.write_int(ident, self.tab.torque_enable, 0)  # protect it
            except ServoError:  # its status reports the same fault; the write took
                pass

    def first_readings(self) -> None:
        """The node read before the first step; the servos' state comes after each
        step's goals, the odd IDs first, as the firmware's tick k reads the half k % 2
        (a restart is then found, and a supply read, at the same tick by both)."""
        self._read_node()

    def _state(self, ident):
        """One servo's present position, present voltage (0.1 V) and torque enable: one
        READ where they lie close (RX-28: 24..42), else one each (XM430)."""
        t = self.tab
        lo, hi = t.torque_enable.addr, t.present_voltage.addr + t.present_voltage.size
        if hi - lo <= 24:
            raw = self.bus.read(ident, lo, hi - lo)

            def item(i):
                return int.from_bytes(raw[i.addr - lo : i.addr - lo + i.size], "little")

            return item(t.present_position), item(t.present_voltage), item(t.torque_enable)
        read = self.bus.read_int
        return (
            read(ident, t.present_position),
            read(ident, t.present_voltage),
            read(ident, t.torque_enable),
        )

    def set_torque(self, joint: int, on: bool) -> None:
        ident = self.ids[joint]
        if on:
            self.protected.discard(ident)
        else:
            self.protected.add(ident)  # off on purpose: not a restart
        if ident in self.lost:  # no status to wait for: a SYNC_WRITE has none
            self.bus.sync_write_int(self.tab.torque_enable, {ident: int(on)})
        else:
            self.bus.write_int(ident, self.tab.torque_enable, int(on))

    def advance(self):
        """Read the sensors and half the servos, then wait for the next 20 ms tick."""
        self._poll()
        if self.realtime:
            self._next += self.dt
            wait = self._next - time.monotonic()
            if wait > 0:
                time.sleep(wait)
            else:
                self._next = time.monotonic()  # late: do not try to catch up

    def read_sensors(self):
        """The last readings: forces (NaN = none), roll/pitch/yaw, joint angles."""
        known = self.volts[np.isfinite(self.volts)]
        return Sensors(
            forces=self.forces.copy(),
            rpy=self.rpy.copy(),
            joints=self.joints.copy(),
            ir=None if self.ir is None else self.ir.copy(),
            supply=float(known.min()) if known.size else math.nan,
            extra={
                "servo_restored": self._restored_now.copy(),
                "servo_lost": self._lost_now.copy(),
            },
        )

    def torque_off(self) -> TorqueReport:
        """One broadcast, twice (the second after a pause, in case the first landed on a
        servo still holding a partial packet); then each servo's torque read back."""
        off = (dxl.BROADCAST, self.tab.torque_enable.addr, b"\x00")
        self.bus.write(*off)
        time.sleep(0.025)
        self.bus.write(*off)
        rep = TorqueReport([], [], [])
        for ident in self.ids:
            try:
                (rep.on if self.bus.read_int(ident, self.tab.torque_enable) else rep.off).append(
                    ident
                )
            except BusClosed:
                raise
            except BusError:
                rep.unknown.append(ident)
        return rep

    def close(self, reopen_s: float = 2.0) -> TorqueReport:
        """Every servo's torque off, whatever state the bus is in; a TorqueReport. A lost
        port is opened again (for up to reopen_s) to send the torque-off."""
        try:
            try:
                return self.torque_off()
            except BusClosed:
                self.bus.reopen(reopen_s)  # BusClosed again if it does not come back
                return self.torque_off()
        except BusError as e:
            return TorqueReport([], [], list(self.ids), str(e))
