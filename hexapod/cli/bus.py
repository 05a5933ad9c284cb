"""`hexapod bus scan|calibration`: who answers on a bus; the default joint map to edit."""

import os
import sys

from ._args import (
    DefaultsHelpFormatter,
    OneLineErrorParser,
    UsageError,
    add_command,
    baud_arg,
    bounded_number,
    protocol_arg,
)


def port_args(sp):
    """The options of a command that opens a serial port."""
    sp.add_argument(
        "--port",
        required=True,
        help="the serial port (a USB-RS485 adapter, or `hexapod emulate`'s)",
    )
    protocol_arg(sp)
    baud_arg(sp)
    sp.add_argument(
        "--timeout",
        type=bounded_number(0.0, 10.0, lo_open=True),
        default=0.02,
        help="s to wait for each reply",
    )


def open_bus(args):
    from ..bus.master import ServoBus

    return ServoBus(args.port, args.baud, args.protocol, timeout=args.timeout)


def add_parser(sub):
    b = add_command(sub, "bus", "servo bus tools: scan, calibration", None)
    tools = b.add_subparsers(
        dest="bus_cmd", required=True, parser_class=OneLineErrorParser, metavar="TOOL"
    )
    sc = tools.add_parser(
        "scan",
        help="ping every ID in a range and list who answers",
        formatter_class=DefaultsHelpFormatter,
    )
    port_args(sc)
    sc.add_argument(
        "--first", type=bounded_number(0, 252, integer=True), default=0, help="first ID to ping"
    )
    sc.add_argument(
        "--last", type=bounded_number(0, 252, integer=True), default=252, help="last ID to ping"
    )
    sc.set_defaults(func=cmd_bus_scan)
    ca = tools.add_parser(
        "calibration",
        help="write the default joint map (servo IDs 1-19, "
        "centred, the parameter set's limits) to edit",
        formatter_class=DefaultsHelpFormatter,
    )
    ca.add_argument("file", help="the JSON file to write (refuses to overwrite)")
    protocol_arg(ca, "Dynamixel protocol of the servos")
    ca.set_defaults(func=cmd_bus_calibration)


def cmd_bus_scan(args):
    from ..bus import tables
    from ..bus.master import BusError

    if args.first > args.last:
        raise UsageError(f"--first {args.first} is above --last {args.last}")
    names = {
        tables.RX28.model: "RX-28",
        tables.XM430.model: "XM430-W350",
        tables.NODE_MODEL: "foot-sensor node",
    }
    found = 0
    try:
        with open_bus(args) as bus:
            for ident, model in bus.scan(range(args.first, args.last + 1)):
                found += 1
                shown = f"{model:5d}" if model is not None else "    ?"
                print(f"  ID {ident:3d}  model {shown}  {names.get(model, '')}", flush=True)
    except BusError as e:
        print(f"error: {e} ({found} device(s) found before)", file=sys.stderr)
        return 1
    print(f"{found} device(s) answered on {args.port}")
    return 0


def cmd_bus_calibration(args):
    from ..bus import calibration

    if os.path.exists(args.file):
        raise UsageError(f"{args.file}: exists; not overwritten")
    try:
        calibration.default(args.protocol).save(args.file)
    except OSError as e:
        raise UsageError(f"{args.file}: cannot write it ({e.strerror})") from None
    print(
        f"default joint map for protocol {args.protocol} written to {args.file}: set each "
        "joint's servo_id, zero (servo units at joint angle 0), sign and limits (rad)"
    )
    return 0
