"""hexapod: the adaptive locomotion controller of Chen et al. 2014, its simulation, its
servo bus and its firmware.

  walk, replay        a simulated walk (report, plots, video) and its video again
  experiment, gaits   the paper's experiments; the controller's gait table
  emulate, bus, bench the servo bus: a virtual one, tools, the controller on servos
  firmware            build, size, or run in QEMU

Every argument and input file is checked before any work starts; a bad one ends the
command with one line naming it and exit status 2. Other failures print one line and
exit 1; --debug (or HEXAPOD_DEBUG=1) shows the traceback instead."""
import argparse
import json
import math
import os
import sys
import time

from .params import GAITS, LEGS, MODEL_FORWARD, MODEL_IK, PMAX, Params

NAMES = {p: name for name, p in GAITS.items()}
MAX_SECONDS = 3600.0     # a simulated walk: an hour of robot time is already hours of CPU
MAX_GAIT_STEPS = 200_000  # about 90 MB of controller output
MAX_FIRMWARE_TICKS = 100_000


def emit_json(command, settings, results):
    """The one JSON shape of every --json output (docs/cli.md)."""
    from . import __version__
    from .run import _jsonable
    print(json.dumps({"command": command, "version": __version__, "settings": settings,
                      "results": results}, default=_jsonable))


class UsageError(Exception):
    """A bad argument or input file: one line, exit status 2."""


def number(lo=None, hi=None, integer=False, lo_open=False):
    """An argparse type: a finite number (an integer if asked) within [lo, hi] ((lo, hi]
    with lo_open), with an error that names the range."""
    kind = "an integer" if integer else "a number"
    f = "{:d}".format if integer else "{:g}".format
    rng = (f" in {'(' if lo_open else '['}{f(lo)}, {f(hi)}]" if lo is not None and hi is not None
           else f" > {f(lo)}" if lo_open else f" >= {f(lo)}" if lo is not None else "")

    def parse(text):
        try:
            v = int(text) if integer else float(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"{text!r} is not {kind}{rng}") from None
        if not math.isfinite(v) or (lo is not None and (v <= lo if lo_open else v < lo)) \
                or (hi is not None and v > hi):
            raise argparse.ArgumentTypeError(f"{text} is out of range: {kind}{rng}")
        return v
    return parse


def out_dir(path):
    """Make the output directory now (before hours of simulation), or a UsageError."""
    if not path:
        return path
    if os.path.exists(path) and not os.path.isdir(path):
        raise UsageError(f"--out {path}: exists and is not a directory")
    try:
        os.makedirs(path, exist_ok=True)
    except OSError as e:
        raise UsageError(f"--out {path}: cannot create it ({e.strerror})") from None
    if not os.access(path, os.W_OK | os.X_OK):
        raise UsageError(f"--out {path}: not writable")
    return path


def _steppers():
    from .sim import SimConfig
    return {"world": SimConfig(),
            "quick": SimConfig(stepper="quick", physics_dt=0.005, quick_iterations=100)}


def _core(pure):
    from . import core, reference
    return reference if pure else core


def ascii_diagram(swing):
    """One row per leg: '#' swing, '.' stance."""
    return "\n".join(f"  {leg}  " + "".join("#" if v else "." for v in swing[:, i])
                     for i, leg in enumerate(LEGS))


def cmd_gaits(args):
    from . import gaits, plots

    out_dir(args.out)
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
        emit_json("gaits", {"periods": periods, "steps": args.steps,
                            "implementation": core.IMPLEMENTATION}, {"gaits": rows})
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
    from .sim.walk import Walk

    period = args.period if args.period is not None else GAITS[args.gait]
    params = Params(feedback=0 if args.no_feedback else 1,
                    model=MODEL_FORWARD if args.forward_model else MODEL_IK,
                    heading_hold=int(args.heading_hold), level=int(args.level))
    if args.heading_hold and args.forward_model:
        raise UsageError("--heading-hold steers: it needs the inverse kinematics (no "
                         "--forward-model)")
    if args.controller == "firmware" and (args.no_feedback or args.forward_model):
        raise UsageError("--controller firmware runs the image's parameters: no "
                         "--no-feedback or --forward-model")
    if (args.switch_to is None) != (args.at is None):
        raise UsageError("--switch-to and --at go together")
    if args.at is not None and not args.at < args.seconds:
        raise UsageError(f"--at {args.at:g}: must lie within the walk (< --seconds "
                         f"{args.seconds:g})")
    command, commands = _walk_commands(args)
    out_dir(args.out)
    if args.video and not args.out:
        raise UsageError("--video needs --out (the video is made from the saved log)")
    faults = _faults(args.fault) if args.fault else None
    if faults and args.controller == "host":
        raise UsageError("--fault acts on the servo bus: it needs --controller bus or "
                         "firmware")
    if args.controller == "firmware" and (commands or args.switch_to):
        raise UsageError("--controller firmware takes one velocity command (rounded to "
                         "the firmware's mm/s and mrad/s), no course or gait switch yet")
    return Walk(period=period, seconds=args.seconds, terrain=Terrain(args.terrain, args.seed),
                params=params, config=_steppers()[args.stepper], switch_to=args.switch_to,
                switch_at=args.at, command=command, commands=commands,
                controller=args.controller, faults=faults)


