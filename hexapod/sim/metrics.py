"""Walk metrics from a run log (hexapod.loop): distance, speed, straightness, body
height and attitude, gait measured from the foot forces, slip, falls.

Body height three ways (docs/simulation.md): over the ground under the body centre
(`height_*`: on rough ground mostly the terrain's own spread), world z with its linear
trend removed (`z_detrended_sd_m`: the body's own motion and the ground it covers), and
over the mean ground under the six feet (`height_footprint_*`); that ground's own
detrended sd (`ground_detrended_sd_m`) says how much of the world z is the terrain."""

import math

import numpy as np

from ..gaits import gait_period
from ..params import (
    FLAG_AVOID,
    FLAG_CMD_SATURATED,
    FLAG_STALL,
    NAV_ARRIVED,
    NAV_GAVE_UP,
    TERRAIN_NAMES,
)
from ..power import SAT, SITTING, WARNING
from .regions import SENSED
from .stability import energy_metrics, stability_metrics


def measured_stance(log, params):
    """Stance as the foot sensors see it: force above F_L times the static leg load."""
    return log["forces"] > params.f_low * params.leg_load


def body_velocity(body, yaw, dt):
    """Per-step body-frame velocity (vx right, vy forward, m/s) and yaw rate (rad/s):
    each step's world displacement turned by -yaw; one row fewer than body."""
    yaw = np.unwrap(yaw)
    step = np.diff(body[:, :2], axis=0)
    # math's, not numpy's SIMD sin and cos: the same bits on every CPU (sim/robot.py)
    c = np.array([math.cos(v) for v in yaw[:-1]])
    s = np.array([math.sin(v) for v in yaw[:-1]])
    return (
        np.stack(
            [c * step[:, 0] + s * step[:, 1], -s * step[:, 0] + c * step[:, 1], np.diff(yaw)],
            axis=1,
        )
        / dt
    )


# ODE's contact solver blowing up, not a walk: in 53 walks without one no foot force
# exceeded 50 N (12 static leg loads) and no foot moved faster than 2.1 m/s; blow-ups
# read 1,517 and 16,000 N and moved feet 1 m in a step (docs/simulation.md)
BLOWUP_LOADS = 50.0  # foot force, in static leg loads
BLOWUP_FOOT_SPEED = 10.0  # m/s


def true_path(log):
    """The body centre's path from the start (x, y per step, m) and its length, m."""
    body = log["body"][:, :2] - log["body"][0, :2]
    return body, float(np.sum(np.linalg.norm(np.diff(body, axis=0), axis=1)))


def pose_metrics(log):
    """The pose estimate against the simulation's truth over the whole walk (the estimate
    starts at the origin facing +y, where the robot stands): the end's position error per
    metre walked, that error, and the end's heading error."""
    (body, walked), est = true_path(log), log["pose"]
    err = math.hypot(*(est[-1, :2] - body[-1]))
    yaw_err = (est[-1, 2] - log["rpy"][-1, 2] + math.pi) % (2 * math.pi) - math.pi
    return {
        "pose_error_m_per_m": err / walked if walked > 0 else 0.0,
        "pose_error_end_m": err,
        "pose_yaw_error_deg": math.degrees(yaw_err),
    }


def stride_parts(log):
    """A walk's pose estimate split by body axis: the running sums (world frame, per step)
    of each step's body-x and body-y motion, turned into the world by the heading it was
    estimated at (as the core does), and the true path from the start (a row more)."""
    body, _ = true_path(log)
    pose = log["pose"]
    bx, by, _ = body_velocity(pose, pose[:, 2], 1.0).T  # each step in its body frame
    c, s = np.cos(pose[:-1, 2]), np.sin(pose[:-1, 2])
    part_x = np.cumsum(np.stack([c * bx, s * bx], axis=1), axis=0)
    part_y = np.cumsum(np.stack([-s * by, c * by], axis=1), axis=0)
    return part_x, part_y, body


