"""A simulated walk: controller settled in open loop, robot on ODE, log and metrics."""
from dataclasses import dataclass, field

import numpy as np

from . import Controller
from .metrics import walk_metrics
from .params import NLEGS, Params
from .run import run
from .sim import SimConfig, SimRobot, Terrain

WARMUP = 1000   # controller steps before the robot moves: every gait has settled (SPEC 3)
BLEND = 25      # steps to hand over from the standing pose to the controller's targets
SETTLE = 50     # further steps left out of the metrics


@dataclass
class Walk:
    period: int = 4
    seconds: float = 10.0
    terrain: Terrain = field(default_factory=Terrain)
    params: Params = field(default_factory=Params)
    config: SimConfig = field(default_factory=SimConfig)
    switch_to: int = None
    switch_at: float = None  # s after the start
    warmup: int = WARMUP


def settled_controller(params, period, warmup=WARMUP):
    """A controller run in open loop on static loads until its gait has settled."""
    ctl = Controller(params, period)
    ctl.run(np.full((warmup, NLEGS), params.leg_load))
    return ctl


def simulate(w, progress=False, label="walk"):
    """Run the walk; returns (log, metrics)."""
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
