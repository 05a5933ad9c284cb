"""What a walk's MCAP log shows in 3D (docs/logs.md), as Foxglove's well-known messages:
every link's transform per step (the URDF's tree at the measured joint angles, the body
placed by the simulation's truth) and one scene of the ground, obstacles, route and the
robot's own shapes (each fixed to its link's frame, so any viewer draws the robot without
loading the URDF)."""

from __future__ import annotations

import math

import numpy as np

from ..mcap_log import nanoseconds, stamp
from ..params import Params
from . import urdf
from .terrain import WALL, Terrain

WORLD = "world"
GROUND, RAISED, OBSTACLE, ROBOT, ROUTE = (
    {"r": 0.55, "g": 0.55, "b": 0.5, "a": 1.0},
    {"r": 0.45, "g": 0.4, "b": 0.3, "a": 1.0},
    {"r": 0.8, "g": 0.35, "b": 0.2, "a": 1.0},
    {"r": 0.2, "g": 0.45, "b": 0.8, "a": 1.0},
    {"r": 0.1, "g": 0.7, "b": 0.2, "a": 1.0},
)


def _vec(v, names="xyz"):
    return {n: float(c) for n, c in zip(names, v)}


def _pose(xyz=(0.0, 0.0, 0.0), quaternion=(0.0, 0.0, 0.0, 1.0)):
    return {"position": _vec(xyz), "orientation": _vec(quaternion, "xyzw")}


def _yaw(a):
    return (0.0, 0.0, math.sin(a / 2), math.cos(a / 2))


def transforms(par: Params, log: dict):
    """(t in ns, foxglove.FrameTransforms) per step: world -> body_front where the log
    has the truth (a simulated walk), and every joint of the URDF's tree."""
    q = np.asarray(log["joints_measured"], float)
    times = nanoseconds(log["t"])
    joints = urdf.tree(par)
    rotations = [
        urdf.joint_rotations(j, q[:, j.index] if j.index is not None else np.zeros(len(q)))
        for j in joints
    ]
    body = None
    if "halves" in log and np.isfinite(log["halves"]).all():
        body = urdf.body_poses(par, log["halves"])
    for k, t_ns in enumerate(times):
        at = stamp(t_ns)
        out = []
        if body is not None:
            out.append(_transform(at, WORLD, urdf.HALVES[0], body[0][k], body[1][k]))
        for j, r in zip(joints, rotations):
            out.append(_transform(at, j.parent, j.child, j.xyz, r[k]))
        yield t_ns, {"transforms": out}


def _transform(stamp, parent, child, xyz, quaternion):
    return {
        "timestamp": stamp,
        "parent_frame_id": parent,
        "child_frame_id": child,
        "translation": _vec(xyz),
        "rotation": _vec(quaternion, "xyzw"),
    }


def _entity(id_, frame, **primitives):
    zero = {"sec": 0, "nsec": 0}
    return {
        "timestamp": zero,
        "frame_id": frame,
        "id": id_,
        "lifetime": zero,
        "frame_locked": frame != WORLD,
        "metadata": [],
        **primitives,
    }


def _ground(t: Terrain):
    (x0, x1), (y0, y1) = t.x_range, t.y_range
    floor = {
        "pose": _pose(((x0 + x1) / 2, (y0 + y1) / 2, -0.005)),
        "size": _vec((x1 - x0, y1 - y0, 0.01)),
        "color": GROUND,
    }
    ground = {"cubes": [floor]}
    if t.kind == "rough":
        ground["cubes"] += [
            {"pose": _pose((x, y, h / 2)), "size": _vec((t.cell, t.cell, h)), "color": RAISED}
            for x, y, h in t.cells()
        ]
    elif t.meshed:
        vertices, triangles = t.mesh()
        ground["triangles"] = [
            {
                "pose": _pose(),
                "points": [_vec(p) for p in vertices],
                "indices": triangles.ravel().tolist(),
                "color": RAISED,
            }
        ]
    if t.wall_y is not None:
        (thick, high) = WALL
        ground["cubes"].append(
            {
                "pose": _pose(((x0 + x1) / 2, t.wall_y, high / 2)),
                "size": _vec((x1 - x0, thick, high)),
                "color": OBSTACLE,
            }
        )
    return ground


def _obstacles(t: Terrain):
    cubes, cylinders = [], []
    for o in t.obstacle_list():
        pose = _pose((o.x, o.y, o.h / 2), _yaw(o.yaw))
        if o.kind == "box":
            cubes.append({"pose": pose, "size": _vec((o.sx, o.sy, o.h)), "color": OBSTACLE})
        else:
            size = _vec((2 * o.sx, 2 * o.sx, o.h))
            cylinders.append(
                {"pose": pose, "size": size, "bottom_scale": 1, "top_scale": 1, "color": OBSTACLE}
            )
    return {"cubes": cubes, "cylinders": cylinders}


def _robot(par: Params):
    """One entity per link, fixed to its frame: the URDF's shapes."""
    out = []
    for link, (kind, size, xyz, rpy) in urdf.shapes(par).items():
        pose = _pose(xyz, urdf.quaternions(urdf.rotation_rpy(rpy)))
        if kind == "box":
            shape = {"cubes": [{"pose": pose, "size": _vec(size), "color": ROBOT}]}
        elif kind == "cylinder":
            r, length = size
            c = {"pose": pose, "size": _vec((2 * r, 2 * r, length)), "color": ROBOT}
            shape = {"cylinders": [{**c, "bottom_scale": 1, "top_scale": 1}]}
        else:
            d = 2 * size[0]
            shape = {"spheres": [{"pose": pose, "size": _vec((d, d, d)), "color": ROBOT}]}
        out.append(_entity(f"robot/{link}", link, **shape))
    return out


def scene(par: Params, terrain: Terrain, route=None) -> dict:
    """foxglove.SceneUpdate of the ground, the obstacles, the route (from the start at
    the origin) and the robot's shapes."""
    entities = [_entity("ground", WORLD, **_ground(terrain))]
    if terrain.obstacle_list():
        entities.append(_entity("obstacles", WORLD, **_obstacles(terrain)))
    if route:
        points = [_vec((0.0, 0.0, 0.01))] + [_vec((x, y, 0.01)) for x, y in route]
        line = {"pose": _pose(), "type": 0, "thickness": 0.01, "scale_invariant": False}
        entities.append(_entity("route", WORLD, lines=[{**line, "points": points, "color": ROUTE}]))
    entities += _robot(par)
    return {"deletions": [], "entities": entities}


def pose_estimates(log: dict):
    """(t in ns, foxglove.PoseInFrame) per step: the controller's own pose estimate,
    in the world frame (the start at the origin facing +y; its yaw counts from there)."""
    times = nanoseconds(log["t"])
    for t_ns, (x, y, yaw) in zip(times, np.asarray(log["pose"], float).tolist()):
        yield (
            t_ns,
            {"timestamp": stamp(t_ns), "frame_id": WORLD, "pose": _pose((x, y, 0.0), _yaw(yaw))},
        )
