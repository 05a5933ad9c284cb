"""Command line: `hexapod walk` (a simulated walk), `hexapod experiment` (the paper's
section-4 experiments), `hexapod gaits` (the controller alone, SPEC 3), `hexapod
emulate` / `bus scan` / `bench` (the servo bus), `hexapod firmware` (the firmware)."""
import argparse
import json
import os
import sys
import time

from .params import GAITS, LEGS, MODEL_FORWARD, MODEL_IK, PMAX, Params

NAMES = {p: name for name, p in GAITS.items()}


def _steppers():
    from .sim import SimConfig
    return {"world": SimConfig(),
            "quick": SimConfig(stepper="quick", physics_dt=0.005, quick_iterations=100)}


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


def _walk_from_args(args):
    from .sim import Terrain
    from .walk import Walk

    period = args.period if args.period is not None else GAITS[args.gait]
    params = Params(feedback=0 if args.no_feedback else 1,
                    model=MODEL_FORWARD if args.forward_model else MODEL_IK)
    if (args.switch_to is None) != (args.at is None):
        raise SystemExit("--switch-to and --at go together")
    if args.at is not None and not 0 <= args.at < args.seconds:
        raise SystemExit("--at must lie within the walk")
    if not args.seconds >= 2.0:
        raise SystemExit("--seconds must be at least 2 (1.5 s of hand-over and settling "
                         "are left out of the metrics)")
    return Walk(period=period, seconds=args.seconds, terrain=Terrain(args.terrain, args.seed),
                params=params, config=_steppers()[args.stepper], switch_to=args.switch_to,
                switch_at=args.at)


def print_metrics(m, file=sys.stdout):
    rows = [("forward distance", f"{m['forward_distance_m']:.3f} m"),
            ("speed", f"{m['speed_m_s'] * 100:.1f} cm/s"),
            ("lateral deviation", f"{m['lateral_deviation_m'] * 100:+.1f} cm "
                                  f"(max {m['lateral_max_m'] * 100:.1f} cm)"),
            ("heading drift", f"{m['heading_drift_deg']:+.1f} deg"),
            ("straightness", f"{m['straightness']:.4f}"),
            ("lateral sway rms", f"{m['lateral_sway_rms_m'] * 1000:.1f} mm"),
            ("body height", f"{m['height_mean_m'] * 1000:.1f} mm, "
                            f"sd {m['height_sd_m'] * 1000:.2f} mm"),
            ("roll / pitch / yaw rms", f"{m['roll_rms_deg']:.2f} / {m['pitch_rms_deg']:.2f} / "
                                       f"{m['yaw_rms_deg']:.2f} deg"),
            ("duty factor", " ".join(f"{leg} {d:.2f}" for leg, d in zip(LEGS, m["duty_factor"]))),
            ("gait agreement", f"{m['gait_agreement'] * 100:.1f} % of leg-steps "
                               "(controller vs foot sensors)"),
            ("stance slip", f"{m['stance_slip_mm_s']:.1f} mm/s"),
            ("fell", "no" if not m["fell"] else f"YES at {m['fall_time_s']:.2f} s")]
    w = max(len(r[0]) for r in rows)
    for k, v in rows:
        print(f"  {k:<{w}}  {v}", file=file)


def cmd_walk(args):
    from . import plots
    from .run import save_log
    from .walk import simulate

    w = _walk_from_args(args)
    label = f"p={w.period} {w.terrain.kind}"
    log, m = simulate(w, progress=None if not args.json else False, label=label)
    if args.out:
        os.makedirs(args.out, exist_ok=True)
        meta = {"walk": w, "metrics": m}
        save_log(os.path.join(args.out, "log.npz"), log, meta)
        with open(os.path.join(args.out, "metrics.json"), "w") as f:
            json.dump(m, f, indent=2)
        title = f"p = {w.period} ({NAMES.get(w.period, '-')}), {w.terrain.kind}" + (
            f" seed {w.terrain.seed}" if w.terrain.kind == "rough" else "")
        files = plots.walk_report(log, w.params, m, args.out, title)
    if args.json:
        print(json.dumps(m))
        return 0
    print(f"walk: p = {w.period} ({NAMES.get(w.period, '-')}), {w.terrain.kind} ground"
          + (f" (seed {w.terrain.seed})" if w.terrain.kind == "rough" else "")
          + f", {w.seconds:g} s, feedback {'on' if w.params.feedback else 'off'}, "
          + ("forward model" if w.params.model else "inverse kinematics")
          + (f", switch to p = {w.switch_to} at {w.switch_at:g} s" if w.switch_to else ""))
    print_metrics(m)
    if args.out:
        print(f"\nlog, metrics and plots in {args.out}/: log.npz metrics.json "
              + " ".join(files.values()))
    return 0


