"""SimRobot: the ODE world with the robot and its terrain, as a robot backend.

Per physics step: collide robot geoms against terrain geoms (dSpaceCollide2; the near
callback in C, or in Python with its exceptions re-raised after ODE returns), each
outdoor surface with its own contact template; the grass's drag on the feet; run the
servo loops (velocity = clip(kp (target - angle), +-speed), torque-limited by FMax),
step. Per control step (several physics steps): read the foot springs and the IMU.
"""

from __future__ import annotations

import ctypes as C
import math
import signal
from dataclasses import dataclass
from typing import Any

import numpy as np

from ..params import NJOINTS, NLEGS, Params
from ..reference import ik
from ..robot import Robot, Sensors
from . import ir, ode
from .battery import Battery, Pack
from .regions import GROUND, SURFACES
from .robot import BACKBONE_LIMIT, HIP_Y, RobotModel, leg_points
from .terrain import WALL, Terrain

try:
    from ._contacts import Bodies, Contacts, near_address  # the near callback in C
except ImportError:  # a source tree never built: the same contacts from Python, slower
    Bodies = Contacts = None

MAX_CONTACTS = 4
BODY_STATE = ("Position", "Quaternion", "LinearVel", "AngularVel")
MESH_FLOOR = 0.05  # m: the plane's depth below a smooth terrain's mesh (beyond its edges)


@dataclass(frozen=True)
class SimConfig:
    """The simulator's own settings: stepper, physics step, contact and servo-model
    constants (docs/simulation.md)."""

    physics_dt: float = 0.005  # s; dWorldStep at 5 ms holds the robot (docs/simulation.md)
    stepper: str = "world"  # "world" (dWorldStep) or "quick" (dWorldQuickStep)
    quick_iterations: int = 20
    servo_kp: float = 60.0  # 1/s, position loop gain of the servo model
    mu: float = 1.0  # foot-ground friction
    contact_erp: float = 0.2
    contact_cfm: float = 1e-5
    seed: int = 0  # ODE's RNG (QuickStep's constraint order)
    battery: bool = False  # the servos on a pack that sags (ours: docs/power.md)
    battery_soc: float = 1.0  # its state of charge at the start, 0..1
    battery_cells: int = 4
    battery_ah: float = 2.2
    # the joints' positive mechanical work, for the cost of transport (ours:
    # docs/simulation.md, "Cost of transport"); off: it reads 19 joints a physics step
    energy: bool = False

    def pack(self) -> Pack | None:
        """The battery's pack (None: an ideal supply)."""
        if not self.battery:
            return None
        return Pack(cells=self.battery_cells, capacity_ah=self.battery_ah, soc=self.battery_soc)

    @classmethod
    def preset(cls, name: str) -> SimConfig:
        """A named stepper setting: "world" (dWorldStep 5 ms, the default) or "quick"
        (QuickStep 5 ms x 100 iterations: faster, 1.6 mm more sag; docs/simulation.md)."""
        if name not in STEPPERS:
            raise ValueError(f"stepper must be one of {', '.join(STEPPERS)}")
        return cls(**STEPPERS[name])


HELD_SIGNALS = {signal.SIGINT, signal.SIGTERM, signal.SIGHUP}
STEPPERS: dict[str, dict[str, Any]] = {
    "world": {},
    "quick": {"stepper": "quick", "physics_dt": 0.005, "quick_iterations": 100},
}


def check_simulable(par: Params, c: SimConfig) -> None:
    """ValueError for parameters or simulator settings ODE cannot take (it would abort
    the process on these, or step nonsense); checked before any world is built."""
    for name in (
        "coxa_mass",
        "femur_mass",
        "tibia_mass",
        "foot_mass",
        "body_length",
        "body_width",
        "body_height",
        "foot_k",
        "servo_torque",
        "servo_speed",
    ):
        if not getattr(par, name) > 0:
            raise ValueError(f"{name} must be > 0 for the simulation")
    if par.foot_c < 0:
        raise ValueError("foot_c must be >= 0")
    if c.stepper not in ("world", "quick"):
        raise ValueError("stepper must be 'world' or 'quick'")
    if not (
        0 < c.physics_dt <= par.dt
        and c.quick_iterations >= 1
        and c.servo_kp > 0
        and c.mu >= 0
        and 0 < c.contact_erp <= 1
        and c.contact_cfm >= 0
    ):
        raise ValueError(f"invalid simulation settings: {c}")
    c.pack()  # its own checks


