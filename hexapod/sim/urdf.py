"""The robot as a URDF (ours; docs/logs.md, "The URDF"): one kinematic tree, read from the same
numbers as the ODE model (hexapod.sim.robot), written as URDF and used to place every
link in the logs (hexapod.sim.scene).

Frames: the body frame of docs/spec.md (x right, y forward, z up), its origin at the
backbone hinge, is `body_front`'s; `body_hind` hangs from it by the backbone (about x).
Each leg's links have x along the segment at zero angle (the coxa straight out, femur
and tibia level) and z up, so that the URDF's joint values are the controller's angles,
not ODE's (which count from the build posture). Generated, never edited by hand: the
inertias are read back from the ODE bodies themselves.
"""

from __future__ import annotations

import ctypes as C
import math
import xml.etree.ElementTree as ET
from dataclasses import dataclass

import numpy as np

from ..params import JOINTS, LEGS, NLEGS, Params
from ..reference import ik
from . import ir, ode
from .robot import BACKBONE_LIMIT, HIP_Y, RIGHT, RobotModel, leg_points

SEGMENTS = ("coxa", "femur", "tibia")
HALVES = ("body_front", "body_hind")


@dataclass(frozen=True)
class Joint:
    """One joint of the tree: `index` into the 19 joint angles (None: fixed), its origin
    in the parent's frame (xyz, m; rpy, rad: URDF's fixed-axis roll, pitch, yaw) and its
    axis in its own frame."""

    name: str
    parent: str
    child: str
    xyz: tuple
    rpy: tuple = (0.0, 0.0, 0.0)
    axis: tuple = (0.0, 0.0, 1.0)
    index: int | None = None
    limits: tuple = (0.0, 0.0)


def leg_joint_limits(par: Params):
    """(lower, upper) of TC, CTr, FTi (rad)."""
    return (par.tc_min, par.tc_max), (par.ctr_min, par.ctr_max), (par.fti_min, par.fti_max)


def tree(par: Params) -> list[Joint]:
    """The joints, parents before children: the backbone, then per leg TC, CTr, FTi, the
    foot (fixed) and the sensor frames (fixed): `<leg>_force` at the foot, z along the
    foot's spring (the tibia); `<leg>_ir` at the TC joint, x along the IR ray."""
    out = [
        Joint(
            "backbone",
            HALVES[0],
            HALVES[1],
            (0.0, 0.0, 0.0),
            axis=(1.0, 0.0, 0.0),
            index=3 * NLEGS,
            limits=(-BACKBONE_LIMIT, BACKBONE_LIMIT),
        )
    ]
    limits = leg_joint_limits(par)
    dirs = ir.directions([1 if leg in RIGHT else -1 for leg in range(NLEGS)])
    for leg, name in enumerate(LEGS):
        sx = 1.0 if leg in RIGHT else -1.0
        hip = leg_points(par, leg, np.zeros(3))[0]
        parent = HALVES[0] if HIP_Y[leg % 3] >= 0 else HALVES[1]
        links = [f"{name}_{s}" for s in SEGMENTS]
        chain = [(parent, tuple(hip), (0.0, 0.0, 0.0 if sx > 0 else math.pi), (0.0, 0.0, sx))]
        # lifting a segment is a turn about -y of the segment before it (x out, z up)
        chain += [(links[0], (par.l1, 0.0, 0.0), (0.0, 0.0, 0.0), (0.0, -1.0, 0.0))]
        chain += [(links[1], (par.l2, 0.0, 0.0), (0.0, 0.0, 0.0), (0.0, -1.0, 0.0))]
        for j, (p, xyz, rpy, axis) in enumerate(chain):
            out.append(
                Joint(f"{name}_{JOINTS[j]}", p, links[j], xyz, rpy, axis, 3 * leg + j, limits[j])
            )
        foot = (par.l3, 0.0, 0.0)
        out.append(Joint(f"{name}_foot_joint", links[2], f"{name}_foot", foot))
        out.append(
            Joint(f"{name}_force_joint", links[2], f"{name}_force", foot, (0, math.pi / 2, 0))
        )
        yaw = math.atan2(dirs[leg][1], dirs[leg][0])
        out.append(Joint(f"{name}_ir_joint", parent, f"{name}_ir", tuple(hip), (0.0, 0.0, yaw)))
    return out


