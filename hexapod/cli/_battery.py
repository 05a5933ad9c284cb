"""The battery's options, for `walk` and `emulate` (docs/power.md)."""

from ._args import UsageError, bounded_number


def battery_args(sp, prefix="", guard=False):
    """--battery, --battery-soc; with guard, --power-guard (the walk's)."""
    sp.add_argument(
        "--battery",
        action="store_true",
        help=prefix + "the servos on a 4S LiPo pack that sags under load: their torque "
        "follows its voltage, below 7 V a servo browns out; on the bus their present "
        "voltage and input voltage error follow it (ours: docs/power.md)",
    )
    sp.add_argument(
        "--battery-soc",
        type=bounded_number(0.0, 1.0),
        default=1.0,
        metavar="X",
        help="the pack's state of charge at the start, 0..1 (with --battery)",
    )
    if guard:
        sp.add_argument(
            "--power-guard",
            action="store_true",
            help="with --battery: under 3.6 V a cell the slow wave gait, under 3.4 V (or a "
            "servo lost) a controlled sit-down, then every servo's torque off (ours: "
            "docs/power.md)",
        )


def check_battery(args):
    if args.battery_soc != 1.0 and not args.battery:
        raise UsageError("--battery-soc sets the pack of --battery")
