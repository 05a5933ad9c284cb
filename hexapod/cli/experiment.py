"""`hexapod experiment`: the paper's section-4 experiments, and ours, side by side."""

import sys

from ._args import (
    MAX_SECONDS,
    MIN_SECONDS,
    UsageError,
    add_command,
    bounded_number,
    emit_json,
    engine_args,
    engine_of,
    json_arg,
    out_dir,
)


def add_parser(sub):
    from ..experiments import EXPERIMENTS

    e = add_command(
        sub,
        "experiment",
        "the paper's section-4 experiments side by side, with figures (docs/spec.md section 8)",
        cmd_experiment,
    )
    e.add_argument(
        "name",
        choices=[*EXPERIMENTS, "all"],
        help="which experiment: "
        + "; ".join(f"{name}, {what}" for name, (_, _, what) in EXPERIMENTS.items())
        + "; all of them",
    )
    e.add_argument(
        "--seeds",
        type=bounded_number(1, 1000, integer=True),
        default=20,
        help="rough-terrain seeds per configuration (paired)",
    )
    e.add_argument(
        "--seconds",
        type=bounded_number(MIN_SECONDS, MAX_SECONDS),
        default=10.0,
        help="length of each walk, s",
    )
    e.add_argument("--out", default="out/experiments", help="directory for the figures")
    engine_args(e)
    json_arg(e)


def cmd_experiment(args):
    from ..experiments import EXPERIMENTS, run_experiment

    names = list(EXPERIMENTS) if args.name == "all" else [args.name]
    if not args.out:
        raise UsageError("--out '': an experiment's figures need a directory")
    out_dir(args.out)
    results = {}
    with engine_of(args) as engine:
        for name in names:
            if not args.json:
                print(f"running {name} ...", file=sys.stderr, flush=True)
            summary, text, fig = run_experiment(
                name, engine, seeds=args.seeds, seconds=args.seconds, outdir=args.out
            )
            results[name] = {"summary": summary, "figure": fig}
            if not args.json:
                print(text)
                print(f"figure: {fig}\n")
    if args.json:
        emit_json(
            "experiment", {"names": names, "seeds": args.seeds, "seconds": args.seconds}, results
        )
    return 0
