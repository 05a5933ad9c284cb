"""The firmware's control loop (firmware/main.c) in Python, on the reference controller
and codec: the third implementation that the QEMU and host builds are compared with,
byte for byte on the bus. Also writes the scripted bus input those runs read."""

import math

import numpy as np

from ..bus import tables
from ..params import NJOINTS, Params
from ..power import NORMAL, SAT, SITTING, WARNING, seated
from ..reference import dxl
from ..reference.hx_cmd import hx_set_command
from ..reference.hx_ctrl import hx_init, hx_set_period, hx_step
from ..reference.hx_ik import hx_ik
from ..reference.hx_nav import hx_set_route
from ..reference.hx_pose import hx_set_pose_fix
from .fil import guard_defs

PROTO = 1
ADDR_TORQUE_ENABLE, ADDR_GOAL_POSITION, ADDR_PRESENT_POSITION = 24, 30, 36
ADDR_PRESENT_VOLTAGE = 42
STATE_LEN = ADDR_PRESENT_VOLTAGE + 1 - ADDR_TORQUE_ENABLE  # one READ: 24..42
ERR_OVERHEATING, ERR_OVERLOAD = 1 << 2, 1 << 5
TICKS_PER_RAD = 1023 / math.radians(300.0)
CENTRE = 512.0
NSCHED = 16
LINE_MAX = 47
V_MAX = 10000  # mm/s, mrad/s
V_ERROR = "error: v <vx mm/s> <vy mm/s> <yaw mrad/s>, each -10000..10000"
W_MAX = 1000000000  # mm
W_ERROR = "error: w <x mm> <y mm>, each -1000000000..1000000000"
ROUTE_MAX = 16
U32 = 0xFFFFFFFF
VOLTS_NONE = 255  # no reading yet


def script(forces, rpy=None, servo_errors=None, ir=None, volts=None):
    """The bus input of a scripted run: per tick, the foot-sensor node's reply (forces
    in N, NaN = no reading; ir in m, NaN = nothing) and the replies of that tick's half
    of the servos (torque enable to present voltage: torque on, at its centre, volts[t]
    in 0.1 V, 120 without; error bits from servo_errors {(tick, id): err})."""
    n = len(forces)
    rpy = np.zeros((n, 3)) if rpy is None else rpy
    servo_errors = servo_errors or {}
    out = bytearray()
    for t in range(n):
        sensors = tables.encode_sensors(forces[t], rpy[t], None if ir is None else ir[t])
        out += dxl.encode_status(PROTO, tables.NODE_ID, 0, sensors)
        state = bytearray(STATE_LEN)
        state[0] = 1
        at = ADDR_PRESENT_POSITION - ADDR_TORQUE_ENABLE
        state[at : at + 2] = int(CENTRE).to_bytes(2, "little")
        state[ADDR_PRESENT_VOLTAGE - ADDR_TORQUE_ENABLE] = 120 if volts is None else volts[t]
        for ident in half(t):
            out += dxl.encode_status(PROTO, ident, servo_errors.get((t, ident), 0), bytes(state))
    return bytes(out)


def half(tick):
    """The servo IDs read at a tick: the odd ones, then the even (main.c's check_servos)."""
    return range(tick % 2 + 1, NJOINTS + 1, 2)


def to_ticks(q):
    t = CENTRE + q * TICKS_PER_RAD
    if not t >= 0.0:
        t = 0.0
    if t > 1023.0:
        t = 1023.0
    return int(t + 0.5)


