"""`hexapod gaits`: the gait table and diagram of the controller alone, no robot."""

import os

from ._args import add_command, bounded_number, emit_json, json_arg, out_dir, period_number

MAX_GAIT_STEPS = 200_000  # about 90 MB of controller output


def add_parser(sub):
    g = add_command(
        sub,
        "gaits",
        "the gait table and diagram of the controller alone, no robot (docs/spec.md section 3)",
        cmd_gaits,
    )
    g.add_argument(
        "--period",
        type=period_number,
        action="append",
        metavar="P",
        help="a CPG period 1..12; repeat the option for several (default: 4, 5, 6, 8 and 9)",
    )
    g.add_argument(
        "--steps",
        type=bounded_number(400, MAX_GAIT_STEPS, integer=True),
        default=3000,
        help="controller steps from reset, per period",
    )
    g.add_argument("--out", default="out/gaits", help="directory for gaits.png ('' for none)")
    json_arg(g)
    g.add_argument("--pure", action="store_true", help="use the pure-Python reference")


def ascii_diagram(swing):
    """One row per leg: '#' swing, '.' stance."""
    from ..params import LEGS

    return "\n".join(
        f"  {leg}  " + "".join("#" if v else "." for v in swing[:, i]) for i, leg in enumerate(LEGS)
    )


def cmd_gaits(args):
    from .. import gaits, plots, reference
    from .._select import core
    from ..params import GAIT_NAMES, Params

    out_dir(args.out)
    impl = reference if args.pure else core
    periods = args.period or [4, 5, 6, 8, 9]
    rows, panels = [], []
    for p in periods:
        row, res = gaits.analyze(impl, p, steps=args.steps)
        row["gait"] = GAIT_NAMES.get(p, "stand still" if p == 1 else "-")
        rows.append(row)
        P = row["measured_period"] or gaits.gait_period(p)
        show = res["swing"][-2 * P :]
        panels.append((f"p = {p} ({row['gait']}): two gait periods of {P} steps", show))
        if not args.json:
            print(f"p = {p} ({row['gait']}), last {len(show)} steps:")
            print(ascii_diagram(show))
            print()
    if args.out:
        png = os.path.join(args.out, "gaits.png")
        plots.gait_diagram(panels, png, dt=Params().dt)
    if args.json:
        emit_json(
            "gaits",
            {"periods": periods, "steps": args.steps, "implementation": impl.IMPLEMENTATION},
            {"gaits": rows},
        )
        return 0
    print(
        f"{'p':>3} {'gait':<11} {'period':>6} {'swing':>5}  {'steps to periodic':>17}  "
        "who swings together (in order)"
    )
    for r in rows:
        swing = sorted(set(r["swing_steps"]))
        swing_s = "/".join(map(str, swing)) if r["groups"] else "-"
        order = "  ->  ".join("+".join(g) for g in gaits.rotate_to(r["groups"])) or (
            "nobody (stands still)" if r["stands_still"] else "no steady gait"
        )
        print(
            f"{r['period']:>3} {r['gait']:<11} {r['measured_period'] or '-':>6} {swing_s:>5}  "
            f"{r['periodic_from'] if r['periodic_from'] is not None else '-':>17}  {order}"
        )
    if args.out:
        print(f"\ngait diagram: {png}")
    return 0
