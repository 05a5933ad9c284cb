"""The ODE simulation: standing, determinism, gaits measured from the foot sensors,
walking, bad input. Needs Debian's libode8 (installed by make setup / .ci/run)."""

import hashlib
import math
import subprocess
import sys

import numpy as np
import pytest

from hexapod import Params
from hexapod.sim import OdeError, SimConfig, SimRobot, Terrain, call_isolated, world
from hexapod.sim.terrain import Obstacle
from hexapod.walks import Walk, run_walk, settled_controller

P = Params()


def test_standing_weight_and_height():
    with SimRobot(P) as robot:
        for _ in range(100):
            robot.advance()
        forces = robot.foot_forces()
        z = robot.body_position()[2]
    weight = P.total_mass * P.gravity
    assert abs(forces.sum() - weight) <= 0.05 * weight
    assert np.all(forces > 0)
    predicted = -P.neutral_z + 0.01  # kinematics of the neutral posture + foot radius
    assert abs(z - predicted) <= 0.005


def log_digest(log):
    h = hashlib.sha256()
    for k in sorted(log):
        h.update(k.encode())
        h.update(np.ascontiguousarray(log[k]).tobytes())
    return h.hexdigest()


def short_walk():
    return Walk(period=5, seconds=2.0, terrain=Terrain("rough", seed=3))


def test_deterministic_in_process_and_across_processes():
    a = log_digest(run_walk(short_walk())[0])
    b = log_digest(run_walk(short_walk())[0])
    code = (
        "from tests.test_sim import short_walk, log_digest; "
        "from hexapod.walks import run_walk; print(log_digest(run_walk(short_walk())[0]))"
    )
    c = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert a == b == c.stdout.strip()


GAIT_WALKS = {}


def walk_of(p):
    if p not in GAIT_WALKS:
        GAIT_WALKS[p] = run_walk(Walk(period=p, seconds=8.0))
    return GAIT_WALKS[p]


@pytest.mark.parametrize("p", [4, 5, 6, 8, 9])
def test_gait_from_foot_forces_matches_controller(p):
    _, m = walk_of(p)
    assert m["gait_agreement"] >= 0.90, m["gait_agreement_per_leg"]


def test_every_gait_walks_forward_slower_as_p_rises():
    speeds = []
    for p in (4, 5, 6, 8, 9):
        _, m = walk_of(p)
        assert not m["fell"] and m["forward_distance_m"] > 0.1 and m["straightness"] > 0.98
        speeds.append(m["speed_m_s"])
    assert all(a > b for a, b in zip(speeds, speeds[1:])), speeds
    _, m1 = run_walk(Walk(period=1, seconds=3.0))
    assert abs(m1["forward_distance_m"]) < 0.002 and not m1["fell"]


def test_rough_terrain_is_seeded():
    a, b, c = Terrain("rough", 1).cells(), Terrain("rough", 1).cells(), Terrain("rough", 2).cells()
    assert np.array_equal(a, b) and not np.array_equal(a, c)
    assert a[:, 2].max() <= 0.035 and a[:, 2].min() > 0
    assert np.all(np.hypot(a[:, 0], a[:, 1]) >= Terrain().start_patch)  # flat start patch


def test_a_terrain_without_a_flat_start_is_walked_from_above_it():
    """start_patch 0: blocks under the feet at the start. The robot is built above the
    highest (nothing inside a block), drops onto them during the hand-over and walks."""
    t = Terrain("rough", 2, start_patch=0.0)
    with SimRobot(P, t) as robot:
        z0 = robot.body_position()[2]
        feet = robot.foot_positions()
    top = t.heights(feet[:, 0], feet[:, 1]).max()
    assert top > 0.02 and z0 >= -P.neutral_z + 0.01 + top - 1e-9
    for kind in ("flat", "rough", "smooth"):  # the default patch: built where it always was
        for seed in range(1, 6):
            with SimRobot(P, Terrain(kind, seed)) as robot:
                assert robot.body_position()[2] == -P.neutral_z + 0.01
    log, m = run_walk(Walk(period=5, seconds=4.0, terrain=t))
    assert not m["fell"] and m["forward_distance_m"] > 0.1
    feet = log["feet"][-1]
    assert (feet[:, 2] > t.heights(feet[:, 0], feet[:, 1]) - 0.005).all()  # on, not in, the blocks


