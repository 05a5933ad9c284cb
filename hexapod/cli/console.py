"""`hexapod console`: the simulated robot walking live in the browser (viser; the
`console` extra), driven from sliders, switches and clicks (docs/logs.md, "The
console")."""

from ._args import (
    UsageError,
    add_command,
    bounded_number,
    gait_args,
    period_of,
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
        choices=["host", "bus"],
        default="host",
        help="host: the controller drives the simulation; bus: over the emulated servo bus",
    )
    gait_args(c, help="the gait to start with")
    terrain_args(c)
    c.add_argument(
        "--obstacles",
        type=bounded_number(0, 1000, integer=True),  # the Terrain says how many it takes
        default=0,
        metavar="N",
        help="N seeded boxes and posts straight ahead (docs/spec.md section 14)",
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
    from ..console.server import Console
    from ..console.session import Session
    from ..sim.terrain import Terrain

    try:
        terrain = Terrain(args.terrain, args.seed, obstacles=args.obstacles)
    except ValueError as e:
        raise UsageError(str(e)) from None
    session = Session(period_of(args), terrain, controller=args.controller)
    try:
        try:
            console = Console(session, args.host, args.port, args.out)
        except OSError as e:
            raise UsageError(
                f"cannot serve on {args.host}:{args.port}: {e.strerror or e}"
            ) from None
        stderr_line(f"console: {console.url} (Ctrl-C ends it)")
        stats = console.run(args.seconds)
    finally:
        session.close()
    stderr_line(
        f"served {stats.wall_s:.1f} s: {stats.steps} steps (real time "
        f"x{stats.real_time_factor:.2f}), {stats.frames_per_s:.1f} scene frames/s"
    )
    return 0