def rpy_from_rotation(R):
    """Roll (about y, forward), pitch (about x, right), yaw (about z) of a body frame
    with y forward, x right, z up; ODE's R is row-major 3x4."""
    r = np.array([[R[0], R[1], R[2]], [R[4], R[5], R[6]], [R[8], R[9], R[10]]])
    fwd, right, up = r[:, 1], r[:, 0], r[:, 2]
    yaw = math.atan2(-fwd[0], fwd[1])
    pitch = math.asin(max(-1.0, min(1.0, fwd[2])))  # nose up positive
    roll = math.atan2(-right[2], up[2])  # right side down positive
    return np.array([roll, pitch, yaw])


class _PyBodies:
    """_contacts.Bodies through ctypes, where the extension was never built."""

    def __init__(self, L, bodies):
        self.L, self.bodies, self.state = L, bodies, []

    def save(self):
        get = [getattr(self.L, f"dBodyGet{k}") for k in BODY_STATE]
        self.state = [[f(b)[: 4 if i == 1 else 3] for i, f in enumerate(get)] for b in self.bodies]

    def restore(self):
        L = self.L
        for b, (p, q, v, w) in zip(self.bodies, self.state):
            L.dBodySetPosition(b, *p)
            L.dBodySetQuaternion(b, (ode.dReal * 4)(*q))
            L.dBodySetLinearVel(b, *v)
            L.dBodySetAngularVel(b, *w)


