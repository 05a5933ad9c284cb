"""`hexapod bench`: the controller on real servos (or the emulator) at 50 Hz, torque off
and verified however it ends (the sequence is hexapod.bus.bench.run_bench)."""

from ._args import (
    UsageError,
    add_command,
    bounded_number,
    file_in_a_directory,
    gait_args,
    period_of,
    stderr_line,
)
from .bus import open_bus, port_args


def add_parser(sub):
    bn = add_command(
        sub,
        "bench",
        "the controller on real servos (or the emulator) at 50 Hz; "
        "torque off and verified however it ends",
        cmd_bench,
    )
    port_args(bn)
    gait_args(bn, help="the gait")
    bn.add_argument(
        "--seconds",
        type=bounded_number(0.0, 86400.0, lo_open=True),
        default=10.0,
        help="how long to walk, s",
    )
    bn.add_argument(
        "--ramp",
        type=bounded_number(0.0, 60.0),
        default=1.0,
        help="s over which the torque limit rises from 0 at the start",
    )
    bn.add_argument(
        "--log",
        metavar="FILE",
        help="write what was walked (joints, forces, IMU, the controller, the bus's counts) "
        "here as MCAP, however the run ends (docs/logs.md)",
    )
    bn.add_argument(
        "--calibration",
        metavar="FILE",
        help="the joint map, JSON (`hexapod bus calibration` writes one; "
        "default: IDs 1-19, centred)",
    )


def load_calibration(path, protocol):
    """The joint map of --calibration (or the default one); UsageError for a bad file or
    one written for the other protocol."""
    from ..bus import calibration

    if not path:
        return calibration.default(protocol)
    try:
        cal = calibration.Calibration.load(path)
    except ValueError as e:
        raise UsageError(f"--calibration {e}") from None
    if cal.protocol != protocol:
        raise UsageError(
            f"--calibration {path}: written for protocol {cal.protocol}, "
            f"the bus speaks --protocol {protocol}"
        )
    return cal


def cmd_bench(args):
    from ..bus.bench import run_bench
    from ..bus.master import BusError

    cal = load_calibration(args.calibration, args.protocol)
    if args.log:
        file_in_a_directory("--log", args.log)
    try:
        bus = open_bus(args)
    except BusError as e:
        stderr_line(f"error: {e}")
        return 1
    report = run_bench(
        bus, cal, period_of(args), args.seconds, args.ramp, say=stderr_line, log_path=args.log
    )
    return report.exit_code
