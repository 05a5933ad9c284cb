"""`hexapod urdf`: the robot's URDF, generated from its parameters and the simulation's
model (docs/logs.md, "The URDF")."""

from ._args import add_command, file_in_a_directory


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
    with open(file_in_a_directory("--out", args.out), "w") as f:
        f.write(text)
    print(f"URDF: {args.out}")
    return 0
