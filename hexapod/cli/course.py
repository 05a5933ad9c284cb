"""`hexapod course`: the paper's outdoor course walked by itself, and side by side with
each other way of choosing the gait (docs/spec.md section 15)."""

import os

from ._args import (
    MAX_SECONDS,
    UsageError,
    add_command,
    body_args,
    bounded_number,
    emit_json,
    engine_args,
    engine_of,
    json_arg,
    out_dir,
)


def add_parser(sub):
    from ..experiments.course import AUTO, COURSE_SECONDS, PAPER, VARIANTS

    c = add_command(
        sub,
        "course",
        "the paper's outdoor course walked along its route, with its report and plots",
        cmd_course,
    )
    c.add_argument(
        "--gait",
        choices=list(VARIANTS),
        default=AUTO,
        help=f"how the gait is chosen: '{AUTO}', by the robot from the ground it senses "
        f"(ours: docs/spec.md section 15); '{PAPER}', the paper's by hand (granite and "
        "tile tripod, gravel the transition gait, grass tetrapod, the slope the slow "
        "wave gait: an oracle that knows the ground under the body); or one gait",
    )
    c.add_argument(
        "--seed",
        type=bounded_number(0, 2**32 - 1, integer=True),
        default=0,
        help="the course's seed (its granite's and gravel's bumps)",
    )
    c.add_argument(
        "--slope-deg",
        type=bounded_number(0.0, 40.0),
        default=15.0,
        help="the ramp's angle (the paper's: about 15 deg)",
    )
    c.add_argument(
        "--seconds",
        type=bounded_number(10.0, MAX_SECONDS),
        default=COURSE_SECONDS,
        help="time allowed, s",
    )
    body_args(c)
    c.add_argument(
        "--crab",
        action="store_true",
        help="walk the route without turning: forwards, sideways, backwards (ours)",
    )
    c.add_argument(
        "--compare",
        action="store_true",
        help="walk the same course with every way of choosing the gait, side by side "
        "(on the engine: --workers, --scheduler)",
    )
    engine_args(c)
    c.add_argument(
        "--out",
        default="out/course",
        help="directory for the log, metrics and plots ('' for none)",
    )
    json_arg(c)
    c.add_argument("--video", action="store_true", help="also write walk.mp4 in --out")


def _config(args, variant):
    from ..experiments.course import config

    return config(
        variant,
        args.seed,
        slope_deg=args.slope_deg,
        seconds=args.seconds,
        heading_hold=args.heading_hold,
        level=args.level,
        incline=args.incline,
        nav_crab=args.crab,
    )


def cmd_course(args):
    from .. import plots, report, video
    from ..experiments.config import walk_from_config
    from ..walks import Result, run_walk

    out_dir(args.out)
    if args.video and not args.out:
        raise UsageError("--video needs --out (the video is made from the saved log)")
    w = walk_from_config(_config(args, args.gait))
    label = f"course {args.gait}"
    log, m = run_walk(w, progress=None if not args.json else False, label=label)
    files = {}
    if args.out:
        Result(w, log, m).save(args.out)
        title = f"the outdoor course (seed {args.seed}), {args.gait}"
        files = plots.walk_report(
            log, w.params, m, args.out, title, terrain=w.terrain, route=w.route
        )
        plots.course_timeline(log, w.params, w.terrain, os.path.join(args.out, "course.png"), title)
        files["course"] = "course.png"
        if args.video:
            path = os.path.join(args.out, "walk.mp4")
            files["video"] = os.path.basename(
                video.render_with_bar(log, w.params, w.terrain, path, title, quiet=args.json)
            )
    compared = _compare(args) if args.compare else None
    if args.json:
        emit_json("course", w, {**m, **({"compare": compared[0]} if compared else {})})
        return 0
    print(report.describe(w, None))
    print(report.metrics_table(m, commanded=True))
    if compared:
        print("\n" + compared[1])
    if args.out:
        print(f"\nlog, metrics and plots in {args.out}/: " + " ".join(files.values()))
    return 0


def _compare(args):
    """Every way of choosing the gait on this seed: (summary, its table)."""
    from ..experiments.course import VARIANTS, format_summary, summarize
    from ..experiments.runs import run_walks

    plan = [(v, args.seed) for v in VARIANTS]
    with engine_of(args) as engine:
        ms = run_walks(engine, [_config(args, v) for v, _ in plan], label="course")
    summary = summarize(plan, ms)
    return summary, f"the same course (seed {args.seed}) each way:\n" + format_summary(summary)
