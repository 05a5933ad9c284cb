"""`hexapod walk`: a simulated walk on ODE, with its report, plots and video."""

import os
from dataclasses import replace

from ._args import (
    MAX_SECONDS,
    MIN_SECONDS,
    UsageError,
    add_command,
    body_args,
    bounded_number,
    emit_json,
    gait_args,
    json_arg,
    out_dir,
    period_number,
    period_of,
    terrain_args,
)
from ._battery import battery_args, check_battery
from ._steering import route_args, walk_commands, walk_route


def add_parser(sub):
    w = add_command(
        sub, "walk", "a simulated walk on ODE, with its report, plots and video", cmd_walk
    )
    gait_args(w)
    terrain_args(w)
    w.add_argument(
        "--seconds",
        type=bounded_number(MIN_SECONDS, MAX_SECONDS),
        default=10.0,
        help="length of the walk, s; at least 2 (the first 1.5 s, hand-over "
        "and settling, are left out of the metrics)",
    )
    w.add_argument("--no-feedback", action="store_true", help="contact-force feedback off")
    w.add_argument(
        "--forward-model",
        action="store_true",
        help="the paper's baseline: leg signals straight to joints, no IK",
    )
    body_args(w)
    w.add_argument(
        "--auto-gait",
        action="store_true",
        help="choose the gait by the ground sensed each gait cycle: firm tripod, gravel "
        "p = 6, grass tetrapod, a slope the slow wave gait (ours: docs/spec.md section 15)",
    )
    w.add_argument(
        "--pose",
        action="store_true",
        help="estimate the pose from the feet and the IMU's yaw, reported against the "
        "simulation's truth (ours: docs/spec.md section 14)",
    )
    w.add_argument(
        "--switch-to",
        type=period_number,
        metavar="P",
        help="change the gait to this period during the walk (with --at)",
    )
    w.add_argument(
        "--at",
        type=bounded_number(0.0, MAX_SECONDS),
        metavar="T",
        help="when --switch-to happens, s from the start",
    )
    w.add_argument(
        "--vx",
        type=bounded_number(-10.0, 10.0),
        metavar="M_S",
        help="body velocity command, sideways (m/s, + right); with --vy and "
        "--yaw-rate (any left out is 0); none of them: the paper's fixed "
        "stride (docs/spec.md section 10)",
    )
    w.add_argument(
        "--vy",
        type=bounded_number(-10.0, 10.0),
        metavar="M_S",
        help="body velocity command, forward (m/s, - backwards)",
    )
    w.add_argument(
        "--yaw-rate",
        type=bounded_number(-573.0, 573.0),
        metavar="DEG_S",
        help="turn rate command (deg/s, + to the left)",
    )
    w.add_argument(
        "--course",
        "--commands",
        dest="course",
        metavar="FILE",
        help="a course: CSV rows t, vx, vy, yaw_rate (s, m/s, m/s, deg/s), each "
        "command from its time on (--commands: its name before 0.3)",
    )
    route_args(w)
    w.add_argument(
        "--controller",
        choices=["host", "bus", "firmware"],
        default="host",
        help="host: the controller drives the simulation directly; bus: through "
        "the servo bus (ServoBus and BusRobot over a pseudo-terminal to the "
        "simulated robot, in lockstep: docs/bus.md); firmware: the firmware "
        "image in QEMU on that bus (docs/firmware.md)",
    )
    w.add_argument(
        "--fault",
        action="append",
        metavar="KIND[=VALUE]",
        help="with --controller bus or firmware: drop=RATE, corrupt=RATE, "
        "missing=ID, overheat=ID, node-silent, brownout=ID@S, factory-reset=ID@S, "
        "battery-sag=OHM@S (with --battery; repeat for several)",
    )
    battery_args(w, guard=True)
    w.add_argument(
        "--stepper",
        choices=["world", "quick"],
        default="world",
        help="dWorldStep 5 ms (accurate) or QuickStep 5 ms x 100 iterations "
        "(faster, 1.6 mm more sag; docs/simulation.md)",
    )
    w.add_argument(
        "--out",
        default="out/walk",
        help="directory for log.npz, metrics.json and the plots ('' for none)",
    )
    json_arg(w)
    w.add_argument(
        "--video",
        action="store_true",
        help="also write walk.mp4 in --out (25 fps, real time), rendered from the saved log",
    )


