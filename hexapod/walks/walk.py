"""A simulated walk: controller settled in open loop, robot on ODE, log and metrics, by
one of three drivers (host, bus, firmware: this package's modules of those names).

The warm-up: before the robot moves, the controller runs WARMUP steps (20 s) in open
loop on static loads. From reset the CPG and its delay line take 191-423 steps to settle
into the gait (docs/spec.md section 3); a controller started fresh on the robot walks that
transient (0.89 m in 10 s instead of 1.56 m for the tripod). Then BLEND steps hand over
from the standing pose to the controller's targets, and SETTLE more are left out of the
metrics.
"""

from __future__ import annotations

import json
import os
import warnings
from dataclasses import dataclass, field, replace

import numpy as np

from .._select import Controller
from ..bus.emulator import fault_set
from ..controller_io import NO_COMMAND_FORWARD, check_route
from ..firmware.fil import firmware_command, firmware_route
from ..gaits import gait_period
from ..loop import save_log
from ..mcap_log import McapLog, nanoseconds
from ..params import MAP_MAX, NLEGS, Params, check_period
from ..power import PowerGuard, PowerLimits
from ..sim import scene
from ..sim.isolated import call_isolated
from ..sim.metrics import walk_metrics
from ..sim.terrain import Terrain
from ..sim.urdf import urdf
from ..sim.world import SimConfig, SimRobot, check_simulable
from .bus import run_on_bus
from .course import check_course
from .firmware import run_firmware
from .host import run_on_host

WARMUP = 1000  # controller steps before the robot moves: every gait has settled (docs/spec.md 3)
BLEND = 25  # steps to hand over from the standing pose to the controller's targets
SETTLE = 50  # further steps left out of the metrics
CONTROLLERS = ("host", "bus", "firmware")
MAX_SECONDS = 3600.0  # an hour of robot time is already hours of CPU
LINGER_S = 1.0  # s a walk that ends with its route goes on standing (it has come to rest)
MIN_MEASURED_S = 2.0  # the shortest walk whose metrics mean something: they leave out 1.5 s