class Firmware:
    """main.c, step for step. run(bus_in, commands, ticks) -> the bytes put on the bus."""

    def __init__(self, params=None, guard=None):
        """params: Params() or, for an image built with HX_HEADING_HOLD / HX_LEVEL /
        HX_NAV / HX_AVOID / HX_AVOID_MEMORY / HX_AVOID_PLAN / HX_NAV_CRAB, those switches
        on it; guard: the PowerLimits of an image built with HX_GUARD
        (hexapod.firmware.fil.guard_defs)."""
        self.par = Params() if params is None else params
        self.guard = guard
        self.st = hx_init(self.par, 4)
        if self.par.nav:  # from the start at the origin facing +y
            hx_set_pose_fix(self.st, 0.0, 0.0, 0.0)
        self.route = []  # waypoints given by "w", m
        q, _ = hx_ik(self.par, (self.par.neutral_x, self.par.neutral_y, self.par.neutral_z))
        self.stance = [q[i % 3] for i in range(NJOINTS - 1)] + [0.0]
        self.dec = dxl.Decoder(PROTO, gap=1)
        self.bus_turn = 0
        self.tx = bytearray()
        self.tick = 0
        self.leg_fault = 0
        self.volts = [VOLTS_NONE] * NJOINTS  # each servo's last present voltage, 0.1 V
        self.volts_said = 0  # the lowest of a round, as last said ("V")
        self.lost = set()  # servo ids that stopped answering
        self.probe = 0  # the lost servo last asked again
        self.lost_new = False
        self.all_off = False
        if guard is not None:
            g = {k: int(v) for k, v in guard_defs(guard, self.par.dt).items() if k[-1] != "Z"}
            self.levels = [g["HX_GUARD_WARN"], g["HX_GUARD_CRIT"]]
            self.hold, self.sit = g["HX_GUARD_HOLD"], g["HX_GUARD_SIT"]
            self.pw_state, self.below, self.pw_sit = NORMAL, [0, 0], 0
            self.seat = list(seated(self.par))
        self.running = True
        self.telemetry = False
        self.sched = []  # (tick, command), sorted by tick
        self.line = ""
        self.line_long = False
        self.out = []  # what the command channel printed
        self.forces = [0.0] * 6
        self.rpy = [0.0] * 3
        self.ir = [0.0] * 6  # m, 0 for nothing in range (main.c's in.ir)

    # the bus
    def write(self, pkt):
        self.tx += pkt

    def request(self, pkt, ident):
        self.write(pkt)
        self.bus_turn = (self.bus_turn + 1) & U32
        while self.pos < len(self.bus_in):
            c = self.bus_in[self.pos]
            self.pos += 1
            p = self.dec.feed_byte(c, self.bus_turn)
            if p is not None and p.id == ident:
                return p
        return None

    def read_sensors(self):
        p = self.request(
            dxl.read(PROTO, tables.NODE_ID, tables.NODE_FORCES.addr, tables.NODE_SENSORS.size),
            tables.NODE_ID,
        )
        if p is not None and p.inst == 0 and len(p.params) == tables.NODE_SENSORS.size:
            self.forces, self.rpy, ir = tables.decode_sensors(p.params)
            self.ir = [0.0] * 6 if ir is None else [0.0 if v != v else v for v in ir]
        else:
            self.forces, self.rpy, self.ir = [math.nan] * 6, [math.nan] * 3, [0.0] * 6

    def send_goals(self, q):
        data = b"".join(to_ticks(v).to_bytes(2, "little") for v in q)
        self.write(dxl.sync_write(PROTO, ADDR_GOAL_POSITION, 2, list(range(1, NJOINTS + 1)), data))

    def torque(self, first, n, on):
        """Servos first..first+n-1 in one broadcast SYNC_WRITE (main.c's torque)."""
        self.write(
            dxl.sync_write(
                PROTO, ADDR_TORQUE_ENABLE, 1, list(range(first, first + n)), bytes([on] * n)
            )
        )

    def check_servo(self, ident, tries):
        leg = (ident - 1) // 3
        for _ in range(tries):  # a reply lost to noise is asked for again
            p = self.request(dxl.read(PROTO, ident, ADDR_TORQUE_ENABLE, STATE_LEN), ident)
            if p is not None and len(p.params) == STATE_LEN:
                break
        else:
            if ident not in self.lost:
                self.lost.add(ident)
                self.lost_new = True
                self.out.append(f"L servo {ident} lost")
            return
        self.lost.discard(ident)
        faulted = ident <= 18 and self.leg_fault >> leg & 1
        if p.inst:
            if p.inst & (ERR_OVERHEATING | ERR_OVERLOAD) and ident <= 18 and not faulted:
                self.leg_fault |= 1 << leg
                self.torque(3 * leg + 1, 3, 0)
                self.out.append(f"F leg {leg} torque off")
            return
        if not p.params[0] and not self.all_off and not faulted:
            self.torque(ident, 1, 1)
            self.out.append(f"R servo {ident} restarted: torque on")
        self.volts[ident - 1] = p.params[ADDR_PRESENT_VOLTAGE - ADDR_TORQUE_ENABLE]

    def check_servos(self):
        for ident in half(self.tick):
            if ident not in self.lost:
                self.check_servo(ident, 3)
        if self.lost and self.tick % NJOINTS == 0:  # a lost servo is asked again
            self.probe = min((i for i in self.lost if i > self.probe), default=min(self.lost))
            self.check_servo(self.probe, 1)
        low = min(self.volts)
        if self.tick % 2 and low != VOLTS_NONE and low != self.volts_said:
            self.volts_said = low
            self.out.append(f"V {low}")

    def guarded(self, q):
        """main.c's guard(): the goals sent, the power guard's say on them."""
        if self.guard is None:
            self.lost_new = False
            return q
        low = min(self.volts)
        if self.pw_state <= WARNING:
            if low != VOLTS_NONE:
                self.below = [b + 1 if low < v else 0 for b, v in zip(self.below, self.levels)]
            if self.pw_state == NORMAL and self.below[0] >= self.hold:
                self.pw_state = WARNING
                hx_set_period(self.st, self.guard.slow_period)
                self.out.append(f"P warning: supply {low}: slow gait")
            if self.below[1] >= self.hold or self.lost_new:
                self.pw_state, self.pw_from = SITTING, list(q)
                what = "servo lost" if self.lost_new else "critical"
                self.out.append(f"P {what}: sitting down")
        self.lost_new = False
        if self.pw_state < SITTING:
            return q
        self.pw_sit = min(self.pw_sit + 1, self.sit)
        k, first = self.pw_sit, self.sit // 3
        if k <= first:
            a = k / first
            goal = [(1.0 - a) * f + a * s for f, s in zip(self.pw_from, self.stance)]
        else:
            a = (k - first) / (self.sit - first)
            goal = [(1.0 - a) * s + a * z for s, z in zip(self.stance, self.seat)]
        if k == self.sit:
            self.pw_state = SAT
        return goal

    def guard_seated(self):
        if self.guard is not None and self.pw_state == SAT and not self.all_off:
            self.all_off = True
            self.torque(1, NJOINTS, 0)
            self.out.append("P seated: torque off")

    # the command channel
    @staticmethod
    def parse_u(s, k, top):
        """Decimal digits from s[k] on, at most top; (value, next index), or None if there
        are none or they exceed top (main.c's parse_u)."""
        j = k
        while j < len(s) and "0" <= s[j] <= "9":
            j += 1
        if j == k or int(s[k:j]) > top:
            return None
        return int(s[k:j]), j

    @classmethod
    def parse_arg(cls, s, k, top=V_MAX):
        """ " <integer>" from s[k] on, |value| <= top: (value, next index) or None."""
        if k >= len(s) or s[k] != " ":
            return None
        neg = s[k + 1 : k + 2] == "-"
        r = cls.parse_u(s, k + 1 + neg, top)
        return None if r is None else (-r[0] if neg else r[0], r[1])

    @classmethod
    def parse_cmd(cls, s):
        """(kind, arg) of one whole command, or the error main.c prints."""
        if s.startswith("v"):
            k, v = 1, []
            for _ in range(3):
                r = cls.parse_arg(s, k)
                if r is None:
                    return V_ERROR
                v.append(r[0])
                k = r[1]
            return V_ERROR if k != len(s) else ("v", tuple(v))
        if s.startswith("w"):
            k, v = 1, []
            for _ in range(2):
                r = cls.parse_arg(s, k, W_MAX)
                if r is None:
                    return W_ERROR
                v.append(r[0])
                k = r[1]
            return W_ERROR if k != len(s) else ("w", tuple(v))
        if s.startswith("g"):
            r = cls.parse_u(s, 1, 12)
            if r is None or r[0] < 1 or r[1] != len(s):
                return "error: period 1..12"
            return "g", r[0]
        if s in ("s", "r", "t", "n"):
            return s, 0
        return "error: unknown command"

    def execute(self, c):
        kind, arg = c
        if kind == "g":
            hx_set_period(self.st, arg)
            self.out.append(f"ok p={arg}")
        elif kind == "s":
            self.running = False
            self.out.append("stopped")
        elif kind == "r":
            self.running = True
            self.out.append("running")
        elif kind == "t":
            self.telemetry = not self.telemetry
        elif kind == "w":
            if len(self.route) == 2 * ROUTE_MAX:
                self.out.append("error: route full")
            else:
                self.route += [v / 1000.0 for v in arg]
                self.out.append(f"ok w {len(self.route) // 2}")
        elif kind == "n":
            ok = bool(self.route) and hx_set_route(self.st, self.route)
            self.out.append("ok n" if ok else "error: route refused")
            self.route = []
        elif kind == "v":
            ok = hx_set_command(self.st, *(v / 1000.0 for v in arg))
            self.out.append("ok v" if ok else "error: v refused")

    def command(self, s):
        if not s:
            return
        at = None
        if s.startswith("@"):
            r = self.parse_u(s, 1, U32)
            if r is None or r[1] == len(s) or s[r[1]] != " ":
                self.out.append("error: @<tick> <command>")
                return
            at, s = r[0], s[r[1] :].lstrip(" ")
        c = self.parse_cmd(s)
        if isinstance(c, str):
            self.out.append(c)
        elif at is None:
            self.execute(c)
        elif len(self.sched) == NSCHED:
            self.out.append("error: schedule full")
        else:
            k = len(self.sched)
            while k > 0 and self.sched[k - 1][0] > at:  # after equal ticks
                k -= 1
            self.sched.insert(k, (at, c))

    def serve_commands(self):
        while self.cmd_pos < len(self.cmd_in):
            c = self.cmd_in[self.cmd_pos]
            self.cmd_pos += 1
            if c in "\r\n":
                if self.line_long:
                    self.out.append("error: line too long")
                else:
                    self.command(self.line)
                self.line, self.line_long = "", False
            elif len(self.line) < LINE_MAX:
                self.line += c
            else:
                self.line_long = True
        while self.sched and self.tick >= self.sched[0][0]:
            self.execute(self.sched.pop(0)[1])

    def run(self, bus_in, commands="", ticks=0, stall_at=None):
        """stall_at: the tick at which the board reports a stall (the host board's
        HX_STALL_AT)."""
        self.bus_in, self.pos = bytes(bus_in), 0
        self.cmd_in, self.cmd_pos = commands, 0
        self.torque(1, NJOINTS, 1)
        for _ in range(ticks):
            if self.tick == stall_at:  # the loop missed ticks: safe stance, wait for "r"
                self.running = False
                self.out.append("W stall: safe stance")
            self.read_sensors()
            if self.running:
                roll, pitch, yaw = self.rpy
                out = hx_step(self.st, self.forces, roll, pitch, yaw, self.ir)
                self.send_goals(self.guarded(out.joints))
            else:
                self.send_goals(self.guarded(self.stance))
            self.check_servos()
            self.guard_seated()
            self.serve_commands()
            self.tick += 1
        return bytes(self.tx)
