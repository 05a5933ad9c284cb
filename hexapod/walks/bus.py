"""The bus driver: the host controller drives the simulated robot over the servo bus
(ServoBus and BusRobot over a pseudo-terminal to SimServos, in lockstep)."""

from contextlib import contextmanager

import numpy as np

from ..bus.emulator import fault_set
from ..bus.master import ServoBus
from ..bus.robot import BusRobot
from ..bus.sim_servos import SimServos
from ..loop import control_loop

# the master's wait for each reply: in lockstep a reply comes at once or never, so this is
# only what a missing device costs, with room for a loaded machine's scheduling: the
# first reply of a cycle waits for the emulator's physics step, which a loaded machine
# stretched past 50 ms once (CI's pure-Python run: a timeout and a retry moved the bus's
# counts, not the walk)
REPLY_TIMEOUT_S = 0.2


@contextmanager
def behind_the_bus(robot, faults=None):
    """`robot` (a SimRobot) behind the servo bus: yields (BusRobot, SimServos, ServoBus),
    the first readings taken; the emulator stopped on leaving."""
    sim = SimServos(robot, faults=fault_set(faults)).start()
    try:
        with ServoBus(sim.path, protocol=1, timeout=REPLY_TIMEOUT_S) as bus:
            backend = BusRobot(bus, sim.cal, robot.par, realtime=False)
            backend.start(ramp_s=0.0)
            backend.first_readings()
            yield backend, sim, bus
    finally:
        sim.stop()


# the simulation's truth a bus walk's log takes from the emulated robot
TRUTH_KEYS = (
    "body",
    "feet",
    "skeleton",
    "halves",
    "ir_true",
    "collision",
    "battery",
    "servo_v",
    "servo_reset",
    "work_j",
)


def with_truth(log, sim, steps, master):
    """The bus walk's log with the simulation's truth per step (from the stopped
    emulator `sim`) and the bus's counts under "bus" (`master`: the master's)."""
    # the emulator's counts only now that its thread has ended: it counts a reply after
    # sending it, so a count read while it runs can miss the last one
    truth = sim.truth_log()
    for k in (*TRUTH_KEYS, "ir_sim"):
        if k in truth:  # those of obstacles, IR or a battery only with them
            log[k] = truth[k][-steps - 1 : -1]  # row k: the state the step-k reading saw
    log["joints_sim"] = truth["joints"][-steps - 1 : -1]  # every joint, every step
    log["goals"] = np.array(sim.goals)  # the goal ticks of each cycle
    log["bus"] = {
        "frames": sim.frames,
        **sim.stats,
        **{f"master_{k}": v for k, v in master.items()},
    }
    return log


def run_on_bus(
    controller,
    robot,
    steps,
    schedule=None,
    commands=None,
    faults=None,
    blend=0,
    progress=False,
    label="walk",
    guard=None,
):
    """control_loop with `robot` behind the servo bus (servo-tick and 0.01 N quantisation,
    as the firmware sees it), with the power guard `guard` if any (it reads the servos'
    present voltage). Returns control_loop's log, with the simulation's truth per step and
    the bus's counts under "bus"."""
    with behind_the_bus(robot, faults) as (backend, sim, bus):
        log = control_loop(
            controller,
            backend,
            steps,
            schedule,
            progress=progress,
            label=label,
            blend=blend,
            start=robot.offset.copy(),
            commands=commands,
            guard=guard,
        )
        master = dict(bus.stats)
    return with_truth(log, sim, steps, master)
