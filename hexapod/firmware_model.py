"""The firmware's control loop (firmware/main.c) in Python, on the reference controller
and codec: the third implementation that the QEMU and host builds are compared with,
byte for byte on the bus. Also writes the scripted bus input those runs read."""
import math

import numpy as np

from .bus import tables as T
from .params import NJOINTS, Params
from .reference import dxl
from .reference.hx_ctrl import hx_init, hx_set_period, hx_step
from .reference.hx_ik import hx_ik

PROTO = 1
ADDR_TORQUE_ENABLE, ADDR_GOAL_POSITION, ADDR_PRESENT_POSITION = 24, 30, 36
ERR_OVERHEATING, ERR_OVERLOAD = 1 << 2, 1 << 5
TICKS_PER_RAD = 1023 / math.radians(300.0)
CENTRE = 512.0
NSCHED = 8


def script(forces, rpy=None, servo_errors=None, positions=None):
    """The bus input of a scripted run: per tick, the foot-sensor node's reply (forces
    in N, NaN = no reading) and the round-robin servo's reply (error bits per tick from
    servo_errors {tick: err})."""
    n = len(forces)
    rpy = np.zeros((n, 3)) if rpy is None else rpy
    servo_errors = servo_errors or {}
    out = bytearray()
    for t in range(n):
        out += dxl.encode_status(PROTO, T.NODE_ID, 0, T.encode_sensors(forces[t], rpy[t]))
        ident = t % NJOINTS + 1
        pos = 512 if positions is None else int(positions[t])
        out += dxl.encode_status(PROTO, ident, servo_errors.get(t, 0), pos.to_bytes(2, "little"))
    return bytes(out)


def to_ticks(q):
    t = CENTRE + q * TICKS_PER_RAD
    if not t >= 0.0:
        t = 0.0
    if t > 1023.0:
        t = 1023.0
    return int(t + 0.5)


class Firmware:
    """main.c, step for step. run(bus_in, commands, ticks) -> the bytes put on the bus."""

    def __init__(self):
        self.par = Params()
        self.st = hx_init(self.par, 4)
        q, _ = hx_ik(self.par, (self.par.neutral_x, self.par.neutral_y, self.par.neutral_z))
        self.stance = [q[i % 3] for i in range(NJOINTS - 1)] + [0.0]
        self.dec = dxl.Decoder(PROTO)
        self.tx = bytearray()
        self.tick = 0
        self.leg_fault = 0
        self.running = True
        self.telemetry = False
        self.sched = []
        self.line = ""
        self.forces = [0.0] * 6

    # the bus
    def write(self, pkt):
        self.tx += pkt

    def request(self, pkt, ident):
        self.write(pkt)
        while self.pos < len(self.bus_in):
            c = self.bus_in[self.pos]
            self.pos += 1
            p = self.dec.feed_byte(c)
            if p is not None and p.id == ident:
                return p
        return None

    def read_forces(self):
        p = self.request(dxl.read(PROTO, T.NODE_ID, T.NODE_FORCES.addr, T.NODE_SENSORS.size),
                         T.NODE_ID)
        if p is not None and p.inst == 0 and len(p.params) == T.NODE_SENSORS.size:
            self.forces = T.decode_sensors(p.params)[0]
        else:
            self.forces = [math.nan] * 6

    def send_goals(self, q):
        data = b"".join(to_ticks(v).to_bytes(2, "little") for v in q)
        self.write(dxl.sync_write(PROTO, ADDR_GOAL_POSITION, 2, list(range(1, NJOINTS + 1)), data))

    def torque(self, ident, on):
        self.write(dxl.write(PROTO, ident, ADDR_TORQUE_ENABLE, bytes([on])))

    def check_servo(self):
        ident = self.tick % NJOINTS + 1
        leg = (ident - 1) // 3
        p = self.request(dxl.read(PROTO, ident, ADDR_PRESENT_POSITION, 2), ident)
        if p is None:
            return
        if p.inst & (ERR_OVERHEATING | ERR_OVERLOAD) and ident <= 18 and not (
                self.leg_fault >> leg & 1):
            self.leg_fault |= 1 << leg
            for j in range(3):
                self.torque(3 * leg + j + 1, 0)

    # the command channel
    @staticmethod
    def parse_u(s, k):
        """Digits from s[k] on as C's uint32 arithmetic reads them; (value, next index)."""
        v = 0
        while k < len(s) and "0" <= s[k] <= "9":
            v = (v * 10 + ord(s[k]) - 48) & 0xFFFFFFFF
            k += 1
        return v, k

    def command(self, s):
        if s.startswith("@"):
            at, k = self.parse_u(s, 1)
            if len(self.sched) < NSCHED:
                self.sched.append((at, s[k:].lstrip(" ")[:23]))
        elif s.startswith("g"):
            v, _ = self.parse_u(s, 1)
            if 1 <= v <= 12:
                hx_set_period(self.st, v)
        elif s.startswith("s"):
            self.running = False
        elif s.startswith("r"):
            self.running = True
        elif s.startswith("t"):
            self.telemetry = not self.telemetry

    def serve_commands(self):
        while self.cmd_pos < len(self.cmd_in):
            c = self.cmd_in[self.cmd_pos]
            self.cmd_pos += 1
            if c in "\r\n":
                self.command(self.line)
                self.line = ""
            elif len(self.line) < 31:
                self.line += c
        while self.sched and self.tick >= self.sched[0][0]:
            self.command(self.sched.pop(0)[1])

    def run(self, bus_in, commands="", ticks=0):
        self.bus_in, self.pos = bytes(bus_in), 0
        self.cmd_in, self.cmd_pos = commands, 0
        for i in range(1, NJOINTS + 1):
            self.torque(i, 1)
        for _ in range(ticks):
            self.read_forces()
            if self.running:
                out = hx_step(self.st, self.forces)
                self.send_goals(out.joints)
            else:
                self.send_goals(self.stance)
            self.check_servo()
            self.serve_commands()
            self.tick += 1
        return bytes(self.tx)
