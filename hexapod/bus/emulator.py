"""A servo bus on a pseudo-terminal: 19 virtual servos (RX-28 on Protocol 1.0, XM430 on
2.0) and the foot-sensor node, for DynamixelSDK, our ServoBus and the firmware to talk
to. It blocks in select() between packets (no busy-wait), honours status return level,
broadcast and return delay, and with pace=True delivers each reply when the wire would
have (10 bits a byte at the chosen baud, one talker at a time); with half_duplex=True
the wire is one shared pair on which talkers that overlap in time garble each other
(see Emulator). Faults can be injected:
dropped or corrupted replies, missing IDs, servo error bits, an unplugged adapter. Bad
input never kills it: each packet is served on its own, a malformed request gets the
protocol's error status, and a packet cut short by silence is dropped (the gap rule).
"""

import math
import os
import random
import select
import threading
import time
import tty
from dataclasses import dataclass, field

from .. import dxl
from . import tables

SERVO_IDS = tuple(range(1, 20))
GAP_S = 0.01  # a packet whose bytes are this far apart is dropped (see docs/bus.md)
RETURN_DELAY_UNIT_S = 2e-6  # a servo's return delay register counts 2 us (RX-28, XM430)
# parameter bytes a READ / WRITE / REG_WRITE needs at least (address, length or data)
MIN_PARAMS = {
    1: {dxl.READ: 2, dxl.WRITE: 2, dxl.REG_WRITE: 2},
    2: {dxl.READ: 4, dxl.WRITE: 3, dxl.REG_WRITE: 3},
}


@dataclass
class Faults:
    """Faults to inject into the emulated bus (set or change them while it serves)."""

    drop_rate: float = 0.0  # probability that a reply is not sent
    corrupt_rate: float = 0.0  # probability that one byte of a reply is flipped
    drop_next: int = 0  # the next n replies are not sent
    corrupt_next: int = 0  # the next n replies get a wrong checksum
    missing: set = field(default_factory=set)  # IDs that do not answer at all
    errors: dict = field(default_factory=dict)  # ID -> P1 error bits / P2 hardware bits
    brownouts: dict = field(default_factory=dict)  # ID -> s (Emulator.elapsed): it restarts
    # ID -> s: it restarts with its EEPROM's factory values, ID 1 at 57600 baud (RX-28):
    # on the bus's 1 Mbps it hears and answers nothing more, its torque off
    resets: dict = field(default_factory=dict)
    deaf: set = field(default_factory=set)  # IDs reset so: nothing reaches them
    # (s, ohm): the simulated pack's series resistance rises so much then (SimServos)
    sags: list = field(default_factory=list)
    seed: int = 0


# a walk's faults as plain data (hexapod.walks.Walk.faults, `--fault KIND[=VALUE]`)
FAULTS = {
    "drop": "replies dropped at this rate",
    "corrupt": "replies corrupted at this rate",
    "missing": "this servo ID never answers",
    "overheat": "this servo reports overheating",
    "node-silent": "the foot-sensor node never answers",
    "brownout": "this servo restarts, its torque off, at this simulated time (ID@S)",
    "factory-reset": "this servo restarts as ID 1 at 57600 baud (its EEPROM reset), silent "
    "on the bus from then on, its torque off (ID@S)",
    "battery-sag": "the simulated pack's resistance rises by OHM at this simulated time: a "
    "failing cell, a loose connector (OHM@S; needs the battery)",
}


