"""Walk metrics on synthetic logs whose answers are known by construction."""

import math

import numpy as np
import pytest

from hexapod import Params
from hexapod.sim import Terrain
from hexapod.sim.metrics import measured_stance, walk_metrics

P = Params()


def synthetic(n=501, vy=0.1, vx=0.0, z=0.1, yaw_rate=0.0, roll=None, dt=P.dt):
    """A body moving at (vx, vy) m/s at height z, yawing at yaw_rate rad/s; tripod-like
    foot forces agreeing with the controller's swing flags; feet fixed in stance."""
    t = np.arange(n) * dt
    log = {
        "t": t,
        "body": np.stack([vx * t, vy * t, np.full(n, z)], axis=1),
        "rpy": np.zeros((n, 3)),
        "swing": np.zeros((n, 6), np.int8),
        "forces": np.full((n, 6), P.leg_load),
        "feet": np.zeros((n, 6, 3)),
    }
    log["rpy"][:, 2] = yaw_rate * t
    if roll is not None:
        log["rpy"][:, 0] = roll
    swing = (np.arange(n)[:, None] // 9 + np.array([0, 1, 0, 1, 0, 1])) % 2 == 1
    log["swing"][:] = swing
    log["forces"][swing] = 0.0
    return log


def test_a_straight_walk_in_numbers():
    log = synthetic()
    m = walk_metrics(log, P, Terrain(), start=100, gait_period=36)
    assert m["window_s"] == [pytest.approx(2.0), pytest.approx(10.0)]
    assert m["window_length_s"] == pytest.approx(8.0)
    assert m["forward_distance_m"] == pytest.approx(0.8)  # over the window, not from 0
    assert m["speed_m_s"] == pytest.approx(0.1)
    assert m["straightness"] == pytest.approx(1.0)
    assert m["lateral_deviation_m"] == 0.0 and m["heading_drift_deg"] == 0.0
    assert m["height_mean_m"] == pytest.approx(0.1) and m["height_sd_m"] < 1e-12
    assert m["gait_agreement"] == 1.0 and m["duty_factor"] == pytest.approx([0.5] * 6, abs=0.02)
    assert m["stance_slip_mm_s"] == 0.0 and not m["fell"] and m["fall_time_s"] is None


def test_body_frame_velocity_on_an_arc():
    """A body sidestepping left and walking forward while it turns: world path an arc,
    velocity in the body frame constant; the command's mean and saturation beside it."""
    n, w, vb = 501, math.radians(25.0), np.array([-0.03, 0.06])
    log = synthetic(n=n)
    yaw = w * log["t"]
    world_v = np.stack(
        [np.cos(yaw) * vb[0] - np.sin(yaw) * vb[1], np.sin(yaw) * vb[0] + np.cos(yaw) * vb[1]],
        axis=1,
    )
    log["body"][1:, :2] = np.cumsum(world_v[:-1] * P.dt, axis=0)  # v at the step's start
    log["body"][0, :2] = 0.0
    log["rpy"][:, 2] = np.angle(np.exp(1j * yaw))  # wrapped, as an IMU reads it
    log["command"] = np.tile([-0.03, 0.06, w], (n, 1))
    log["command"][:250] = 0.0
    log["flags"] = np.zeros(n, np.uint8)
    log["flags"][400:] = 8 | 1  # saturated (and clamped IK)
    m = walk_metrics(log, P, Terrain(), start=100)
    assert m["velocity_body_m_s"] == pytest.approx(vb, abs=1e-12)
    assert m["body_yaw_rate_deg_s"] == pytest.approx(25.0)  # past 180 deg: unwrapped
    assert m["command_body_m_s"] == pytest.approx(vb * 251 / 401)
    assert m["command_yaw_rate_deg_s"] == pytest.approx(25.0 * 251 / 401)
    assert m["command_saturated"] == pytest.approx(101 / 401)


def test_the_window_starts_where_asked():
    """Moving the window by one step moves every window figure by exactly that step."""
    log = synthetic(vy=0.05)
    a = walk_metrics(log, P, Terrain(), start=100)
    b = walk_metrics(log, P, Terrain(), start=101)
    assert b["window_s"][0] - a["window_s"][0] == pytest.approx(P.dt)
    assert a["forward_distance_m"] - b["forward_distance_m"] == pytest.approx(0.05 * P.dt)


def test_sideways_drift_turning_and_sway():
    log = synthetic(vy=0.1, vx=0.02, yaw_rate=math.radians(2.0))
    log["body"][:, 0] += 0.003 * np.sin(np.arange(501) * 2 * np.pi / 36)
    m = walk_metrics(log, P, Terrain(), start=0, gait_period=36)
    assert m["lateral_deviation_m"] == pytest.approx(0.2, abs=0.004)
    assert m["heading_drift_deg"] == pytest.approx(20.0)
    assert m["straightness"] == pytest.approx(1.0, abs=1e-3)  # straight, just not ahead
    assert m["lateral_sway_rms_m"] == pytest.approx(0.003 / math.sqrt(2), rel=0.05)


def test_roll_sign_and_rms():
    log = synthetic(roll=np.where(np.arange(501) % 2, 0.02, -0.02))
    m = walk_metrics(log, P, Terrain(), start=0)
    assert m["roll_rms_deg"] == pytest.approx(math.degrees(0.02), rel=1e-3)
    assert m["pitch_rms_deg"] == 0.0


def test_falls_slip_and_gait_disagreement():
    log = synthetic()
    log["body"][300:, 2] = 0.02  # body on the ground from t = 6 s
    log["feet"][:, 0, 1] = np.arange(501) * 0.001  # RF slides 5 cm/s all along
    log["forces"][:, 5] = P.leg_load  # LH never leaves the ground: half its steps wrong
    m = walk_metrics(log, P, Terrain(), start=100)
    assert m["fell"] and m["fall_time_s"] == pytest.approx(6.0)
    assert m["solver_blowup_s"] is None
    assert m["gait_agreement_per_leg"][5] == pytest.approx(0.5, abs=0.02)
    assert m["gait_agreement_per_leg"][:5] == [1.0] * 5
    assert m["stance_slip_mm_s"] > 0


def test_height_is_over_the_ground_under_the_body():
    t = Terrain("rough", 1)
    log = synthetic()
    ground = np.array([t.height(x, y) for x, y in log["body"][:, :2]])
    log["body"][:, 2] = 0.1 + ground
    m = walk_metrics(log, P, t, start=0)
    assert m["height_mean_m"] == pytest.approx(0.1) and m["height_sd_m"] < 1e-12


def test_three_body_heights():
    """A body bobbing 2 mm (sd) on a rising ramp of ground, over a smooth terrain: the
    detrended world z sees only the bob, the footprint height is over the feet's ground."""
    t = Terrain("smooth", 4)
    n = 501
    log = synthetic(n=n)
    bob = 0.002 * math.sqrt(2) * np.sin(np.arange(n) * 2 * np.pi / 50)
    log["body"][:, 2] = 0.1 + 0.01 * log["t"] + bob
    log["feet"][..., 0] = log["body"][:, None, 0] + np.array([0.2, 0.2, 0.2, -0.2, -0.2, -0.2])
    log["feet"][..., 1] = log["body"][:, None, 1] + np.array([0.15, 0, -0.15] * 2)
    under = t.heights(log["feet"][..., 0], log["feet"][..., 1]).mean(axis=1)
    m = walk_metrics(log, P, t, start=0)
    assert m["z_detrended_sd_m"] == pytest.approx(0.002, rel=0.01)
    assert m["height_footprint_mean_m"] == pytest.approx(np.mean(log["body"][:, 2] - under))
    assert m["height_footprint_sd_m"] == pytest.approx(np.std(log["body"][:, 2] - under))
    assert under.std() > 0.002  # the feet cross the terrain's heights
    k = np.arange(n)
    assert m["ground_detrended_sd_m"] == pytest.approx(
        np.std(under - np.polyval(np.polyfit(k, under, 1), k))
    )


def test_a_solver_blowup_is_told_from_a_fall():
    """A foot force of 60 leg loads, or a foot that jumps 0.3 m in a step: ODE's contact
    solver, flagged with its time; 40 loads and 5 m/s are still walking."""
    log = synthetic()
    log["forces"][200, 2] = 40 * P.leg_load
    log["feet"][250:, 1, 2] = 0.1  # 5 m/s for one step
    assert walk_metrics(log, P, Terrain(), start=100)["solver_blowup_s"] is None
    log["forces"][300, 2] = 60 * P.leg_load
    assert walk_metrics(log, P, Terrain(), start=100)["solver_blowup_s"] == pytest.approx(6.0)
    log["forces"][300, 2] = P.leg_load
    log["feet"][280:, 4, 0] = 0.3
    assert walk_metrics(log, P, Terrain(), start=100)["solver_blowup_s"] == pytest.approx(5.6)


def test_stance_threshold_is_strict():
    log = {
        "forces": np.array(
            [[P.f_low * P.leg_load, np.nextafter(P.f_low * P.leg_load, 1e9), 0, 1, 1, 1]]
        )
    }
    assert measured_stance(log, P)[0, :2].tolist() == [False, True]


def test_too_short_a_window_is_an_error():
    with pytest.raises(ValueError, match="too short"):
        walk_metrics(synthetic(n=10), P, Terrain(), start=9)