def cmd_experiment(args):
    from .experiments import experiment

    names = ["gaits", "ik", "feedback-flat", "feedback-rough", "transition"] \
        if args.name == "all" else [args.name]
    if not args.seconds >= 2.0 or args.seeds < 1:
        raise SystemExit("--seconds must be at least 2 and --seeds at least 1")
    results = {}
    for name in names:
        if not args.json:
            print(f"running {name} ...", file=sys.stderr, flush=True)
        summary, text, fig = experiment(name, seeds=args.seeds, seconds=args.seconds,
                                        outdir=args.out)
        results[name] = {"summary": summary, "figure": fig}
        if not args.json:
            print(text)
            print(f"figure: {fig}\n")
    if args.json:
        print(json.dumps(results))
    return 0


def cmd_emulate(args):
    from .bus.emulator import Emulator

    em = Emulator(args.protocol, args.baud, pace=args.pace)
    print(em.path, flush=True)
    kind = "RX-28, Protocol 1.0" if args.protocol == 1 else "XM430, Protocol 2.0"
    paced = ", paced" if args.pace else ""
    print(f"serving 19 servos ({kind}) and the foot-sensor node (ID 100) at {args.baud} "
          f"baud{paced}; Ctrl-C stops", file=sys.stderr, flush=True)
    try:
        em.serve()
    except KeyboardInterrupt:
        pass
    finally:
        em.stop()
    return 0


def _open_bus(args):
    from .bus.master import ServoBus
    return ServoBus(args.port, args.baud, args.protocol, timeout=args.timeout)


def cmd_bus_scan(args):
    from .bus import tables as T
    from .bus.master import BusError

    names = {T.RX28.model: "RX-28", T.XM430.model: "XM430-W350", T.NODE_MODEL: "foot-sensor node"}
    try:
        with _open_bus(args) as bus:
            found = bus.scan(range(args.first, args.last + 1))
    except BusError as e:
        print(f"error: {e}", file=sys.stderr)
        return 1
    for ident, model in found:
        shown = f"{model:5d}" if model is not None else "    ?"
        print(f"  ID {ident:3d}  model {shown}  {names.get(model, '')}")
    print(f"{len(found)} device(s) answered on {args.port}")
    return 0


def cmd_bench(args):
    from . import Controller
    from .bus import calibration
    from .bus.master import BusError
    from .bus.robot import BusRobot
    from .run import run

    cal = (calibration.Calibration.load(args.calibration) if args.calibration
           else calibration.default(args.protocol))
    period = args.period if args.period is not None else GAITS[args.gait]
    try:
        bus = _open_bus(args)
    except BusError as e:
        print(f"error: {e}", file=sys.stderr)
        return 1
    robot = BusRobot(bus, cal, Params(), realtime=True)
    ctl = Controller(Params(), period)
    steps = int(round(args.seconds / robot.dt))
    t0 = time.monotonic()
    try:
        print(f"torque on (ramp {args.ramp:g} s) ...", file=sys.stderr, flush=True)
        robot.start(args.ramp)
        log = run(ctl, robot, steps, progress=None, label=f"bench p={period}")
        el = time.monotonic() - t0 - args.ramp
        print(f"{steps} ticks in {el:.2f} s ({steps / el:.1f} Hz, target {1 / robot.dt:g} Hz); "
              f"bus: {bus.stats}; targets clamped {robot.clamped} times; "
              f"sensor readings rejected in {int((log['flags'] & 2 != 0).sum())} ticks"
              + (f"; servo faults {robot.faults}" if robot.faults else ""))
        return 0
    except KeyboardInterrupt:
        print("\ninterrupted", file=sys.stderr)
        return 130
    except BusError as e:
        print(f"bus error: {e}", file=sys.stderr)
        return 1
    finally:
        robot.close()  # every servo torque off, whatever happened
        bus.close()
        print("torque off", file=sys.stderr)