def fault_set(spec):
    """Faults from a walk's plain-data faults {"drop": rate, "corrupt": rate, "missing":
    [ids], "overheat": [ids], "node-silent": bool, "brownout": [[id, s]], "factory-reset":
    [[id, s]], "battery-sag": [[ohm, s]]}; None for none.
    ValueError naming an unknown kind or a value out of range."""
    if not spec:
        return None
    unknown = set(spec) - set(FAULTS)
    if unknown:
        raise ValueError(f"unknown fault {sorted(unknown)[0]!r}: one of {', '.join(FAULTS)}")
    for kind in ("drop", "corrupt"):
        if not 0.0 <= spec.get(kind, 0.0) <= 1.0:
            raise ValueError(f"fault {kind}={spec[kind]} is out of range: a rate in [0, 1]")
    for kind in ("missing", "overheat"):
        bad = [i for i in spec.get(kind, ()) if i not in SERVO_IDS]
        if bad:
            raise ValueError(f"fault {kind}={bad[0]} is out of range: a servo ID 1..19")
    for kind in ("brownout", "factory-reset"):
        for ident, t in spec.get(kind, ()):
            if ident not in SERVO_IDS or not t >= 0:
                raise ValueError(f"fault {kind}={ident}@{t}: a servo ID 1..19 at a time >= 0 s")
    for ohm, t in spec.get("battery-sag", ()):
        if not (0 < ohm <= 100 and t >= 0):
            raise ValueError(f"fault battery-sag={ohm}@{t}: 0 < OHM <= 100 at a time >= 0 s")
    missing = set(spec.get("missing", ())) | (
        {tables.NODE_ID} if spec.get("node-silent") else set()
    )
    return Faults(
        drop_rate=spec.get("drop", 0.0),
        corrupt_rate=spec.get("corrupt", 0.0),
        missing=missing,
        errors={int(i): 1 << 2 for i in spec.get("overheat", ())},
        brownouts={int(i): float(t) for i, t in spec.get("brownout", ())},
        resets={int(i): float(t) for i, t in spec.get("factory-reset", ())},
        sags=[(float(t), float(ohm)) for ohm, t in spec.get("battery-sag", ())],
    )


def faults_from_text(items):
    """Plain-data faults from "KIND[=VALUE]" strings (`--fault`): drop=RATE,
    corrupt=RATE, missing=ID, overheat=ID, brownout=ID@S, factory-reset=ID@S,
    battery-sag=OHM@S (repeatable), node-silent; None
    for none.
    ValueError naming a malformed item; the ranges are fault_set's, which a Walk applies."""
    out: dict = {}
    for item in items:
        kind, _, value = item.partition("=")
        try:
            if kind in ("drop", "corrupt") and value:
                out[kind] = float(value)
            elif kind in ("missing", "overheat") and value:
                out.setdefault(kind, []).append(int(value))
            elif kind == "node-silent" and not value:
                out[kind] = True
            elif kind in ("brownout", "factory-reset") and "@" in value:
                ident, _, t = value.partition("@")
                out.setdefault(kind, []).append([int(ident), float(t)])
            elif kind == "battery-sag" and "@" in value:
                ohm, _, t = value.partition("@")
                out.setdefault(kind, []).append([float(ohm), float(t)])
            else:
                raise ValueError
        except ValueError:
            forms = {
                "drop": "=RATE",
                "corrupt": "=RATE",
                "missing": "=ID",
                "overheat": "=ID",
                "brownout": "=ID@S",
                "factory-reset": "=ID@S",
                "battery-sag": "=OHM@S",
            }
            raise ValueError(
                f"fault {item}: one of " + ", ".join(k + forms.get(k, "") for k in FAULTS)
            ) from None
    return out or None


class Device:
    """A control table with the behaviour the bus master sees."""

    def __init__(self, ident, size):
        self.table = bytearray(size)
        self.ident = ident
        self.pending = None  # REG_WRITE

    def get(self, item):
        return int.from_bytes(self.table[item.addr : item.addr + item.size], "little")

    def set(self, item, value):
        self.table[item.addr : item.addr + item.size] = int(value).to_bytes(
            item.size, "little", signed=value < 0
        )

    def update(self, now):
        """Advance internal state to `now`."""

    def writable(self, addr, n):
        return True

    def error(self, protocol):
        return 0

    def alarms(self):
        """Hardware alarm bits (bit 0: input voltage; P1 ERR bits, P2 hardware error)."""
        return 0

    def power_on(self):
        """Its controller restarted (a brownout)."""


