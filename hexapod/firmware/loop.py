"""Firmware in the loop (docs/firmware.md): the mps2-an385 image in QEMU walks the
simulated robot over the servo bus. QEMU's UART0 is the pseudo-terminal of a SimBus in
FIL mode (the reply timeout as a token on the wire, in no clock), the image is built with
the walk's gait, the same warm-up and hand-over as the host loop, and as many ticks as the
walk has steps; the simulation advances one period per goal SYNC_WRITE.

The log's controller columns (swing, feedback state, joint targets...) are the core
replayed in this process on exactly the readings the firmware was sent; the replay's goal
ticks are then compared with the firmware's, tick by tick, so the log is the firmware's
or the walk fails (FirmwareError)."""
import subprocess
import tempfile
from pathlib import Path

import numpy as np

from . import QEMU, FirmwareError, build
from ..backend import RobotBackend, Sensors
from ..bus import tables as T
from ..bus.simbus import SimBus, fault_set


def firmware_command(command):
    """A velocity command in the firmware's units (integer mm/s, mm/s, mrad/s) and back in
    the API's, as the firmware computes it: (ints, floats)."""
    ints = tuple(int(round(v * 1000.0)) for v in command)
    return ints, tuple(v / 1000.0 for v in ints)


def image(period, ticks, warmup, blend, command=None, heading_hold=False, level=False):
    """The FIL image of a walk (built once per setting, then reused; one build at a time,
    as the workers of a sweep may all ask at once). command: integer mm/s, mm/s, mrad/s;
    heading_hold, level: the body-level feedback's switches (docs/spec.md section 11)."""
    import fcntl

    from . import source_tree
    defs = f"-DHX_WARMUP={warmup} -DHX_BLEND={blend} -DHX_PERIOD={period} -DFIL=1"
    variant = f"fil-p{period}-w{warmup}-b{blend}"
    if command is not None:
        defs += " -DHX_COMMAND=" + ",".join(map(str, command))
        variant += "-v" + "_".join(map(str, command))
    if heading_hold or level:
        defs += f" -DHX_HEADING_HOLD={int(heading_hold)} -DHX_LEVEL={int(level)}"
        variant += f"-h{int(heading_hold)}l{int(level)}"
    lock = source_tree() / "firmware" / "build" / ".fil.lock"
    lock.parent.mkdir(parents=True, exist_ok=True)
    with open(lock, "w") as f:
        fcntl.flock(f, fcntl.LOCK_EX)
        return build("mps2_an385", ticks=ticks, variant=variant, make_vars=[f"DEFS={defs}"])


def run_qemu_on(elf, bus_path, timeout):
    """QEMU with UART0 on the serial device bus_path; (returncode, telemetry)."""
    with tempfile.TemporaryDirectory() as d:
        d = Path(d)
        (d / "cmd.in").write_text("")
        (d / "cmd.out").write_text("")
        try:
            r = subprocess.run(
                ["timeout", str(timeout), QEMU, "-M", "mps2-an385", "-display", "none",
                 "-monitor", "none", "-semihosting-config", "enable=on,target=native",
                 "-icount", "shift=0", "-kernel", str(elf),
                 "-chardev", f"serial,id=bus,path={bus_path}", "-serial", "chardev:bus",
                 "-chardev", f"pipe,id=cmd,path={d / 'cmd'}", "-serial", "chardev:cmd"],
                stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE,
                text=True, timeout=timeout + 10)
        except FileNotFoundError:
            raise FirmwareError(f"{QEMU} not found: install qemu-system-arm") from None
        if r.returncode == 124:
            raise FirmwareError(f"the firmware walk did not finish within {timeout} s")
        return r.returncode, (d / "cmd.out").read_text() + r.stderr


class Replay(RobotBackend):
    """The readings the firmware got, tick by tick, with the simulation's truth."""

    def __init__(self, inputs, truth, dt):
        self.inputs, self.truth, self.dt, self.k = inputs, truth, dt, 0
        self.targets = []

    def read_sensors(self):
        forces, rpy = self.inputs[self.k]
        extra = {key: self.truth[key][self.k] for key in ("body", "feet", "skeleton", "halves")}
        return Sensors(forces=forces, rpy=rpy, joints=self.truth["joints"][self.k], extra=extra)

    def write_targets(self, joints):
        self.targets.append(np.asarray(joints, float))

    def advance(self):
        self.k += 1


def run_firmware(controller, robot, steps, period, warmup, blend, faults=None, command=None,
                 progress=False, label="walk"):
    """The walk under the firmware; run()'s log (see module docstring), with the bus
    counts and the firmware's output under "bus" and "firmware". command: the integer
    (mm/s, mm/s, mrad/s) one the controller was given (firmware_command)."""
    from ..run import run

    par = controller.params
    elf = image(period, steps, warmup, blend, command, par.heading_hold, par.level)
    sim = SimBus(robot, fil=True, faults=fault_set(faults)).start()
    try:
        code, telemetry = run_qemu_on(elf, sim.path, timeout=30 + 0.1 * steps)  # 5x margin
    finally:
        sim.stop()
    if code != 0 or sim.frames != steps:
        raise FirmwareError(f"the firmware walk ended with status {code} after {sim.frames} "
                            f"of {steps} cycles:\n{telemetry}")
    truth = sim.truth_log()
    inputs = [(np.full(6, np.nan), np.full(3, np.nan)) if raw is None else
              tuple(map(np.array, T.decode_sensors(raw))) for raw in sim.node_reads[:steps]]
    replay = Replay(inputs, truth, robot.dt)
    log = run(controller, replay, steps, progress=progress, label=label, blend=blend,
              start=robot.offset.copy())
    log["joints_sim"] = truth["joints"][:steps]
    mine = np.array([sim.cal.to_ticks(q)[0] for q in replay.targets])
    theirs = np.array(sim.goals)
    if not np.array_equal(mine, theirs):
        k = int(np.argwhere(mine != theirs)[0][0])
        raise FirmwareError(f"the replayed controller differs from the firmware at tick {k}: "
                            f"{mine[k].tolist()} vs {theirs[k].tolist()}")
    log["goals"] = theirs
    log["bus"] = {"frames": sim.frames, **sim.stats}
    log["firmware"] = [line for line in telemetry.splitlines() if line.strip()]
    return log
