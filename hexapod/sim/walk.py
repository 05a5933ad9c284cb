"""A simulated walk: controller settled in open loop, robot on ODE, log and metrics.

The warm-up: before the robot moves, the controller runs WARMUP steps (20 s) in open
loop on static loads. From reset the CPG and its delay line take 191-423 steps to settle
into the gait (docs/controller.md); a controller started fresh on the robot walks that
transient (0.89 m in 10 s instead of 1.56 m for the tripod). Then BLEND steps hand over
from the standing pose to the controller's targets, and SETTLE more are left out of the
metrics.
"""
from __future__ import annotations

import json
import math
import os
from dataclasses import dataclass, field

import numpy as np

from .. import Controller
from .metrics import walk_metrics
from ..params import NLEGS, Params
from ..run import run
from .terrain import Terrain
from .world import SimConfig, SimRobot

WARMUP = 1000   # controller steps before the robot moves: every gait has settled (docs/spec.md 3)
BLEND = 25      # steps to hand over from the standing pose to the controller's targets
SETTLE = 50     # further steps left out of the metrics
CONTROLLERS = ("host", "bus", "firmware")


@dataclass
class Walk:
    """One walk's settings: gait period, length (s), terrain, parameters, simulator
    settings, an optional gait switch (to `switch_to` at `switch_at` s), an optional
    body velocity command (vx, vy, yaw_rate: m/s, m/s, rad/s; docs/spec.md section 10)
    or a course of them, rows (t, vx, vy, yaw_rate), each from t s on. Without either
    (and before a course's first row), the paper's controller."""
    period: int = 4
    seconds: float = 10.0
    terrain: Terrain = field(default_factory=Terrain)
    params: Params = field(default_factory=Params)
    config: SimConfig = field(default_factory=SimConfig)
    switch_to: int | None = None
    switch_at: float | None = None  # s after the start
    warmup: int = WARMUP
    command: tuple | None = None
    commands: tuple | None = None
    controller: str = "host"  # "host": the direct loop; "bus": over the servo bus;
    #                           "firmware": the firmware image in QEMU over the bus
    faults: dict | None = None  # on the bus: the emulator's faults (hexapod.bus.simbus)

    def __post_init__(self):
        if self.controller not in CONTROLLERS:
            raise ValueError(f"controller must be one of {', '.join(CONTROLLERS)}")
        if self.faults and self.controller == "host":
            raise ValueError("faults are injected on the bus: they need controller='bus' "
                             "or 'firmware'")
        if self.controller == "firmware" and (self.commands or self.switch_to is not None):
            raise ValueError("the firmware walk takes one command, no course or gait "
                             "switch yet")
        if self.controller == "firmware" and self.params != Params().replace(
                heading_hold=self.params.heading_hold, level=self.params.level):
            raise ValueError("the firmware walk runs the image's parameters (the defaults); "
                             "only heading_hold and level are build options")
        if self.command is not None and self.commands is not None:
            raise ValueError("give a command or a course of commands, not both")
        if self.commands is not None:
            self.commands = check_course(self.commands)
        if self.command is not None:
            self.command = tuple(check_course([(0.0, *self.command)])[0][1:])

    def command_steps(self) -> dict:
        """{step: (vx, vy, yaw_rate)} of the walk; step 0's is set before the warm-up."""
        rows = [(0.0, *self.command)] if self.command is not None else self.commands or ()
        return {max(0, int(round(t / self.params.dt))): tuple(c) for t, *c in rows}


def check_course(rows):
    """Rows (t, vx, vy, yaw_rate), finite, times ascending from >= 0, as a tuple of
    tuples; ValueError naming the first bad row."""
    out = []
    for i, row in enumerate(rows):
        row = tuple(float(v) for v in row)
        if len(row) != 4 or not all(math.isfinite(v) for v in row):
            raise ValueError(f"command row {i + 1}: want 4 finite numbers t, vx, vy, "
                             f"yaw_rate, got {row}")
        if row[0] < 0 or (out and row[0] <= out[-1][0]):
            raise ValueError(f"command row {i + 1}: times must rise from 0, got t={row[0]}")
        out.append(row)
    if not out:
        raise ValueError("no commands in the course")
    return tuple(out)


def load_course(path: str):
    """A course of commands from a CSV file: rows `t, vx, vy, yaw_rate` in s, m/s, m/s and
    deg/s (as on the command line); a header row and lines starting with # are skipped.
    Rows in the API's units (yaw rate in rad/s); ValueError naming the bad line."""
    import csv
    rows = []
    with open(path, newline="") as f:
        for n, row in enumerate(csv.reader(f), 1):
            if not row or row[0].lstrip().startswith("#") or (n == 1 and row[0].strip() == "t"):
                continue
            try:
                t, vx, vy, yaw = (float(v) for v in row)
            except ValueError:
                raise ValueError(f"{path} line {n}: want t, vx, vy, yaw_rate (numbers), got "
                                 f"{','.join(row)!r}") from None
            rows.append((t, vx, vy, math.radians(yaw)))
    try:
        return check_course(rows)
    except ValueError as e:
        raise ValueError(f"{path}: {e}") from None


