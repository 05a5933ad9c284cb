"""The simulated robot on the servo bus (docs/bus.md, "The simulated robot on the bus"):
the emulator's 19 servos are the ODE robot's joints, through the joint map (goal ticks ->
the simulation's joint targets; present position from the simulated joints), and the
foot-sensor node reports the simulation's six foot forces and its IMU.

Lockstep: the simulation advances exactly one control period at each SYNC_WRITE of goal
positions (the master's control cycle), never by wall time, so a slow host walks the same
walk as a fast one; `frames` counts those cycles. A servo whose torque is off is limp in
the simulation.

With wire="fil" the wire is the firmware's in QEMU (the mps2 board's FIL build): every 0xFD
byte goes out as 0xFD 0xFD, and a READ or PING that gets no intact reply (a missing
device, a dropped or corrupted reply) is followed by 0xFD 0x00, "silent past the
timeout": the firmware's reply timeout without a clock, so the walk repeats to the bit.

With a `Lockstep` the bus waits at each goal write until the caller lets that cycle
through: the live console steps the firmware in QEMU so, one control period at a time.
"""

import threading

import numpy as np

from .. import dxl
from ..params import NJOINTS
from . import tables
from .calibration import default as default_calibration
from .emulator import SERVO_IDS, Device, Emulator, Servo

FIL_ESCAPE = b"\xfd"  # the mps2 board's FIL wire (firmware/boards/mps2_an385/board.c)


WIRES = ("plain", "fil")


class Lockstep:
    """A turnstile between the bus's thread and whoever steps the walk: the bus waits at
    each goal write (`arrive`) until that cycle is let through (`allow`). The master on
    the other end waits for the replies that follow, so it stops there too."""

    def __init__(self):
        self._cond = threading.Condition()
        self.arrived = 0  # goal writes seen
        self.allowed = 0  # cycles let through
        self.closed = False

    def arrive(self):
        with self._cond:
            self.arrived += 1
            self._cond.notify_all()
            while self.allowed < self.arrived and not self.closed:
                self._cond.wait()

    def allow(self):
        with self._cond:
            self.allowed += 1
            self._cond.notify_all()

    def wait_arrivals(self, n, timeout):
        """True once n goal writes have arrived, False after `timeout` s without."""
        with self._cond:
            return self._cond.wait_for(lambda: self.arrived >= n or self.closed, timeout) and (
                self.arrived >= n
            )

    def close(self):
        """Let everything through from now on (the bus's thread must not wait at stop)."""
        with self._cond:
            self.closed = True
            self._cond.notify_all()


class SimJoint(Servo):
    """A servo whose position is the simulated joint's (set by SimServos at each frame)."""

    def update(self, now):
        pass


