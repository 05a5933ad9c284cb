"""The firmware driver (docs/firmware.md): the mps2-an385 image in QEMU walks the
simulated robot over the servo bus. The image's bus is the pseudo-terminal of SimServos
(opened by semihosting: hexapod.firmware.qemu) on the FIL wire (the reply timeout as a
token on the wire, in no clock); the image is built with the walk's gait, the same
warm-up and hand-over as the host loop, and as many ticks as the walk has steps; the
simulation advances one period per goal SYNC_WRITE.

The log's controller columns (swing, feedback state, joint targets...) are the core
replayed in this process on exactly the readings the firmware was sent; the replay's goal
ticks are then compared with the firmware's, tick by tick, so the log is the firmware's
or the walk fails (FirmwareError).

LiveFirmware does the same a step at a time, for the live console: the bus lets one
cycle through per step (Lockstep), commands go to the firmware's command channel and
reach the replayed controller at the tick the firmware says it executed them."""

import math
import os
import subprocess
import tempfile
import time
from pathlib import Path

import numpy as np

from ..bus import tables
from ..bus.emulator import fault_set
from ..bus.sim_servos import Lockstep, SimServos
from ..firmware import FirmwareError
from ..firmware.fil import image, run_qemu_on
from ..firmware.mirror import STATE_LEN
from ..firmware.qemu import kill_qemu, qemu_argv, start_qemu
from ..loop import control_loop
from ..params import NJOINTS
from ..robot import Robot, Sensors
from .bus import TRUTH_KEYS

LIVE_TICKS = 2**31 - 1  # a live image's ticks: 497 days at 50 Hz, for ever to a console
START_S = 60.0  # the build and the image's warm-up, at most
CYCLE_S = 10.0  # one control cycle in QEMU, at most (it takes 5-20 ms)


def node_inputs(raw):
    """(forces, rpy, ir) as the firmware read them from the node's sensor bytes (None:
    no intact reply)."""
    f, rpy, ir = tables.decode_sensors(raw) if raw is not None else (None, None, None)
    return (
        np.full(6, np.nan) if f is None else np.array(f),
        np.full(3, np.nan) if rpy is None else np.array(rpy),
        None if ir is None else np.array(ir),
    )


def servo_states(reads, steps):
    """What the firmware knew of its servos at each tick, from its servo READs
    (SimServos.servo_reads), as main.c's check_servo takes them: (supply, lost), the
    lowest present voltage read before the tick (V; NaN: none yet) and, per servo, lost
    in the tick before (no reply to any of its tries)."""
    supply, lost = np.full(steps, np.nan), np.zeros((steps, NJOINTS), bool)
    volts: dict = {}
    gone: set = set()
    tries: dict = {}
    for frame, ident, got in reads:  # a READ after tick k's goals: frame k + 1
        tries.setdefault(frame, {}).setdefault(ident, []).append(got)
    for k in range(steps):
        for ident, got in tries.get(k, {}).items():
            reply = next((g for g in got if g is not None and len(g[1]) == STATE_LEN), None)
            if reply is None:
                lost[k, ident - 1] = ident not in gone
                gone.add(ident)
                continue
            gone.discard(ident)
            if reply[0] == 0:  # no error bit: its state is read
                volts[ident] = reply[1][STATE_LEN - 1]
        if volts:
            supply[k] = min(volts.values()) / 10.0
    return supply, lost


class Replay(Robot):
    """The readings the firmware got, tick by tick (inputs; supply and lost from
    servo_states), with the simulation's truth (rows as SimServos.truth)."""

    def __init__(self, inputs, truth, dt, supply=None, lost=None):
        self.inputs, self.truth, self.dt, self.k = inputs, truth, dt, 0
        self.supply, self.lost = supply, lost
        self.targets = []

    def read_sensors(self):
        forces, rpy, ir = self.inputs[self.k]
        row = self.truth[self.k]
        extra = {key: row[key] for key in TRUTH_KEYS if key in row}
        supply = math.nan
        if self.supply is not None:
            supply = float(self.supply[self.k])
            extra["servo_lost"] = self.lost[self.k]
        return Sensors(
            forces=forces, rpy=rpy, joints=row["joints"], ir=ir, supply=supply, extra=extra
        )

    def write_targets(self, joints):
        self.targets.append(np.asarray(joints, float))

    def set_torque(self, joint, on):
        """The firmware's guard switched it (main.c): nothing to do here."""

    def advance(self):
        self.k += 1


