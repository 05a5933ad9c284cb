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


@dataclass
class Walk:
    """One walk's settings: gait period, length (s), terrain, parameters, simulator
    settings, an optional gait switch (to `switch_to` at `switch_at` s)."""
    period: int = 4
    seconds: float = 10.0
    terrain: Terrain = field(default_factory=Terrain)
    params: Params = field(default_factory=Params)
    config: SimConfig = field(default_factory=SimConfig)
    switch_to: int | None = None
    switch_at: float | None = None  # s after the start
    warmup: int = WARMUP


def settled_controller(params: Params, period: int, warmup: int = WARMUP):
    """A controller run in open loop on static loads until its gait has settled."""
    ctl = Controller(params, period)
    ctl.run(np.full((warmup, NLEGS), params.leg_load))
    return ctl


def run_walk(w: Walk, progress: bool | None = False, label: str = "walk"):
    """Run the walk in this process; returns (log, metrics)."""
    par = w.params
    ctl = settled_controller(par, w.period, w.warmup)
    steps = int(round(w.seconds / par.dt))
    schedule = {}
    if w.switch_to is not None:
        schedule[int(round(w.switch_at / par.dt))] = w.switch_to
    with SimRobot(par, w.terrain, w.config) as robot:
        log = run(ctl, robot, steps, schedule, progress=progress, label=label,
                  blend=BLEND, start=robot.offset.copy())
    gait_period = w.period * (2 * w.period + 1)
    metrics = walk_metrics(log, par, w.terrain, start=min(BLEND + SETTLE, steps - 2),
                           gait_period=gait_period)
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
             isolated: bool = True, progress: bool = False) -> Result:
    """Simulate a walk on ODE and measure it: the public entry point.

    period: the CPG period p (4 tripod, 5 tetrapod, 6 transition, 8 and 9 wave);
    terrain: "flat", "rough" (with `seed`) or a Terrain; params: the parameter set
    (default Params()); switch_to/switch_at: change the gait at that time (s).
    isolated: run in a child process, so that ODE aborting (it cannot be caught) raises
    OdeError here instead of ending the caller (a notebook, say).
    """
    if not isinstance(terrain, Terrain):
        terrain = Terrain(terrain, seed)
    w = Walk(period=period, seconds=seconds, terrain=terrain,
             params=params if params is not None else Params(),
             config=config if config is not None else SimConfig(), switch_to=switch_to,
             switch_at=switch_at)
    if isolated:
        from .isolated import call_isolated
        log, metrics = call_isolated(run_walk, w, progress=progress)
    else:
        log, metrics = run_walk(w, progress=progress)
    return Result(w, log, metrics)
