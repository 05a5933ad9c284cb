"""Firmware in the loop (docs/firmware.md): the mps2 image in QEMU walks the simulated
robot over the servo bus. The same goal stream, tick by tick, as the host controller over
the bus; as far as the direct loop on flat ground; its reactions to an overheating servo
and a silent sensor node, seen in the simulation. Needs the ARM toolchain and QEMU."""

import shutil

import numpy as np
import pytest

from hexapod import Params
from hexapod.params import FLAG_AVOID, FLAG_IMU_REJECTED
from hexapod.sim import Terrain
from hexapod.sim.terrain import Obstacle
from hexapod.walks import Walk, run_walk

pytestmark = pytest.mark.skipif(
    shutil.which("arm-none-eabi-gcc") is None or shutil.which("qemu-system-arm") is None,
    reason="needs gcc-arm-none-eabi and qemu-system-arm (.ci/run installs them)",
)


def bus_and_firmware(**walk):
    """The same walk with the host controller over the bus, then with the firmware:
    run_walk's (log, metrics) of each."""
    return [run_walk(Walk(**walk, controller=c)) for c in ("bus", "firmware")]


def test_bus_and_firmware_send_the_same_goals_tick_by_tick():
    """A 4 s tetrapod walk on rough ground: every goal of every cycle, and therefore the
    whole simulated walk, the same bits."""
    runs = bus_and_firmware(period=5, seconds=4, terrain=Terrain("rough", 3))
    (bus, mb), (fw, mf) = runs
    assert bus["goals"].shape == fw["goals"].shape == (200, 19)
    assert np.array_equal(bus["goals"], fw["goals"])
    assert np.array_equal(bus["body"], fw["body"])
    assert mb["forward_distance_m"] == mf["forward_distance_m"] > 0.1
    assert mf["firmware"][0] == "hexapod firmware: p=5"


def test_firmware_walks_as_far_as_the_host_on_flat_ground(walked):
    """The walks of tests/golden_walks.py's host-flat-p4 and firmware-flat-p4 cases."""
    host = walked(Walk(period=4, seconds=3.0))[1]
    fw = walked(Walk(period=4, seconds=3.0, controller="firmware"))[1]
    assert fw["forward_distance_m"] == pytest.approx(host["forward_distance_m"], rel=0.01)
    assert fw["bus"]["frames"] == 150 and not fw["fell"]


def test_an_overheating_servo_costs_its_leg_in_the_simulation():
    """Servo 5 (RM femur) overheats: the firmware cuts RM's three servos; in the
    simulation the whole leg is limp, the other legs walk on."""
    log, m = run_walk(Walk(period=5, seconds=4, controller="firmware", faults={"overheat": [5]}))
    assert "F leg 1 torque off" in m["firmware"]
    lag = np.degrees(np.abs(log["joints_target"] - log["joints_sim"])[100:]).mean(axis=0)
    assert min(lag[3:6]) > 10 and np.delete(lag, [3, 4, 5]).max() < 5  # 52, 20, 51 vs <= 3
    assert m["duty_factor"][1] < 0.1 and min(np.delete(m["duty_factor"], 1)) > 0.5  # RM: 0
    assert not m["fell"]


def test_a_silent_sensor_node_walks_without_feedback():
    """No reply from the node: the firmware's timeout (the FIL wire's silence token) gives
    no readings, the core flags every one, and the robot walks on."""
    log, m = run_walk(
        Walk(period=5, seconds=3, controller="firmware", faults={"node-silent": True})
    )
    assert np.isnan(log["forces"]).all() and (log["flags"] & 2).all()
    assert (log["dz"] == 0).all()  # feedback off without readings (spec section 6)
    assert m["forward_distance_m"] > 0.05 and not m["fell"]


def test_a_steered_firmware_walk_matches_the_bus():
    """One velocity command (in the firmware's mm/s and mrad/s), set before the warm-up in
    both: the same goals every tick, and the robot moves as commanded."""
    c = (0.03, 0.02, 0.2)
    (bus, _), (fw, m) = bus_and_firmware(period=5, seconds=4, command=c)
    assert np.array_equal(bus["goals"], fw["goals"])
    assert m["velocity_body_m_s"] == pytest.approx(c[:2], rel=0.2)
    assert m["body_yaw_rate_deg_s"] == pytest.approx(np.degrees(c[2]), rel=0.15)


def test_body_feedback_in_the_loop_matches_the_bus():
    """Heading hold and levelling on: the firmware reads the simulated IMU from the
    node's registers and sends the goals the host controller sends over the bus."""
    par = Params(heading_hold=True, level=True)
    runs = bus_and_firmware(period=8, seconds=3, terrain=Terrain("rough", 2), params=par)
    (bus, _), (fw, _) = runs
    assert np.array_equal(bus["goals"], fw["goals"])
    assert np.abs(fw["dz_level"]).max() > 0.05 and np.abs(fw["yaw_correction"]).max() > 0
    assert not (fw["flags"] & FLAG_IMU_REJECTED).any()  # every IMU reading taken


