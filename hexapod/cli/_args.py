"""What every command shares: one-line usage errors, bounded numbers, the output
directory made before any work, the parser and help formatter, shared option groups, and
the one JSON shape of --json (docs/cli.md)."""

import argparse
import json
import math
import os
import re
import sys
from contextlib import contextmanager

from ..params import GAITS, PMAX
from ..sim.terrain import KINDS

# a walk's length, s: hexapod.walks' MIN_MEASURED_S and MAX_SECONDS (tests/test_cli.py holds
# them equal), here so that --help imports no simulation
MIN_SECONDS, MAX_SECONDS = 2.0, 3600.0


NEGATIVE_NUMBER = re.compile(r"^-(\d+\.?\d*|\.\d+)([eE][-+]?\d+)?$|^-(inf|nan)$", re.I)


class UsageError(Exception):
    """A bad argument or input file: one line, exit status 2."""


def stderr_line(msg):
    """A line on stderr that cannot fail (the terminal may be gone: SIGHUP)."""
    try:
        print(msg, file=sys.stderr, flush=True)
    except (OSError, ValueError):
        pass


def bounded_number(lo=None, hi=None, integer=False, lo_open=False):
    """An argparse type: a finite number (an integer if asked) within [lo, hi] ((lo, hi]
    with lo_open), with an error that names the range."""
    kind = "an integer" if integer else "a number"
    f = "{:d}".format if integer else "{:g}".format
    rng = (
        f" in {'(' if lo_open else '['}{f(lo)}, {f(hi)}]"
        if lo is not None and hi is not None
        else f" > {f(lo)}"
        if lo_open
        else f" >= {f(lo)}"
        if lo is not None
        else ""
    )

    def parse(text):
        try:
            v = int(text) if integer else float(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"{text!r} is not {kind}{rng}") from None
        if (
            not math.isfinite(v)
            or (lo is not None and (v <= lo if lo_open else v < lo))
            or (hi is not None and v > hi)
        ):
            raise argparse.ArgumentTypeError(f"{text} is out of range: {kind}{rng}")
        return v

    return parse


period_number = bounded_number(1, PMAX, integer=True)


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


def file_in_a_directory(option, path):
    """A file option's path whose directory exists (checked before any work), or a
    UsageError naming the option."""
    folder = os.path.dirname(os.path.abspath(path))
    if not os.path.isdir(folder):
        raise UsageError(f"{option} {path}: no such directory {os.path.dirname(path)}")
    return path


def emit_json(command, settings, results):
    """Print the one JSON shape of every --json output (docs/cli.md)."""
    from .. import __version__
    from ..loop import jsonable

    print(
        json.dumps(
            {"command": command, "version": __version__, "settings": settings, "results": results},
            default=jsonable,
        )
    )


class OneLineErrorParser(argparse.ArgumentParser):
    """argparse with one-line errors (the usage is a --help away), and negative numbers in
    any notation taken as values: argparse's own test knows -5 and -0.05 but reads
    `--vy -5e-2` as a second option."""

    def __init__(self, *args, **kwargs):
        super().__init__(*args, **kwargs)
        self._negative_number_matcher = NEGATIVE_NUMBER

    def error(self, message):
        stderr_line(f"{self.prog}: error: {message} (see {self.prog} --help)")
        sys.exit(2)


class DefaultsHelpFormatter(argparse.RawDescriptionHelpFormatter):
    """Each option's default after its sentence (where it has one); descriptions kept as
    written."""

    def _get_help_string(self, action):
        h = action.help or ""
        if (
            action.default not in (None, False, argparse.SUPPRESS)
            and "%(default)" not in h
            and action.option_strings
        ):
            h += " (default: %(default)s)"
        return h


def add_command(sub, name, help, func):
    """A subcommand parser whose description is its help as a sentence."""
    sp = sub.add_parser(
        name,
        help=help,
        description=help[0].upper() + help[1:] + ".",
        formatter_class=DefaultsHelpFormatter,
    )
    sp.set_defaults(func=func)
    return sp


def gait_args(
    sp, help="the gait, by name (4 tripod, 5 tetrapod, 6 transition, 8 wave-fast, 9 wave-slow)"
):
    sp.add_argument("--gait", choices=sorted(GAITS), default="tripod", help=help)
    sp.add_argument(
        "--period", type=period_number, metavar="P", help="the CPG period 1..12 instead of --gait"
    )


def period_of(args):
    """The CPG period of --gait or --period."""
    return args.period if args.period is not None else GAITS[args.gait]


def terrain_args(sp, prefix=""):
    """--terrain and --seed; `prefix` says when they apply."""
    sp.add_argument(
        "--terrain",
        choices=list(KINDS),
        default="flat",
        help=prefix + "rough: 10 cm blocks 0-3.5 cm high; smooth: a surface as high; the "
        "paper's outdoor surfaces, a slope, its course (docs/spec.md sections 12, 15)",
    )
    sp.add_argument(
        "--seed",
        type=bounded_number(0, 2**32 - 1, integer=True),
        default=0,
        help=prefix + "the terrain's seed (its blocks, heights or bumps)",
    )


def json_arg(sp):
    sp.add_argument(
        "--json",
        action="store_true",
        help="print {command, version, settings, results} as one JSON "
        "object instead of the text report (docs/cli.md)",
    )


def body_args(sp):
    sp.add_argument(
        "--heading-hold",
        action="store_true",
        help="hold the heading from the IMU through the yaw-rate command "
        "(ours, beyond the paper: docs/spec.md section 11)",
    )
    sp.add_argument(
        "--level",
        action="store_true",
        help="level the body from the IMU's roll and pitch, through the "
        "stance legs' heights (ours: docs/spec.md section 11)",
    )
    sp.add_argument(
        "--incline",
        action="store_true",
        help="on a slope, shift the body uphill over the feet: the inclination posture "
        "(ours: docs/spec.md section 15)",
    )


def engine_args(sp):
    where = sp.add_mutually_exclusive_group()
    where.add_argument(
        "--workers",
        type=bounded_number(1, 1024, integer=True),
        metavar="N",
        help="local worker processes (default: one per core)",
    )
    where.add_argument(
        "--scheduler",
        metavar="ADDRESS",
        help="a running Dask scheduler, e.g. tcp://host:8786 (workers "
        "started with `dask worker ADDRESS --nthreads 1`)",
    )


@contextmanager
def engine_of(args):
    """The experiment engine of --workers or --scheduler (hexapod.experiments.engine), for
    a `with` block; a scheduler that does not answer is a UsageError (exit 2)."""
    from ..experiments.engine import Engine, SchedulerUnreachable

    try:
        engine = Engine(workers=args.workers, scheduler=args.scheduler).__enter__()
    except SchedulerUnreachable as e:
        raise UsageError(f"--scheduler {args.scheduler}: {e}") from None
    try:
        yield engine
    except BaseException:
        engine.close(abandon=True)  # the runs in flight are not wanted: no waiting for them
        raise
    engine.close()


def protocol_arg(sp, help="Dynamixel protocol 1 or 2"):
    sp.add_argument("--protocol", type=int, choices=[1, 2], default=1, help=help)


def baud_arg(sp, help="bit rate"):
    sp.add_argument(
        "--baud", type=bounded_number(1200, 10_500_000, integer=True), default=1_000_000, help=help
    )