class LiveFirmware(Replay):
    """The firmware image in QEMU walking `sim` (a SimRobot) one control period per
    step, driven by a Stepper whose controller is the image's own, settled as the image
    settles it (hexapod.walks.settled_controller with the image's parameters, command
    and period). read_sensors gives the readings the firmware got this tick;
    write_targets checks the controller's goals against the firmware's (FirmwareError at
    the first that differs); advance lets the cycle through. `send(line, then)` writes a
    line to the firmware's command channel and calls `then()` once the firmware has
    executed it (its "ok"), after the step of that tick, where the firmware took it.
    command: the integer one the image is built with (firmware_command)."""

    def __init__(self, sim, period, params, blend, warmup, command=None):
        elf = image(
            period,
            LIVE_TICKS,
            warmup,
            blend,
            command,
            params.heading_hold,
            params.level,
            nav=True,
            incline=params.incline,
            auto_gait=params.auto_gait,
        )
        self.gate = Lockstep()
        self.bus = SimServos(sim, wire="fil", gate=self.gate)
        super().__init__([], self.bus.truth, sim.dt)
        self.pending: list = []  # (line, then) sent and not yet executed
        self.telemetry: list = []  # every other line the firmware wrote
        self.refused: list = []  # the firmware's errors, with the line refused
        self._text = b""
        self._tmp = tempfile.TemporaryDirectory()
        d = Path(self._tmp.name)
        for end in ("in", "out"):
            os.mkfifo(d / f"cmd.{end}")
        # read-write ends: neither open waits for QEMU's, nor a read for a writer
        self._cmd_in = os.open(d / "cmd.in", os.O_RDWR)
        self._cmd_out = os.open(d / "cmd.out", os.O_RDWR | os.O_NONBLOCK)
        self._err = open(d / "qemu.err", "w+")
        self.qemu = None
        try:
            self.bus.start()
            self.qemu = start_qemu(
                qemu_argv(elf, d / "cmd", bus_device=self.bus.path),
                stdin=subprocess.DEVNULL,
                stdout=subprocess.DEVNULL,
                stderr=self._err,
            )
            self._wait(1, START_S)
        except BaseException:
            self.close()
            raise

    def _wait(self, n, timeout):
        """Until the firmware's n-th goal write has come (its reading for tick n - 1 is
        in, its command channel served after tick n - 2)."""
        end, qemu = time.monotonic() + timeout, self.qemu
        assert qemu is not None
        while not self.gate.wait_arrivals(n, 0.1):
            if qemu.poll() is not None:
                self._err.seek(0)
                raise FirmwareError(
                    f"the firmware ended (status {qemu.returncode}) at tick {self.k}: "
                    + (self._err.read().strip() or "no message")
                )
            if time.monotonic() > end:
                raise FirmwareError(f"the firmware did not answer within {timeout:g} s")

    def read_sensors(self):
        self._wait(self.k + 1, CYCLE_S)
        self.inputs.append(node_inputs(self.bus.node_reads[self.k]))
        return super().read_sensors()

    def write_targets(self, joints):
        mine = self.bus.cal.to_ticks(joints)[0]
        theirs = self.bus.goals[self.k]
        if list(mine) != list(theirs):
            raise FirmwareError(
                f"the replayed controller differs from the firmware at tick {self.k}: "
                f"{list(mine)} vs {list(theirs)}"
            )
        super().write_targets(joints)

    def advance(self):
        self.gate.allow()
        super().advance()
        self._wait(self.k + 1, CYCLE_S)
        self._executed()

    def send(self, line, then=None):
        os.write(self._cmd_in, line.encode() + b"\n")
        self.pending.append((line, then))

    def _executed(self):
        """The firmware's replies so far: each "ok" or "error" answers the oldest line
        sent (the firmware takes them in order)."""
        try:
            while chunk := os.read(self._cmd_out, 4096):
                self._text += chunk
        except BlockingIOError:
            pass
        *lines, self._text = self._text.split(b"\n")
        for raw in lines:
            line = raw.decode(errors="replace")
            if self.pending and line.startswith(("ok", "error")):
                sent, then = self.pending.pop(0)
                if line.startswith("error"):
                    self.refused.append((sent, line))
                elif then is not None:
                    then()
            elif line:
                self.telemetry.append(line)

    def close(self):
        if self._err.closed:
            return
        if self.qemu is not None:
            kill_qemu(self.qemu)
        self.bus.stop()  # the gate first: its thread must not wait
        for fd in (self._cmd_in, self._cmd_out):
            os.close(fd)
        self._err.close()
        self._tmp.cleanup()


