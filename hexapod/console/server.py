"""The console in the browser (`hexapod console`; ours, docs/logs.md "The console"), on
viser: its web client ships inside the wheel, so it works offline.

One thread owns the session: the browser's callbacks (viser's threads) only queue what
they ask, and the loop here applies it between steps, steps the walk at real time and
sends the scene at SCENE_HZ. With no browser connected the walk pauses, so a robot is
never walking unwatched.
"""

from __future__ import annotations

import contextlib
import io
import math
import queue
import time
import warnings
from dataclasses import dataclass

import numpy as np

from ..params import GAIT_NAMES, GAITS, LEGS, NLEGS
from ..sim import urdf
from ..sim.robot import RobotModel
from ..velocity_limits import command_limits
from .session import SWITCHES, Session

SCENE_HZ = 25.0  # robot poses per second to the browser
PLOT_HZ = 4.0
PLOT_S = 20.0  # the plots' window
CAMERA = np.array([0.5, -0.7, 0.45])  # m from the body: behind it, on its right
ROBOT_RGB, GROUND_RGB, RAISED_RGB, OBSTACLE_RGB, ROUTE_RGB = (
    (30, 80, 210),
    (110, 110, 100),
    (95, 80, 60),
    (204, 90, 50),
    (25, 180, 50),
)


@dataclass
class Stats:
    """What serving measured: control steps and scene frames per second of the wall time
    spent walking (not paused, a browser there)."""

    dt: float
    steps: int = 0
    frames: int = 0
    wall_s: float = 0.0

    @property
    def real_time_factor(self) -> float:
        """Simulated time per wall time."""
        return self.steps * self.dt / self.wall_s if self.wall_s else math.nan

    @property
    def frames_per_s(self) -> float:
        return self.frames / self.wall_s if self.wall_s else math.nan


def _z_to(d):
    """Quaternions (x, y, z, w) turning z onto the directions d [n, 3] (half way between:
    a cylinder is the same turned about its axis)."""
    d = d / np.linalg.norm(d, axis=1, keepdims=True)
    q = np.stack([-d[:, 1], d[:, 0], np.zeros(len(d)), 1.0 + d[:, 2]], axis=1)
    down = q[:, 3] < 1e-9  # straight down: half a turn about x
    q[down] = (1.0, 0.0, 0.0, 0.0)
    return q / np.linalg.norm(q, axis=1, keepdims=True)


def _drawn_from_joints(par, row):
    """(halves, skeleton) as the simulation logs them, for a robot without the truth (real
    servos): the URDF's kinematics at the measured angles, the body over the origin at
    its standing height turned by the IMU. (None, None) before every joint was read."""
    q, rpy = np.asarray(row["joints_measured"]), np.asarray(row["rpy"])
    if not (np.isfinite(q).all() and np.isfinite(rpy).all()):
        return None, None
    roll, pitch, yaw = rpy  # the IMU's: roll about y (forward), pitch about x (right)
    cr, sr, cp, sp, cy, sy = (f(a) for a in (roll, pitch, yaw) for f in (math.cos, math.sin))
    Rz = np.array([[cy, -sy, 0.0], [sy, cy, 0.0], [0.0, 0.0, 1.0]])
    Rx = np.array([[1.0, 0.0, 0.0], [0.0, cp, -sp], [0.0, sp, cp]])
    Ry = np.array([[cr, 0.0, sr], [0.0, 1.0, 0.0], [-sr, 0.0, cr]])
    R = Rz @ Rx @ Ry  # hexapod.sim.world.rpy_from_rotation's inverse
    origin = np.array([0.0, 0.0, -par.neutral_z + RobotModel.FOOT_RADIUS])
    frames = urdf.link_frames(par, q)
    half = par.body_length / 4
    halves = np.empty((2, 3, 4))
    for k, (name, dy) in enumerate(zip(urdf.HALVES, (half, -half))):
        p, Rl = frames[name]
        halves[k, :, :3] = R @ Rl
        halves[k, :, 3] = origin + R @ (p + Rl @ np.array([0.0, dy, 0.0]))
    skeleton = np.empty((NLEGS, 4, 3))
    for i, leg in enumerate(LEGS):
        points = [frames[f"{leg}_{s}"][0] for s in (*urdf.SEGMENTS, "foot")]
        skeleton[i] = origin + np.array(points) @ R.T
    return halves, skeleton