class SimServos(Emulator):
    """Emulator(protocol, ...) whose servos and node are `robot` (a SimRobot); wire:
    "plain", or "fil" for the firmware's in QEMU (above); other keywords go to Emulator
    (baud, pace, faults, link); gate: a Lockstep, the cycles let through one by one;
    timed: each reply waits its device's return delay in wall time, as for an outside
    client (`hexapod emulate --sim`). A walk's own master or firmware, in lockstep, needs
    none: simulated time runs by goal writes, and the delay (an RX-28's default, 500 us)
    would only cost wall time, ten replies a cycle."""

    def __init__(
        self, robot, protocol=1, calibration=None, wire="plain", gate=None, timed=False, **emulator
    ):
        if wire not in WIRES:
            raise ValueError(f"wire must be one of {', '.join(WIRES)}")
        # no gap rule: in lockstep the host's timing must not matter, and a packet whose
        # bytes a busy host read 10 ms apart would be dropped (the firmware then waits
        # for ever: FIL has no clock)
        emulator.setdefault("gap_s", 0.0)
        super().__init__(protocol, **emulator)
        self.timed = timed
        if self.faults.sags and robot.battery is None:
            raise ValueError("fault battery-sag: the simulated robot needs a battery (--battery)")
        self.fil = wire == "fil"
        self.gate = gate
        spec = tables.TABLES[protocol]
        self.devices: dict[int, Device] = {i: SimJoint(i, spec) for i in SERVO_IDS}
        self.devices[tables.NODE_ID] = self.node
        self.robot = robot
        self.cal = calibration or default_calibration(protocol, robot.par)
        self.frames = 0
        self.truth = []  # per frame (and the start): what the simulation's sensors saw
        self.goals = []  # per frame: the goal ticks it was given
        self.node_reads = []  # per READ of the node: the bytes sent intact, or None
        # per READ of a servo: (frames so far, its ID, (ERR, params) sent intact or None)
        self.servo_reads = []
        self._sent = None
        self._limp = np.zeros(NJOINTS, bool)
        for j, q in zip(self.cal.joints, robot.offset):  # goals: the pose it stands in
            self.devices[j.servo_id].set(spec.goal_position, self.cal.ticks_of(j, q))
        self._publish()

    def write_wire(self, data):
        super().write_wire(data.replace(FIL_ESCAPE, FIL_ESCAPE * 2) if self.fil else data)

    def send(self, dev, err, params):
        self._sent = (err, bytes(params))
        super().send(dev, err, params)

    def handle(self, pkt, now):
        replies, corrupted = self.stats["replies"], self.stats["corrupted"]
        self._sent = None
        super().handle(pkt, now)
        lost = self.stats["replies"] == replies or self.stats["corrupted"] > corrupted
        if pkt.inst == dxl.READ and pkt.id == tables.NODE_ID:
            a, n = tables.NODE_SENSORS.addr, tables.NODE_SENSORS.size
            self.node_reads.append(None if lost else bytes(self.node.table[a : a + n]))
        elif pkt.inst == dxl.READ and pkt.id in SERVO_IDS:
            self.servo_reads.append((self.frames, pkt.id, None if lost else self._sent))
        if self.fil and pkt.inst in (dxl.READ, dxl.PING) and pkt.id != dxl.BROADCAST and lost:
            super().write_wire(FIL_ESCAPE + b"\x00")

    def broadcast(self, pkt, field):
        super().broadcast(pkt, field)
        if pkt.inst == dxl.SYNC_WRITE:
            addr, k = field(0)
            n, k = field(k)
            goal, p = self.cal.table.goal_position, pkt.params
            if addr <= goal.addr < addr + n:
                at = k + 1 + goal.addr - addr  # in each servo's entry: its ID, then n bytes
                sent = {
                    p[i]: int.from_bytes(p[i + at - k : i + at - k + goal.size], "little")
                    for i in range(k, len(p) - n, 1 + n)
                }
                self.step(sent)

    def step(self, sent):
        """One control cycle: goals to the simulated servos, one period of physics; sent:
        {ID: goal ticks} as the SYNC_WRITE gave them (a servo gone deaf keeps its old
        goal, but the record is what was sent)."""
        tab, r = self.cal.table, self.robot
        ticks = [self.devices[j.servo_id].get(tab.goal_position) for j in self.cal.joints]
        self.goals.append([sent.get(j.servo_id, t) for j, t in zip(self.cal.joints, ticks)])
        if self.gate is not None:
            self.gate.arrive()
        q = np.array([self.cal.rad_of(j, t) for j, t in zip(self.cal.joints, ticks)])
        limp = np.array(
            [not self.devices[j.servo_id].get(tab.torque_enable) for j in self.cal.joints]
        )
        for i in np.flatnonzero(limp != self._limp):
            r.set_torque(int(i), not limp[i])
        self._limp = limp
        r.write_targets(np.clip(q, r.lo, r.hi))  # the robot's own stops, as a real leg's
        for sag in [x for x in self.faults.sags if self.elapsed(0.0) >= x[0] - 1e-9]:
            self.faults.sags.remove(sag)
            r.battery.sag(sag[1])  # checked: a sag needs the battery
        r.advance()
        self.frames += 1
        self._publish()
        for i in np.flatnonzero(r.reset_now):  # browned out: restarted, its torque off
            self.devices[self.cal.joints[i].servo_id].power_on()

    def _publish(self):
        s = self.robot.read_sensors()
        tab = self.cal.table
        supply = s.extra.get("servo_v")  # on a battery: each servo's supply
        for i, (j, q) in enumerate(zip(self.cal.joints, s.joints)):
            self.devices[j.servo_id].set(tab.present_position, self.cal.ticks_of(j, q))
            if supply is not None:
                self.devices[j.servo_id].set(tab.present_voltage, round(10 * supply[i]))
        self.node.sensors(s.forces, s.rpy, s.ir)
        row = {"forces": s.forces, "rpy": s.rpy, "joints": s.joints, **s.extra}
        if s.ir is not None:  # what the node was given, to set beside what the bus read
            row["ir_sim"] = s.ir
        self.truth.append(row)

    def sleep(self, seconds):
        if self.timed:
            super().sleep(seconds)

    def elapsed(self, now):
        """The simulated time: injected brownouts happen in the walk's time."""
        return self.frames * self.robot.dt

    def stop(self):
        if self.gate is not None:
            self.gate.close()
        super().stop()

    def truth_log(self):
        """The simulation's truth per frame, as arrays (row k: after k frames)."""
        return {k: np.array([row[k] for row in self.truth]) for k in self.truth[0]}