@pytest.mark.parametrize("bad", [math.nan, math.inf, 3.0])
def test_bad_joint_targets_never_reach_ode(bad):
    with SimRobot(P) as robot:
        q = robot.offset.copy()
        q[4] = bad
        with pytest.raises(ValueError, match="joint target 4"):
            robot.write_targets(q)
        with pytest.raises(ValueError):
            robot.write_targets(q[:5])
        robot.advance()  # the previous targets stay in force
        assert np.isfinite(robot.body_position()).all()


def test_nan_state_stops_with_an_error():
    """A state gone NaN (as after a numerical blow-up) stops the run, never logged."""
    with SimRobot(P) as robot:
        robot.advance()
        robot.L.dBodySetLinearVel(robot.model.halves[0], math.nan, 0.0, 0.0)
        with pytest.raises(OdeError, match="diverged"):
            robot.advance()


def test_invalid_model_refused_before_ode():
    with pytest.raises(ValueError, match="coxa_mass"):
        SimRobot(Params(coxa_mass=0.0))
    with pytest.raises(ValueError):
        SimRobot(P, config=SimConfig(physics_dt=0.0))


def _provoke_ode_abort():
    import ctypes

    from hexapod.sim import ode

    L = ode.lib()
    body = L.dBodyCreate(L.dWorldCreate())
    L.dBodySetMass(body, ctypes.byref(ode.Mass()))  # zero mass: ODE asserts and aborts
    return "not reached"


def test_ode_abort_does_not_take_the_caller_down():
    with pytest.raises(OdeError, match="died"):
        call_isolated(_provoke_ode_abort)
    assert call_isolated(lambda: 42) == 42
    with pytest.raises(ZeroDivisionError):
        call_isolated(lambda: 1 / 0)


def test_exception_in_collision_callback_is_reraised(monkeypatch):
    monkeypatch.setattr(world, "Contacts", None)  # the Python callback (no extension built)
    with SimRobot(P) as robot:
        robot.advance()  # feet in contact
        robot._contacts = lambda *_: 1 / 0  # the next contact fails inside ODE's callback
        with pytest.raises(ZeroDivisionError):
            robot.physics_step()


def test_ode_messages_are_formatted_once(capfd):
    """ODE's messages arrive as a format and a va_list: shown expanded, once each."""
    import ctypes
    import platform

    from hexapod.sim import ode

    L = ode.lib()
    for v in (-1.25e-9, -3e-9):
        L.dll.dMessage(4711, b"LCP internal error, s <= 0 (s=%.4e)", ctypes.c_double(v))
    err = capfd.readouterr().err
    want = "(s=-1.2500e-09)" if platform.machine() == "x86_64" else "(s=%.4e)"
    assert err == f"ODE message 4711 (shown once): LCP internal error, s <= 0 {want}\n"


@pytest.mark.parametrize("axis,index,sign", [("y", 0, 1), ("x", 1, 1), ("z", 2, 1)])
def test_imu_conventions(axis, index, sign):
    """Roll: about the forward axis (y), right side down positive; pitch: about x, nose
    up positive; yaw: about z, turning left positive (docs/spec.md section 1)."""
    from hexapod.sim.world import rpy_from_rotation

    a = 0.2
    c, s = math.cos(a), math.sin(a)
    R = {
        "y": [[c, 0, s], [0, 1, 0], [-s, 0, c]],  # x -> (c, 0, -s): right side down
        "x": [[1, 0, 0], [0, c, -s], [0, s, c]],  # y -> (0, c, s): nose up
        "z": [[c, -s, 0], [s, c, 0], [0, 0, 1]],
    }[axis]
    flat = [v for row in R for v in (*row, 0.0)]
    rpy = rpy_from_rotation(flat)
    want = np.zeros(3)
    want[index] = sign * a
    assert rpy == pytest.approx(want, abs=1e-12)


