"""The robot of docs/spec.md section 7 as ODE bodies and joints, built standing in its
neutral posture.

Two body halves joined by the backbone hinge (about x); per leg a coxa, femur and tibia
on TC, CTr and FTi hinges, and a foot on a slider along the tibia whose spring-damper is
ODE's own joint-limit softness (implicit, so a stiff spring stays stable at 5 ms). All
joints are attached child-first, so ODE's hinge angle is the child's rotation about the
axis, which is our joint angle minus its value in the build posture.
"""

import ctypes as C
import math
from dataclasses import dataclass

import numpy as np

from ..params import NLEGS
from . import ode

RIGHT = (0, 1, 2)
HIP_Y = (1, 0, -1)  # front, middle, hind in units of hip_y
BACKBONE_LIMIT = 0.5  # rad either way: the backbone hinge's stops


@dataclass
class Leg:
    bodies: list  # coxa, femur, tibia, foot
    hinges: list  # TC, CTr, FTi
    slider: int


def leg_points(par, leg, q):
    """Body-frame points hip, CTr, knee, foot of `leg` at joint angles q."""
    sx = 1.0 if leg in RIGHT else -1.0
    hip = np.array([sx * par.hip_x, HIP_Y[leg % 3] * par.hip_y, 0.0])
    # math's sin and cos, not numpy's: numpy picks a SIMD version by the CPU (AVX-512 or
    # not), which moves the model, and so every walk, by the last bit between machines
    d = np.array([sx * math.cos(q[0]), math.sin(q[0]), 0.0])
    z = np.array([0.0, 0.0, 1.0])
    ctr = hip + par.l1 * d
    knee = ctr + par.l2 * (math.cos(q[1]) * d + math.sin(q[1]) * z)
    foot = knee + par.l3 * (math.cos(q[1] + q[2]) * d + math.sin(q[1] + q[2]) * z)
    return hip, ctr, knee, foot, d


def _norm(v):
    """|v| of a 3-vector, in one order on every machine (np.linalg.norm goes through the
    CPU's BLAS kernel)."""
    return math.sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2])


def _rotation_z_to(v):
    """Row-major 3x4 rotation (ODE layout) whose z axis is the unit vector v."""
    v = v / _norm(v)
    a = np.array([1.0, 0, 0]) if abs(v[0]) < 0.9 else np.array([0, 1.0, 0])
    x = np.cross(a, v)
    x /= _norm(x)
    y = np.cross(v, x)
    R = np.stack([x, y, v], axis=1)  # columns: the body axes in world coordinates
    out = (ode.dReal * 12)()
    for i in range(3):
        for j in range(3):
            out[4 * i + j] = R[i, j]
    return out