def stride_fit(logs, stride=(1.0, 1.0), every=100):
    """The odometry's calibration (Params.pose_stride_x, _y) that fits walks' pose
    estimates, made with `stride`, best to the truth: the least-squares scales of their
    stride_parts, every `every` steps, against the true path."""
    rows, truth = [], []
    for log in logs:
        part_x, part_y, body = stride_parts(log)
        k = np.arange(every - 1, len(part_x), every)
        rows.append(np.stack([part_x[k], part_y[k]], axis=2).reshape(-1, 2))
        truth.append(body[k + 1].reshape(-1))
    scale = np.linalg.lstsq(np.concatenate(rows), np.concatenate(truth), rcond=None)[0]
    return float(scale[0] * stride[0]), float(scale[1] * stride[1])


ROUTE_TOLERANCE = 0.15  # m: a waypoint reached, by the truth (docs/spec.md section 14)


def route_metrics(log, route):
    """A route walked, by the simulation's truth: the waypoints reached in order (the
    body centre within ROUTE_TOLERANCE of each, after the one before: the judge's
    tolerance, whatever Params.nav_arrive the navigator aims for), whether all were, when the
    navigator said it had arrived, the true path's length over the planned one (from the
    start through the waypoints), the end's distance from the last waypoint, and the
    navigator's stalls and whether it gave up."""
    body, walked = true_path(log)
    reached = 0
    for k in range(len(body)):
        if reached < len(route) and np.hypot(*(body[k] - route[reached])) <= ROUTE_TOLERANCE:
            reached += 1
    planned = np.vstack([[0.0, 0.0], route])
    plan_len = float(np.sum(np.linalg.norm(np.diff(planned, axis=0), axis=1)))
    arrived = np.flatnonzero(log["nav_state"] == NAV_ARRIVED)
    return {
        "waypoints_reached": reached,
        "route_reached": reached == len(route),
        "route_time_s": float(log["t"][arrived[0]]) if len(arrived) else None,
        "path_length_ratio": walked / plan_len if plan_len > 0 else None,
        "route_end_error_m": float(np.hypot(*(body[-1] - route[-1]))),
        "stall_events": int(np.count_nonzero(log["flags"] & FLAG_STALL)),
        "gave_up": bool((log["nav_state"] == NAV_GAVE_UP).any()),
    }


