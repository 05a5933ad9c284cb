"""A live walk, one control step at a time (ours; docs/logs.md, "The console"): what the
browser console (hexapod.console.server) drives, and what tests drive without a browser.

Every change the browser asks for is checked as the command line checks it (a command
as one row of a course; a period as --period; a route as --route) and refused with the
same one-line message, the walk unchanged. Switching feedback, heading hold or levelling
restarts the controller with the new parameters (settled in open loop and handed over
from the robot's present pose, as a walk starts): the core's parameters are fixed for a
controller's life. Under the firmware they are the image's, fixed for the session's
life: the switches are refused, and a route, once given, is walked to its end (no
command of the firmware's takes it back yet).
"""

from __future__ import annotations

import math
from collections import deque
from contextlib import ExitStack

import numpy as np

from ..bus.master import BusError
from ..bus.robot import BusRobot
from ..controller_io import check_route
from ..firmware.fil import firmware_command, firmware_route
from ..gaits import gait_period
from ..loop import TRUTH_SHAPES, Stepper, store
from ..params import NAV_BACKING, NAV_GOING, NAV_WAVE, Params, check_period
from ..sim.metrics import walk_metrics
from ..sim.terrain import Terrain
from ..sim.world import SimRobot
from ..velocity_limits import command_limits
from ..walks import BLEND, MIN_MEASURED_S, Result, Walk, settled_controller
from ..walks.bus import behind_the_bus
from ..walks.course import check_course
from ..walks.firmware import LiveFirmware
from ..walks.walk import SETTLE, WARMUP

SWITCHES = ("feedback", "heading_hold", "level", "incline", "auto_gait", "nav_crab")
# the simulation directly, over the emulated bus, or under the firmware in QEMU; a real
# robot's servos
CONTROLLERS = ("host", "bus", "firmware", "servos")
KEEP_S = 1800.0  # what Save can save: the last half hour walked