def cmd_firmware(args):
    from . import firmware as fw

    try:
        if args.action == "build":
            for board in args.board or ["lpc1752"]:
                print(f"{board}: {fw.build(board)}")
        elif args.action == "size":
            elf = fw.build("lpc1752")
            s = fw.size(elf)
            print(f"LPC1752 image {elf}: flash {s.flash} B of 65536 ({s.flash / 655.36:.1f} %), "
                  f"RAM {s.ram} B of 16352 ({s.ram / 163.52:.1f} %; the rest is stack)")
        else:  # run: the mps2 build in QEMU on a scripted walk
            import numpy as np
            from .firmware_model import script
            from .params import Params
            p = Params()
            load = p.leg_load
            elf = fw.build("mps2_an385", ticks=args.ticks)
            r = fw.run_qemu(elf, script(np.full((args.ticks, 6), load)), args.commands)
            print(r.telemetry, end="")
            print(f"{len(r.bus)} bytes on the bus; QEMU exit status {r.returncode}")
    except fw.FirmwareError as e:
        print(f"error: {e}", file=sys.stderr)
        return 1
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

    w = sub.add_parser("walk", help="a simulated walk on ODE, with its report and plots")
    w.add_argument("--gait", choices=sorted(GAITS), default="tripod")
    w.add_argument("--period", type=_period, help="CPG period (overrides --gait)")
    w.add_argument("--terrain", choices=["flat", "rough"], default="flat")
    w.add_argument("--seed", type=int, default=0, help="rough-terrain seed")
    w.add_argument("--seconds", type=float, default=10.0)
    w.add_argument("--no-feedback", action="store_true", help="force feedback off")
    w.add_argument("--forward-model", action="store_true",
                   help="the paper's baseline: leg signals straight to joints, no IK")
    w.add_argument("--switch-to", type=_period, help="switch to this period ...")
    w.add_argument("--at", type=float, help="... at this time (s)")
    w.add_argument("--stepper", choices=["world", "quick"], default="world",
                   help="dWorldStep 5 ms (default, accurate) or QuickStep 5 ms x 100 "
                        "iterations (faster, 1.6 mm more sag; docs/simulation.md)")
    w.add_argument("--out", default="out/walk", help="directory for log and plots ('' for none)")
    w.add_argument("--json", action="store_true", help="print the metrics as one JSON object")
    w.set_defaults(func=cmd_walk)

    e = sub.add_parser("experiment", help="the paper's section-4 experiments (SPEC 8)")
    e.add_argument("name", choices=["gaits", "ik", "feedback-flat", "feedback-rough",
                                     "transition", "all"])
    e.add_argument("--seeds", type=int, default=10, help="rough-terrain seeds (default 10)")
    e.add_argument("--seconds", type=float, default=10.0, help="length of each walk")
    e.add_argument("--out", default="out/experiments", help="directory for the figures")
    e.add_argument("--json", action="store_true")
    e.set_defaults(func=cmd_experiment)

    em = sub.add_parser("emulate", help="a virtual servo bus on a pseudo-terminal")
    em.add_argument("--protocol", type=int, choices=[1, 2], default=1)
    em.add_argument("--baud", type=int, default=1_000_000)
    em.add_argument("--pace", action="store_true", help="deliver bytes at the wire rate")
    em.set_defaults(func=cmd_emulate)

    def bus_args(sp):
        sp.add_argument("--port", required=True)
        sp.add_argument("--protocol", type=int, choices=[1, 2], default=1)
        sp.add_argument("--baud", type=int, default=1_000_000)
        sp.add_argument("--timeout", type=float, default=0.02, help="s per reply")

    b = sub.add_parser("bus", help="servo bus tools")
    bsub = b.add_subparsers(dest="bus_cmd", required=True)
    sc = bsub.add_parser("scan", help="ping every ID and list who answers")
    bus_args(sc)
    sc.add_argument("--first", type=int, default=0)
    sc.add_argument("--last", type=int, default=252)
    sc.set_defaults(func=cmd_bus_scan)

    bn = sub.add_parser("bench", help="run the controller on real servos (or the emulator)")
    bus_args(bn)
    bn.add_argument("--gait", choices=sorted(GAITS), default="tripod")
    bn.add_argument("--period", type=_period)
    bn.add_argument("--seconds", type=float, default=10.0)
    bn.add_argument("--ramp", type=float, default=1.0, help="torque ramp at start, s")
    bn.add_argument("--calibration", help="joint map JSON (default: IDs 1-19, centred)")
    bn.set_defaults(func=cmd_bench)

    fw = sub.add_parser("firmware", help="build, size or run (in QEMU) the firmware")
    fw.add_argument("action", choices=["build", "size", "run"])
    fw.add_argument("--board", action="append", choices=["lpc1752", "mps2_an385", "host"],
                    help="for build (repeatable; default lpc1752)")
    fw.add_argument("--ticks", type=int, default=500, help="for run: scripted ticks")
    fw.add_argument("--commands", default="t\n", help="for run: command-channel input")
    fw.set_defaults(func=cmd_firmware)
    args = ap.parse_args(argv)
    return args.func(args)


if __name__ == "__main__":
    sys.exit(main())