def walk_metrics(log, params, terrain, start, gait_period=None, route=None):
    """Metrics over one window, steps start..end (all of them: distances, speeds, rms
    values; `window_s` gives its times, `seconds` its length); gait_period (steps) samples
    the path once per cycle for straightness."""
    dt = params.dt
    body = log["body"][start:]
    rpy = log["rpy"][start:]
    n = len(body)
    if n < 2:
        raise ValueError("walk too short for metrics (need at least 2 steps after settling)")
    T = (n - 1) * dt
    d = body[-1, :2] - body[0, :2]
    every = max(1, gait_period or 1)
    samples = body[::every, :2]
    if len(samples) < 2 or not np.array_equal(samples[-1], body[-1, :2]):
        samples = np.vstack([samples, body[-1, :2]])
    path = float(np.sum(np.linalg.norm(np.diff(samples, axis=0), axis=1)))
    ground = terrain.heights(body[:, 0], body[:, 1])
    height = body[:, 2] - ground
    steps = np.arange(n)

    def detrended(a):  # a with its linear trend over the window removed
        return a - np.polyval(np.polyfit(steps, a, 1), steps)

    stance_f = measured_stance(log, params)[start:]
    swing_c = log["swing"][start:].astype(bool)
    feet = log["feet"][start:]
    under_feet = terrain.heights(feet[..., 0], feet[..., 1]).mean(axis=1)
    over_footprint = body[:, 2] - under_feet
    foot_v = np.linalg.norm(np.diff(feet[:, :, :2], axis=0), axis=2) / dt
    st = stance_f[1:] & stance_f[:-1]
    tilt = np.abs(rpy[:, :2]).max(axis=1)
    low = height < params.body_height / 2 + 0.005
    if "power_state" in log:  # a body the power guard sat down rests low: not a fall
        low &= log["power_state"][start:] < SITTING
    fallen = low | (tilt > math.radians(45))
    blowup = log["forces"][start:].max(axis=1) > BLOWUP_LOADS * params.leg_load
    blowup[1:] |= (np.linalg.norm(np.diff(feet, axis=0), axis=2) / dt).max(
        axis=1
    ) > BLOWUP_FOOT_SPEED
    yaw = np.unwrap(rpy[:, 2])

    def rms(a):
        return float(np.sqrt(np.mean((a - a.mean()) ** 2)))

    v_body = body_velocity(body, rpy[:, 2], dt)[:, :2].mean(axis=0)
    command = log["command"][start:].mean(axis=0) if "command" in log else np.full(3, np.nan)

    t = log["t"]
    walked = route_metrics(log, np.asarray(route)) if route else {}
    # outdoors, the segment under the body at each step (the course's and sensing's)
    segments = (
        [terrain.segment_at(x, y) for x, y in log["body"][:, :2]] if terrain.regions() else []
    )
    return {
        "window_s": [float(t[start]), float(t[-1])],
        "window_length_s": T,
        "forward_distance_m": float(d[1]),
        "speed_m_s": float(d[1] / T),
        "lateral_deviation_m": float(body[-1, 0] - body[0, 0]),
        "lateral_max_m": float(np.abs(body[:, 0] - body[0, 0]).max()),
        "heading_drift_deg": math.degrees(yaw[-1] - yaw[0]),
        "velocity_body_m_s": [float(v) for v in v_body],
        "body_yaw_rate_deg_s": math.degrees(yaw[-1] - yaw[0]) / T,
        "command_body_m_s": [float(v) for v in command[:2]],
        "command_yaw_rate_deg_s": math.degrees(float(command[2])),
        "command_saturated": (
            float(np.mean(log["flags"][start:] & FLAG_CMD_SATURATED > 0)) if "flags" in log else 0.0
        ),
        "straightness": float(np.linalg.norm(d) / path) if path > 0 else 1.0,
        "lateral_sway_rms_m": rms(detrended(body[:, 0])),
        "height_mean_m": float(height.mean()),
        "height_sd_m": float(height.std()),
        "z_detrended_sd_m": float(detrended(body[:, 2]).std()),
        "height_footprint_mean_m": float(over_footprint.mean()),
        "height_footprint_sd_m": float(over_footprint.std()),
        "ground_detrended_sd_m": float(detrended(under_feet).std()),
        "roll_rms_deg": math.degrees(rms(rpy[:, 0])),
        "pitch_rms_deg": math.degrees(rms(rpy[:, 1])),
        "yaw_rms_deg": math.degrees(rms(yaw)),
        "duty_factor": [float(v) for v in stance_f.mean(axis=0)],
        "gait_agreement": float(np.mean(stance_f == ~swing_c)),
        "gait_agreement_per_leg": [float(v) for v in np.mean(stance_f == ~swing_c, axis=0)],
        "stance_slip_mm_s": float(foot_v[st].mean() * 1000) if st.any() else 0.0,
        "fell": bool(fallen.any()),
        "fall_time_s": float(t[start + np.flatnonzero(fallen)[0]]) if fallen.any() else None,
        "solver_blowup_s": (float(t[start + np.flatnonzero(blowup)[0]]) if blowup.any() else None),
        **(pose_metrics(log) if params.pose and "pose" in log else {}),
        **walked,
        **(sensing_metrics(log, segments, params) if "terrain" in log and segments else {}),
        **(
            course_metrics(walked, log, segments, params, start, bool(fallen.any()))
            if route and terrain.kind == "course"
            else {}
        ),
        **(obstacle_metrics(log) if "collision" in log else {}),
        **(battery_metrics(log) if "battery" in log else {}),
        **(energy_metrics(log, params, start, path) if "work_j" in log else {}),
        # outdoors, where slopes are: NaN-free skeletons only (a real robot logs none)
        **(
            stability_metrics(log, params, terrain, start)
            if terrain.regions() and np.isfinite(log["skeleton"]).all()
            else {}
        ),
        **(guard_metrics(log) if "power_state" in log else {}),
        **(
            {"servo_resets_detected": int(np.count_nonzero(log["servo_restored"]))}
            if "servo_restored" in log
            else {}
        ),
        **(
            {"servos_lost": int(np.count_nonzero(log["servo_lost"]))} if "servo_lost" in log else {}
        ),
    }