def _box_mesh(centres, sizes):
    """Vertices and faces of boxes (centres, sizes: [n, 3]) as one mesh."""
    import trimesh  # viser's own dependency

    unit = trimesh.creation.box((1.0, 1.0, 1.0))
    centres, sizes = np.asarray(centres, float), np.asarray(sizes, float)
    vertices = centres[:, None, :] + unit.vertices[None, :, :] * sizes[:, None, :]
    faces = unit.faces[None] + len(unit.vertices) * np.arange(len(centres))[:, None, None]
    return vertices.reshape(-1, 3), faces.reshape(-1, 3)


class Console:
    """The viser server and its GUI, bound to a Session."""

    def __init__(
        self, session: Session, host: str = "127.0.0.1", port: int = 8080, outdir="out/console"
    ):
        import viser  # the `console` extra

        self.session, self.outdir = session, outdir
        with contextlib.redirect_stdout(io.StringIO()):  # viser's banner: we say our own
            self.server = viser.ViserServer(host=host, port=port, verbose=False)
        self.url = f"http://{host}:{self.server.get_port()}"  # the next free port from `port`
        self.actions: queue.Queue = queue.Queue()
        self.paused = False
        self.stats = Stats(session.params.dt)
        self._draw_world()
        self._draw_robot()
        self._build_gui()
        self.server.scene.on_click()(self._clicked)
        self.server.initial_camera.position = tuple(CAMERA)
        self.server.initial_camera.look_at = (0.0, 0.1, 0.0)

    # --- the scene --------------------------------------------------------------------
    def _draw_world(self):
        s, t = self.server.scene, self.session.terrain
        (x0, x1), (y0, y1) = t.x_range, t.y_range
        s.add_box(
            "/world/ground",
            GROUND_RGB,
            (x1 - x0, y1 - y0, 0.01),
            position=((x0 + x1) / 2, (y0 + y1) / 2, -0.005),
        )
        if t.kind == "rough" and len(t.cells()):
            c = t.cells()
            centres = np.stack([c[:, 0], c[:, 1], c[:, 2] / 2], axis=1)
            sizes = np.stack([np.full(len(c), t.cell), np.full(len(c), t.cell), c[:, 2]], axis=1)
            s.add_mesh_simple(
                "/world/blocks",
                *_box_mesh(centres, sizes),
                color=RAISED_RGB,
                flat_shading=True,
            )
        elif t.meshed:
            vertices, triangles = t.mesh()
            s.add_mesh_simple(
                "/world/surface",
                vertices,
                triangles,
                color=RAISED_RGB,
                flat_shading=True,
            )
        for i, o in enumerate(t.obstacle_list()):
            wxyz = (math.cos(o.yaw / 2), 0.0, 0.0, math.sin(o.yaw / 2))
            at = (o.x, o.y, o.h / 2)
            if o.kind == "box":
                s.add_box(
                    f"/world/obstacle{i}",
                    OBSTACLE_RGB,
                    (o.sx, o.sy, o.h),
                    wxyz=wxyz,
                    position=at,
                )
            else:
                s.add_cylinder(f"/world/obstacle{i}", o.sx, o.h, OBSTACLE_RGB, position=at)
        self.route_handle = None

    def _draw_route(self):
        route = self.session.route
        if self.route_handle is not None:
            self.route_handle.remove()
            self.route_handle = None
        if route:
            points = np.array([(0.0, 0.0), *route])
            z = np.full((len(points), 1), 0.01)
            p = np.hstack([points, z])
            segments = np.stack([p[:-1], p[1:]], axis=1)
            self.route_handle = self.server.scene.add_line_segments(
                "/world/route", segments, ROUTE_RGB, thickness=0.01
            )

    def _draw_robot(self):
        """The robot as five batched meshes (the halves' boxes, the coxae, femurs and
        tibiae as capsules' cylinders, the feet's spheres): a pose update is five
        messages of the simulation's own poses, whatever the controller thinks."""
        import trimesh  # viser's own dependency

        s, par = self.server.scene, self.session.params
        r = RobotModel.LINK_RADIUS
        shapes = {
            "halves": trimesh.creation.box((par.body_width, par.body_length / 2, par.body_height)),
            **{
                name: trimesh.creation.cylinder(radius=r, height=length, sections=12)
                for name, length in zip(urdf.SEGMENTS, (par.l1, par.l2, par.l3))
            },
            "feet": trimesh.creation.icosphere(subdivisions=2, radius=RobotModel.FOOT_RADIUS),
        }
        self.robot = {}
        for name, mesh in shapes.items():
            n = 2 if name == "halves" else NLEGS
            self.robot[name] = s.add_batched_meshes_simple(
                f"/robot/{name}",
                mesh.vertices,
                mesh.faces,
                batched_wxyzs=np.tile([1.0, 0.0, 0.0, 0.0], (n, 1)),
                batched_positions=np.zeros((n, 3)),
                batched_colors=ROBOT_RGB,
                lod="off",
            )

    def _pose_robot(self, row):
        halves, skeleton = row["halves"], row["skeleton"]
        if not (np.isfinite(halves).all() and np.isfinite(skeleton).all()):
            halves, skeleton = _drawn_from_joints(self.session.params, row)
            if halves is None:
                return
        poses = {"halves": (halves[:, :, 3], urdf.quaternions(halves[:, :, :3]))}
        for i, name in enumerate(urdf.SEGMENTS):  # TC to CTr, CTr to FTi, FTi to the foot
            a, b = skeleton[:, i], skeleton[:, i + 1]
            poses[name] = ((a + b) / 2, _z_to(b - a))
        poses["feet"] = (skeleton[:, 3], np.tile([0.0, 0.0, 0.0, 1.0], (NLEGS, 1)))
        with self.server.atomic():
            for name, (position, q_xyzw) in poses.items():
                handle = self.robot[name]
                handle.batched_positions = position
                handle.batched_wxyzs = q_xyzw[:, [3, 0, 1, 2]]
        self._follow((halves[0, :, 3] + halves[1, :, 3]) / 2)
        self.stats.frames += 1

    # --- the GUI ------------------------------------------------------------------------
    def _build_gui(self):
        g, ses = self.server.gui, self.session
        lim = command_limits(ses.params, ses.period)
        # the gait's own limits, rounded down to the sliders' steps
        step_v, step_w = 0.005, 1.0
        v = math.floor(lim["speed_m_s"] / step_v) * step_v
        w = math.floor(math.degrees(lim["yaw_rate_rad_s"]) / step_w) * step_w
        g.add_markdown("**hexapod**: the simulated robot, live")
        self.status = g.add_markdown("")
        with g.add_folder("Command"):
            self.vx = g.add_slider("vx (right, m/s)", -v, v, step_v, ses.command[0])
            self.vy = g.add_slider("vy (forward, m/s)", -v, v, step_v, ses.command[1])
            self.yaw = g.add_slider("yaw rate (deg/s)", -w, w, step_w, math.degrees(ses.command[2]))
            for h in (self.vx, self.vy, self.yaw):
                h.on_update(lambda _: self._ask(self._command))
            gaits = [f"{p} {name}" for name, p in GAITS.items()]
            now = f"{ses.period} {GAIT_NAMES.get(ses.period, 'period')}"
            options = gaits if now in gaits else [now, *gaits]
            self.gait = g.add_dropdown("gait", options, initial_value=now)
            self.gait.on_update(
                lambda _: self._ask(lambda: ses.set_period(int(self.gait.value.split()[0])))
            )
        with g.add_folder("Feedback and routes"):
            built_in = ses.controller_kind == "firmware"  # the image's, set at the start
            for name in SWITCHES:
                box = g.add_checkbox(
                    name.replace("_", " "), bool(getattr(ses.params, name)), disabled=built_in
                )
                box.on_update(self._switch_of(name, box))
            if built_in:
                g.add_markdown("Built into the firmware image: `--heading-hold`, `--level`.")
        with g.add_folder("Walk"):
            pause = g.add_button("pause / resume")
            pause.on_click(lambda _: self._ask(self._toggle_pause))
            one = g.add_button("one step")
            one.on_click(lambda _: self._ask(self._one_step))
            reset = g.add_button("reset")
            reset.on_click(lambda _: self._ask(self._reset))
            save = g.add_button("save as a walk")
            save.on_click(lambda event: self._ask(lambda: self._save(event.client)))
            self.follow = g.add_checkbox("camera follows the robot", True)
            g.add_markdown("Click on the ground to add a waypoint: the navigator walks the route.")
        from viser import uplot

        def plot(title, *labels):
            n = int(PLOT_S * PLOT_HZ)
            data = tuple(np.zeros(n) for _ in range(len(labels) + 1))
            series = (uplot.Series(label="t"),) + tuple(
                uplot.Series(label=lab, stroke=c, width=2)
                for lab, c in zip(labels, ("#3373cc", "#cc5a32", "#19b432"))
            )
            return g.add_uplot(data, series, title=title, aspect=2.0)

        with g.add_folder("Plots"):
            self.plots = {
                "speed": plot("speed (m/s, world)", "x", "y"),
                "heading": plot("heading (deg)", "yaw"),
                "attitude": plot("roll and pitch (deg)", "roll", "pitch"),
            }
        self.history: list = []

    def _switch_of(self, name, box):
        def update(_event):
            self._ask(lambda: self.session.set_switch(name, box.value))

        return update

    def _ask(self, action):
        self.actions.put(action)

    def _command(self):
        self.session.set_command(self.vx.value, self.vy.value, math.radians(self.yaw.value))

    def _toggle_pause(self):
        self.paused = not self.paused

    def _one_step(self):
        self.paused = True
        self._pose_robot(self.session.step())

    def _reset(self):
        self.session.open()
        self.history = []
        self._draw_route()

    def _save(self, client):
        from .. import plots

        r = self.session.save(self.outdir)
        plots.walk_report(
            r.log, r.walk.params, r.metrics, self.outdir, "console walk", terrain=r.walk.terrain
        )
        if client is not None:
            client.add_notification(
                "saved", f"the walk is in {self.outdir}/", auto_close_seconds=5.0
            )

    def _clicked(self, event):
        (ox, oy, oz), (dx, dy, dz) = event.ray_origin, event.ray_direction
        if dz >= 0:
            return  # a click above the horizon
        s = -oz / dz
        x, y = ox + s * dx, oy + s * dy
        self._ask(lambda: self._add_waypoint(x, y))

    def _add_waypoint(self, x, y):
        self.session.add_waypoint(x, y)
        self._draw_route()

    # --- the loop -------------------------------------------------------------------------
    def _apply(self):
        while True:
            try:
                action = self.actions.get_nowait()
            except queue.Empty:
                return
            try:
                action()
            except (ValueError, OSError) as e:  # refused as the CLI refuses it (or a save
                # that could not be written): said in the browser, the walk goes on
                for client in self.server.get_clients().values():
                    client.add_notification("refused", str(e), auto_close_seconds=5.0, color="red")

    def _follow(self, origin):
        """Each browser's camera behind the robot, on its right (while following)."""
        if self.follow.value:
            for client in self.server.get_clients().values():
                with client.atomic(), warnings.catch_warnings():
                    # a browser that left since get_clients(): viser warns and drops it
                    warnings.simplefilter("ignore", UserWarning)
                    client.camera.look_at = tuple(origin + (0.0, 0.1, 0.0))
                    client.camera.position = tuple(origin + CAMERA)

    def _update_plots(self):
        ses = self.session
        if not ses.rows:
            return
        row = ses.rows[-1]
        vx, vy = ses.speed()
        roll, pitch, yaw = np.degrees(row["rpy"])
        self.history.append((ses.t, vx, vy, yaw, roll, pitch))
        self.history = self.history[-int(PLOT_S * PLOT_HZ) :]
        h = np.array(self.history).T
        self.plots["speed"].data = (h[0], h[1], h[2])
        self.plots["heading"].data = (h[0], h[3])
        self.plots["attitude"].data = (h[0], h[4], h[5])
        state = (
            "paused"
            if self.paused
            else ("waiting for a browser" if not self.server.get_clients() else "walking")
        )
        self.status.content = (
            f"t = {ses.t:.1f} s, {state}; speed x {vx:+.3f}, y {vy:+.3f} m/s; "
            f"real time x{self.stats.real_time_factor:.2f}"
        )

    def run(self, seconds: float | None = None, need_browser: bool = True) -> Stats:
        """Serve until interrupted (or `seconds` of wall time): the walk steps at real
        time while a browser is connected (always, with need_browser False)."""
        dt = self.session.params.dt
        t0 = last = next_step = next_frame = next_plot = time.monotonic()
        try:
            while seconds is None or time.monotonic() - t0 < seconds:
                self._apply()
                now = time.monotonic()
                walking = not self.paused and (self.server.get_clients() or not need_browser)
                if not walking:
                    next_step = max(next_step, now)  # no burst of steps on resuming
                elif now >= next_step:
                    row = self.session.step()
                    self.stats.steps += 1
                    next_step = max(next_step + dt, now - 0.5)  # behind by more: let it go
                    if now >= next_frame:
                        self._pose_robot(row)
                        next_frame = max(next_frame + 1 / SCENE_HZ, now)
                if now >= next_plot:
                    self._update_plots()
                    next_plot = now + 1 / PLOT_HZ
                now = time.monotonic()
                if walking:
                    self.stats.wall_s += now - last
                last = now
                pause = min(next_step, next_plot) - time.monotonic()
                if pause > 0:
                    time.sleep(min(pause, 0.02))
        finally:
            with contextlib.redirect_stdout(io.StringIO()):
                self.server.stop()
        return self.stats
