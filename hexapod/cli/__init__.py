"""hexapod: the adaptive locomotion controller of Chen et al. 2014, its simulation, its
servo bus and its firmware.

  walk, replay        a simulated walk (report, plots, video) and its video again
  course              the paper's outdoor course, walked with each choice of gait
  experiment, sweep   the paper's experiments and ours; walks over a grid of settings
  gaits               the controller's gait table
  emulate, bus, bench the servo bus: a virtual one, tools, the controller on servos
  firmware            build, size, or run in QEMU
  urdf, console       the robot's URDF; the robot live in the browser

Every argument and input file is checked before any work starts; a bad one ends the
command with one line naming it and exit status 2. Other failures print one line and
exit 1; --debug (or HEXAPOD_DEBUG=1) shows the traceback instead."""

import os
import signal
import sys
from importlib import import_module

from ..bus.signals import Stopped, record, stopping, take
from ._args import DefaultsHelpFormatter, OneLineErrorParser, UsageError, stderr_line

# command -> its module in this package (each: add_parser(sub), one cmd_* function per
# command). A module imports the library only when its command runs, so --help is cheap.
COMMANDS = {
    "gaits": "gaits",
    "walk": "walk",
    "course": "course",
    "replay": "replay",
    "experiment": "experiment",
    "sweep": "sweep",
    "emulate": "emulate",
    "bus": "bus",
    "bench": "bench",
    "firmware": "firmware",
    "urdf": "urdf",
    "console": "console",
}


def build_parser():
    from .. import __version__

    ap = OneLineErrorParser(
        prog="hexapod", description=__doc__, formatter_class=DefaultsHelpFormatter
    )
    ap.add_argument("--version", action="version", version=f"hexapod {__version__}")
    ap.add_argument("--debug", action="store_true", help="show tracebacks (also HEXAPOD_DEBUG=1)")
    sub = ap.add_subparsers(
        dest="cmd", required=True, parser_class=OneLineErrorParser, metavar="COMMAND"
    )
    for module in COMMANDS.values():
        import_module(f".{module}", __name__).add_parser(sub)
    return ap


def _stop(signum, frame):
    record(signum)  # in case this exception is lost (hexapod.bus.signals)
    raise stopping(signum)


def main(argv=None):
    """The `hexapod` command; returns its exit status."""
    args = build_parser().parse_args(argv)
    debug = args.debug or os.environ.get("HEXAPOD_DEBUG") == "1"
    prog = f"hexapod {args.cmd}" + (f" {args.bus_cmd}" if args.cmd == "bus" else "")
    # SIGTERM and SIGHUP end a command as Ctrl-C does, through every `finally` on the way
    # (QEMU, the emulator, a sweep's cluster: nothing is left running); one whose
    # exception Python swallowed is acted on at the next wait or at the end
    take()  # none left from an earlier call in this process
    for s in (signal.SIGINT, signal.SIGTERM, signal.SIGHUP):
        signal.signal(s, _stop)
    try:
        status = args.func(args)
        lost = take()  # a signal whose exception was swallowed on the way
        if lost is not None:
            raise stopping(lost)
        return status
    except UsageError as e:
        stderr_line(f"{prog}: error: {e}")
        return 2
    except KeyboardInterrupt:
        stderr_line("interrupted")
        return 130
    except Stopped as e:
        stderr_line(f"{prog}: {e}")
        return 128 + e.signum
    except BrokenPipeError:  # `| head`: the reader has all it wanted
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 141
    except Exception as e:
        if debug:
            raise
        stderr_line(f"{prog}: error: {e or type(e).__name__} (--debug shows the traceback)")
        return 1


def run():
    """The `hexapod` program: main(), and then no signal is acted on any more. One SIGINT
    was seen (strace, 2 of 40 walks) to raise KeyboardInterrupt a second time after main
    had handled it and said "interrupted", while Python shut down: the process then
    ended by SIGINT (-2) instead of with its status. The command's outcome is decided
    once main returns."""
    try:
        status = main()
    except KeyboardInterrupt:  # the second one, raised while main said the first
        status = 130
    for s in (signal.SIGINT, signal.SIGTERM, signal.SIGHUP):
        signal.signal(s, signal.SIG_IGN)
    return status
