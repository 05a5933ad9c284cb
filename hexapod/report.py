"""The walk report: a walk's one-line name and description, and its metrics as a table,
for the CLI (`hexapod walk`, `hexapod replay`), the plots, videos and notebooks."""

import math

from .params import GAIT_NAMES, LEGS


def walk_title(period, terrain, switch_to=None, switch_at=None, command=None, course=None):
    """p, gait name(s), terrain, command: a walk's one-line name in plots and videos."""
    gait = f"p = {period} ({GAIT_NAMES.get(period, '-')})"
    if switch_to is not None:
        gait += f" -> {switch_to} ({GAIT_NAMES.get(switch_to, '-')}) at {switch_at:g} s"
    title = f"{gait}, {terrain.kind}" + (f" seed {terrain.seed}" if terrain.kind != "flat" else "")
    if command is not None:
        title += ", " + command_text(command)
    elif course is not None:
        title += f", a course of {len(course)} commands"
    return title


def command_text(c):
    """(vx, vy, yaw_rate) in m/s, m/s, rad/s as the command line writes it."""
    return f"vx {c[0]:+.3g} vy {c[1]:+.3g} m/s, yaw {math.degrees(c[2]):+.3g} deg/s"


def velocity_text(v, yaw_deg_s):
    """A body velocity (m/s, body frame) and yaw rate (deg/s) in cm/s and deg/s."""
    return f"vx {v[0] * 100:+.1f} vy {v[1] * 100:+.1f} cm/s, yaw {yaw_deg_s:+.2f} deg/s"