@dataclass
class Walk:
    """One walk's settings: gait period, length (s), terrain, parameters, simulator
    settings, an optional gait switch (to `switch_to` at `switch_at` s), an optional
    body velocity command (vx, vy, yaw_rate: m/s, m/s, rad/s; docs/spec.md section 10)
    or a course of them, rows (t, vx, vy, yaw_rate), each from t s on. Without either
    (and before a course's first row), the paper's controller.

    controller: "host", the direct loop; "bus", over the servo bus; "firmware", the
    firmware image in QEMU over the bus. faults: on the bus, the emulator's faults as
    plain data (hexapod.bus.emulator.fault_set). route: waypoints ((x, y), ...) in
    metres, world frame (the start at the origin facing +y), walked by the navigator
    (docs/spec.md section 14; it turns on Params.nav and Params.pose). pose_fix_s: every
    so many seconds the pose estimate gets the simulation's truth as an outside fix (as
    motion capture would give it; host walks only). warmup: open-loop
    steps before the walk, a hook for tests (every walk uses WARMUP). power_guard: the
    control loop (host, bus) or the firmware watches the battery's supply (hexapod.power;
    needs config.battery). ground_gaits: ((surface, period), ...), the gait set by the
    true surface under the body as it changes (an oracle: the paper chose its gaits by
    hand so, regions.PAPER_GAITS; host walks on an outdoor terrain only). end_with_route:
    the walk ends LINGER_S after the navigator arrives or gives up (host walks).
    known_obstacles: the terrain's obstacles given to the avoidance as a map before the
    walk (Obstacle.outline: four points each, in whole mm under the firmware; needs
    Params.avoid_memory; docs/spec.md section 14)."""

    period: int = 4
    seconds: float = 10.0
    terrain: Terrain = field(default_factory=Terrain)
    params: Params = field(default_factory=Params)
    config: SimConfig = field(default_factory=SimConfig)
    switch_to: int | None = None
    switch_at: float | None = None  # s after the start
    warmup: int = WARMUP
    command: tuple | None = None
    course: tuple | None = None
    controller: str = "host"
    faults: dict | None = None
    route: tuple | None = None
    pose_fix_s: float | None = None
    power_guard: bool = False
    ground_gaits: tuple | None = None
    end_with_route: bool = False
    known_obstacles: bool = False

    def __post_init__(self):
        """Every rule of a walk, checked before anything runs (a sweep checks each of its
        walks so before starting a cluster): ValueError naming the first broken one."""
        self.period = check_period(self.period)
        if not 0 < self.seconds <= MAX_SECONDS:  # 1e6 s would ask for 27 GB of log
            raise ValueError(f"seconds {self.seconds:g}: a walk lasts up to {MAX_SECONDS:g} s")
        if self.params.avoid and self.route is None:
            raise ValueError("avoidance steers the navigator: it needs a route")
        if self.params.nav_crab and self.route is None:
            raise ValueError("crabbing (nav_crab) is a way to walk a route: it needs a route")
        if self.route is not None and not self.params.model:  # the navigator, on its pose
            self.params = self.params.replace(pose=True, nav=True)
        self.params.validate()
        check_simulable(self.params, self.config)
        if self.switch_to is not None:
            self.switch_to = check_period(self.switch_to)
        if self.controller not in CONTROLLERS:
            raise ValueError(f"controller must be one of {', '.join(CONTROLLERS)}")
        if self.faults:
            fault_set(self.faults)  # the kinds and values, checked now
            if self.faults.get("battery-sag") and not self.config.battery:
                raise ValueError("fault battery-sag sags the pack: it needs the battery")
        if self.faults and self.controller == "host":
            raise ValueError(
                "faults are injected on the bus: they need controller='bus' or 'firmware'"
            )
        if self.controller == "firmware" and (self.course or self.switch_to is not None):
            raise ValueError("the firmware walk takes one command, no course or gait switch yet")
        builds = (
            "heading_hold",
            "level",
            "incline",
            "auto_gait",
            "pose",
            "nav",
            "avoid",
            "avoid_memory",
            "avoid_plan",
            "nav_crab",
            "pose_stride_x",
            "pose_stride_y",
        )
        if self.controller == "firmware" and self.params != Params().replace(
            **{k: getattr(self.params, k) for k in builds}
        ):
            raise ValueError(
                "the firmware walk runs the image's parameters (the defaults); "
                "only heading_hold, level, incline, auto_gait, a route, avoid, avoid_memory, "
                "avoid_plan, nav_crab and pose_stride_x, _y are build options"
            )
        if self.controller == "firmware" and self.params.pose and self.route is None:
            raise ValueError("the firmware estimates its pose only with a route")
        if (self.switch_to is None) != (self.switch_at is None):
            raise ValueError("switch_to and switch_at go together")
        if self.switch_at is not None and not 0 <= self.switch_at < self.seconds:
            raise ValueError(
                f"switch_at {self.switch_at:g} s must lie within the walk (0 .. {self.seconds:g} s)"
            )
        if self.end_with_route and (self.route is None or self.controller != "host"):
            raise ValueError("end_with_route ends a host walk with its route: it needs a route")
        if self.ground_gaits is not None:
            self.ground_gaits = check_ground_gaits(self.ground_gaits, self.terrain)
            if self.controller != "host" or self.switch_to is not None:
                raise ValueError(
                    "ground_gaits sets the gait from the simulation's truth: a host walk "
                    "without a gait switch"
                )
        if self.command is not None and self.course is not None:
            raise ValueError("give a command or a course, not both")
        if (self.command is not None or self.course is not None) and self.params.model:
            raise ValueError(NO_COMMAND_FORWARD)
        if self.course is not None:
            self.course = check_course(self.course)
        if self.command is not None:
            self.command = tuple(check_course([(0.0, *self.command)])[0][1:])
        if self.route is not None:
            if self.command is not None or self.course is not None:
                raise ValueError("give a route or a command or course, not two")
            if self.params.model:
                raise ValueError("the navigator steers: a route needs model=Model.IK")
            xy = check_route(self.route, self.params)
            self.route = tuple(zip(xy[::2], xy[1::2]))
            if self.controller == "firmware":  # in whole mm, as the image is built
                self.route = firmware_route(self.route)[1]
            if self.terrain.obstacles and not self.terrain.along:  # they line the route
                self.terrain = replace(self.terrain, along=self.route)
            self.terrain = self.terrain.covering(self.route)
        if self.power_guard and not self.config.battery:
            raise ValueError(
                "the power guard watches the battery: it needs one (--battery; "
                "SimConfig(battery=True))"
            )
        if self.known_obstacles:
            if not self.params.avoid_memory:
                raise ValueError(
                    "a map of the obstacles is kept by the memory: it needs avoid_memory"
                )
            if len(self.obstacle_map()) > MAP_MAX:
                raise ValueError(f"a map holds {MAP_MAX} points: {MAP_MAX // 4} obstacles at most")
        if self.pose_fix_s is not None:
            if not (self.params.pose and self.controller == "host"):
                raise ValueError("pose fixes need the pose estimate (pose or a route), host walks")
            if not self.params.dt <= self.pose_fix_s <= self.seconds:
                raise ValueError(f"pose_fix_s {self.pose_fix_s:g}: from one step to the walk")

    def obstacle_map(self) -> list:
        """The terrain's obstacles as a map: their outlines' points (x, y), m, world frame
        (in whole mm under the firmware, as its image is built)."""
        points = [p for o in self.terrain.obstacle_list() for p in o.outline()]
        return list(firmware_route(points)[1]) if self.controller == "firmware" else points

    def command_steps(self) -> dict:
        """{step: (vx, vy, yaw_rate)} of the walk; step 0's is set before the warm-up."""
        rows = [(0.0, *self.command)] if self.command is not None else self.course or ()
        return {max(0, int(round(t / self.params.dt))): tuple(c) for t, *c in rows}


