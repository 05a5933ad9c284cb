"""The firmware driver (docs/firmware.md): the mps2-an385 image in QEMU walks the
simulated robot over the servo bus. QEMU's UART0 is the pseudo-terminal of SimServos on
the FIL wire (the reply timeout as a token on the wire, in no clock); the image is built
with the walk's gait, the same warm-up and hand-over as the host loop, and as many ticks
as the walk has steps; the simulation advances one period per goal SYNC_WRITE.

The log's controller columns (swing, feedback state, joint targets...) are the core
replayed in this process on exactly the readings the firmware was sent; the replay's goal
ticks are then compared with the firmware's, tick by tick, so the log is the firmware's
or the walk fails (FirmwareError)."""

import numpy as np

from ..bus import tables
from ..bus.emulator import fault_set
from ..bus.sim_servos import SimServos
from ..firmware import FirmwareError
from ..firmware.fil import image, run_qemu_on
from ..loop import control_loop
from ..robot import Robot, Sensors


class Replay(Robot):
    """The readings the firmware got, tick by tick, with the simulation's truth."""

    def __init__(self, inputs, truth, dt):
        self.inputs, self.truth, self.dt, self.k = inputs, truth, dt, 0
        self.targets = []

    def read_sensors(self):
        forces, rpy, ir = self.inputs[self.k]
        keys = ("body", "feet", "skeleton", "halves", "ir_true", "collision")
        extra = {key: self.truth[key][self.k] for key in keys if key in self.truth}
        joints = self.truth["joints"][self.k]
        return Sensors(forces=forces, rpy=rpy, joints=joints, ir=ir, extra=extra)

    def write_targets(self, joints):
        self.targets.append(np.asarray(joints, float))

    def advance(self):
        self.k += 1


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
):
    """The walk under the firmware. Returns control_loop's log (see the module docstring),
    with the bus counts under "bus" and the firmware's telemetry lines under "firmware".
    command: the integer (mm/s, mm/s, mrad/s) one the controller was given
    (hexapod.firmware.fil.firmware_command); route: the controller's route in integer mm
    (hexapod.firmware.fil.firmware_route)."""
    par = controller.params
    elf = image(
        period, steps, warmup, blend, command, par.heading_hold, par.level, route, par.avoid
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
    inputs = []
    for raw in sim.node_reads[:steps]:
        f, rpy, ir = tables.decode_sensors(raw) if raw is not None else (None, None, None)
        inputs.append(
            (
                np.full(6, np.nan) if f is None else np.array(f),
                np.full(3, np.nan) if rpy is None else np.array(rpy),
                None if ir is None else np.array(ir),
            )
        )
    replay = Replay(inputs, truth, robot.dt)
    log = control_loop(
        controller,
        replay,
        steps,
        progress=progress,
        label=label,
        blend=blend,
        start=robot.offset.copy(),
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