class Servo(Device):
    """An RX-28 (P1) or XM430 (P2) with a first-order position response."""

    TAU = 0.03  # s, first-order response of the position loop

    def __init__(self, ident, spec):
        super().__init__(ident, spec.size)
        self.spec = spec
        s = spec
        self.set(s.model_number, s.model)
        self.set(s.firmware, 40)
        self.set(s.id, ident)
        self.set(s.baud_rate, tables.BAUD_CODES[s.protocol][1_000_000])
        self.set(s.return_delay, 250)
        self.set(s.status_return_level, 2)
        self.set(s.limit_low, 0)
        self.set(s.limit_high, 1023 if s.protocol == 1 else 4095)
        self.set(s.torque_limit, s.torque_max)
        self.set(s.goal_position, s.centre)
        self.set(s.present_voltage, 120)
        self.set(s.voltage_low, s.rated_v[0])  # the rated range, not the factory limits
        self.set(s.voltage_high, s.rated_v[1])
        self.set(s.present_temperature, 35)
        self.pos = float(s.centre)
        self.t = time.monotonic()
        self.limit_error = False
        self.vmax = 6.0 * s.ticks_per_rad()  # 6 rad/s

    def update(self, now):
        dt, self.t = now - self.t, now
        s = self.spec
        if self.get(s.torque_enable) and dt > 0:
            goal = self.get(s.goal_position)
            for _ in range(min(200, max(1, math.ceil(dt / 0.002)))):
                h = min(dt, 0.002)
                v = max(-self.vmax, min(self.vmax, (goal - self.pos) / self.TAU))
                self.pos += v * h
                dt -= h
                if dt <= 0:
                    break
            load = max(-1023, min(1023, int(4 * (goal - self.pos))))
            self.set(
                s.present_load,
                (load if load >= 0 else 1024 - load) if s.protocol == 1 else (load & 0xFFFF),
            )
        self.set(s.present_position, max(0, int(round(self.pos))))

    def writable(self, addr, n):
        eeprom_end = 24 if self.spec.protocol == 1 else 64
        return addr + n <= self.spec.size and (
            addr >= eeprom_end or not self.get(self.spec.torque_enable)
        )

    def after_write(self, addr, n):
        s = self.spec
        if addr <= s.goal_position.addr < addr + n:
            goal = self.get(s.goal_position)
            lo, hi = self.get(s.limit_low), self.get(s.limit_high)
            self.limit_error = not lo <= goal <= hi
            if self.limit_error:  # an RX-28 keeps its old goal and flags angle limit
                self.set(s.goal_position, min(max(goal, lo), hi))

    def error(self, protocol):
        return (1 << 1) if (protocol == 1 and self.limit_error) else 0

    def alarms(self):
        s = self.spec
        v = self.get(s.present_voltage)
        return int(not self.get(s.voltage_low) <= v <= self.get(s.voltage_high))

    def power_on(self):
        """The RAM table's defaults: the torque off, the goal where it stands."""
        s = self.spec
        self.set(s.torque_enable, 0)
        self.set(s.goal_position, self.get(s.present_position))
        self.set(s.torque_limit, s.torque_max)
        self.limit_error = False


class FootNode(Device):
    """The foot-sensor node (ID 100): six forces and the IMU, read-only."""

    def __init__(self):
        super().__init__(tables.NODE_ID, tables.NODE_SIZE)
        self.set(tables.NODE_MODEL_NUMBER, tables.NODE_MODEL)
        self.set(tables.NODE_FIRMWARE_VERSION, tables.NODE_FIRMWARE)
        self.set(tables.NODE_ID_ITEM, tables.NODE_ID)
        self.set(tables.NODE_BAUD_RATE, 1)
        self.set(tables.NODE_RETURN_DELAY, 0)
        self.set(tables.NODE_STATUS_RETURN_LEVEL, tables.NODE_STATUS_RETURN_DEFAULT)
        self.sensors(6 * [0.0], [0.0, 0.0, 0.0])
        self.source = None  # optional callable() -> (forces, rpy)

    def sensors(self, forces, rpy, ir=None):
        a = tables.NODE_SENSORS.addr
        self.table[a : a + tables.NODE_SENSORS.size] = tables.encode_sensors(forces, rpy, ir)

    def update(self, now):
        if self.source is not None:
            self.sensors(*self.source())

    def writable(self, addr, n):
        return addr + n <= tables.NODE_FORCES.addr  # the sensor registers are read-only


def _fine_timer_slack():
    """Linux rounds sleeps up by the thread's timer slack (50 us by default), which is
    most of a paced reply's error; ask for 1 us. Harmless where it is not supported."""
    try:
        import ctypes

        ctypes.CDLL(None).prctl(29, 1000, 0, 0, 0)  # PR_SET_TIMERSLACK, ns
    except (OSError, AttributeError):
        pass