def settled_controller(params: Params, period: int, warmup: int = WARMUP, command=None):
    """A controller run in open loop on static loads until its gait has settled (with
    `command` set first: the ramp to it is over too). No IMU readings yet (NaN): the
    body-level feedback starts from the robot's first."""
    ctl = Controller(params, period)
    if command is not None:
        ctl.set_command(*command)
    ctl.run(np.full((warmup, NLEGS), params.leg_load), imu=np.full((warmup, 3), np.nan))
    if params.pose:  # the walk starts at the origin facing +y, whatever the warm-up counted
        ctl.set_pose_fix(0.0, 0.0, 0.0)
    return ctl


def run_walk(w: Walk, progress: bool | None = False, label: str = "walk"):
    """Run the walk in this process. Returns (log, metrics)."""
    par = w.params
    commands = w.command_steps()
    fw_command = None
    if w.controller == "firmware" and 0 in commands:  # in the firmware's units
        fw_command, commands[0] = firmware_command(commands[0])
    ctl = settled_controller(par, w.period, w.warmup, commands.pop(0, None))
    if w.route is not None:
        ctl.set_route(w.route)
    if w.known_obstacles:
        ctl.set_obstacles(w.obstacle_map())
    steps = int(round(w.seconds / par.dt))
    schedule = {}
    if w.switch_to is not None and w.switch_at is not None:  # both or neither (Walk)
        schedule[int(round(w.switch_at / par.dt))] = w.switch_to
    guard = PowerGuard(PowerLimits(cells=w.config.battery_cells), par) if w.power_guard else None
    with SimRobot(par, w.terrain, w.config) as robot:
        if w.controller == "bus":
            log = run_on_bus(
                ctl,
                robot,
                steps,
                schedule,
                commands,
                w.faults,
                blend=BLEND,
                progress=progress,
                label=label,
                guard=guard,
            )
        elif w.controller == "firmware":
            log = run_firmware(
                ctl,
                robot,
                steps,
                w.period,
                w.warmup,
                BLEND,
                w.faults,
                fw_command,
                route=firmware_route(w.route)[0] if w.route is not None else None,
                obstacle_map=firmware_route(w.obstacle_map())[0] if w.known_obstacles else None,
                progress=progress,
                label=label,
                guard=guard,
            )
        else:
            fix_every = round(w.pose_fix_s / par.dt) if w.pose_fix_s else 0
            log = run_on_host(
                ctl,
                robot,
                steps,
                schedule,
                commands,
                BLEND,
                progress=progress,
                label=label,
                pose_fix_every=fix_every,
                guard=guard,
                ground_gait=ground_gait(w.terrain, w.ground_gaits) if w.ground_gaits else None,
                linger=round(LINGER_S / par.dt) if w.end_with_route else None,
            )
        redone = robot.steps_redone
    metrics = walk_metrics(
        log,
        par,
        w.terrain,
        start=min(BLEND + SETTLE, len(log["t"]) - 2),
        gait_period=gait_period(w.period),
        route=w.route,
    )
    if redone:  # ODE's LCP solver gave up on these physics steps: redone (world.py)
        metrics["solver_steps_redone"] = redone
    for k in ("bus", "firmware"):
        if k in log:
            metrics[k] = log.pop(k)
    return log, metrics


def check_ground_gaits(pairs, terrain):
    """((surface, period), ...) as a sorted tuple, every surface of the terrain given;
    ValueError otherwise."""
    out = tuple(sorted((str(name), check_period(p)) for name, p in dict(pairs).items()))
    missing = {r.surface for r in terrain.regions()} - {name for name, _ in out}
    if not terrain.regions() or missing:
        raise ValueError(
            "ground_gaits needs an outdoor terrain and a gait for each of its surfaces"
            + (f" (missing: {', '.join(sorted(missing))})" if missing else "")
        )
    return out


