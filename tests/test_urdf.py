"""The URDF (hexapod.sim.urdf, docs/logs.md, "The URDF"): parsed by an independent reader
(urdf_parser_py, ROS's own), its forward kinematics, computed here from the parsed
joints alone, equals the ODE model's at random joint angles."""

import math

import numpy as np
import pytest

from hexapod.params import LEGS, NJOINTS, NLEGS, Params
from hexapod.sim import ir, ode
from hexapod.sim.robot import RobotModel, leg_points
from hexapod.sim.urdf import link_frames, urdf
from hexapod.sim.world import SimRobot

urdf_parser = pytest.importorskip("urdf_parser_py.urdf", reason="urdfdom-py (the test extra)")


def rpy_matrix(r, p, y):
    def rx(a):
        return np.array([[1, 0, 0], [0, math.cos(a), -math.sin(a)], [0, math.sin(a), math.cos(a)]])

    def ry(a):
        return np.array([[math.cos(a), 0, math.sin(a)], [0, 1, 0], [-math.sin(a), 0, math.cos(a)]])

    def rz(a):
        return np.array([[math.cos(a), -math.sin(a), 0], [math.sin(a), math.cos(a), 0], [0, 0, 1]])

    return rz(y) @ ry(p) @ rx(r)


def axis_angle(axis, a):
    """Rodrigues' formula."""
    k = np.asarray(axis, float) / np.linalg.norm(axis)
    K = np.array([[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]])
    return np.eye(3) + math.sin(a) * K + (1 - math.cos(a)) * K @ K


def fk(robot, angles):
    """{link: 4x4 pose in the root link's frame} from the parsed URDF; angles: {joint
    name: rad}."""
    out = {robot.get_root(): np.eye(4)}
    pending = list(robot.joints)
    while pending:
        for j in list(pending):
            if j.parent not in out:
                continue
            T = np.eye(4)
            T[:3, :3] = rpy_matrix(*(j.origin.rpy or (0, 0, 0)))
            T[:3, 3] = j.origin.xyz
            M = np.eye(4)
            if j.type == "revolute":
                M[:3, :3] = axis_angle(j.axis, angles[j.name])
            out[j.child] = out[j.parent] @ T @ M
            pending.remove(j)
    return out


@pytest.fixture(scope="module")
def parsed():
    return urdf_parser.URDF.from_xml_string(urdf(Params()))


def random_postures(n, seed=7):
    par = Params()
    rng = np.random.default_rng(seed)
    lo = np.array([par.tc_min, par.ctr_min, par.fti_min])
    hi = np.array([par.tc_max, par.ctr_max, par.fti_max])
    return [rng.uniform(lo, hi, (NLEGS, 3)) for _ in range(n)]


def test_the_tree_has_the_19_joints_of_the_simulation_with_its_limits(parsed):
    revolute = [j for j in parsed.joints if j.type == "revolute"]
    assert len(revolute) == NJOINTS
    names = [f"{leg}_{j}" for leg in LEGS for j in ("TC", "CTr", "FTi")] + ["backbone"]
    by_name = {j.name: j for j in revolute}
    with SimRobot(Params()) as sim:
        for i, name in enumerate(names):
            assert (by_name[name].limit.lower, by_name[name].limit.upper) == (sim.lo[i], sim.hi[i])
    assert sum(link.inertial.mass for link in parsed.links if link.inertial) == pytest.approx(
        Params().total_mass, rel=1e-12
    )


@pytest.mark.parametrize("posture", range(10))
def test_forward_kinematics_equals_the_ode_model_at_random_angles(parsed, posture):
    par = Params()
    q = random_postures(10)[posture]
    L = ode.lib()
    world, space = L.dWorldCreate(), L.dSimpleSpaceCreate(None)
    try:
        origin = np.array([0.3, -0.2, 0.5])
        model = RobotModel(L, world, space, par, q, tuple(origin), par.dt)
        anchor = (ode.dReal * 4)()
        angles = {
            f"{LEGS[i]}_{j}": q[i, k]
            for i in range(NLEGS)
            for k, j in enumerate(("TC", "CTr", "FTi"))
        }
        frames = fk(parsed, {**angles, "backbone": 0.0})
        for i, leg in enumerate(model.legs):
            for hinge, link in zip(leg.hinges, ("coxa", "femur", "tibia")):
                L.dJointGetHingeAnchor(hinge, anchor)
                got = frames[f"{LEGS[i]}_{link}"][:3, 3] + origin
                assert np.abs(got - np.array(anchor[:3])).max() < 1e-9
            foot = np.array(L.dBodyGetPosition(leg.bodies[3])[:3])
            assert np.abs(frames[f"{LEGS[i]}_foot"][:3, 3] + origin - foot).max() < 1e-9
    finally:
        L.dSpaceDestroy(space)
        L.dWorldDestroy(world)


@pytest.mark.parametrize("backbone", [-0.5, -0.2, 0.3, 0.5])
def test_the_backbone_turns_the_hind_legs_about_x(parsed, backbone):
    par = Params()
    q = random_postures(1, seed=11)[0]
    angles = {
        f"{LEGS[i]}_{j}": q[i, k] for i in range(NLEGS) for k, j in enumerate(("TC", "CTr", "FTi"))
    }
    frames = fk(parsed, {**angles, "backbone": backbone})
    for i in range(NLEGS):
        foot = leg_points(par, i, q[i])[3]
        if i % 3 == 2:  # the hind legs hang from the hind half
            foot = axis_angle((1, 0, 0), backbone) @ foot
        assert np.abs(frames[f"{LEGS[i]}_foot"][:3, 3] - foot).max() < 1e-9


def test_the_sensor_frames_point_as_the_sensors_do(parsed):
    frames = fk(parsed, {j.name: 0.0 for j in parsed.joints})
    dirs = ir.directions([1, 1, 1, -1, -1, -1])
    for i, leg in enumerate(LEGS):
        assert np.abs(frames[f"{leg}_ir"][:3, 0] - dirs[i]).max() < 1e-12
        tibia = frames[f"{leg}_tibia"]
        assert np.abs(frames[f"{leg}_force"][:3, 2] - tibia[:3, 0]).max() < 1e-12


def test_the_logs_place_the_links_by_the_same_kinematics(parsed):
    """hexapod.sim.urdf.link_frames (which the MCAP log's transforms use) is the URDF's
    forward kinematics."""
    q = np.concatenate([random_postures(1, seed=3)[0].ravel(), [0.25]])
    names = [f"{leg}_{j}" for leg in LEGS for j in ("TC", "CTr", "FTi")] + ["backbone"]
    frames = fk(parsed, dict(zip(names, q)))
    for link, (p, R) in link_frames(Params(), q).items():
        assert np.abs(frames[link][:3, 3] - p).max() < 1e-12
        assert np.abs(frames[link][:3, :3] - R).max() < 1e-12


def test_the_command_writes_the_same_urdf(tmp_path, capsys):
    from hexapod.cli import main

    assert main(["urdf", "--out", str(tmp_path / "hexapod.urdf")]) == 0
    assert (tmp_path / "hexapod.urdf").read_text() == urdf()
    assert main(["urdf", "--out", str(tmp_path / "no" / "such.urdf")]) == 2
    assert "no such directory" in capsys.readouterr().err