@pytest.mark.skipif(world.Contacts is None, reason="needs the built extension (make build)")
@pytest.mark.parametrize("terrain", ["rough", "gravel", "obstacles"])
def test_the_c_near_callback_makes_the_pythons_contacts_to_the_bit(terrain, monkeypatch):
    """hexapod/sim/_contacts.pyx against world.py's Python callback: 2 s on blocks, on
    gravel (a soft surface's own contact template), and among a box and a post the body
    and the legs run into: the same bodies, joint angles and foot forces every step, the
    same collisions."""
    ground = (
        Terrain(
            placed=(
                Obstacle("box", 0.0, 0.3, 0.15, 0.05, 0.08, 0.3),
                Obstacle("post", 0.2, 0.0, 0.03, 0.03, 0.3, 0.0),
            )
        )
        if terrain == "obstacles"
        else Terrain(terrain, 4)
    )

    def walk():
        robot = SimRobot(P, ground, SimConfig())
        ctl = settled_controller(P, 5)
        rows = []
        try:
            for _ in range(100):
                s = robot.read_sensors()
                robot.write_targets(ctl.step(s.forces).joints)
                robot.advance()
                rows.append((s.extra["body"].copy(), s.joints, s.forces, robot.touching))
        finally:
            robot.close()
        return rows

    in_c = walk()
    monkeypatch.setattr(world, "Contacts", None)
    in_python = walk()
    for a, b in zip(in_c, in_python):
        assert all(np.array_equal(x, y) for x, y in zip(a[:3], b[:3])) and a[3] == b[3]
    if terrain == "obstacles":
        assert any(r[3] for r in in_python)  # something was touched


def _walk_with(fail, bodies=True, monkeypatch=None):
    """30 steps on blocks; at step 20 `fail(L)` gives the next dWorldStep its stand-in.
    Returns the body's position after, and how many physics steps were redone."""
    if not bodies:
        monkeypatch.setattr(world, "Bodies", None)
    robot = SimRobot(P, Terrain("rough", 4), SimConfig())
    ctl = settled_controller(P, 5)
    step = robot.L.dWorldStep
    try:
        for k in range(30):
            s = robot.read_sensors()
            robot.write_targets(ctl.step(s.forces).joints)
            if k == 20:
                calls = []

                def stand_in(w, h):  # the first step from here is the one given up on
                    calls.append(h)
                    return fail(robot.L, step, w, h) if len(calls) == 1 else step(w, h)

                robot.L.dWorldStep = stand_in
            robot.advance()
        return robot.body_position(), robot.steps_redone
    finally:
        robot.L.dWorldStep = step
        robot.close()


def _gives_up(L, step, w, h):
    """dWorldStep as when its LCP solver stops part way: a step taken, and the message."""
    from hexapod.sim import ode

    ok = step(w, h)
    ode.lcp_errors += 1
    return ok


@pytest.mark.parametrize("bodies", [True, False], ids=["C", "Python"])
def test_a_step_odes_solver_gave_up_on_is_redone_by_quickstep(bodies, monkeypatch):
    """world.py's answer to "LCP internal error" (docs/simulation.md, "When ODE's solver
    gives up"): the bodies put back as they were before the step, which QuickStep then
    takes: the state of a walk whose step was QuickStep's from the start (to 1e-12 m: ODE
    normalises the quaternion put back), not the step given up on (0.5 mm off ten steps
    later); with the extension's Bodies and with the Python one."""
    if bodies and world.Bodies is None:
        pytest.skip("needs the built extension (make build)")
    redone_body, redone = _walk_with(_gives_up, bodies, monkeypatch)
    quick_body, none = _walk_with(lambda L, step, w, h: L.dWorldQuickStep(w, h))
    plain_body, _ = _walk_with(lambda L, step, w, h: step(w, h))
    assert (redone, none) == (1, 0)
    assert np.abs(redone_body - quick_body).max() < 1e-12
    assert np.abs(redone_body - plain_body).max() > 1e-4
