"""`hexapod sweep`: walks over a grid of settings on Dask, saved as they finish."""

import math
import os

from ._args import (
    MAX_SECONDS,
    MIN_SECONDS,
    UsageError,
    add_command,
    body_args,
    bounded_number,
    emit_json,
    engine_args,
    engine_of,
    json_arg,
    out_dir,
    stderr_line,
)

MAX_RUNS = 10_000  # a grid's runs, unless --max-runs says more: 10k 20 s walks are a day on 8 cores


def add_parser(sub):
    sw = add_command(
        sub,
        "sweep",
        "walks over a grid of settings on Dask, each saved as it "
        "finishes (a rerun resumes), with paired statistics",
        cmd_sweep,
    )
    sw.add_argument(
        "--grid",
        action="append",
        required=True,
        metavar="KEY=V1,V2",
        help="a key and its values (integer ranges as A..B); repeat for more "
        "keys: every combination runs (docs/cli.md lists the keys)",
    )
    sw.add_argument(
        "--seconds",
        type=bounded_number(MIN_SECONDS, MAX_SECONDS),
        default=20.0,
        help="length of each walk, s (unless a --grid seconds=... says)",
    )
    sw.add_argument(
        "--out",
        default="out/sweep",
        help="directory for runs.jsonl, runs.csv, failed.jsonl, paired.png ('' keeps nothing)",
    )
    sw.add_argument(
        "--pair",
        metavar="KEY",
        help="per-seed differences of every metric between KEY's values (the "
        "first is the base), mean, bootstrap 95 %% interval, seeds improved",
    )
    sw.add_argument(
        "--max-runs",
        type=bounded_number(1, 10**9, integer=True),
        default=MAX_RUNS,
        help="refuse a grid of more runs than this (a typo in a range can ask for millions)",
    )
    body_args(sw)
    engine_args(sw)
    json_arg(sw)


def cmd_sweep(args):
    from ..experiments.config import walk_from_config
    from ..experiments.paired import format_pairs, pair, pair_figure
    from ..experiments.sweep import expand, parse_grid, run_sweep

    try:
        grid = parse_grid(args.grid)
        fixed = {"seconds": args.seconds}
        for flag, key in (
            (args.heading_hold, "heading_hold"),
            (args.level, "level"),
            (args.incline, "incline"),
        ):
            if flag and key in grid:
                raise ValueError(
                    f"--{key.replace('_', '-')} and --grid {key}=...: one or the other"
                )
            if flag:
                fixed[key] = 1
        runs = math.prod(len(v) for v in grid.values())
        if runs > args.max_runs:
            raise ValueError(
                f"the grid has {runs:,} runs, more than --max-runs {args.max_runs:,} (raise it "
                "if you mean it)"
            )
        if args.pair and args.pair not in grid:
            raise ValueError(f"--pair {args.pair}: not a key of the grid ({', '.join(grid)})")
        if args.pair and len(grid[args.pair]) < 2:
            raise ValueError(f"--pair {args.pair}: the grid gives it one value; pairing needs two")
        configs = expand(grid, fixed)
        for c in configs:  # every run valid by the walk's own rules before the first starts
            walk_from_config(c)
    except ValueError as e:
        raise UsageError(str(e)) from None
    if not args.json:
        stderr_line(f"sweep: {len(configs)} runs, each checked")
    out_dir(args.out)
    with engine_of(args) as engine:
        res = run_sweep(configs, engine, out=args.out or None)
    pairs = pair(res["runs"], args.pair) if args.pair else None
    fig = None
    if pairs and args.out:
        fig = pair_figure(pairs, os.path.join(args.out, "paired.png"))
    if args.json:
        emit_json(
            "sweep",
            {"grid": grid, "seconds": args.seconds, "runs": len(configs)},
            {
                "runs": [{**r["config"], **r["metrics"]} for r in res["runs"]],
                "failed": [{**f["config"], "error": f["error"]} for f in res["failed"]],
                "skipped": res["skipped"],
                "unreadable": res["unreadable"],
                "paired": pairs,
            },
        )
    else:
        if res["unreadable"]:
            stderr_line(
                f"sweep: {res['unreadable']} line(s) of {args.out}/runs.jsonl held no finished "
                "run (cut short, or not this tool's): skipped, their runs run again"
            )
        print(
            f"sweep: {len(configs)} runs, {len(res['runs'])} done "
            f"({res['skipped']} found in {args.out}), {len(res['failed'])} failed"
        )
        for f in res["failed"]:
            print(f"  FAILED {f['config']}: {f['error']}")
        if pairs:
            print(format_pairs(pairs))
        if args.out:
            print(
                f"\nruns in {args.out}/runs.csv and runs.jsonl"
                + (f", paired plot {fig}" if fig else "")
            )
    return 1 if res["failed"] else 0
