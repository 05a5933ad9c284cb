"""`hexapod console`: the robot walking live in the browser (viser; the `console` extra),
simulated or on real servos, driven from sliders, switches and clicks (docs/logs.md, "The
console")."""

from ._args import (
    UsageError,
    add_command,
    baud_arg,
    body_args,
    bounded_number,
    gait_args,
    period_of,
    protocol_arg,
    stderr_line,
    terrain_args,
)


def add_parser(sub):
    c = add_command(
        sub,
        "console",
        "the simulated robot walking live in the browser: velocity, gait, feedback switches, "
        "waypoints by clicking, live plots, save as a walk (docs/logs.md)",
        cmd_console,
    )
    c.add_argument(
        "--port", type=bounded_number(1024, 65535, integer=True), default=8080, help="the port"
    )
    c.add_argument(
        "--host",
        default="127.0.0.1",
        help="the address to serve on: this machine only unless you say otherwise (a "
        "console that moves a robot must not be open to the network by accident)",
    )
    c.add_argument(
        "--controller",
        choices=["host", "bus", "firmware"],
        default="host",
        help="host: the controller drives the simulation; bus: over the emulated servo bus; "
        "firmware: the firmware image in QEMU on that bus, its goals checked against the "
        "core's at every step (its switches are built in: set them here)",
    )
    gait_args(c, help="the gait to start with")
    body_args(c)
    terrain_args(c)
    c.add_argument(
        "--obstacles",
        type=bounded_number(0, 1000, integer=True),  # the Terrain says how many it takes
        default=0,
        metavar="N",
        help="N seeded boxes and posts straight ahead (docs/spec.md section 14)",
    )
    c.add_argument(
        "--servos",
        metavar="PORT",
        help="drive a real robot's servos on this serial port instead of the simulation "
        "(or `hexapod emulate`'s): every servo must answer, the torque ramps up, and it "
        "is off and read back however the console ends; with no browser it stands",
    )
    protocol_arg(c, help="the servos' Dynamixel protocol (with --servos)")
    baud_arg(c, help="the servos' bit rate (with --servos)")
    c.add_argument(
        "--calibration", metavar="FILE", help="the servos' joint map (with --servos; as bench)"
    )
    c.add_argument(
        "--ramp",
        type=bounded_number(0.0, 60.0),
        default=1.0,
        help="s over which the servos' torque limit rises (with --servos)",
    )
    c.add_argument("--out", default="out/console", help="where 'save as a walk' writes")
    c.add_argument(
        "--seconds",
        type=bounded_number(0.0, 86400.0, lo_open=True),
        help="stop after this long (wall time); default: until Ctrl-C",
    )


def cmd_console(args):
    try:
        import viser  # noqa: F401
    except ImportError:
        raise UsageError("the console needs viser: pip install 'hexapod[console]'") from None
    from ..bus.master import BusError, ServoBus
    from ..bus.signals import StopOnSignal, Stopped
    from ..console.session import Session
    from ..firmware import FirmwareError
    from ..params import Params
    from ..sim.terrain import Terrain
    from .bench import load_calibration

    try:
        terrain = Terrain(args.terrain, args.seed, obstacles=args.obstacles)
    except ValueError as e:
        raise UsageError(str(e)) from None
    if args.servos and args.controller != "host":
        raise UsageError("--servos drives the servos itself: leave --controller out")
    servos = None
    if args.servos:
        cal = load_calibration(args.calibration, args.protocol)
        try:
            servos = (ServoBus(args.servos, args.baud, args.protocol), cal, args.ramp)
        except BusError as e:
            stderr_line(f"error: {e}")
            return 1
    with StopOnSignal() as stop:  # as the bench: nothing interrupts the torque-off
        session = None
        try:
            kind = "servos" if servos else args.controller
            params = Params(heading_hold=args.heading_hold, level=args.level, incline=args.incline)
            session = Session(period_of(args), terrain, params, controller=kind, servos=servos)
            stats = _serve(session, args)
        except Stopped as e:
            stderr_line(f"hexapod console: {e}")
            return 128 + e.signum
        except BusError as e:
            stderr_line(f"bus error: {e}")
            return 1
        except FirmwareError as e:
            stderr_line(f"firmware error: {e}")
            return 1
        finally:
            stop.hold()
            if session is not None:
                session.close()
                if session.torque is not None:
                    stderr_line(str(session.torque))
            elif servos is not None:
                servos[0].close()
    if not stats.steps:
        stderr_line("served: no browser came, so no step was walked")
    else:
        stderr_line(
            f"walked {stats.wall_s:.1f} s: {stats.steps} steps (real time "
            f"x{stats.real_time_factor:.2f}), {stats.frames_per_s:.1f} scene frames/s"
        )
    return 0


def _serve(session, args):
    from ..console.server import Console

    try:
        console = Console(session, args.host, args.port, args.out)
    except OSError as e:
        raise UsageError(f"cannot serve on {args.host}:{args.port}: {e.strerror or e}") from None
    stderr_line(f"console: {console.url} (Ctrl-C ends it)")
    return console.run(args.seconds)