def ground_gait(terrain, pairs):
    """The oracle: the body's (x, y, z) -> the period for the surface under it."""
    gaits = dict(pairs)

    def period(body):
        r = terrain.region_at(body[0], body[1])
        return gaits.get(r.surface) if r is not None else None

    return period


@dataclass
class Result:
    """A simulated walk: its settings, its log (numpy arrays, one row per 20 ms step:
    see hexapod.loop.control_loop) and its metrics (docs/simulation.md)."""

    walk: Walk
    log: dict
    metrics: dict

    def save(self, outdir: str) -> tuple[str, ...]:
        """Write log.npz (with the settings), metrics.json and walk.mcap (the same log
        with the 3D scene, docs/logs.md) in outdir; returns their paths."""
        os.makedirs(outdir, exist_ok=True)
        paths = tuple(os.path.join(outdir, n) for n in ("log.npz", "metrics.json", "walk.mcap"))
        meta = {"walk": self.walk, "metrics": self.metrics}
        save_log(paths[0], self.log, meta)
        with open(paths[1], "w") as f:
            json.dump(self.metrics, f, indent=2)
        write_mcap(paths[2], self.walk, self.log, meta)
        return paths


def write_mcap(path: str, w: Walk, log: dict, meta: dict) -> None:
    """The walk as MCAP: its log, the links' transforms, the estimated pose, the scene,
    the metrics at the end and the URDF attached (docs/logs.md)."""
    par = w.params
    with McapLog(path, meta) as m:
        m.write("/scene", "foxglove.SceneUpdate", 0, scene.scene(par, w.terrain, w.route))
        m.write_log(log)
        for t_ns, message in scene.transforms(par, log):
            m.write("/tf", "foxglove.FrameTransforms", t_ns, message)
        if par.pose:
            for t_ns, message in scene.pose_estimates(log):
                m.write("/pose_estimate", "foxglove.PoseInFrame", t_ns, message)
        m.write("/metrics", "hexapod.Record", nanoseconds(log["t"][-1:])[0], meta["metrics"])
        m.attach("robot.urdf", "application/xml", urdf(par).encode())


def simulate(
    period: int = 4,
    seconds: float = 10.0,
    terrain: str | Terrain = "flat",
    seed: int = 0,
    params: Params | None = None,
    switch_to: int | None = None,
    switch_at: float | None = None,
    config: SimConfig | None = None,
    command: tuple | None = None,
    course=None,
    isolated: bool = True,
    progress: bool = False,
    commands=None,
    route=None,
    pose_fix_s: float | None = None,
) -> Result:
    """Simulate a walk on ODE and measure it: the public entry point.

    period: the CPG period p (4 tripod, 5 tetrapod, 6 transition, 8 and 9 wave);
    terrain: "flat", "rough" (with `seed`) or a Terrain; params: the parameter set
    (default Params()); switch_to/switch_at: change the gait at that time (s);
    command: (vx, vy, yaw_rate) in m/s, m/s, rad/s (body frame: x right, y forward), or
    course: rows (t, vx, vy, yaw_rate) (docs/spec.md section 10); `commands`, its name
    before 0.3, still works for this release, with a DeprecationWarning.
    route: waypoints ((x, y), ...) in m, world frame (the start at the origin facing
    +y), walked by the navigator on the pose estimate; pose_fix_s: an outside fix of the
    estimate from the simulation's truth every so many seconds (docs/spec.md section 14).
    isolated: run in a child process, so that ODE aborting (it cannot be caught) raises
    OdeError here instead of ending the caller (a notebook, say).
    """
    if commands is not None:
        warnings.warn(
            "simulate(commands=...) is now simulate(course=...)", DeprecationWarning, stacklevel=2
        )
        course = commands if course is None else course
    if not isinstance(terrain, Terrain):
        terrain = Terrain(terrain, seed)
    w = Walk(
        period=period,
        seconds=seconds,
        terrain=terrain,
        params=params if params is not None else Params(),
        config=config if config is not None else SimConfig(),
        switch_to=switch_to,
        switch_at=switch_at,
        command=command,
        course=course,
        route=route,
        pose_fix_s=pose_fix_s,
    )
    if isolated:
        log, metrics = call_isolated(run_walk, w, progress=progress)
    else:
        log, metrics = run_walk(w, progress=progress)
    return Result(w, log, metrics)