def course_metrics(route, log, segments, params, start, fell):
    """The outdoor course's (docs/spec.md section 15), from its route_metrics `route` and
    the segment under the body at each step (Terrain.segment_at):
    course_completed (every waypoint reached, no fall), course_time_s (when the
    navigator arrived, if completed), and segment_time_s, the time the body centre spent
    over each of its segments until then."""
    done = bool(route["route_reached"]) and not fell
    arrived = np.flatnonzero(log["nav_state"] == NAV_ARRIVED)
    seconds: dict = {}
    for name in segments[start : arrived[0] if len(arrived) else None]:  # then it stands
        if name is not None:
            seconds[name] = seconds.get(name, 0.0) + params.dt
    return {
        "course_completed": done,
        "course_time_s": route["route_time_s"] if done else None,
        "segment_time_s": seconds,
    }


def sensing_metrics(log, segments, params):
    """The auto gait's, against the segment under the body at each step (`segments`,
    Terrain.segment_at; docs/spec.md section 15):
    `classification_accuracy` over its classified cycles, their `confusion` (segment ->
    sensed -> cycles), and `switch_latency_cycles`, the median over the body's entries
    onto ground of another class (where the gait should change) of the gait cycles until
    the period is that ground's, 0 where it already was (`switches_missed`: entries it
    never switched for)."""
    feat, period, sensed = log["terrain_features"], log["period"], log["terrain"]
    ends = np.flatnonzero(np.any(np.diff(feat, axis=0) != 0, axis=1)) + 1
    confusion: dict = {}
    right = 0
    for k in ends:
        seg = segments[k]
        if seg is None:
            continue
        name = TERRAIN_NAMES[sensed[k]]
        row = confusion.setdefault(seg, {})
        row[name] = row.get(name, 0) + 1
        right += SENSED[seg] == name
    n = sum(sum(row.values()) for row in confusion.values())
    gait = {
        "firm": params.gait_firm,
        "gravel": params.gait_gravel,
        "grass": params.gait_grass,
        "slope": params.gait_slope,
    }
    # the period each step's ground asks for (0 off the segments)
    want = [gait.get(SENSED.get(seg or "", ""), 0) for seg in segments]
    latencies, missed = [], 0
    for i in range(1, len(want)):
        if not want[i] or want[i] == want[i - 1]:
            continue
        j = i  # an entry made in the ground's gait already (switched early) counts 0
        while j < len(want) and want[j] == want[i] and period[j] != want[i]:
            j += 1
        if j < len(want) and want[j] == want[i]:
            latencies.append((j - i) / gait_period(int(period[i])))
        else:
            missed += 1
    return {
        "classification_accuracy": right / n if n else None,
        "confusion": confusion,
        "switch_latency_cycles": float(np.median(latencies)) if latencies else None,
        "switches_missed": missed,
    }


def guard_metrics(log):
    """The power guard's: how often the warning level was reached, whether (and when)
    the sit-down began and ended seated."""
    state = log["power_state"]
    t = log["t"]
    began = np.flatnonzero(state >= SITTING)
    return {
        "power_warnings": int(
            np.count_nonzero((state[1:] >= WARNING) & (state[:-1] < WARNING))
            + (state[0] >= WARNING)
        ),
        "sat_down": bool((state == SAT).any()),
        "sit_down_s": float(t[began[0]]) if began.size else None,
    }


def battery_metrics(log):
    """Over the whole walk: the pack's lowest terminal voltage and its largest current,
    the state of charge at the end, the charge drawn, and the servos' brownouts (each
    reset of a servo's controller counts once)."""
    v, a, soc, _ = log["battery"].T
    dt = float(log["t"][1] - log["t"][0]) if len(v) > 1 else 0.0
    return {
        "battery_min_v": float(v.min()),
        "battery_max_a": float(a.max()),
        "battery_mean_a": float(a.mean()),
        "battery_end_soc": float(soc[-1]),
        "battery_used_mah": float(a.sum() * dt / 3.6),
        "servo_resets": int(np.count_nonzero(log["servo_reset"])),
    }


def obstacle_metrics(log):
    """Over the whole walk: collisions (a link or the body touching an obstacle; each
    contact that begins counts once), the time in contact, and the time avoiding."""
    c = log["collision"].astype(bool)
    dt = float(log["t"][1] - log["t"][0]) if len(c) > 1 else 0.0
    return {
        "collisions": int(np.count_nonzero(c[1:] & ~c[:-1]) + c[:1].sum()),
        "collision_s": float(c.sum() * dt),
        "avoiding_s": float(np.count_nonzero(log["flags"] & FLAG_AVOID) * dt),
    }