def walk_from_args(args):
    """The Walk of the options; UsageError for a bad one (the Walk's own rules included)."""
    from ..bus.emulator import faults_from_text
    from ..params import MODEL_FORWARD, MODEL_IK, Params
    from ..sim import SimConfig, Terrain
    from ..walks import Walk

    if args.heading_hold and args.forward_model:
        raise UsageError(
            "--heading-hold steers: it needs the inverse kinematics (no --forward-model)"
        )
    if (args.switch_to is None) != (args.at is None):
        raise UsageError("--switch-to and --at go together")
    if args.at is not None and not args.at < args.seconds:
        raise UsageError(
            f"--at {args.at:g}: must lie within the walk (< --seconds {args.seconds:g})"
        )
    command, course = walk_commands(args)
    out_dir(args.out)
    check_battery(args)
    if args.video and not args.out:
        raise UsageError("--video needs --out (the video is made from the saved log)")
    try:
        params = Params(
            feedback=not args.no_feedback,
            model=MODEL_FORWARD if args.forward_model else MODEL_IK,
            heading_hold=args.heading_hold,
            level=args.level,
            incline=args.incline,
            auto_gait=args.auto_gait,
            pose=args.pose,
            avoid=args.avoid,
            avoid_memory=args.avoid_memory,
            avoid_plan=args.avoid_plan,
            nav_crab=args.crab,
            pose_stride_x=args.pose_stride[0],
            pose_stride_y=args.pose_stride[1],
        )
        return Walk(
            period=period_of(args),
            seconds=args.seconds,
            terrain=Terrain(args.terrain, args.seed, obstacles=args.obstacles),
            params=params,
            config=replace(
                SimConfig.preset(args.stepper), battery=args.battery, battery_soc=args.battery_soc
            ),
            switch_to=args.switch_to,
            switch_at=args.at,
            command=command,
            course=course,
            controller=args.controller,
            faults=faults_from_text(args.fault or ()),
            route=walk_route(args),
            pose_fix_s=args.pose_fix,
            power_guard=args.power_guard,
            known_obstacles=args.known_obstacles,
        )
    except ValueError as e:
        raise UsageError(str(e)) from None


def cmd_walk(args):
    from .. import plots, report, video
    from ..walks import Result, run_walk

    w = walk_from_args(args)
    log, m = run_walk(
        w, progress=None if not args.json else False, label=f"p={w.period} {w.terrain.kind}"
    )
    if args.out:  # made by walk_from_args
        Result(w, log, m).save(args.out)
        title = report.walk_title(
            w.period, w.terrain, w.switch_to, w.switch_at, w.command, w.course
        )
        files = plots.walk_report(
            log, w.params, m, args.out, title, terrain=w.terrain, route=w.route
        )
        if args.video:
            files["video"] = os.path.basename(
                video.render_with_bar(
                    log,
                    w.params,
                    w.terrain,
                    os.path.join(args.out, "walk.mp4"),
                    title,
                    quiet=args.json,
                )
            )
    if args.json:
        emit_json("walk", w, m)
        return 0
    print(report.describe(w, args.course))
    steered = w.command is not None or w.course is not None or w.route is not None
    print(report.metrics_table(m, commanded=steered))
    if args.out:
        print(
            f"\nlog, metrics and plots in {args.out}/: log.npz walk.mcap metrics.json "
            + " ".join(files.values())
        )
    return 0