class Session:
    """The robot walking under a controller, a step at a time: `controller` "host" (the
    simulation), "bus" (the simulation over the emulated servo bus), "firmware" (the
    firmware image in QEMU on that bus, hexapod.walks.firmware.LiveFirmware) or "servos"
    (a real robot: `servos` = (ServoBus, Calibration, torque ramp s); as `hexapod bench`:
    every servo must answer, the torque ramped up, and off and read back at close)."""

    def __init__(
        self,
        period: int = 5,
        terrain: Terrain | None = None,
        params: Params | None = None,
        controller: str = "host",
        servos: tuple | None = None,
    ):
        if controller not in CONTROLLERS:
            raise ValueError(f"the console drives controller {', '.join(CONTROLLERS)}")
        if (controller == "servos") != (servos is not None):
            raise ValueError("the servos' bus and calibration go with controller 'servos'")
        self.servos = servos
        self.torque = None  # the servos' TorqueReport, once closed
        self.period = check_period(period)
        self.terrain = terrain if terrain is not None else Terrain()
        self.params = (params if params is not None else Params()).validate()
        self.controller_kind = controller
        limits = command_limits(self.params, self.period)
        self.command = (0.0, round(0.5 * limits["speed_m_s"], 2), 0.0)  # half speed ahead
        if controller == "firmware":
            par = self.params
            if par != Params().replace(heading_hold=par.heading_hold, level=par.level):
                raise ValueError(
                    "the firmware runs its image's parameters: the defaults, with "
                    "heading hold and levelling as build options"
                )
            self.command = firmware_command(self.command)[1]  # in the firmware's units
        self.route: tuple = ()
        self._stack: ExitStack | None = None
        self.open()

    # --- the walk -------------------------------------------------------------------
    def open(self) -> None:
        """A fresh walk: the simulated robot standing at the origin, the controller
        settled; on real servos, a fresh controller where the robot stands."""
        self.route = ()
        self.rows: deque = deque(maxlen=int(KEEP_S / self.params.dt))
        self.events: list = []  # (t, what changed), for the saved walk's settings
        self.start_params, self.start_period = self.params, self.period
        if self.servos is not None:
            if self._stack is None:
                self._stack = ExitStack()
                try:
                    self._start_servos(*self.servos)
                except BaseException:
                    self.close()  # the bus closed, the torque off if it went on
                    raise
            self._restart(None, 0)
            return
        self.close()
        stack = self._stack = ExitStack()
        self.sim = stack.enter_context(SimRobot(self.params, self.terrain))
        self.bus = None
        robot = self.sim
        if self.controller_kind == "bus":
            robot, self.bus_sim, self.bus = stack.enter_context(behind_the_bus(self.sim))
        if self.controller_kind == "firmware":
            robot = stack.enter_context(
                LiveFirmware(
                    self.sim,
                    self.period,
                    self.params,
                    BLEND,
                    WARMUP,
                    firmware_command(self.command)[0],
                )
            )
        self.robot = robot
        self._restart(self.sim.offset.copy(), 0)

    def _start_servos(self, bus, calibration, ramp_s):
        """The bench's start: every servo answers, then the torque ramps up."""
        assert self._stack is not None
        self._stack.callback(bus.close)  # last, whatever happens
        robot = BusRobot(bus, calibration, self.params, realtime=True)
        missing = robot.check()
        if missing:
            raise BusError(
                f"servo(s) {missing} do not answer (protocol {bus.protocol}, "
                f"{bus.baudrate} baud): check power, wiring, IDs, protocol and baud"
            )
        self.robot, self.sim, self.bus = robot, None, None
        self._stack.callback(self._torque_off)
        robot.start(ramp_s)

    def _torque_off(self):
        """Every servo's torque off and read back (however the console ends)."""
        self.torque = self.robot.close()

    def _restart(self, start, k: int | None = None) -> None:
        """A new controller with the session's parameters, handed over from `start` (the
        walk's clock at step k: default, where it is)."""
        par = self.params
        if self.route or self.controller_kind == "firmware":  # the image: always on
            par = par.replace(pose=True, nav=True)
        ctl = settled_controller(par, self.period, command=None if self.route else self.command)
        if self.route:
            ctl.set_route(self.route)
        k = self.stepper.k if k is None else k
        # on servos no hand-over (the robot's pose is read a servo a tick): as the bench
        stepper = Stepper(ctl, self.robot, 0 if self.servos else BLEND, start)
        stepper.k = k
        self.stepper: Stepper = stepper

    def _pose_now(self):
        """The joint angles the robot stands in now (its last reading)."""
        if self.rows:
            return np.asarray(self.rows[-1]["joints_measured"])
        return self.sim.offset.copy() if self.sim is not None else None

    @property
    def t(self) -> float:
        return self.stepper.k * self.params.dt

    def step(self) -> dict:
        """One control step; returns its log row."""
        truth = self.bus_sim.truth[-1] if self.bus is not None else None
        row = self.stepper.step()
        if truth is not None:  # the simulation's state the step's reading saw
            row.update({k: v for k, v in truth.items() if k in TRUTH_SHAPES})
            row["joints_sim"] = truth["joints"]
        self.rows.append(row)
        return row

    def close(self) -> None:
        if self._stack is not None:
            self._stack.close()
            self._stack = None

    # --- what the browser changes -----------------------------------------------------
    def set_command(self, vx: float, vy: float, yaw_rate: float) -> None:
        """Body velocity (m/s right, m/s forward, rad/s left), checked as a course row is;
        ValueError leaves the walk as it was. A route, if any, is dropped (the firmware's
        is walked to its end: refused while it lasts)."""
        ((_, *command),) = check_course([(0.0, vx, vy, yaw_rate)])
        if isinstance(self.robot, LiveFirmware):
            going = self.rows and self.rows[-1]["nav_state"] in (NAV_GOING, NAV_BACKING, NAV_WAVE)
            if going or any(line == "n" for line, _ in self.robot.pending):
                raise ValueError(
                    "the firmware walks its route to the end: the velocity is yours "
                    "again once it has arrived (or given up)"
                )
            ints, self.command = firmware_command(command)
            ctl, v = self.stepper.controller, self.command
            self.robot.send("v {} {} {}".format(*ints), lambda: ctl.set_command(*v))
        else:
            self.command = tuple(command)
            if self.route:
                self.route = ()
                self._restart(self._pose_now())
            else:
                self.stepper.controller.set_command(*self.command)
        self.events.append((self.t, "command", self.command))

    def set_period(self, period) -> None:
        self.period = p = check_period(period)
        ctl = self.stepper.controller
        if isinstance(self.robot, LiveFirmware):
            self.robot.send(f"g{p}", lambda: ctl.set_period(p))
        else:
            ctl.set_period(p)
        self.events.append((self.t, "period", p))

    def set_switch(self, name: str, on: bool) -> None:
        """Contact-force feedback, heading hold, levelling, the inclination posture, the
        auto gait (docs/spec.md section 15) or crabbing (routes walked without turning:
        section 14) on or off."""
        if name not in SWITCHES:
            raise ValueError(f"switch must be one of {', '.join(SWITCHES)}")
        if self.controller_kind == "firmware":
            raise ValueError(
                "the firmware's feedback, heading hold, levelling, posture, auto gait and "
                "crabbing are built into its image"
            )
        self.params = self.params.replace(**{name: bool(on)}).validate()
        self._restart(self._pose_now())
        self.events.append((self.t, name, bool(on)))

    def add_waypoint(self, x: float, y: float) -> None:
        """Walk to (x, y) (world frame, m) after the route so far: the navigator steers."""
        route = (*self.route, (float(x), float(y)))
        xy = check_route(route, self.params.replace(pose=True, nav=True))
        route = tuple(zip(xy[::2], xy[1::2]))
        if isinstance(self.robot, LiveFirmware):  # in whole mm, as the firmware takes it
            ints, route = firmware_route(route)
            for i in range(0, len(ints), 2):
                self.robot.send(f"w {ints[i]} {ints[i + 1]}")
            ctl = self.stepper.controller
            self.robot.send("n", lambda: ctl.set_route(route))
            self.route = route
        else:
            self.route = route
            self._restart(self._pose_now())
        self.events.append((self.t, "route", self.route))

    # --- what was walked ---------------------------------------------------------------
    def log(self) -> dict:
        """What was walked (the last KEEP_S at most) as a walk's log."""
        rows = list(self.rows)
        out: dict = {}
        for k, row in enumerate(rows):
            store(out, k, len(rows), row)
        if len(rows):
            out["t"] = out["t"] - out["t"][0]
        return out

    def save(self, outdir: str) -> Result:
        """The walk so far as `hexapod walk` would save it (log.npz, metrics.json,
        walk.mcap; the caller adds the plots). Its settings are those it started with;
        what changed since is in the log (period, command, flags) and under "console"."""
        if self.servos is not None:
            raise ValueError("save as a walk needs the simulation (on servos: hexapod bench --log)")
        log = self.log()
        steps = len(log.get("t", ()))
        shortest = MIN_MEASURED_S + (BLEND + SETTLE) * self.params.dt  # what metrics leave out
        if steps * self.params.dt < shortest:
            raise ValueError(f"walk at least {shortest:g} s before saving")
        w = Walk(
            period=self.start_period,
            seconds=steps * self.params.dt,
            terrain=self.terrain,
            params=self.start_params,
            controller=self.controller_kind,
            warmup=0,
        )
        metrics = walk_metrics(
            log,
            self.start_params,
            self.terrain,
            start=BLEND + SETTLE,
            gait_period=gait_period(self.start_period),
            route=self.route or None,
        )
        metrics["console"] = [list(e) for e in self.events]
        result = Result(w, log, metrics)
        result.save(outdir)
        return result

    def speed(self, window_s: float = 1.0) -> tuple[float, float]:
        """The body's true velocity over the last `window_s`, world frame (m/s): x, y."""
        n = min(max(2, int(window_s / self.params.dt)), len(self.rows))
        if n < 2 or not np.isfinite(self.rows[-n]["body"]).all():
            return (math.nan, math.nan)
        d = (np.asarray(self.rows[-1]["body"]) - np.asarray(self.rows[-n]["body"])) / (
            (n - 1) * self.params.dt
        )
        return float(d[0]), float(d[1])
