"""The walk's command, course and route options (`hexapod walk`), in the API's units."""

import argparse
import math

from ._args import MAX_SECONDS, UsageError, bounded_number


def route_args(w):
    """walk's options for a route, its obstacles and the pose estimate's outside fix."""
    w.add_argument(
        "--route",
        metavar="X,Y;X,Y",
        help="walk to these waypoints in turn (m, world frame: the start at the origin "
        "facing +y) with the navigator and the pose estimate (ours: docs/spec.md section 14)",
    )
    w.add_argument("--route-file", metavar="FILE", help="the route from a CSV of x, y rows")
    w.add_argument(
        "--obstacles",
        type=bounded_number(0, 1000, integer=True),  # the Terrain says how many it takes
        default=0,
        metavar="N",
        help="N seeded boxes and posts along the route (or straight ahead), never within "
        "0.3 m of the start or a waypoint (ours: docs/spec.md section 14)",
    )
    w.add_argument(
        "--avoid",
        action="store_true",
        help="with a route: turn away from what the six IR sensors see (ours: docs/spec.md "
        "section 14)",
    )
    w.add_argument(
        "--avoid-memory",
        action="store_true",
        help="with --avoid: remember where the IR sensors saw something and walk round it "
        "(ours: docs/spec.md section 14)",
    )
    w.add_argument(
        "--avoid-plan",
        action="store_true",
        help="with --avoid-memory: choose the way round by a plan over what the IR sensors "
        "saw (ours: docs/spec.md section 14)",
    )
    w.add_argument(
        "--known-obstacles",
        action="store_true",
        help="with --avoid-memory: give it the obstacles' outlines as a map before the walk, "
        "as a floor plan would (ours: docs/spec.md section 14)",
    )
    w.add_argument(
        "--crab",
        action="store_true",
        help="with a route: keep the heading it began with and walk to each waypoint "
        "forwards, sideways or backwards, never turning (ours: docs/spec.md section 14)",
    )
    w.add_argument(
        "--pose-fix",
        type=bounded_number(0.02, MAX_SECONDS),
        metavar="S",
        help="every S s the pose estimate gets the simulation's truth as an outside fix "
        "(as motion capture would give it)",
    )
    w.add_argument(
        "--pose-stride",
        type=stride_pair,
        default=(1.0, 1.0),
        metavar="X,Y",
        help="the odometry's calibration: the share of the commanded stride the ground "
        "takes sideways and forwards, each in (0, 2] (default 1,1; tools/fit_odometry.py "
        "fits it: docs/simulation.md)",
    )


def stride_pair(text):
    """--pose-stride's X,Y: two numbers in (0, 2]."""
    try:
        x, y = (float(v) for v in text.split(","))
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r}: two numbers X,Y expected") from None
    if not (0.0 < x <= 2.0 and 0.0 < y <= 2.0):
        raise argparse.ArgumentTypeError(f"{text!r}: each must be in (0, 2]")
    return x, y


def walk_route(args):
    """The walk's --route or --route-file, or None; UsageError for a malformed one."""
    from ..walks import load_route, parse_route

    if args.route is not None and args.route_file is not None:
        raise UsageError("--route and --route-file exclude each other")
    try:
        if args.route is not None:
            return parse_route(args.route)
        return load_route(args.route_file) if args.route_file is not None else None
    except OSError as e:
        raise UsageError(f"--route-file {args.route_file}: {e.strerror}") from None
    except ValueError as e:
        raise UsageError(
            f"--route {e}" if args.route is not None else f"--route-file {e}"
        ) from None


def walk_commands(args):
    """(command, course) of the walk's --vx/--vy/--yaw-rate or --course, in the API's
    units; (None, None) for the paper's controller."""
    from ..walks import load_course

    given = [v is not None for v in (args.vx, args.vy, args.yaw_rate)]
    if not any(given) and args.course is None:
        return None, None
    if args.forward_model:
        raise UsageError(
            "--vx/--vy/--yaw-rate/--course need the inverse kinematics: the "
            "forward model has no Cartesian trajectory"
        )
    if args.course is None:
        return (args.vx or 0.0, args.vy or 0.0, math.radians(args.yaw_rate or 0.0)), None
    if any(given):
        raise UsageError("--course and --vx/--vy/--yaw-rate exclude each other")
    try:
        course = load_course(args.course)
    except OSError as e:
        raise UsageError(f"--course {args.course}: {e.strerror}") from None
    except ValueError as e:
        raise UsageError(f"--course {e}") from None
    late = [r for r in course if r[0] >= args.seconds]
    if late:
        raise UsageError(
            f"--course {args.course}: a row at t = {late[0][0]:g} s, "
            f"after the walk's end (--seconds {args.seconds:g})"
        )
    return None, course
