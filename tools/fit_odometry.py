"""Fit the pose estimate's odometry calibration (Params.pose_stride_x, _y; ours,
docs/spec.md section 14) on routes walked on one terrain with the pose estimate alone,
against the simulation's truth (hexapod.sim.metrics.stride_fit). Prints each walk's own
fit, the fit of all of them, and each walk's end error before and after it (the after is
on the fitting walks: judge it on other seeds, e.g. with `hexapod sweep`). On a robot the
truth would be a measured route or motion capture. Run by hand, e.g.
`python tools/fit_odometry.py --terrain smooth --seeds 401..405` (a minute on 2 cores);
the outdoor course as `hexapod course` walks it: `--terrain course --turning --period 4
--auto-gait --seconds 600`."""

import argparse
import math
from concurrent.futures import ProcessPoolExecutor
from functools import partial

from hexapod import Params
from hexapod.experiments.sweep import parse_grid
from hexapod.sim import Terrain
from hexapod.sim.metrics import stride_fit, stride_parts
from hexapod.sim.regions import course_route
from hexapod.walks import Walk, parse_route, run_walk

ROUTE = "0,1.5;1.5,1.5;1.5,3"  # issue 22's three waypoints


def walk(seed, args, route):
    """The log of one route walk on its own pose estimate."""
    par = Params(
        pose=True, nav=True, nav_crab=not args.turning, level=args.level, auto_gait=args.auto_gait
    )
    w = Walk(
        period=args.period,
        seconds=args.seconds,
        terrain=Terrain(args.terrain, seed),
        params=par,
        route=route,
        end_with_route=True,
    )
    log, _ = run_walk(w)
    return log


def end_error(log, stride):
    """The end's position error (m) had the walk been estimated with `stride`: its steps
    rescaled in the body frame (the path walked stays the one walked)."""
    part_x, part_y, body = stride_parts(log)
    return math.hypot(*(stride[0] * part_x[-1] + stride[1] * part_y[-1] - body[-1]))


def seeds(text):
    return parse_grid([f"seed={text}"])["seed"]


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--terrain", default="smooth")
    ap.add_argument("--seeds", type=seeds, default=seeds("401..405"), help="A..B")
    ap.add_argument("--period", type=int, default=5)
    ap.add_argument("--route", help=f"X,Y;X,Y (default {ROUTE}; on the course its own)")
    ap.add_argument("--turning", action="store_true", help="the turning navigator, not crabbing")
    ap.add_argument("--level", action="store_true")
    ap.add_argument("--auto-gait", action="store_true", help="the gait chosen by the ground")
    ap.add_argument("--seconds", type=float, default=150.0)
    args = ap.parse_args()
    if args.route is None and args.terrain == "course":
        route = course_route()
    else:
        route = parse_route(args.route or ROUTE)
    with ProcessPoolExecutor() as ex:
        logs = list(ex.map(partial(walk, args=args, route=route), args.seeds))
    both = stride_fit(logs)
    print(f"{args.terrain}, p = {args.period}, route {route}, seeds {args.seeds}")
    print("seed   own fit x, y    end error: as walked -> with the fit of all")
    for s, log in zip(args.seeds, logs):
        x, y = stride_fit([log])
        before, after = end_error(log, (1.0, 1.0)), end_error(log, both)
        print(f"{s:<6} {x:.3f}, {y:.3f}    {before:.3f} m -> {after:.3f} m")
    print(f"all: --pose-stride {both[0]:.3f},{both[1]:.3f}")


if __name__ == "__main__":
    main()