def test_the_inclination_posture_in_the_loop_matches_the_bus():
    """Up a 20 deg ramp with the inclination posture built in (HX_INCLINE): the firmware
    sends the goals the host controller sends over the bus."""
    runs = bus_and_firmware(
        period=4, seconds=6, terrain=Terrain("slope", 0, slope_deg=20), params=Params(incline=True)
    )
    (bus, _), (fw, _) = runs
    assert np.array_equal(bus["goals"], fw["goals"])
    assert np.degrees(fw["rpy"][-1, 1]) > 10  # on the ramp: the posture at work


def test_the_auto_gait_in_the_loop_matches_the_bus():
    """Tripod onto a 20 deg ramp with the auto gait built in (HX_AUTO_GAIT): the
    firmware senses the slope and changes to the slope's gait with the host controller
    over the bus, goal for goal."""
    runs = bus_and_firmware(
        period=4,
        seconds=9,
        terrain=Terrain("slope", 0, slope_deg=20),
        params=Params(auto_gait=True),
    )
    (bus, _), (fw, _) = runs
    assert np.array_equal(bus["goals"], fw["goals"])
    assert fw["period"][0] == 4 and fw["period"][-1] == Params().gait_slope


def test_the_firmware_walks_a_route_around_posts_as_the_host_over_the_bus():
    """A route in whole mm, the pose estimate, the navigator and avoidance built in; the
    IR distances read from the node, remembered and planned round (HX_AVOID_MEMORY,
    HX_AVOID_PLAN): the firmware sends the goals the host controller sends over the bus,
    tick by tick, while it avoids (FLAG_AVOID) and reaches the route's first waypoint."""
    posts = tuple(
        Obstacle("post", x, y, 0.03, 0.03, 0.3, 0.0) for x, y in ((0.3, 0.35), (-0.33, 0.3))
    )
    par = Params(pose=True, nav=True, avoid=True, avoid_memory=True, avoid_plan=True)
    runs = bus_and_firmware(
        period=5,
        seconds=8,
        route=((0.0, 0.35), (0.3, 0.6)),
        terrain=Terrain(placed=posts),
        params=par,
    )
    (bus, _), (fw, m) = runs
    assert np.array_equal(bus["goals"], fw["goals"])
    assert (fw["flags"] & FLAG_AVOID).any() and np.isfinite(fw["ir"]).any()
    assert m["waypoints_reached"] >= 1


def test_the_firmware_walks_round_a_map_as_the_host_over_the_bus():
    """The terrain's obstacles built in as a map (HX_MAP, whole mm): a box under the
    rays on the way, seen by no sensor; the same goals tick by tick, going round it
    (FLAG_AVOID with nothing in range)."""
    box = Obstacle("box", 0.0, 0.5, 0.16, 0.16, 0.06, 0.0)
    par = Params(pose=True, nav=True, avoid=True, avoid_memory=True, avoid_plan=True)
    runs = bus_and_firmware(
        period=5,
        seconds=6,
        route=((0.0, 1.0),),
        terrain=Terrain(placed=(box,)),
        params=par,
        known_obstacles=True,
    )
    (bus, _), (fw, _) = runs
    assert np.array_equal(bus["goals"], fw["goals"])
    assert (fw["flags"] & FLAG_AVOID).any() and "ir" not in fw  # nothing ever in range


def test_the_firmware_crabs_a_route_as_the_host_over_the_bus():
    """nav_crab and the odometry's calibration built in (HX_NAV_CRAB, HX_POSE_STRIDE as
    exact hex floats): on blocks, to a waypoint at the right and one behind it, the same
    goals tick by tick; the first reached walking sideways."""
    par = Params(pose=True, nav=True, nav_crab=True, pose_stride_x=0.95, pose_stride_y=0.93)
    runs = bus_and_firmware(
        period=5,
        seconds=10,
        route=((0.35, 0.0), (0.35, -0.2)),
        terrain=Terrain("rough", 5),
        params=par,
    )
    (bus, _), (fw, m) = runs
    assert np.array_equal(bus["goals"], fw["goals"])
    assert m["waypoints_reached"] >= 1 and abs(m["heading_drift_deg"]) < 15


def test_a_firmware_route_is_walked_in_whole_millimetres():
    w = Walk(period=5, seconds=1, route=((0.0, 0.3333), (0.1, 0.5)), controller="firmware")
    assert w.route == ((0.0, 0.333), (0.1, 0.5))
    with pytest.raises(ValueError, match="only with a route"):
        Walk(period=5, seconds=1, params=Params(pose=True), controller="firmware")