def rotation_rpy(rpy) -> np.ndarray:
    """URDF's rpy as a matrix: Rz(yaw) Ry(pitch) Rx(roll)."""
    r, p, y = rpy
    cr, sr, cp, sp, cy, sy = (
        math.cos(r),
        math.sin(r),
        math.cos(p),
        math.sin(p),
        math.cos(y),
        math.sin(y),
    )
    return np.array(
        [
            [cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
            [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
            [-sp, cp * sr, cp * cr],
        ]
    )


def quaternions(R) -> np.ndarray:
    """Unit quaternions (x, y, z, w) of rotation matrices R[..., 3, 3]."""
    R = np.asarray(R, float)
    w = np.sqrt(np.maximum(0.0, 1.0 + R[..., 0, 0] + R[..., 1, 1] + R[..., 2, 2])) / 2
    x = np.sqrt(np.maximum(0.0, 1.0 + R[..., 0, 0] - R[..., 1, 1] - R[..., 2, 2])) / 2
    y = np.sqrt(np.maximum(0.0, 1.0 - R[..., 0, 0] + R[..., 1, 1] - R[..., 2, 2])) / 2
    z = np.sqrt(np.maximum(0.0, 1.0 - R[..., 0, 0] - R[..., 1, 1] + R[..., 2, 2])) / 2
    x = np.copysign(x, R[..., 2, 1] - R[..., 1, 2])
    y = np.copysign(y, R[..., 0, 2] - R[..., 2, 0])
    z = np.copysign(z, R[..., 1, 0] - R[..., 0, 1])
    return np.stack([x, y, z, w], axis=-1)


def quaternion_multiply(a, b) -> np.ndarray:
    """a b for quaternions (x, y, z, w), broadcast over leading axes."""
    ax, ay, az, aw = np.moveaxis(np.asarray(a, float), -1, 0)
    bx, by, bz, bw = np.moveaxis(np.asarray(b, float), -1, 0)
    return np.stack(
        [
            aw * bx + ax * bw + ay * bz - az * by,
            aw * by - ax * bz + ay * bw + az * bx,
            aw * bz + ax * by - ay * bx + az * bw,
            aw * bw - ax * bx - ay * by - az * bz,
        ],
        axis=-1,
    )


def joint_rotations(joint: Joint, angles) -> np.ndarray:
    """The child's orientation in the parent's frame, quaternions (x, y, z, w), one per
    angle (rad; ignored for a fixed joint)."""
    base = quaternions(rotation_rpy(joint.rpy))
    half = np.asarray(angles, float) / 2 if joint.index is not None else np.zeros(np.shape(angles))
    turn = np.concatenate(
        [np.multiply.outer(np.sin(half), joint.axis), np.cos(half)[..., None]], axis=-1
    )
    return quaternion_multiply(base, turn)


def body_poses(par: Params, halves) -> tuple[np.ndarray, np.ndarray]:
    """`body_front`'s origin (m) and orientation (x, y, z, w) in the world, per step, from
    the front half's pose (the log's "halves": rotation beside its centre, 3x4): its
    frame sits half a half-length behind that centre, at the backbone."""
    front = np.asarray(halves, float)[..., 0, :, :]
    R, centre = front[..., :3], front[..., 3]
    return centre - R @ np.array([0.0, par.body_length / 4, 0.0]), quaternions(R)


def _inertials(par: Params) -> dict:
    """{link: (mass, centre of mass, inertia 3x3)} in each link's frame, read from the
    ODE bodies of the robot built in its standing posture (body frame = world)."""
    L = ode.lib()
    world, space = L.dWorldCreate(), L.dSimpleSpaceCreate(None)
    try:
        q0, _ = ik(par, (par.neutral_x, par.neutral_y, par.neutral_z))
        q = np.array([q0] * NLEGS)
        model = RobotModel(L, world, space, par, q, (0.0, 0.0, 0.0), par.dt)
        frames = link_frames(par, np.concatenate([q.ravel(), [0.0]]))
        bodies = dict(zip(HALVES, model.halves))
        for leg, name in enumerate(LEGS):
            parts = [*SEGMENTS, "foot"]
            bodies.update({f"{name}_{s}": b for s, b in zip(parts, model.legs[leg].bodies)})
        out = {}
        m = ode.Mass()
        for link, body in bodies.items():
            L.dBodyGetMass(body, C.byref(m))
            p, Rb = L.dBodyGetPosition(body), L.dBodyGetRotation(body)
            Rw = np.array(Rb[:12]).reshape(3, 4)[:, :3]  # identity at build
            Iw = Rw @ np.array(m.I[:12]).reshape(3, 4)[:, :3] @ Rw.T
            origin, R = frames[link]
            com, inertia = R.T @ (np.array(p[:3]) - origin), R.T @ Iw @ R
            out[link] = (m.mass, _chop(com, 1e-12), _chop(inertia, 1e-12 * abs(inertia).max()))
        return out
    finally:
        L.dSpaceDestroy(space)
        L.dWorldDestroy(world)


def _chop(a, tiny):
    """a with the rounding of the rotations (|a| < tiny) set to 0."""
    return np.where(abs(a) < tiny, 0.0, a)


def link_frames(par: Params, q) -> dict:
    """{link or frame: (origin, rotation 3x3)} in `body_front`'s frame at the 19 joint
    angles q: forward kinematics along the tree."""
    out = {HALVES[0]: (np.zeros(3), np.eye(3))}
    for j in tree(par):
        p, R = out[j.parent]
        angle = q[j.index] if j.index is not None else 0.0
        x, y, z, w = joint_rotations(j, angle)
        Rj = np.array(
            [
                [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
                [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
                [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
            ]
        )
        out[j.child] = (p + R @ np.array(j.xyz), R @ Rj)
    return out


def shapes(par: Params) -> dict[str, tuple]:
    """{link: (kind, size, origin xyz, rpy)} of the collision shapes ODE gives each link:
    the halves' boxes, each leg segment a capsule of RobotModel.LINK_RADIUS (a cylinder
    here: URDF has no capsule; ODE gives the links a geom only where there are
    obstacles), the feet's spheres."""
    half = par.body_length / 2
    box = (par.body_width, half, par.body_height)
    out: dict[str, tuple] = {
        HALVES[0]: ("box", box, (0.0, half / 2, 0.0), (0.0, 0.0, 0.0)),
        HALVES[1]: ("box", box, (0.0, -half / 2, 0.0), (0.0, 0.0, 0.0)),
    }
    r = RobotModel.LINK_RADIUS
    for name in LEGS:
        for s, length in zip(SEGMENTS, (par.l1, par.l2, par.l3)):
            along_x = (0.0, math.pi / 2, 0.0)  # a URDF cylinder lies along its z
            out[f"{name}_{s}"] = ("cylinder", (r, length), (length / 2, 0.0, 0.0), along_x)
        out[f"{name}_foot"] = ("sphere", (RobotModel.FOOT_RADIUS,), (0.0, 0.0, 0.0), (0, 0, 0))
    return out


def _numbers(v) -> str:
    return " ".join(repr(float(x)) for x in v)


def urdf(par: Params | None = None) -> str:
    """The URDF (XML text) of the robot with parameters `par` (default Params())."""
    par = (par if par is not None else Params()).validate()
    robot = ET.Element("robot", name="hexapod")
    robot.append(ET.Comment(" generated by `hexapod urdf` from Params; do not edit "))
    inertials, geometry = _inertials(par), shapes(par)
    joints = tree(par)
    for link in [HALVES[0], *(j.child for j in joints)]:
        el = ET.SubElement(robot, "link", name=link)
        if link in inertials:
            mass, com, inertia = inertials[link]
            i = ET.SubElement(el, "inertial")
            ET.SubElement(i, "origin", xyz=_numbers(com), rpy="0 0 0")
            ET.SubElement(i, "mass", value=repr(float(mass)))
            names = ("ixx", "ixy", "ixz", "iyy", "iyz", "izz")
            ET.SubElement(
                i,
                "inertia",
                {n: repr(float(inertia[a, b])) for n, a, b in zip(names, *np.triu_indices(3))},
            )
        if link in geometry:
            kind, size, xyz, rpy = geometry[link]
            for tag in ("visual", "collision"):
                g = ET.SubElement(el, tag)
                ET.SubElement(g, "origin", xyz=_numbers(xyz), rpy=_numbers(rpy))
                shape = ET.SubElement(g, "geometry")
                if kind == "box":
                    ET.SubElement(shape, "box", size=_numbers(size))
                elif kind == "cylinder":
                    ET.SubElement(shape, "cylinder", radius=repr(size[0]), length=repr(size[1]))
                else:
                    ET.SubElement(shape, "sphere", radius=repr(size[0]))
    for j in joints:
        el = ET.SubElement(
            robot, "joint", name=j.name, type="revolute" if j.index is not None else "fixed"
        )
        ET.SubElement(el, "parent", link=j.parent)
        ET.SubElement(el, "child", link=j.child)
        ET.SubElement(el, "origin", xyz=_numbers(j.xyz), rpy=_numbers(j.rpy))
        if j.index is not None:
            ET.SubElement(el, "axis", xyz=_numbers(j.axis))
            lo, hi = j.limits
            torque, speed = repr(par.servo_torque), repr(par.servo_speed)
            ET.SubElement(
                el, "limit", lower=repr(lo), upper=repr(hi), effort=torque, velocity=speed
            )
    ET.indent(robot)
    return '<?xml version="1.0"?>\n' + ET.tostring(robot, encoding="unicode") + "\n"