def _faults(items):
    """--fault KIND[=VALUE] options as a walk's plain-data faults (hexapod.bus.simbus)."""
    from .bus.simbus import FAULTS
    out = {}
    for item in items:
        kind, _, value = item.partition("=")
        try:
            if kind in ("drop", "corrupt"):
                out[kind] = number(0.0, 1.0)(value)
            elif kind in ("missing", "overheat"):
                out.setdefault(kind, []).append(number(1, 19, integer=True)(value))
            elif kind == "node-silent" and not value:
                out[kind] = True
            else:
                raise UsageError(f"--fault {item}: one of " + ", ".join(
                    f"{k}=RATE" if k in ("drop", "corrupt") else f"{k}=ID" if k in (
                        "missing", "overheat") else k for k in FAULTS))
        except argparse.ArgumentTypeError as e:
            raise UsageError(f"--fault {item}: {e}") from None
    return out


def _walk_commands(args):
    """(command, course) of the walk's --vx/--vy/--yaw-rate or --commands, in the API's
    units; (None, None) for the paper's controller."""
    from .sim.walk import load_course

    given = [v is not None for v in (args.vx, args.vy, args.yaw_rate)]
    if not any(given) and args.commands is None:
        return None, None
    if args.forward_model:
        raise UsageError("--vx/--vy/--yaw-rate/--commands need the inverse kinematics: the "
                         "forward model has no Cartesian trajectory")
    if args.commands is not None:
        if any(given):
            raise UsageError("--commands and --vx/--vy/--yaw-rate exclude each other")
        try:
            course = load_course(args.commands)
        except OSError as e:
            raise UsageError(f"--commands {args.commands}: {e.strerror}") from None
        except ValueError as e:
            raise UsageError(f"--commands {e}") from None
        late = [r for r in course if r[0] >= args.seconds]
        if late:
            raise UsageError(f"--commands {args.commands}: a row at t = {late[0][0]:g} s, "
                             f"after the walk's end (--seconds {args.seconds:g})")
        return None, course
    return (args.vx or 0.0, args.vy or 0.0, math.radians(args.yaw_rate or 0.0)), None


def walk_title(period, terrain, switch_to=None, switch_at=None, command=None,
               commands=None):
    """p, gait name(s), terrain, command: a walk's one-line name in plots and videos."""
    gait = f"p = {period} ({NAMES.get(period, '-')})"
    if switch_to is not None:
        gait += f" -> {switch_to} ({NAMES.get(switch_to, '-')}) at {switch_at:g} s"
    title = f"{gait}, {terrain.kind}" + (f" seed {terrain.seed}" if terrain.kind != "flat"
                                         else "")
    if command is not None:
        title += ", " + command_text(command)
    elif commands is not None:
        title += f", a course of {len(commands)} commands"
    return title


def command_text(c):
    """(vx, vy, yaw_rate) in m/s, m/s, rad/s as the command line writes it."""
    return f"vx {c[0]:+.3g} vy {c[1]:+.3g} m/s, yaw {math.degrees(c[2]):+.3g} deg/s"