class Emulator:
    """The virtual bus. start() serves in a thread; serve() in the calling thread."""

    def __init__(
        self,
        protocol=1,
        baud=1_000_000,
        pace=False,
        faults=None,
        ids=SERVO_IDS,
        echo=False,
        link=None,
        gap_s=GAP_S,
        half_duplex=False,
    ):
        """half_duplex: the RS-485 pair as one shared medium, in wire time (10 bits a byte
        at `baud`). The master's bytes go out back to back from when they arrive; a servo
        starts its status its return delay after the request's last byte (the servos of
        one broadcast read one after another). Anything on the wire at the same time as
        something else is garbled: the request is lost (not applied, not answered) and
        so is every status it overlaps, as are two statuses that overlap each other.
        Statuses reach the client when their last byte would have."""
        if protocol not in (1, 2):
            raise ValueError("protocol must be 1 or 2")
        self.protocol, self.baud, self.pace = protocol, baud, pace
        self.echo = echo  # like a USB-RS485 adapter that hears what it sends
        self.faults = faults if faults is not None else Faults()
        self.rng = random.Random(self.faults.seed)
        self._started = None  # the first request's time (elapsed)
        spec = tables.TABLES[protocol]
        self.devices: dict[int, Device] = {i: Servo(i, spec) for i in ids}
        self.node = FootNode()
        self.devices[tables.NODE_ID] = self.node
        self.link = link  # a symlink to the port, kept pointing at it across unplug()
        self.gap_us = int(gap_s * 1e6)
        self.stats = {
            "packets": 0,
            "replies": 0,
            "dropped": 0,
            "corrupted": 0,
            "errors": 0,
            "malformed": 0,
            "unplugged": 0,
            "bytes_in": 0,
            "bytes_out": 0,
            "garbled": 0,
        }
        self.wire_free = 0.0
        self.half_duplex = half_duplex
        self.master_free = 0.0  # half duplex: when the master's last byte is out
        self.talk_from = 0.0  # half duplex: the earliest start of the next status
        self.pending: list = []  # half duplex: [start, end, bytes] of statuses on the wire
        self._stop = threading.Event()
        self._thread = None
        self._plug()

    def _plug(self):
        self.master, self.slave = os.openpty()
        tty.setraw(self.slave)
        tty.setraw(self.master)
        self.path = os.ttyname(self.slave)
        self.decoder = dxl.Decoder(self.protocol, gap=self.gap_us)
        if self.link:
            tmp = f"{self.link}.new"
            if os.path.lexists(tmp):
                os.unlink(tmp)
            os.symlink(self.path, tmp)
            os.replace(tmp, self.link)

    def _close_fds(self):
        for fd in (self.master, self.slave):
            try:
                os.close(fd)
            except OSError:
                pass

    def unplug(self, away_s=0.3):
        """The adapter pulled out and put back: the client's port dies (it must open the
        port again, by the link's name); the servos keep their state."""
        self._close_fds()
        self.stats["unplugged"] += 1
        time.sleep(away_s)
        self._plug()

    # --- running ---------------------------------------------------------------------
    def start(self):
        """Serve in a daemon thread; returns self."""
        self._thread = threading.Thread(target=self.serve, name="dxl-emulator", daemon=True)
        self._thread.start()
        return self

    def stop(self):
        self._stop.set()
        if self._thread is not None:
            self._thread.join(timeout=2.0)
        self._close_fds()

    def __enter__(self):
        return self.start()

    def __exit__(self, *exc):
        self.stop()

    def serve(self, unplug_requested=None):
        """Serve until stop(); unplug_requested: an Event that asks for unplug()."""
        if self.pace:
            _fine_timer_slack()
        while not self._stop.is_set():
            if unplug_requested is not None and unplug_requested.is_set():
                unplug_requested.clear()
                self.unplug()
            try:
                wait = 0.05
                if self.pending:
                    wait = min(wait, max(0.0, self.pending[0][1] - time.monotonic()))
                ready, _, _ = select.select([self.master], [], [], wait)
                if not ready:
                    self._deliver()
                    continue
                data = os.read(self.master, 4096)
            except OSError:
                if self._stop.is_set():
                    return
                time.sleep(0.01)  # the port is going away (stop() from a signal handler)
                continue
            now = time.monotonic()
            self.stats["bytes_in"] += len(data)
            if self.echo:
                os.write(self.master, data)
            for pkt in self.decoder.feed(data, int(now * 1e6) & 0xFFFFFFFF):
                self.stats["packets"] += 1
                try:
                    self.handle(pkt, now)
                except Exception:  # never die from what the bus master sends
                    self.stats["errors"] += 1
            self._deliver()

    def sleep(self, seconds):
        """Wait before a reply (a method, so that a test can see the waits without timing
        them: the machines are shared and noisy)."""
        time.sleep(seconds)

    def wire(self, n):
        return 10.0 * n / self.baud

    def write_wire(self, data):
        """Bytes onto the wire (the client's side of the pty)."""
        os.write(self.master, data)

    # --- replies -----------------------------------------------------------------------
    def send(self, dev, err, params):
        f = self.faults
        if dev.ident in f.missing:
            return
        pkt = bytearray(dxl.encode_status(self.protocol, dev.ident, err, params))
        if f.drop_next > 0 or self.rng.random() < f.drop_rate:
            f.drop_next = max(0, f.drop_next - 1)
            self.stats["dropped"] += 1
            return
        if f.corrupt_next > 0:  # the checksum byte: a complete packet that fails its check
            f.corrupt_next -= 1
            pkt[-1] ^= 0x5A
            self.stats["corrupted"] += 1
        elif self.rng.random() < f.corrupt_rate:  # anywhere, header and length included
            pkt[self.rng.randrange(2, len(pkt))] ^= 1 << self.rng.randrange(8)
            self.stats["corrupted"] += 1
        delay = dev.get(
            dev.spec.return_delay if isinstance(dev, Servo) else tables.NODE_RETURN_DELAY
        )
        if self.half_duplex:
            self._talk(RETURN_DELAY_UNIT_S * delay, bytes(pkt))
            return
        if self.pace:  # the reply starts when the request is in plus the return delay
            self.wire_free += RETURN_DELAY_UNIT_S * delay + self.wire(len(pkt))
            wait = self.wire_free - time.monotonic()
            if wait > 0:
                self.sleep(wait)
        elif delay:
            self.sleep(RETURN_DELAY_UNIT_S * delay)
        self.write_wire(bytes(pkt))
        self.stats["replies"] += 1
        self.stats["bytes_out"] += len(pkt)

    # --- the half-duplex wire ------------------------------------------------------------
    def _collide(self, start, end):
        """Drop every pending status on the wire during [start, end); True if any was."""
        hit = [r for r in self.pending if r[0] < end and start < r[1]]
        for r in hit:
            self.pending.remove(r)
        self.stats["garbled"] += len(hit)
        return bool(hit)

    def _talk(self, delay_s, pkt):
        start = self.talk_from + delay_s
        end = start + self.wire(len(pkt))
        self.talk_from = end  # the next servo of a broadcast read waits for this one
        if self._collide(start, end):
            self.stats["garbled"] += 1
            return
        self.pending.append([start, end, pkt])
        self.pending.sort(key=lambda r: r[1])

    def _deliver(self):
        """Statuses whose last byte is out by now, to the client."""
        now = time.monotonic()
        while self.pending and self.pending[0][1] <= now:
            pkt = self.pending.pop(0)[2]
            self.write_wire(pkt)
            self.stats["replies"] += 1
            self.stats["bytes_out"] += len(pkt)

    def status_level(self, dev):
        item = (
            dev.spec.status_return_level
            if isinstance(dev, Servo)
            else tables.NODE_STATUS_RETURN_LEVEL
        )
        return dev.get(item)

    def err_of(self, dev, code=0):
        """ERR byte: P1 bits (angle limit, injected), P2 error number + alert bit."""
        injected = self.faults.errors.get(dev.ident, 0) | dev.alarms()
        if self.protocol == 1:
            return dev.error(1) | injected | code
        if injected and isinstance(dev, Servo):
            dev.set(dev.spec.hardware_error, dev.get(dev.spec.hardware_error) | injected)
        return code | (0x80 if injected else 0)

    def reply(self, dev, inst, params=b"", code=0):
        level = self.status_level(dev)
        if (
            inst == dxl.PING
            or (inst in (dxl.READ, dxl.SYNC_READ, dxl.BULK_READ) and level >= 1)
            or level >= 2
        ):
            self.send(dev, self.err_of(dev, code), params)

    def elapsed(self, now):
        """Seconds since the first request: the clock of injected brownouts (SimServos:
        the simulated time)."""
        if self._started is None:
            self._started = now
        return now - self._started

    def _brownouts(self, now):
        """Injected brownouts and factory resets that are due: the servo restarts (torque
        off, RAM defaults); reset, it is gone from the bus (Faults.resets)."""
        f = self.faults
        if not (f.brownouts or f.resets):  # every request passes here
            return
        for due, reset in ((f.brownouts, False), (f.resets, True)):
            for ident, t in list(due.items()):
                if self.elapsed(now) >= t - 1e-9:
                    del due[ident]
                    if ident in self.devices:
                        self.devices[ident].power_on()
                    if reset:
                        f.missing.add(ident)
                        f.deaf.add(ident)

    def handle(self, pkt, now):
        self._brownouts(now)
        p, P2 = pkt.params, self.protocol == 2
        if self.half_duplex:  # the request's bytes on the wire, from when they came
            start = max(now, self.master_free)
            self.master_free = self.talk_from = start + self.wire(len(p) + (10 if P2 else 6))
            if self._collide(start, self.master_free):
                self.stats["garbled"] += 1
                return
        elif self.pace:  # the request itself occupies the wire
            self.wire_free = max(now, self.wire_free) + self.wire(len(p) + (10 if P2 else 6))

        def field(off):
            return (p[off] | p[off + 1] << 8, off + 2) if P2 else (p[off], off + 1)

        if pkt.id == dxl.BROADCAST:
            self.broadcast(pkt, field)
            return
        dev = self.devices.get(pkt.id)
        if dev is None or pkt.id in self.faults.missing:
            return
        dev.update(now)
        self.instruction(dev, pkt, field)

    def instruction(self, dev, pkt, field):
        p, P2, inst = pkt.params, self.protocol == 2, pkt.inst
        range_err = 7 if P2 else 1 << 3  # P2 "access", P1 "range"
        # too short: P2 "data length", P1 "instruction" (it has no length error)
        if len(p) < MIN_PARAMS[self.protocol].get(inst, 0):
            self.stats["malformed"] += 1
            self.reply(dev, inst, code=5 if P2 else 1 << 6)
            return
        if inst == dxl.PING:  # P2 answers with model number and firmware version
            fw = dev.spec.firmware if isinstance(dev, Servo) else tables.NODE_FIRMWARE_VERSION
            body = bytes(dev.table[0:2]) + bytes([dev.get(fw)]) if P2 else b""
            self.reply(dev, inst, body)
        elif inst == dxl.READ:
            addr, k = field(0)
            n, _ = field(k)
            if addr + n > len(dev.table):
                self.reply(dev, inst, code=range_err)
            else:
                self.reply(dev, inst, bytes(dev.table[addr : addr + n]))
        elif inst in (dxl.WRITE, dxl.REG_WRITE):
            addr, k = field(0)
            data = p[k:]
            if not dev.writable(addr, len(data)):
                self.reply(dev, inst, code=range_err)
                return
            if inst == dxl.REG_WRITE:
                dev.pending = (addr, data)
            else:
                self.apply(dev, addr, data)
            self.reply(dev, inst)
        elif inst == dxl.ACTION:
            self.action(dev)
            self.reply(dev, inst)
        elif inst in (dxl.RESET, dxl.REBOOT):
            if isinstance(dev, Servo):
                if P2:
                    dev.set(dev.spec.hardware_error, 0)
                if inst == dxl.RESET:
                    dev.set(dev.spec.torque_enable, 0)
            self.reply(dev, inst)
        else:
            self.reply(dev, inst, code=2 if P2 else 1 << 6)  # instruction error

    def apply(self, dev, addr, data):
        dev.table[addr : addr + len(data)] = data
        if isinstance(dev, Servo):
            dev.after_write(addr, len(data))
            new_id = dev.get(dev.spec.id)
            if new_id != dev.ident and new_id not in self.devices:
                del self.devices[dev.ident]
                dev.ident = new_id
                self.devices[new_id] = dev

    def action(self, dev):
        if dev.pending is not None:
            self.apply(dev, *dev.pending)
            dev.pending = None

    def broadcast(self, pkt, field):
        p, P2, inst = pkt.params, self.protocol == 2, pkt.inst
        now = time.monotonic()
        if inst == dxl.SYNC_WRITE:
            addr, k = field(0)
            n, k = field(k)
            while k + 1 + n <= len(p):
                dev = self.devices.get(p[k])
                if dev is not None and p[k] not in self.faults.deaf and dev.writable(addr, n):
                    dev.update(now)
                    self.apply(dev, addr, p[k + 1 : k + 1 + n])
                k += 1 + n
        elif inst == dxl.BULK_WRITE and P2:
            k = 0
            while k + 5 <= len(p):
                dev = self.devices.get(p[k])
                addr, n = p[k + 1] | p[k + 2] << 8, p[k + 3] | p[k + 4] << 8
                if dev is not None and dev.writable(addr, n):
                    self.apply(dev, addr, p[k + 5 : k + 5 + n])
                k += 5 + n
        elif inst == dxl.SYNC_READ and P2:
            addr, n = p[0] | p[1] << 8, p[2] | p[3] << 8
            for ident in p[4:]:
                self.read_for(ident, addr, n, now)
        elif inst == dxl.BULK_READ:
            if P2:
                entries = [
                    (p[k], p[k + 1] | p[k + 2] << 8, p[k + 3] | p[k + 4] << 8)
                    for k in range(0, len(p) - 4, 5)
                ]
            else:
                entries = [(p[k + 1], p[k + 2], p[k]) for k in range(1, len(p) - 2, 3)]
            for ident, addr, n in entries:
                self.read_for(ident, addr, n, now)
        elif inst == dxl.ACTION:
            for dev in list(self.devices.values()):
                self.action(dev)
        elif inst == dxl.PING and P2:
            for ident in sorted(self.devices):
                dev = self.devices[ident]
                self.instruction(dev, pkt._replace(id=ident), field)
        elif inst == dxl.WRITE:
            addr, k = field(0)
            for dev in list(self.devices.values()):
                if dev.ident not in self.faults.deaf and dev.writable(addr, len(p) - k):
                    dev.update(now)
                    self.apply(dev, addr, p[k:])

    def read_for(self, ident, addr, n, now):
        dev = self.devices.get(ident)
        if dev is None or addr + n > len(dev.table):
            return
        dev.update(now)
        self.reply(dev, dxl.READ, bytes(dev.table[addr : addr + n]))


