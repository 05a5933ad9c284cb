"""`hexapod urdf`: the robot's URDF, generated from its parameters and the simulation's
model (docs/logs.md, "The URDF")."""

import os

from ._args import UsageError, add_command


def add_parser(sub):
    u = add_command(
        sub,
        "urdf",
        "the robot's URDF (links, the 19 joints, masses, inertias, collision shapes, sensor "
        "frames), generated from the simulation's model (docs/logs.md)",
        cmd_urdf,
    )
    u.add_argument("--out", metavar="FILE", help="write it here (default: standard output)")


def cmd_urdf(args):
    from ..sim.urdf import urdf

    text = urdf()
    if not args.out:
        print(text, end="")
        return 0
    folder = os.path.dirname(args.out)
    if folder and not os.path.isdir(folder):
        raise UsageError(f"--out {args.out}: no such directory {folder}")
    with open(args.out, "w") as f:
        f.write(text)
    print(f"URDF: {args.out}")
    return 0