def print_metrics(m, commanded=True, file=sys.stdout):
    """The walk's metrics as a table; commanded: a velocity command was set (else the
    velocity "in effect" is the paper's nominal one, stride over stance time)."""
    rows = [("metrics over", f"t = {m['window_s'][0]:.2f} .. {m['window_s'][1]:.2f} s "
                             "(hand-over and settling left out)"),
            ("forward distance", f"{m['forward_distance_m']:.3f} m"),
            ("speed", f"{m['speed_m_s'] * 100:.1f} cm/s"),
            ("lateral deviation", f"{m['lateral_deviation_m'] * 100:+.1f} cm "
                                  f"(max {m['lateral_max_m'] * 100:.1f} cm)"),
            ("heading drift", f"{m['heading_drift_deg']:+.1f} deg"),
            ("body velocity", "vx {:+.1f} vy {:+.1f} cm/s, yaw {:+.2f} deg/s (measured)".format(
                *(v * 100 for v in m["velocity_body_m_s"]), m["yaw_rate_deg_s"])),
            ("", "vx {:+.1f} vy {:+.1f} cm/s, yaw {:+.2f} deg/s ({})".format(
                *(v * 100 for v in m["command_body_m_s"]), m["command_yaw_rate_deg_s"],
                "commanded, mean" if commanded else "no command: the paper's stride over "
                                                    "the stance time")),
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
    if m.get("solver_blowup_s") is not None:
        rows.append(("ODE blow-up", f"at {m['solver_blowup_s']:.2f} s: a foot force or speed "
                                    "no walk makes; what follows is not the robot's"))
    if "bus" in m:
        b = m["bus"]
        master = (f"; master: {b['master_retries']} retries, {b['master_timeouts']} timeouts"
                  if "master_retries" in b else "")
        rows.append(("servo bus", f"{b['frames']} cycles in lockstep, {b['packets']} packets "
                                  f"and {b['bytes_in']:,} bytes in, {b['replies']} replies and "
                                  f"{b['bytes_out']:,} bytes out, {b['dropped']} dropped, "
                                  f"{b['corrupted']} corrupted{master}"))
    for line in m.get("firmware", []):
        rows.append(("firmware" if line is m["firmware"][0] else "", line))
    w = max(len(r[0]) for r in rows)
    for k, v in rows:
        print(f"  {k:<{w}}  {v}", file=file)


def cmd_walk(args):
    from . import plots
    from .sim.walk import Result, run_walk

    w = _walk_from_args(args)
    label = f"p={w.period} {w.terrain.kind}"
    log, m = run_walk(w, progress=None if not args.json else False, label=label)
    if args.out:  # made by _walk_from_args
        Result(w, log, m).save(args.out)
        title = walk_title(w.period, w.terrain, w.switch_to, w.switch_at, w.command,
                           w.commands)
        files = plots.walk_report(log, w.params, m, args.out, title, terrain=w.terrain)
        if args.video:
            files["video"] = os.path.basename(_video(log, w.params, w.terrain, os.path.join(
                args.out, "walk.mp4"), title, quiet=args.json))
    if args.json:
        emit_json("walk", w, m)
        return 0
    print(f"walk: p = {w.period} ({NAMES.get(w.period, '-')}), {w.terrain.kind} ground"
          + (f" (seed {w.terrain.seed})" if w.terrain.kind != "flat" else "")
          + f", {w.seconds:g} s, feedback {'on' if w.params.feedback else 'off'}, "
          + ("forward model" if w.params.model else "inverse kinematics")
          + (", heading hold" if w.params.heading_hold else "")
          + (", levelling" if w.params.level else "")
          + (f", switch to p = {w.switch_to} at {w.switch_at:g} s" if w.switch_to else "")
          + (f", command {command_text(w.command)}" if w.command else "")
          + (f", {len(w.commands)} commands from {args.commands}" if w.commands else "")
          + (", over the servo bus" if w.controller == "bus" else
             ", the firmware in QEMU over the servo bus" if w.controller == "firmware" else "")
          + (f", faults {w.faults}" if w.faults else ""))
    print_metrics(m, commanded=w.command is not None or w.commands is not None)
    if args.out:
        print(f"\nlog, metrics and plots in {args.out}/: log.npz metrics.json "
              + " ".join(files.values()))
    return 0


def _video(log, params, terrain, path, title, quiet=False):
    from tqdm import tqdm

    from .video import render
    with tqdm(total=1, desc="video", unit="frame", disable=quiet or None,
              leave=False) as bar:
        def progress(done, total):
            bar.total = total
            bar.update(done - bar.n)
        return render(log, params, terrain, path, title=title, progress=progress)


def cmd_replay(args):
    from .video import load_log
    try:
        log, params, terrain, meta = load_log(args.log)
    except (OSError, ValueError, KeyError, TypeError) as e:
        raise UsageError(f"{args.log}: {e}") from None
    walk = meta.get("walk", {})
    title = walk_title(walk.get("period", int(log["period"][0])), terrain,
                       walk.get("switch_to"), walk.get("switch_at"), walk.get("command"),
                       walk.get("commands")) + " (replay)"
    out = args.video or os.path.join(args.log if os.path.isdir(args.log)
                                     else os.path.dirname(args.log) or ".", "walk.mp4")
    print(f"video: {_video(log, params, terrain, out, title)}")
    return 0


def _engine(args):
    from .experiments.engine import Engine
    return Engine(workers=args.workers, scheduler=args.scheduler)


def cmd_experiment(args):
    from .experiments.paper import experiment

    names = ["gaits", "ik", "feedback-flat", "feedback-rough", "transition", "steering",
             "adaptive"] \
        if args.name == "all" else [args.name]
    out_dir(args.out)
    results = {}
    with _engine(args) as engine:
        for name in names:
            if not args.json:
                print(f"running {name} ...", file=sys.stderr, flush=True)
            summary, text, fig = experiment(name, engine, seeds=args.seeds,
                                            seconds=args.seconds, outdir=args.out)
            results[name] = {"summary": summary, "figure": fig}
            if not args.json:
                print(text)
                print(f"figure: {fig}\n")
    if args.json:
        emit_json("experiment", {"names": names, "seeds": args.seeds,
                                 "seconds": args.seconds}, results)
    return 0


def cmd_sweep(args):
    from .experiments.config import walk_of
    from .experiments.paired import format_pairs, pair, pair_figure
    from .experiments.sweep import expand, parse_grid, run_sweep

    try:
        grid = parse_grid(args.grid)
        fixed = {"seconds": args.seconds}
        for flag, key in ((args.heading_hold, "heading_hold"), (args.level, "level")):
            if flag and key in grid:
                raise ValueError(f"--{key.replace('_', '-')} and --grid {key}=...: one or "
                                 "the other")
            if flag:
                fixed[key] = 1
        configs = expand(grid, fixed)
        for c in configs:  # every run valid before the first starts
            walk_of(c).params.validate()
    except ValueError as e:
        raise UsageError(str(e)) from None
    if args.pair and args.pair not in grid:
        raise UsageError(f"--pair {args.pair}: not a key of the grid ({', '.join(grid)})")
    out_dir(args.out)
    with _engine(args) as engine:
        res = run_sweep(configs, engine, out=args.out or None)
    pairs = pair(res["runs"], args.pair) if args.pair else None
    fig = None
    if pairs and args.out:
        fig = pair_figure(pairs, os.path.join(args.out, "paired.png"))
    if args.json:
        emit_json("sweep", {"grid": grid, "seconds": args.seconds, "runs": len(configs)},
                  {"runs": [{**r["config"], **r["metrics"]} for r in res["runs"]],
                   "failed": [{**f["config"], "error": f["error"]} for f in res["failed"]],
                   "skipped": res["skipped"], "paired": pairs})
    else:
        print(f"sweep: {len(configs)} runs, {len(res['runs'])} done "
              f"({res['skipped']} found in {args.out}), {len(res['failed'])} failed")
        for f in res["failed"]:
            print(f"  FAILED {f['config']}: {f['error']}")
        if pairs:
            print(format_pairs(pairs))
        if args.out:
            print(f"\nruns in {args.out}/runs.csv and runs.jsonl"
                  + (f", paired plot {fig}" if fig else ""))
    return 1 if res["failed"] else 0


def cmd_emulate(args):
    import signal
    import threading

    from .bus.emulator import Emulator

    if args.link and os.path.lexists(args.link) and not os.path.islink(args.link):
        raise UsageError(f"--link {args.link}: exists and is not a symlink")
    robot = None
    if args.sim:
        from .bus.simbus import SimBus
        from .sim import SimRobot, Terrain
        robot = SimRobot(Params(), Terrain(args.terrain, args.seed))
        em = SimBus(robot, args.protocol, baud=args.baud, pace=args.pace, link=args.link)
    else:
        em = Emulator(args.protocol, args.baud, pace=args.pace, link=args.link)
    print(args.link or em.path, flush=True)
    kind = "RX-28, Protocol 1.0" if args.protocol == 1 else "XM430, Protocol 2.0"
    paced = ", paced" if args.pace else ""
    what = (f"the simulated robot on {args.terrain} ground (19 servos, {kind}, in lockstep: "
            "one control period per goal SYNC_WRITE) and its foot-sensor node"
            if args.sim else f"19 servos ({kind}) and the foot-sensor node (ID 100)")
    print(f"serving {what} at {args.baud} baud{paced} on {em.path}; SIGUSR1 unplugs and "
          "replugs the adapter; Ctrl-C stops", file=sys.stderr, flush=True)
    unplug = threading.Event()
    signal.signal(signal.SIGUSR1, lambda *_: unplug.set())
    signal.signal(signal.SIGTERM, lambda *_: em.stop())
    try:
        em.serve(unplug)
    except KeyboardInterrupt:
        pass
    finally:
        em.stop()
        if robot is not None:
            start, end = em.truth[0]["body"], em.truth[-1]["body"]
            print(f"simulated {em.frames} control cycles ({em.frames * robot.dt:.2f} s): body "
                  f"from ({start[0]:+.3f}, {start[1]:+.3f}) to ({end[0]:+.3f}, {end[1]:+.3f}) m",
                  file=sys.stderr, flush=True)
            robot.close()
    return 0


def _open_bus(args):
    from .bus.master import ServoBus
    return ServoBus(args.port, args.baud, args.protocol, timeout=args.timeout)


def cmd_bus_scan(args):
    from .bus import tables as T
    from .bus.master import BusError

    if args.first > args.last:
        raise UsageError(f"--first {args.first} is above --last {args.last}")
    names = {T.RX28.model: "RX-28", T.XM430.model: "XM430-W350", T.NODE_MODEL: "foot-sensor node"}
    found = 0
    try:
        with _open_bus(args) as bus:
            for ident, model in bus.scan(range(args.first, args.last + 1)):
                found += 1
                shown = f"{model:5d}" if model is not None else "    ?"
                print(f"  ID {ident:3d}  model {shown}  {names.get(model, '')}", flush=True)
    except BusError as e:
        print(f"error: {e} ({found} device(s) found before)", file=sys.stderr)
        return 1
    print(f"{found} device(s) answered on {args.port}")
    return 0


def _say(msg):
    """A line on stderr that cannot fail (the terminal may be gone: SIGHUP)."""
    try:
        print(msg, file=sys.stderr, flush=True)
    except (OSError, ValueError):
        pass


def load_calibration(path, protocol):
    from .bus import calibration
    if not path:
        return calibration.default(protocol)
    try:
        cal = calibration.Calibration.load(path)
    except ValueError as e:
        raise UsageError(f"--calibration {e}") from None
    if cal.protocol != protocol:
        raise UsageError(f"--calibration {path}: written for protocol {cal.protocol}, "
                         f"the bus speaks --protocol {protocol}")
    return cal


def cmd_bus_calibration(args):
    from .bus import calibration
    if os.path.exists(args.file):
        raise UsageError(f"{args.file}: exists; not overwritten")
    try:
        calibration.default(args.protocol).save(args.file)
    except OSError as e:
        raise UsageError(f"{args.file}: cannot write it ({e.strerror})") from None
    print(f"default joint map for protocol {args.protocol} written to {args.file}: set each "
          "joint's servo_id, zero (servo units at joint angle 0), sign and limits (rad)")
    return 0


def cmd_bench(args):
    from . import Controller
    from .bus.master import BusClosed, BusError
    from .bus.robot import BusRobot
    from .bus.signals import StopOnSignal, Stopped
    from .run import run

    cal = load_calibration(args.calibration, args.protocol)
    period = args.period if args.period is not None else GAITS[args.gait]
    try:
        bus = _open_bus(args)
    except BusError as e:
        _say(f"error: {e}")
        return 1
    robot = BusRobot(bus, cal, Params(), realtime=True)
    ctl = Controller(Params(), period)
    steps = int(round(args.seconds / robot.dt))
    code = 0
    with StopOnSignal() as stop:
        try:
            missing = robot.check()
            if missing:
                raise BusError(
                    f"servo(s) {missing} do not answer (protocol {args.protocol}, "
                    f"{args.baud} baud): check power, wiring, IDs, protocol and baud")
            _say(f"torque on (ramp {args.ramp:g} s) ...")
            robot.start(args.ramp)
            t0 = time.monotonic()
            log = run(ctl, robot, steps, progress=None, label=f"bench p={period}")
            el = time.monotonic() - t0
            _say(f"{steps} ticks in {el:.2f} s ({steps / el:.1f} Hz, target {1 / robot.dt:g} "
                 f"Hz); bus: {bus.stats}; targets clamped {robot.clamped} times; sensor "
                 f"readings rejected in {int((log['flags'] & 2 != 0).sum())} ticks"
                 + (f"; servo faults {robot.faults}" if robot.faults else ""))
            if robot.read_failures * 2 > robot.reads:
                _say(f"error: {robot.read_failures} of {robot.reads} servo reads failed")
                code = 1
        except Stopped as e:
            _say(f"\n{e}")
            code = 128 + e.signum
        except BusClosed as e:
            _say(f"error: port lost: {e}")
            code = 1
        except BusError as e:
            _say(f"bus error: {e}")
            code = 1
        finally:
            stop.hold()  # nothing interrupts what follows
            report = robot.close()  # every servo torque off, whatever happened
            bus.close()
            _say(str(report))
            if not report.safe and code == 0:
                code = 1
    return code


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
            from .firmware.model import script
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


_period = number(1, PMAX, integer=True)


class Parser(argparse.ArgumentParser):
    """argparse with one-line errors (the usage is a --help away)."""

    def error(self, message):
        _say(f"{self.prog}: error: {message} (see {self.prog} --help)")
        sys.exit(2)


class Help(argparse.RawDescriptionHelpFormatter):
    """Each option's default after its sentence (where it has one); descriptions kept as
    written."""

    def _get_help_string(self, action):
        h = action.help or ""
        if action.default not in (None, False, argparse.SUPPRESS) and "%(default)" not in h \
                and action.option_strings:
            h += " (default: %(default)s)"
        return h


def build_parser():
    from . import __version__
    ap = Parser(prog="hexapod", description=__doc__, formatter_class=Help)
    ap.add_argument("--version", action="version", version=f"hexapod {__version__}")
    ap.add_argument("--debug", action="store_true",
                    help="show tracebacks (also HEXAPOD_DEBUG=1)")
    sub = ap.add_subparsers(dest="cmd", required=True, parser_class=Parser, metavar="COMMAND")

    def cmd(name, help, func):
        sp = sub.add_parser(name, help=help, description=help[0].upper() + help[1:] + ".",
                            formatter_class=Help)
        sp.set_defaults(func=func)
        return sp

    def json_arg(sp):
        sp.add_argument("--json", action="store_true",
                        help="print {command, version, settings, results} as one JSON "
                             "object instead of the text report (docs/cli.md)")

    def body_args(sp):
        sp.add_argument("--heading-hold", action="store_true",
                        help="hold the heading from the IMU through the yaw-rate command "
                             "(ours, beyond the paper: docs/spec.md section 11)")
        sp.add_argument("--level", action="store_true",
                        help="level the body from the IMU's roll and pitch, through the "
                             "stance legs' heights (ours: docs/spec.md section 11)")

    def engine_args(sp):
        where = sp.add_mutually_exclusive_group()
        where.add_argument("--workers", type=number(1, 1024, integer=True), metavar="N",
                           help="local worker processes (default: one per core)")
        where.add_argument("--scheduler", metavar="ADDRESS",
                           help="a running Dask scheduler, e.g. tcp://host:8786 (workers "
                                "started with `dask worker ADDRESS --nthreads 1`)")

    g = cmd("gaits", "the gait table and diagram of the controller alone, no robot "
                     "(docs/spec.md section 3)", cmd_gaits)
    g.add_argument("--period", type=_period, action="append", metavar="P",
                   help="a CPG period 1..12; repeat the option for several "
                        "(default: 4, 5, 6, 8 and 9)")
    g.add_argument("--steps", type=number(400, MAX_GAIT_STEPS, integer=True), default=3000,
                   help="controller steps from reset, per period")
    g.add_argument("--out", default="out/gaits", help="directory for gaits.png ('' for none)")
    json_arg(g)
    g.add_argument("--pure", action="store_true", help="use the pure-Python reference")

    w = cmd("walk", "a simulated walk on ODE, with its report, plots and video", cmd_walk)
    w.add_argument("--gait", choices=sorted(GAITS), default="tripod",
                   help="the gait, by name (4 tripod, 5 tetrapod, 6 transition, 8 wave-fast, "
                        "9 wave-slow)")
    w.add_argument("--period", type=_period, metavar="P",
                   help="the CPG period 1..12 instead of --gait")
    w.add_argument("--terrain", choices=["flat", "rough", "smooth"], default="flat",
                   help="flat ground; rough: 10 cm blocks 0-3.5 cm high (seeded); smooth: "
                        "heights 0-3.5 cm at 10 cm grid points, linear between (seeded)")
    w.add_argument("--seed", type=number(0, 2**32 - 1, integer=True), default=0,
                   help="the rough or smooth terrain's seed")
    w.add_argument("--seconds", type=number(2.0, MAX_SECONDS), default=10.0,
                   help="length of the walk, s; at least 2 (the first 1.5 s, hand-over "
                        "and settling, are left out of the metrics)")
    w.add_argument("--no-feedback", action="store_true", help="contact-force feedback off")
    w.add_argument("--forward-model", action="store_true",
                   help="the paper's baseline: leg signals straight to joints, no IK")
    body_args(w)
    w.add_argument("--switch-to", type=_period, metavar="P",
                   help="change the gait to this period during the walk (with --at)")
    w.add_argument("--at", type=number(0.0, MAX_SECONDS), metavar="T",
                   help="when --switch-to happens, s from the start")
    w.add_argument("--vx", type=number(-10.0, 10.0), metavar="M_S",
                   help="body velocity command, sideways (m/s, + right); with --vy and "
                        "--yaw-rate (any left out is 0); none of them: the paper's fixed "
                        "stride (docs/spec.md section 10)")
    w.add_argument("--vy", type=number(-10.0, 10.0), metavar="M_S",
                   help="body velocity command, forward (m/s, - backwards)")
    w.add_argument("--yaw-rate", type=number(-573.0, 573.0), metavar="DEG_S",
                   help="turn rate command (deg/s, + to the left)")
    w.add_argument("--commands", metavar="FILE",
                   help="a course: CSV rows t, vx, vy, yaw_rate (s, m/s, m/s, deg/s), each "
                        "command from its time on")
    w.add_argument("--controller", choices=["host", "bus", "firmware"], default="host",
                   help="host: the controller drives the simulation directly; bus: through "
                        "the servo bus (ServoBus and BusRobot over a pseudo-terminal to the "
                        "simulated robot, in lockstep: docs/bus.md); firmware: the firmware "
                        "image in QEMU on that bus (docs/firmware.md)")
    w.add_argument("--fault", action="append", metavar="KIND[=VALUE]",
                   help="with --controller bus or firmware: drop=RATE, corrupt=RATE, "
                        "missing=ID, overheat=ID, node-silent (repeat for several)")
    w.add_argument("--stepper", choices=["world", "quick"], default="world",
                   help="dWorldStep 5 ms (accurate) or QuickStep 5 ms x 100 iterations "
                        "(faster, 1.6 mm more sag; docs/simulation.md)")
    w.add_argument("--out", default="out/walk",
                   help="directory for log.npz, metrics.json and the plots ('' for none)")
    json_arg(w)
    w.add_argument("--video", action="store_true",
                   help="also write walk.mp4 in --out (25 fps, real time), rendered from "
                        "the saved log")

    rp = cmd("replay", "a walk's video, rendered from its saved log", cmd_replay)
    rp.add_argument("log", help="a walk's --out directory, or its log.npz")
    rp.add_argument("--video", metavar="FILE",
                    help="the video to write (default: walk.mp4 beside the log; a .gif "
                         "needs no ffmpeg)")

    e = cmd("experiment", "the paper's section-4 experiments side by side, with figures "
                          "(docs/spec.md section 8)", cmd_experiment)
    e.add_argument("name", choices=["gaits", "ik", "feedback-flat", "feedback-rough",
                                     "transition", "steering", "adaptive", "all"],
                   help="which experiment (steering and adaptive, the body-level feedback: "
                        "ours, beyond the paper)")
    e.add_argument("--seeds", type=number(1, 1000, integer=True), default=20,
                   help="rough-terrain seeds per configuration (paired)")
    e.add_argument("--seconds", type=number(2.0, MAX_SECONDS), default=10.0,
                   help="length of each walk, s")
    e.add_argument("--out", default="out/experiments", help="directory for the figures")
    engine_args(e)
    json_arg(e)

    sw = cmd("sweep", "walks over a grid of settings on Dask, each saved as it finishes "
                      "(a rerun resumes), with paired statistics", cmd_sweep)
    sw.add_argument("--grid", action="append", required=True, metavar="KEY=V1,V2",
                    help="a key and its values (integer ranges as A..B); repeat for more "
                         "keys: every combination runs (docs/cli.md lists the keys)")
    sw.add_argument("--seconds", type=number(2.0, MAX_SECONDS), default=20.0,
                    help="length of each walk, s (unless a --grid seconds=... says)")
    sw.add_argument("--out", default="out/sweep",
                    help="directory for runs.jsonl, runs.csv, failed.jsonl, paired.png "
                         "('' keeps nothing)")
    sw.add_argument("--pair", metavar="KEY",
                    help="per-seed differences of every metric between KEY's values (the "
                         "first is the base), mean, bootstrap 95 %% interval, seeds improved")
    body_args(sw)
    engine_args(sw)
    json_arg(sw)

    em = cmd("emulate", "a virtual servo bus on a pseudo-terminal: 19 servos and the "
                        "foot-sensor node (prints the port's path)", cmd_emulate)
    em.add_argument("--protocol", type=int, choices=[1, 2], default=1,
                    help="Dynamixel protocol: 1 (RX-28 servos) or 2 (XM430)")
    em.add_argument("--baud", type=number(1200, 10_500_000, integer=True), default=1_000_000,
                    help="the wire's bit rate (for --pace)")
    em.add_argument("--pace", action="store_true",
                    help="deliver each reply when a real wire would have")
    em.add_argument("--sim", action="store_true",
                    help="the servos are the simulated robot's joints and the node reports "
                         "its forces and IMU; the simulation advances one control period "
                         "per SYNC_WRITE of goal positions")
    em.add_argument("--terrain", choices=["flat", "rough", "smooth"], default="flat",
                    help="with --sim: the ground")
    em.add_argument("--seed", type=number(0, 2**32 - 1, integer=True), default=0,
                    help="with --sim: the rough or smooth terrain's seed")
    em.add_argument("--link", metavar="PATH",
                    help="also reach the port by this symlink, kept across an unplug "
                         "(SIGUSR1), as udev's /dev/serial/by-id")

    def bus_args(sp):
        sp.add_argument("--port", required=True,
                        help="the serial port (a USB-RS485 adapter, or `hexapod emulate`'s)")
        sp.add_argument("--protocol", type=int, choices=[1, 2], default=1,
                        help="Dynamixel protocol 1 or 2")
        sp.add_argument("--baud", type=number(1200, 10_500_000, integer=True),
                        default=1_000_000, help="bit rate")
        sp.add_argument("--timeout", type=number(0.0, 10.0, lo_open=True), default=0.02,
                        help="s to wait for each reply")

    b = cmd("bus", "servo bus tools: scan, calibration", None)
    bsub = b.add_subparsers(dest="bus_cmd", required=True, parser_class=Parser,
                            metavar="TOOL")
    sc = bsub.add_parser("scan", help="ping every ID in a range and list who answers",
                         formatter_class=Help)
    bus_args(sc)
    sc.add_argument("--first", type=number(0, 252, integer=True), default=0,
                    help="first ID to ping")
    sc.add_argument("--last", type=number(0, 252, integer=True), default=252,
                    help="last ID to ping")
    sc.set_defaults(func=cmd_bus_scan)
    ca = bsub.add_parser("calibration", help="write the default joint map (servo IDs 1-19, "
                                             "centred, the parameter set's limits) to edit",
                         formatter_class=Help)
    ca.add_argument("file", help="the JSON file to write (refuses to overwrite)")
    ca.add_argument("--protocol", type=int, choices=[1, 2], default=1,
                    help="Dynamixel protocol of the servos")
    ca.set_defaults(func=cmd_bus_calibration)

    bn = cmd("bench", "the controller on real servos (or the emulator) at 50 Hz; torque "
                      "off and verified however it ends", cmd_bench)
    bus_args(bn)
    bn.add_argument("--gait", choices=sorted(GAITS), default="tripod", help="the gait")
    bn.add_argument("--period", type=_period, metavar="P",
                    help="the CPG period 1..12 instead of --gait")
    bn.add_argument("--seconds", type=number(0.0, 86400.0, lo_open=True), default=10.0,
                    help="how long to walk, s")
    bn.add_argument("--ramp", type=number(0.0, 60.0), default=1.0,
                    help="s over which the torque limit rises from 0 at the start")
    bn.add_argument("--calibration", metavar="FILE",
                    help="the joint map, JSON (`hexapod bus calibration` writes one; "
                         "default: IDs 1-19, centred)")

    fw = cmd("firmware", "build, size or run (in QEMU) the firmware, from a source "
                         "checkout", cmd_firmware)
    fw.add_argument("action", choices=["build", "size", "run"],
                    help="build the images, print the LPC1752 image's size, or boot the "
                         "mps2-an385 image in QEMU on a scripted walk")
    fw.add_argument("--board", action="append", choices=["lpc1752", "mps2_an385", "host"],
                    help="for build: the board; repeat for several (default: lpc1752)")
    fw.add_argument("--ticks", type=number(1, MAX_FIRMWARE_TICKS, integer=True), default=500,
                    help="for run: scripted control ticks")
    fw.add_argument("--commands", default="t\n",
                    help="for run: what to send on the command channel (docs/firmware.md)")
    return ap


def main(argv=None):
    args = build_parser().parse_args(argv)
    debug = args.debug or os.environ.get("HEXAPOD_DEBUG") == "1"
    prog = f"hexapod {args.cmd}" + (f" {args.bus_cmd}" if args.cmd == "bus" else "")
    try:
        return args.func(args)
    except UsageError as e:
        _say(f"{prog}: error: {e}")
        return 2
    except KeyboardInterrupt:
        _say("interrupted")
        return 130
    except BrokenPipeError:  # `| head`: the reader has all it wanted
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 141
    except Exception as e:
        if debug:
            raise
        _say(f"{prog}: error: {e or type(e).__name__} (--debug shows the traceback)")
        return 1


if __name__ == "__main__":
    sys.exit(main())