class EmulatorProcess:
    """The emulator in its own process (`hexapod emulate`), for clients that spin (the
    SDK polls in a loop holding the GIL, which would starve an emulator thread)."""

    def __init__(self, protocol=1, baud=1_000_000, pace=False, link=None, args=()):
        """args: more `hexapod emulate` options (["--sim", "--terrain", "rough"])."""
        import subprocess
        import sys

        cmd = (
            [
                sys.executable,
                "-m",
                "hexapod.cli",
                "emulate",
                "--protocol",
                str(protocol),
                "--baud",
                str(baud),
            ]
            + (["--pace"] if pace else [])
            + (["--link", str(link)] if link else [])
            + list(args)
        )
        self.protocol = protocol
        self.proc = subprocess.Popen(
            cmd, stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, text=True
        )
        assert self.proc.stdout is not None  # stdout=PIPE
        self.path = self.proc.stdout.readline().strip()
        if not (self.path and os.path.exists(self.path)):
            self.proc.kill()
            raise RuntimeError("the emulator process did not start")

    def unplug(self):
        """The adapter out and back in 0.3 s (the port is then reached by the link)."""
        import signal

        self.proc.send_signal(signal.SIGUSR1)

    def stop(self):
        self.proc.terminate()
        try:
            self.proc.wait(timeout=5)
        except Exception:
            self.proc.kill()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.stop()