def run_firmware(
    controller,
    robot,
    steps,
    period,
    warmup,
    blend,
    faults=None,
    command=None,
    route=None,
    progress=False,
    label="walk",
    guard=None,
    obstacle_map=None,
):
    """The walk under the firmware. Returns control_loop's log (see the module docstring),
    with the bus counts under "bus" and the firmware's telemetry lines under "firmware".
    command: the integer (mm/s, mm/s, mrad/s) one the controller was given
    (hexapod.firmware.fil.firmware_command); route: the controller's route in integer mm
    (hexapod.firmware.fil.firmware_route), obstacle_map its map's points so; guard: a
    PowerGuard, built into the image (HX_GUARD) and replayed on the supply the firmware
    read."""
    par = controller.params
    elf = image(
        period,
        steps,
        warmup,
        blend,
        command,
        par.heading_hold,
        par.level,
        route,
        par.avoid,
        crab=par.nav_crab,
        guard=None if guard is None else guard.limits,
        dt=par.dt,
        incline=par.incline,
        auto_gait=par.auto_gait,
        pose_stride=(par.pose_stride_x, par.pose_stride_y),
        avoid_memory=par.avoid_memory,
        avoid_plan=par.avoid_plan,
        obstacle_map=obstacle_map,
    )
    sim = SimServos(robot, wire="fil", faults=fault_set(faults)).start()
    try:
        code, telemetry = run_qemu_on(elf, sim.path, timeout=30 + 0.1 * steps)  # 5x margin
    finally:
        sim.stop()
    if code != 0 or sim.frames != steps:
        raise FirmwareError(
            f"the firmware walk ended with status {code} after {sim.frames} "
            f"of {steps} cycles:\n{telemetry}"
        )
    truth = sim.truth_log()
    inputs = [node_inputs(raw) for raw in sim.node_reads[:steps]]
    replay = Replay(inputs, sim.truth, robot.dt, *servo_states(sim.servo_reads, steps))
    log = control_loop(
        controller,
        replay,
        steps,
        progress=progress,
        label=label,
        blend=blend,
        start=robot.offset.copy(),
        guard=guard,
    )
    log["joints_sim"] = truth["joints"][:steps]
    mine = np.array([sim.cal.to_ticks(q)[0] for q in replay.targets])
    theirs = np.array(sim.goals)
    if not np.array_equal(mine, theirs):
        k = int(np.argwhere(mine != theirs)[0][0])
        raise FirmwareError(
            f"the replayed controller differs from the firmware at tick {k}: "
            f"{mine[k].tolist()} vs {theirs[k].tolist()}"
        )
    log["goals"] = theirs
    log["bus"] = {"frames": sim.frames, **sim.stats}
    log["firmware"] = [line for line in telemetry.splitlines() if line.strip()]
    return log