def metrics_table(m, commanded=True):
    """The walk's metrics as lines of a two-column table, returned as one string.
    commanded: a velocity command was set (else the velocity "in effect" is the paper's
    nominal one, stride over stance time)."""
    rows = [
        (
            "metrics over",
            f"t = {m['window_s'][0]:.2f} .. {m['window_s'][1]:.2f} s "
            "(hand-over and settling left out)",
        ),
        ("forward distance", f"{m['forward_distance_m']:.3f} m"),
        ("speed", f"{m['speed_m_s'] * 100:.1f} cm/s"),
        (
            "lateral deviation",
            f"{m['lateral_deviation_m'] * 100:+.1f} cm (max {m['lateral_max_m'] * 100:.1f} cm)",
        ),
        ("heading drift", f"{m['heading_drift_deg']:+.1f} deg"),
        (
            "body velocity",
            velocity_text(m["velocity_body_m_s"], m["body_yaw_rate_deg_s"]) + " (measured)",
        ),
        (
            "",
            velocity_text(m["command_body_m_s"], m["command_yaw_rate_deg_s"])
            + (
                " (commanded, mean)"
                if commanded
                else " (no command: the paper's stride over the stance time)"
            ),
        ),
        ("straightness", f"{m['straightness']:.4f}"),
        ("lateral sway rms", f"{m['lateral_sway_rms_m'] * 1000:.1f} mm"),
        ("body height", f"{m['height_mean_m'] * 1000:.1f} mm, sd {m['height_sd_m'] * 1000:.2f} mm"),
        (
            "roll / pitch / yaw rms",
            f"{m['roll_rms_deg']:.2f} / {m['pitch_rms_deg']:.2f} / {m['yaw_rms_deg']:.2f} deg",
        ),
        ("duty factor", " ".join(f"{leg} {d:.2f}" for leg, d in zip(LEGS, m["duty_factor"]))),
        (
            "gait agreement",
            f"{m['gait_agreement'] * 100:.1f} % of leg-steps (controller vs foot sensors)",
        ),
        ("stance slip", f"{m['stance_slip_mm_s']:.1f} mm/s"),
        ("fell", "no" if not m["fell"] else f"YES at {m['fall_time_s']:.2f} s"),
    ]
    if m.get("command_saturated"):
        rows.append(
            (
                "command saturated",
                f"in {m['command_saturated'] * 100:.1f} % of the steps: beyond the gait's "
                "reach, scaled down (docs/spec.md section 10)",
            )
        )
    if "waypoints_reached" in m:
        when = m["route_time_s"]
        rows.append(
            (
                "route",
                f"{m['waypoints_reached']} waypoints reached (truth, in order)"
                + (", all" if m["route_reached"] else ", NOT all")
                + (f"; the navigator arrived at {when:.1f} s" if when is not None else "")
                + f"; walked {m['path_length_ratio']:.2f} x the planned length, ending "
                f"{m['route_end_error_m']:.2f} m from the last waypoint; "
                f"{m['stall_events']} stalls" + (", gave up" if m["gave_up"] else ""),
            )
        )
    if "collisions" in m:
        rows.append(
            (
                "obstacles",
                f"{m['collisions']} collisions (the body or a link on an obstacle), "
                f"{m['collision_s']:.1f} s in contact; avoiding {m['avoiding_s']:.1f} s "
                "(docs/spec.md section 14)",
            )
        )
    if "battery_min_v" in m:
        rows.append(
            (
                "battery",
                f"lowest {m['battery_min_v']:.2f} V, mean {m['battery_mean_a']:.1f} A (at most "
                f"{m['battery_max_a']:.1f} A), {m['battery_used_mah']:.0f} mAh drawn, "
                f"{m['battery_end_soc'] * 100:.1f} % left; {m['servo_resets']} servo "
                "brownouts (docs/power.md)",
            )
        )
    if m.get("servo_resets_detected"):
        rows.append(
            (
                "servo restarts",
                f"{m['servo_resets_detected']} found by the master (torque off unasked), "
                "the torque switched on again (docs/power.md)",
            )
        )
    if m.get("servos_lost"):
        rows.append(
            (
                "servos lost",
                f"{m['servos_lost']} stopped answering (reset to factory ID 1? unplugged?): "
                "with the power guard the robot sits down (docs/power.md)",
            )
        )
    if "sat_down" in m:
        rows.append(
            (
                "power guard",
                f"{m['power_warnings']} warnings; "
                + (
                    f"sat down from {m['sit_down_s']:.2f} s, torque off"
                    if m["sat_down"]
                    else f"sitting down from {m['sit_down_s']:.2f} s"
                    if m["sit_down_s"] is not None
                    else "no sit-down"
                ),
            )
        )
    if "specific_resistance" in m:
        sr = m["specific_resistance"]
        rows.append(
            (
                "cost of transport",
                f"{m['energy_j']:.0f} J of positive joint work, {m['mechanical_power_w']:.2f} W;"
                + (f" specific resistance {sr:.2f}" if sr is not None else " too short a path")
                + " (mechanical: docs/spec.md section 15)",
            )
        )
    if "nesm_min_m" in m and m["nesm_min_m"] is not None:
        rows.append(
            (
                "stability (NESM)",
                f"least {m['nesm_min_m'] * 1000:.1f} mm, median "
                f"{m['nesm_median_m'] * 1000:.1f} mm; {m['nesm_unstable'] * 100:.1f} % of "
                "the steps not statically stable",
            )
        )
    if "slope_crossed" in m:
        rows.append(
            (
                "slope",
                (
                    f"up, over and down in {m['slope_time_s']:.1f} s"
                    if m["slope_crossed"]
                    else "not over it in the walk's time"
                )
                + f"; slid back at most {m['slide_back_m'] * 100:.1f} cm",
            )
        )
    if "course_completed" in m:
        segments = ", ".join(f"{k} {v:.0f} s" for k, v in m["segment_time_s"].items())
        rows.append(
            (
                "course",
                (
                    f"completed in {m['course_time_s']:.1f} s"
                    if m["course_completed"]
                    else "not completed"
                )
                + f"; time over each segment: {segments}",
            )
        )
    if m.get("classification_accuracy") is not None:
        lat = m["switch_latency_cycles"]
        rows.append(
            (
                "auto gait",
                f"{m['classification_accuracy'] * 100:.1f} % of its cycles sensed right; "
                + (
                    f"the gait switched {lat:.2f} cycles (median) after new ground"
                    if lat is not None
                    else "no switch needed"
                )
                + f", {m['switches_missed']} missed (docs/spec.md section 15)",
            )
        )
    if "pose_error_m_per_m" in m:
        rows.append(
            (
                "pose estimate",
                f"{m['pose_error_end_m']:.3f} m off at the end, {m['pose_error_m_per_m']:.3f} m "
                f"per m walked; heading {m['pose_yaw_error_deg']:+.2f} deg (docs/spec.md "
                "section 14)",
            )
        )
    if m.get("solver_steps_redone"):
        rows.append(
            (
                "ODE's solver",
                f"gave up on {m['solver_steps_redone']} physics step(s), each redone by "
                'QuickStep (docs/simulation.md, "When ODE\'s solver gives up")',
            )
        )
    if m.get("solver_blowup_s") is not None:
        rows.append(
            (
                "ODE blow-up",
                f"at {m['solver_blowup_s']:.2f} s: a foot force or speed "
                "no walk makes; what follows is not the robot's",
            )
        )
    if "bus" in m:
        b = m["bus"]
        master = (
            f"; master: {b['master_retries']} retries, {b['master_timeouts']} timeouts"
            if "master_retries" in b
            else ""
        )
        rows.append(
            (
                "servo bus",
                f"{b['frames']} cycles in lockstep, {b['packets']} packets "
                f"and {b['bytes_in']:,} bytes in, {b['replies']} replies and "
                f"{b['bytes_out']:,} bytes out, {b['dropped']} dropped, "
                f"{b['corrupted']} corrupted{master}",
            )
        )
    for line in m.get("firmware", []):
        rows.append(("firmware" if line is m["firmware"][0] else "", line))
    w = max(len(r[0]) for r in rows)
    return "\n".join(f"  {k:<{w}}  {v}" for k, v in rows)