class SimRobot(Robot):
    """The simulated robot standing at the origin on `terrain`."""

    def __init__(
        self,
        params: Params | None = None,
        terrain: Terrain | None = None,
        config: SimConfig | None = None,
    ):
        self.par = (params if params is not None else Params()).validate()
        self.terrain = terrain if terrain is not None else Terrain()
        self.cfg = config if config is not None else SimConfig()
        check_simulable(self.par, self.cfg)
        self.dt = self.par.dt
        self.substeps = max(1, round(self.dt / self.cfg.physics_dt))
        self.h = self.dt / self.substeps
        L = self.L = ode.lib()
        self.world = L.dWorldCreate()
        L.dRandSetSeed(self.cfg.seed)
        L.dWorldSetGravity(self.world, 0.0, 0.0, -self.par.gravity)
        L.dWorldSetERP(self.world, 0.2)
        L.dWorldSetCFM(self.world, 1e-9)
        L.dWorldSetContactSurfaceLayer(self.world, 0.0005)
        L.dWorldSetContactMaxCorrectingVel(self.world, 0.5)
        L.dWorldSetQuickStepNumIterations(self.world, self.cfg.quick_iterations)
        self.contacts = L.dJointGroupCreate(0)
        self.robot_space = L.dSimpleSpaceCreate(None)
        self.terrain_space = L.dHashSpaceCreate(None)
        # under a mesh the plane lies lower: coplanar with the mesh's flat parts, the two
        # sets of contacts make ODE's LCP degenerate (a foot sank 7.7 mm in one step)
        floor = -MESH_FLOOR if self.terrain.meshed else 0.0
        L.dCreatePlane(self.terrain_space, 0.0, 0.0, 1.0, floor)
        for x, y, hgt in self.terrain.cells():
            g = L.dCreateBox(self.terrain_space, self.terrain.cell, self.terrain.cell, hgt)
            L.dGeomSetPosition(g, x, y, hgt / 2)
        if self.terrain.wall_y is not None:
            (x0, x1), (thick, high) = self.terrain.x_range, WALL
            g = L.dCreateBox(self.terrain_space, x1 - x0, thick, high)
            L.dGeomSetPosition(g, (x0 + x1) / 2, self.terrain.wall_y, high / 2)
        self.obstacles = self.terrain.obstacle_list()
        self.obstacle_space = L.dSimpleSpaceCreate(None)
        for o in self.obstacles:
            if o.kind == "box":
                g = L.dCreateBox(self.obstacle_space, o.sx, o.sy, o.h)
                c, sn = math.cos(o.yaw), math.sin(o.yaw)
                L.dGeomSetRotation(g, (ode.dReal * 12)(c, -sn, 0, 0, sn, c, 0, 0, 0, 0, 1, 0))
            else:
                g = L.dCreateCylinder(self.obstacle_space, o.sx, o.h)
            L.dGeomSetPosition(g, o.x, o.y, o.h / 2)
        # the links' capsules exist only where they can hit something: the obstacles
        self.link_space = L.dSimpleSpaceCreate(None) if self.obstacles else None
        # a triangle mesh, not ODE's heightfield (docs/simulation.md, "Terrains"): the
        # smooth surface's in terrain_space; the outdoor surfaces' each in its own space,
        # so that its contacts get its friction and softness
        self._meshes: list[tuple] = []
        self.surface_spaces: dict[str, Any] = {}
        for name, vertices, triangles in self.terrain.meshes():
            if name == GROUND:
                space = self.terrain_space
            else:
                space = self.surface_spaces.get(name) or L.dSimpleSpaceCreate(None)
                self.surface_spaces[name] = space
            self._add_mesh(space, vertices, triangles)
        self._drag = [  # (region, surface) where blades drag on the feet
            (r, SURFACES[r.surface]) for r in self.terrain.regions() if SURFACES[r.surface].drag
        ]
        neutral = (self.par.neutral_x, self.par.neutral_y, self.par.neutral_z)
        q0, _ = ik(self.par, neutral)
        self.q_build = np.array([q0] * NLEGS)
        height = -self.par.neutral_z + RobotModel.FOOT_RADIUS
        self.model = RobotModel(
            L,
            self.world,
            self.robot_space,
            self.par,
            self.q_build,
            (0.0, 0.0, height + self._ground_under_feet()),
            self.h,
            link_space=self.link_space,
        )
        self.joints = [j for leg in self.model.legs for j in leg.hinges] + [self.model.backbone]
        bodies = [*self.model.halves, *(b for leg in self.model.legs for b in leg.bodies)]
        if Bodies is not None:
            names = [f"dBody{how}{k}" for how in ("Get", "Set") for k in BODY_STATE]
            fns = [C.cast(getattr(L.dll, n), C.c_void_p).value for n in names]
            self._bodies = Bodies(fns, bodies)
        else:
            self._bodies = _PyBodies(L, bodies)
        self.steps_redone = 0  # physics steps redone after the LCP solver gave up on them
        self.offset = np.concatenate([self.q_build.ravel(), [0.0]])
        self._anchor = (ode.dReal * 4)()  # dJointGetHingeAnchor writes here (skeleton)
        lo = [self.par.tc_min, self.par.ctr_min, self.par.fti_min] * NLEGS + [-BACKBONE_LIMIT]
        hi = [self.par.tc_max, self.par.ctr_max, self.par.fti_max] * NLEGS + [BACKBONE_LIMIT]
        self.lo, self.hi = np.array(lo), np.array(hi)
        for j, a, b in zip(self.joints, self.lo - self.offset, self.hi - self.offset):
            L.dJointSetHingeParam(j, ode.PARAM_LO_STOP, a)
            L.dJointSetHingeParam(j, ode.PARAM_HI_STOP, b)
            L.dJointSetHingeParam(j, ode.PARAM_FMAX, self.par.servo_torque)
        self.targets = self.offset.copy()
        self.torque_on = np.ones(NJOINTS, bool)  # what set_torque (a servo's table) says
        self._scale = np.ones(NJOINTS)  # each servo's torque limit, in servo_torque's
        pack = self.cfg.pack()
        self.battery = Battery(pack) if pack is not None else None
        self.reset_now = np.zeros(NJOINTS, bool)  # servos browned out at this step
        if self.battery is not None or self.cfg.energy:  # the joints' torques
            self._feedback = [ode.JointFeedback() for _ in self.joints]
            for j, fb in zip(self.joints, self._feedback):
                L.dJointSetFeedback(j, C.byref(fb))
            self._axis = (ode.dReal * 4)()
            self._torque_sum = np.zeros(NJOINTS)
        self.work = 0.0  # J: the joints' positive mechanical work so far (cfg.energy)
        self._geoms = (ode.ContactGeom * MAX_CONTACTS)()
        self._error: BaseException | None = None
        # the collided pairs (a, b, callback, data): the C callback where it is built
        self._c_obstacles: Any = None  # its obstacles' context: a link or the body touched
        self._keep: list = []  # callbacks and contexts ODE holds: alive with the world
        if Contacts is not None:  # docs/simulation.md, "Speed"
            self._c_near = ode.NearCallback(near_address())
            self._c_fns = [
                C.cast(getattr(L.dll, n), C.c_void_p).value
                for n in ("dCollide", "dJointCreateContact", "dJointAttach", "dGeomGetBody")
            ]
        ground = self._template(None)
        self._pairs = [(self.robot_space, self.terrain_space, *self._callback(ground))]
        for name, space in self.surface_spaces.items():
            soft = SURFACES[name].stiffness is not None
            contact = self._template(SURFACES[name])
            self._pairs.append((self.robot_space, space, *self._callback(contact, soft=soft)))
        if self.obstacles:
            obstacle = self._callback(ground, obstacles=True)
            self._pairs += [
                (a, self.obstacle_space, *obstacle) for a in (self.robot_space, self.link_space)
            ]
        self.touching = self._touch = False  # a link or the body on an obstacle
        # the IR sensors, where something can be seen or the controller looks
        self.ir_on = bool(self.obstacles) or self.par.avoid
        self.rays = [L.dCreateRay(None, ir.RAY_LENGTH) for _ in range(NLEGS)] if self.ir_on else []
        self._ray_callback = ode.NearCallback(self._ray_hit)
        self._ray_d = math.inf
        self._ir_dirs = ir.directions([1 if leg < 3 else -1 for leg in range(NLEGS)])
        self._ir_rng = np.random.default_rng([self.cfg.seed, self.terrain.seed, 17])
        self.time = 0.0
        self.steps = 0

    def _add_mesh(self, space, vertices, triangles):
        v = np.ascontiguousarray(vertices, np.float64)
        t = np.ascontiguousarray(triangles, np.uint32)
        data = self.L.dGeomTriMeshDataCreate()
        self.L.dGeomTriMeshDataBuildDouble(
            data, v.ctypes.data, 3 * 8, len(v), t.ctypes.data, t.size, 3 * 4
        )
        self.L.dCreateTriMesh(space, data, None, None, None)
        self._meshes.append((data, v, t))  # ODE reads the arrays in place: keep them alive

    def _template(self, surface):
        """The contact joints' template on a surface (None: the simulator's own ground)."""
        contact = ode.Contact()
        s = contact.surface
        s.mode = ode.CONTACT_SOFT_ERP | ode.CONTACT_SOFT_CFM | ode.CONTACT_APPROX1
        s.mu, s.soft_erp, s.soft_cfm = self.cfg.mu, self.cfg.contact_erp, self.cfg.contact_cfm
        if surface is not None:
            s.mu = surface.mu
            soft = surface.soft(self.h)
            if soft is not None:
                s.soft_erp, s.soft_cfm = soft
        return contact

    # --- physics --------------------------------------------------------------------
    def _contacts(self, contact, g1, g2, cfm=None):
        """Contact joints (from the template `contact`) between two geoms that touch;
        how many. cfm: a soft surface's, shared by the points (soft_cfm = cfm x them)."""
        L = self.L
        n = L.dCollide(g1, g2, MAX_CONTACTS, self._geoms, C.sizeof(ode.ContactGeom))
        if n:
            if cfm is not None:
                contact.surface.soft_cfm = cfm * n
            b1, b2 = L.dGeomGetBody(g1), L.dGeomGetBody(g2)
            for i in range(n):
                contact.geom = self._geoms[i]
                j = L.dJointCreateContact(self.world, self.contacts, C.byref(contact))
                L.dJointAttach(j, b1, b2)
        return n

    def _callback(self, contact, obstacles=False, soft=False):
        """(callback, data) for dSpaceCollide2 making contacts from the template; with
        obstacles, one that also notes a link or the body touching (a foot on an
        obstacle is a step, not a collision); soft, one whose spring is shared by the
        points of one dCollide (a foot's 1-4 on a mesh: its stiffness is the foot's). The C
        callback where it is built (hexapod/sim/_contacts.pyx): the same contacts in the
        same order, without a ctypes round trip per pair."""
        cfm = contact.surface.soft_cfm
        if Contacts is not None:
            ctx = Contacts(
                self._c_fns,
                self.world,
                self.contacts,
                bytes(contact),
                ode.Contact.geom.offset,
                C.sizeof(ode.ContactGeom),
                MAX_CONTACTS,
                self.model.feet if obstacles else (),
                ode.Contact.surface.offset + ode.SurfaceParameters.soft_cfm.offset if soft else -1,
                cfm,
            )
            if obstacles:
                self._c_obstacles = ctx
            self._keep.append(ctx)
            return self._c_near, ctx.data

        def near(_data, g1, g2):
            try:
                feet = self.model.feet
                if (
                    self._contacts(contact, g1, g2, cfm if soft else None)
                    and obstacles
                    and g1 not in feet
                    and g2 not in feet
                ):
                    self._touch = True
            except BaseException as e:  # never let an exception unwind through ODE
                if self._error is None:
                    self._error = e

        callback = ode.NearCallback(near)
        self._keep += [contact, callback]
        return callback, None

    def _ray_hit(self, _data, g1, g2):
        try:
            if self.L.dCollide(g1, g2, 1, self._geoms, C.sizeof(ode.ContactGeom)):
                self._ray_d = min(self._ray_d, self._geoms[0].depth)
        except BaseException as e:
            if self._error is None:
                self._error = e

    def _collide(self, pairs, python=True):
        """dSpaceCollide2 on each (a, b, callback, data). Python callbacks run by ODE
        through ctypes: a signal's handler (Ctrl-C's KeyboardInterrupt, the CLI's SIGTERM)
        would run inside one, and ctypes prints and drops its exception, so the signal
        would be lost. Held until ODE is done (python=False: the C callback, nothing to
        hold); an error in a callback raised here."""
        held = signal.pthread_sigmask(signal.SIG_BLOCK, HELD_SIGNALS) if python else None
        try:
            for a, b, callback, data in pairs:
                self.L.dSpaceCollide2(a, b, data, callback)
        finally:
            if held is not None:
                signal.pthread_sigmask(signal.SIG_SETMASK, held)
        if self._error is not None:
            err, self._error = self._error, None
            self.L.dJointGroupEmpty(self.contacts)
            raise err

    def _servo(self):
        L, kp, vmax = self.L, self.cfg.servo_kp, self.par.servo_speed
        get, setp = L.dJointGetHingeAngle, L.dJointSetHingeParam
        for j, t in zip(self.joints, self.targets - self.offset):
            v = kp * (t - get(j))
            setp(j, ode.PARAM_VEL, vmax if v > vmax else -vmax if v < -vmax else v)

    def _check_state(self):
        """ODE aborts on a NaN state, so look before each step. One body suffices: a
        step couples the whole robot, so a NaN it produces is everywhere after it."""
        v = self.L.dBodyGetLinearVel(self.model.halves[0])
        p = self.L.dBodyGetPosition(self.model.halves[0])
        if not all(-1e3 < x < 1e3 for x in (v[0], v[1], v[2], p[0], p[1], p[2])):
            raise ode.OdeError(
                f"simulation diverged at t = {self.time:.3f} s (body at "
                f"{p[0]:.3g}, {p[1]:.3g}, {p[2]:.3g}, velocity "
                f"{v[0]:.3g}, {v[1]:.3g}, {v[2]:.3g}); stopped before ODE "
                "stepped a broken state"
            )

    def physics_step(self):
        """One physics step: servo motors, collisions, ODE's step."""
        L = self.L
        self._check_state()
        self._collide(self._pairs, python=Contacts is None)
        if self._c_obstacles is not None:
            self._touch = self._c_obstacles.take_touched() or self._touch
        self._servo()
        if self._drag:
            self._grass_drag()
        if self.cfg.stepper == "world":
            self._bodies.save()
            errors = ode.lcp_errors
            self._step(L.dWorldStep)
            if ode.lcp_errors != errors:
                self._redo()
        else:
            self._step(L.dWorldQuickStep)
        L.dJointGroupEmpty(self.contacts)
        if self.battery is not None or self.cfg.energy:
            torques = self._joint_torques()
            self._torque_sum += np.abs(torques)
            if self.cfg.energy:  # E = sum of max(0, torque x joint speed) dt
                rate = L.dJointGetHingeAngleRate
                power = sum(max(0.0, t * rate(j)) for t, j in zip(torques, self.joints))
                self.work += power * self.h

    def _step(self, step):
        if not step(self.world, self.h):
            raise ode.OdeError("ODE could not step the world (out of memory?)")

    def _redo(self):
        """The step again from the state before it, by QuickStep: ODE's Dantzig solver
        had stopped on a singular pivot ("LCP internal error, s <= 0") and left rows
        unsolved, a few times in 10,000 steps on the ramps and tiles; a foot so left
        without its contact sank through the ramp and tipped the robot over
        (docs/simulation.md, "When ODE's solver gives up"). QuickStep's iterations
        cannot stop so. The contacts are the same: still in their group."""
        self.steps_redone += 1
        self._bodies.restore()
        if self._drag:  # the forces added before the step, which it cleared
            self._grass_drag()
        self._step(self.L.dWorldQuickStep)

    def _grass_drag(self):
        """The blades' drag on each foot below their height over the ground: against
        its horizontal velocity (docs/simulation.md, "Outdoor terrains")."""
        L = self.L
        for leg in self.model.legs:
            foot = leg.bodies[3]
            p = L.dBodyGetPosition(foot)
            for r, s in self._drag:
                if r.x0 <= p[0] < r.x1 and r.y0 <= p[1] < r.y1:
                    base = r.z0 + (p[1] - r.y0) / (r.y1 - r.y0) * (r.z1 - r.z0)
                    if p[2] - RobotModel.FOOT_RADIUS - base < s.drag_height:
                        v = L.dBodyGetLinearVel(foot)
                        L.dBodyAddForce(foot, -s.drag * v[0], -s.drag * v[1], 0.0)
                    break

    def _joint_torques(self) -> np.ndarray:
        """Each joint's torque about its axis in the last physics step, N m, signed as
        its angle: ODE's joint feedback on the first body, along the hinge axis (the
        motor's, and a stop's when the joint is at one: counted as the motor's, an
        overestimate there)."""
        out, axis, get = np.empty(NJOINTS), self._axis, self.L.dJointGetHingeAxis
        for i, (j, fb) in enumerate(zip(self.joints, self._feedback)):
            get(j, axis)
            t = fb.t1
            out[i] = t[0] * axis[0] + t[1] * axis[1] + t[2] * axis[2]
        return out

    def _fmax(self, i: int) -> float:
        """Servo i's torque limit now: none with its torque off; on a battery, scaled
        by its supply voltage."""
        return self.par.servo_torque * float(self._scale[i]) if self.torque_on[i] else 0.0

    def _supply(self) -> None:
        """A control step's draw on the battery: the servos' supply voltages, their torque
        limits, and the servos that brown out (torque off until switched on again)."""
        assert self.battery is not None
        # a limp servo's motor draws nothing: what its joint feels is the stops'
        v = self.battery.draw(self.torque_on * self._torque_sum / self.substeps, self.dt)
        self._torque_sum[:] = 0.0
        self.reset_now = self.torque_on & (v < self.battery.pack.brownout_v)
        self.torque_on &= ~self.reset_now
        self._scale = self.battery.torque_scale()
        for i, j in enumerate(self.joints):
            self.L.dJointSetHingeParam(j, ode.PARAM_FMAX, self._fmax(i))

    # --- backend interface ----------------------------------------------------------
    def write_targets(self, joints) -> None:
        """The 19 joint targets (rad) the servo models follow from now on."""
        q = np.asarray(joints, dtype=float)
        if q.shape != (NJOINTS,):
            raise ValueError(f"expected {NJOINTS} joint targets, got shape {q.shape}")
        bad = ~np.isfinite(q) | (q < self.lo - 1e-9) | (q > self.hi + 1e-9)
        if bad.any():
            i = int(np.flatnonzero(bad)[0])
            raise ValueError(
                f"joint target {i} = {q[i]!r} is not finite or outside "
                f"[{self.lo[i]:.3f}, {self.hi[i]:.3f}]; not sent to ODE"
            )
        self.targets = q

    def set_torque(self, joint: int, on: bool) -> None:
        """A servo's torque on or off: off, the joint is limp (its motor holds nothing)."""
        self.torque_on[joint] = on
        self.L.dJointSetHingeParam(self.joints[joint], ode.PARAM_FMAX, self._fmax(joint))

    def advance(self) -> None:
        """One control period (dt) of physics."""
        self._touch = False
        for _ in range(self.substeps):
            self.physics_step()
        if self.battery is not None:
            self._supply()
        self.touching = self._touch
        self.time += self.dt
        self.steps += 1
        self._check_state()

    def foot_forces(self) -> np.ndarray:
        """Spring force of each foot sensor, N (compression; the sensor reads no tension)."""
        get = self.L.dJointGetSliderPosition
        k = self.par.foot_k
        return np.array([max(0.0, -k * get(leg.slider)) for leg in self.model.legs])

    def joint_angles(self) -> np.ndarray:
        """The 19 joint angles (rad), measured."""
        get = self.L.dJointGetHingeAngle
        return np.array([get(j) for j in self.joints]) + self.offset

    def _ground_under_feet(self):
        """The highest ground under the built robot's feet (body frame = world x, y at
        the start): 0 on the terrains' flat start; without one (a small start_patch)
        the robot is built that much higher and drops onto the ground while the
        controller takes over."""
        feet = np.array([leg_points(self.par, leg, self.q_build[leg])[3] for leg in range(NLEGS)])
        return float(self.terrain.heights(feet[:, 0], feet[:, 1]).max())

    def body_position(self) -> np.ndarray:
        """Body centre: the backbone hinge point, the mean of the two halves' centres."""
        a = self.L.dBodyGetPosition(self.model.halves[0])
        b = self.L.dBodyGetPosition(self.model.halves[1])
        return np.array([(a[0] + b[0]) / 2, (a[1] + b[1]) / 2, (a[2] + b[2]) / 2])

    def rpy(self) -> np.ndarray:
        """The front body half's roll, pitch, yaw (rad), as the IMU reads them."""
        return rpy_from_rotation(self.L.dBodyGetRotation(self.model.halves[0]))

    def foot_positions(self) -> np.ndarray:
        """The six feet's centres, world frame (m)."""
        get = self.L.dBodyGetPosition
        return np.array([[get(leg.bodies[3])[i] for i in range(3)] for leg in self.model.legs])

    def skeleton(self, feet) -> np.ndarray:
        """World points per leg: TC, CTr and FTi hinge anchors and the foot (for drawing);
        feet: foot_positions()."""
        out = np.empty((NLEGS, 4, 3))
        anchor = self._anchor
        for i, leg in enumerate(self.model.legs):
            for k, h in enumerate(leg.hinges):
                self.L.dJointGetHingeAnchor(h, anchor)
                out[i, k] = anchor[:3]
        out[:, 3] = feet
        return out

    def halves_pose(self) -> np.ndarray:
        """Per body half (front, hind): its rotation (3x3) beside its centre, 3x4."""
        out = np.empty((2, 3, 4))
        for k, b in enumerate(self.model.halves):
            R, p = self.L.dBodyGetRotation(b), self.L.dBodyGetPosition(b)
            out[k, :, :3] = np.array(R[:12]).reshape(3, 4)[:, :3]
            out[k, :, 3] = p[:3]
        return out

    def ir_distances(self, skeleton, halves) -> np.ndarray:
        """Each IR sensor's true distance to the terrain or an obstacle along its ray,
        m (inf: nothing within the ray); skeleton, halves: as read_sensors gives them."""
        out = np.full(NLEGS, math.inf)
        for leg, ray in enumerate(self.rays):
            R = halves[0 if HIP_Y[leg % 3] >= 0 else 1, :, :3]
            d = R @ self._ir_dirs[leg]
            self.L.dGeomRaySet(ray, *skeleton[leg, 0], *d)
            self._ray_d = math.inf
            self._collide(
                [
                    (ray, self.terrain_space, self._ray_callback, None),
                    (ray, self.obstacle_space, self._ray_callback, None),
                    *((ray, sp, self._ray_callback, None) for sp in self.surface_spaces.values()),
                ]
            )
            out[leg] = self._ray_d
        return out

    def read_sensors(self) -> Sensors:
        """What the robot's sensors read, and the simulation's truth in .extra."""
        feet = self.foot_positions()
        skeleton, halves = self.skeleton(feet), self.halves_pose()
        extra: dict[str, Any] = {
            "body": self.body_position(),
            "feet": feet,
            "skeleton": skeleton,
            "halves": halves,
        }
        readings = None
        if self.ir_on:
            true = self.ir_distances(skeleton, halves)
            noise = self._ir_rng.normal(0.0, ir.NOISE_V, NLEGS)
            readings = ir.metres([ir.reading_mm(d, n) for d, n in zip(true, noise)])
            extra["ir_true"] = true
        if self.obstacles:
            extra["collision"] = self.touching
        if self.cfg.energy:
            extra["work_j"] = self.work
        if self.battery is not None:  # the pack: terminal V, A drawn, charge, its cells
            b = self.battery
            extra["battery"] = np.array([b.voltage, b.current, b.soc, b.pack.cells])
            extra["servo_v"] = b.servo_v.copy()
            extra["servo_reset"] = self.reset_now.copy()
        return Sensors(
            forces=self.foot_forces(),
            rpy=self.rpy(),
            joints=self.joint_angles(),
            ir=readings,
            supply=float(self.battery.servo_v.min()) if self.battery is not None else None,
            extra=extra,
        )

    def close(self) -> None:
        """Free the ODE world (also on leaving the with block)."""
        if self.world is not None:
            L = self.L
            L.dJointGroupDestroy(self.contacts)
            L.dSpaceDestroy(self.robot_space)
            L.dSpaceDestroy(self.terrain_space)
            L.dSpaceDestroy(self.obstacle_space)
            if self.link_space is not None:
                L.dSpaceDestroy(self.link_space)
            for ray in self.rays:
                L.dGeomDestroy(ray)
            for space in self.surface_spaces.values():
                L.dSpaceDestroy(space)
            for data, _, _ in self._meshes:
                L.dGeomTriMeshDataDestroy(data)
            L.dWorldDestroy(self.world)
            self.world = None

    def __del__(self):
        try:
            self.close()
        except Exception:
            pass