class RobotModel:
    """Creates the robot in `world` with its geoms in `space`, body centre at `origin`."""

    FOOT_RADIUS = 0.01
    LINK_RADIUS = 0.01

    def __init__(self, L, world, space, par, q0, origin, physics_dt, link_space=None):
        self.L, self.par = L, par
        self.link_space = link_space  # capsules of the links go here, if given
        self.q_build = np.array(q0, dtype=float)  # per-leg (TC, CTr, FTi) at build
        self.masses = []
        self.feet: set = set()  # the foot geoms
        ox, oy, oz = origin
        half = par.body_length / 2
        self.halves = []
        for sign in (1.0, -1.0):  # front, hind
            b = self._body(world, (ox, oy + sign * half / 2, oz))
            m = ode.Mass()
            L.dMassSetBoxTotal(C.byref(m), par.body_mass / 2, par.body_width, half, par.body_height)
            L.dBodySetMass(b, C.byref(m))
            g = L.dCreateBox(space, par.body_width, half, par.body_height)
            L.dGeomSetBody(g, b)
            self.halves.append(b)
            self.masses.append(par.body_mass / 2)
        self.backbone = L.dJointCreateHinge(world, None)
        L.dJointAttach(self.backbone, self.halves[1], self.halves[0])
        L.dJointSetHingeAnchor(self.backbone, ox, oy, oz)
        L.dJointSetHingeAxis(self.backbone, 1.0, 0.0, 0.0)
        self.legs = [
            self._leg(world, space, leg, np.asarray(origin), physics_dt) for leg in range(NLEGS)
        ]

    def _body(self, world, pos):
        b = self.L.dBodyCreate(world)
        self.L.dBodySetPosition(b, *pos)
        return b

    def _link(self, world, a, b, mass):
        """A capsule-shaped mass between points a and b; its geom (in link_space) only
        where there are obstacles to hit: the links never touch the ground."""
        L = self.L
        body = self._body(world, (a + b) / 2)
        m = ode.Mass()
        length = _norm(b - a)
        L.dMassSetCapsuleTotal(C.byref(m), mass, 3, self.LINK_RADIUS, length)
        L.dMassRotate(C.byref(m), _rotation_z_to(b - a))
        L.dBodySetMass(body, C.byref(m))
        self.masses.append(mass)
        if self.link_space is not None:
            # ending a radius short of each joint: the tibia's must not reach the
            # foot's sphere, so that a foot on an obstacle is not a leg on it
            r = self.LINK_RADIUS
            g = L.dCreateCapsule(self.link_space, r, max(length - 4 * r, r))
            L.dGeomSetBody(g, body)
            L.dGeomSetOffsetRotation(g, _rotation_z_to(b - a))
        return body

    def _hinge(self, world, child, parent, anchor, axis):
        j = self.L.dJointCreateHinge(world, None)
        self.L.dJointAttach(j, child, parent)
        self.L.dJointSetHingeAnchor(j, *anchor)
        self.L.dJointSetHingeAxis(j, *axis)
        return j

    def _leg(self, world, space, leg, o, h):
        L, par = self.L, self.par
        sx = 1.0 if leg in RIGHT else -1.0
        hip, ctr, knee, foot, d = leg_points(par, leg, self.q_build[leg])
        hip, ctr, knee, foot = hip + o, ctr + o, knee + o, foot + o
        parent = self.halves[0] if HIP_Y[leg % 3] >= 0 else self.halves[1]
        coxa = self._link(world, hip, ctr, par.coxa_mass)
        femur = self._link(world, ctr, knee, par.femur_mass)
        tibia = self._link(world, knee, foot, par.tibia_mass)
        fb = self._body(world, foot)
        m = ode.Mass()
        L.dMassSetSphereTotal(C.byref(m), par.foot_mass, self.FOOT_RADIUS)
        L.dBodySetMass(fb, C.byref(m))
        self.masses.append(par.foot_mass)
        geom = L.dCreateSphere(space, self.FOOT_RADIUS)
        L.dGeomSetBody(geom, fb)
        self.feet.add(geom)
        lift_axis = np.cross(d, [0.0, 0.0, 1.0])  # rotating d about it lifts it
        hinges = [
            self._hinge(world, coxa, parent, hip, (0.0, 0.0, sx)),
            self._hinge(world, femur, coxa, ctr, lift_axis),
            self._hinge(world, tibia, femur, knee, lift_axis),
        ]
        axis = (foot - knee) / _norm(foot - knee)
        slider = L.dJointCreateSlider(world, None)
        L.dJointAttach(slider, fb, tibia)
        L.dJointSetSliderAxis(slider, *axis)
        # foot spring as a soft locked limit: ERP = h k / (h k + c), CFM = 1 / (h k + c)
        k, c = par.foot_k, par.foot_c
        L.dJointSetSliderParam(slider, ode.PARAM_LO_STOP, 0.0)
        L.dJointSetSliderParam(slider, ode.PARAM_HI_STOP, 0.0)
        L.dJointSetSliderParam(slider, ode.PARAM_STOP_ERP, h * k / (h * k + c))
        L.dJointSetSliderParam(slider, ode.PARAM_STOP_CFM, 1.0 / (h * k + c))
        return Leg([coxa, femur, tibia, fb], hinges, slider)

    @property
    def total_mass(self):
        return float(sum(self.masses))