def route_text(route):
    return "; ".join(f"({x:g}, {y:g})" for x, y in route)


def describe(w, course_file=None):
    """A Walk (hexapod.walks) in one line: gait, ground, length, the controller's
    switches, command or course (`course_file`: where it came from), driver, faults."""
    return (
        f"walk: p = {w.period} ({GAIT_NAMES.get(w.period, '-')})"
        + (
            ", then the gait by the ground ("
            + ", ".join(f"{name} {p}" for name, p in w.ground_gaits)
            + ")"
            if w.ground_gaits
            else ""
        )
        + f", {w.terrain.kind} ground"
        + (f" (seed {w.terrain.seed})" if w.terrain.kind != "flat" else "")
        + f", {w.seconds:g} s, feedback {'on' if w.params.feedback else 'off'}, "
        + ("forward model" if w.params.model else "inverse kinematics")
        + (", heading hold" if w.params.heading_hold else "")
        + (", levelling" if w.params.level else "")
        + (", inclination posture" if w.params.incline else "")
        + (", auto gait" if w.params.auto_gait else "")
        + (", pose estimate" if w.params.pose else "")
        + (f", route {route_text(w.route)}" if w.route else "")
        + (f", pose fix every {w.pose_fix_s:g} s" if w.pose_fix_s else "")
        + (", the obstacles given as a map" if w.known_obstacles else "")
        + (f", switch to p = {w.switch_to} at {w.switch_at:g} s" if w.switch_to else "")
        + (f", command {command_text(w.command)}" if w.command else "")
        + (
            f", {len(w.course)} commands" + (f" from {course_file}" if course_file else "")
            if w.course
            else ""
        )
        + (
            ", over the servo bus"
            if w.controller == "bus"
            else ", the firmware in QEMU over the servo bus"
            if w.controller == "firmware"
            else ""
        )
        + (f", faults {w.faults}" if w.faults else "")
    )
