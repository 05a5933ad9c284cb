"""`hexapod firmware build|size|run`: the firmware, from a source checkout."""

import sys

from ._args import add_command, bounded_number

MAX_FIRMWARE_TICKS = 100_000


def add_parser(sub):
    fw = add_command(
        sub,
        "firmware",
        "build, size or run (in QEMU) the firmware, from a source checkout",
        cmd_firmware,
    )
    fw.add_argument(
        "action",
        choices=["build", "size", "run"],
        help="build the images, print the LPC1752 image's size, or boot the "
        "mps2-an385 image in QEMU on a scripted walk",
    )
    fw.add_argument(
        "--board",
        action="append",
        choices=["lpc1752", "mps2_an385", "host"],
        help="for build: the board; repeat for several (default: lpc1752)",
    )
    fw.add_argument(
        "--ticks",
        type=bounded_number(1, MAX_FIRMWARE_TICKS, integer=True),
        default=500,
        help="for run: scripted control ticks",
    )
    fw.add_argument(
        "--commands",
        default="t",
        help="for run: what to send on the command channel, lines of commands "
        "(docs/firmware.md; a last line without its newline is ended)",
    )


def cmd_firmware(args):
    from .. import firmware as fw

    try:
        if args.action == "build":
            for board in args.board or ["lpc1752"]:
                print(f"{board}: {fw.build(board)}")
        elif args.action == "size":
            elf = fw.build("lpc1752")
            s = fw.size(elf)
            print(
                f"LPC1752 image {elf}: flash {s.flash} B of {fw.FLASH_BYTES} "
                f"({100 * s.flash / fw.FLASH_BYTES:.1f} %), RAM {s.ram} B of "
                f"{fw.RAM_BYTES} ({100 * s.ram / fw.RAM_BYTES:.1f} %; the rest is stack)"
            )
        else:  # run: the mps2 build in QEMU on a scripted walk
            import numpy as np

            from ..firmware.mirror import script
            from ..params import Params

            commands = args.commands if args.commands.endswith("\n") else args.commands + "\n"
            elf = fw.build("mps2_an385", ticks=args.ticks)
            r = fw.run_qemu(elf, script(np.full((args.ticks, 6), Params().leg_load)), commands)
            print(r.telemetry, end="")
            print(f"{len(r.bus)} bytes on the bus; QEMU exit status {r.returncode}")
    except fw.FirmwareError as e:
        print(f"error: {e}", file=sys.stderr)
        return 1
    return 0
