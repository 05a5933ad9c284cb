"""Command line: `hexapod gaits` (the controller alone, SPEC 3)."""
import argparse
import json
import os
import sys

from .params import GAITS, LEGS, PMAX, Params

NAMES = {p: name for name, p in GAITS.items()}


def _core(pure):
    if pure:
        from . import reference as core
    else:
        from . import _core as core
    return core


def ascii_diagram(swing):
    """One row per leg: '#' swing, '.' stance."""
    return "\n".join(f"  {leg}  " + "".join("#" if v else "." for v in swing[:, i])
                     for i, leg in enumerate(LEGS))


def cmd_gaits(args):
    from . import gaits, plots

    core = _core(args.pure)
    periods = args.period or [4, 5, 6, 8, 9]
    rows, panels = [], []
    for p in periods:
        row, res = gaits.analyze(core, p, steps=args.steps)
        row["gait"] = NAMES.get(p, "stand still" if p == 1 else "-")
        rows.append(row)
        P = row["measured_period"] or gaits.gait_period(p)
        show = res["swing"][-2 * P:]
        panels.append((f"p = {p} ({row['gait']}): two gait periods of {P} steps", show))
        if not args.json:
            print(f"p = {p} ({row['gait']}), last {len(show)} steps:")
            print(ascii_diagram(show))
            print()
    if args.out:
        os.makedirs(args.out, exist_ok=True)
        png = os.path.join(args.out, "gaits.png")
        plots.gait_diagram(panels, png, dt=Params().dt)
    if args.json:
        print(json.dumps({"implementation": core.IMPLEMENTATION, "gaits": rows}, indent=2))
        return 0
    print(f"{'p':>3} {'gait':<11} {'period':>6} {'swing':>5}  {'steps to periodic':>17}  "
          "who swings together (in order)")
    for r in rows:
        swing = sorted(set(r["swing_steps"]))
        swing_s = "/".join(map(str, swing)) if r["groups"] else "-"
        order = "  ->  ".join("+".join(g) for g in gaits.rotate_to(r["groups"])) or (
            "nobody (stands still)" if r["stands_still"] else "no steady gait")
        print(f"{r['period']:>3} {r['gait']:<11} {r['measured_period'] or '-':>6} {swing_s:>5}  "
              f"{r['periodic_from'] if r['periodic_from'] is not None else '-':>17}  {order}")
    if args.out:
        print(f"\ngait diagram: {png}")
    return 0


def _period(s):
    p = int(s)
    if not 1 <= p <= PMAX:
        raise argparse.ArgumentTypeError(f"period must be in 1..{PMAX}")
    return p


def main(argv=None):
    ap = argparse.ArgumentParser(prog="hexapod", description=__doc__)
    sub = ap.add_subparsers(dest="cmd", required=True)
    g = sub.add_parser("gaits", help="gait table and diagram of the controller alone (SPEC 3)")
    g.add_argument("--period", type=_period, action="append",
                   help="CPG period (repeatable; default 4 5 6 8 9)")
    g.add_argument("--steps", type=int, default=3000, help="steps from reset (default 3000)")
    g.add_argument("--out", default="out/gaits", help="directory for gaits.png ('' for none)")
    g.add_argument("--json", action="store_true", help="print the table as JSON")
    g.add_argument("--pure", action="store_true", help="use the pure-Python reference")
    g.set_defaults(func=cmd_gaits)
    args = ap.parse_args(argv)
    return args.func(args)


if __name__ == "__main__":
    sys.exit(main())