def settled_controller(params: Params, period: int, warmup: int = WARMUP, command=None):
    """A controller run in open loop on static loads until its gait has settled (with
    `command` set first: the ramp to it is over too). No IMU readings yet (NaN): the
    body-level feedback starts from the robot's first."""
    ctl = Controller(params, period)
    if command is not None:
        ctl.set_command(*command)
    ctl.run(np.full((warmup, NLEGS), params.leg_load), imu=np.full((warmup, 3), np.nan))
    return ctl


def run_walk(w: Walk, progress: bool | None = False, label: str = "walk"):
    """Run the walk in this process; returns (log, metrics)."""
    par = w.params
    commands = w.command_steps()
    fw_command = None
    if w.controller == "firmware" and 0 in commands:  # in the firmware's units
        from ..firmware.loop import firmware_command
        fw_command, commands[0] = firmware_command(commands[0])
    ctl = settled_controller(par, w.period, w.warmup, commands.pop(0, None))
    steps = int(round(w.seconds / par.dt))
    schedule = {}
    if w.switch_to is not None:
        schedule[int(round(w.switch_at / par.dt))] = w.switch_to
    with SimRobot(par, w.terrain, w.config) as robot:
        if w.controller == "bus":
            from ..bus.simbus import run_on_bus
            log = run_on_bus(ctl, robot, steps, schedule, commands, w.faults,
                             progress=progress, label=label)
        elif w.controller == "firmware":
            from ..firmware.loop import run_firmware
            log = run_firmware(ctl, robot, steps, w.period, w.warmup, BLEND, w.faults,
                               fw_command, progress=progress, label=label)
        else:
            log = run(ctl, robot, steps, schedule, progress=progress, label=label,
                      blend=BLEND, start=robot.offset.copy(), commands=commands)
    gait_period = w.period * (2 * w.period + 1)
    metrics = walk_metrics(log, par, w.terrain, start=min(BLEND + SETTLE, steps - 2),
                           gait_period=gait_period)
    for k in ("bus", "firmware"):
        if k in log:
            metrics[k] = log.pop(k)
    return log, metrics


@dataclass
class Result:
    """A simulated walk: its settings, its log (numpy arrays, one row per 20 ms step:
    see hexapod.run.run) and its metrics (docs/simulation.md)."""
    walk: Walk
    log: dict
    metrics: dict

    def save(self, outdir: str) -> tuple[str, str]:
        """log.npz (with the settings) and metrics.json in outdir; the paths."""
        from ..run import save_log
        os.makedirs(outdir, exist_ok=True)
        paths = os.path.join(outdir, "log.npz"), os.path.join(outdir, "metrics.json")
        save_log(paths[0], self.log, {"walk": self.walk, "metrics": self.metrics})
        with open(paths[1], "w") as f:
            json.dump(self.metrics, f, indent=2)
        return paths


def simulate(period: int = 4, seconds: float = 10.0, terrain: str | Terrain = "flat",
             seed: int = 0, params: Params | None = None, switch_to: int | None = None,
             switch_at: float | None = None, config: SimConfig | None = None,
             command: tuple | None = None, commands=None,
             isolated: bool = True, progress: bool = False) -> Result:
    """Simulate a walk on ODE and measure it: the public entry point.

    period: the CPG period p (4 tripod, 5 tetrapod, 6 transition, 8 and 9 wave);
    terrain: "flat", "rough" (with `seed`) or a Terrain; params: the parameter set
    (default Params()); switch_to/switch_at: change the gait at that time (s);
    command: (vx, vy, yaw_rate) in m/s, m/s, rad/s (body frame: x right, y forward), or
    commands: rows (t, vx, vy, yaw_rate), a course (docs/spec.md section 10).
    isolated: run in a child process, so that ODE aborting (it cannot be caught) raises
    OdeError here instead of ending the caller (a notebook, say).
    """
    if not isinstance(terrain, Terrain):
        terrain = Terrain(terrain, seed)
    w = Walk(period=period, seconds=seconds, terrain=terrain,
             params=params if params is not None else Params(),
             config=config if config is not None else SimConfig(), switch_to=switch_to,
             switch_at=switch_at, command=command, commands=commands)
    if isolated:
        from .isolated import call_isolated
        log, metrics = call_isolated(run_walk, w, progress=progress)
    else:
        log, metrics = run_walk(w, progress=progress)
    return Result(w, log, metrics)
