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

import numpy as np

from hexapod import Params
from hexapod.sim import Terrain
from hexapod.sim.metrics import body_velocity, stride_fit, true_path
from hexapod.sim.regions import course_route
from hexapod.walks import Walk, parse_route, run_walk

ROUTE = "0,1.5;1.5,1.5;1.5,3"  # issue 22's three waypoints


def walk(job):
    """The log of one route walk on its own pose estimate."""
    terrain, seed, period, route, crab, level, auto_gait, seconds = job
    par = Params(pose=True, nav=True, nav_crab=crab, level=level, auto_gait=auto_gait)
    w = Walk(
        period=period,
        seconds=seconds,
        terrain=Terrain(terrain, seed),
        params=par,
        route=route,
        end_with_route=True,
    )
    log, _ = run_walk(w)
    return log


def end_error(log, stride):
    """The end's position error (m) had the walk been estimated with `stride`: its steps
    rescaled in the body frame (the path walked stays the one walked)."""
    pose, (body, _) = log["pose"], true_path(log)
    bx, by = (body_velocity(pose, pose[:, 2], 1.0)[:, :2] * stride).T
    c, s = np.cos(pose[:-1, 2]), np.sin(pose[:-1, 2])
    end = np.array([np.sum(c * bx - s * by), np.sum(s * bx + c * by)])
    return math.hypot(*(end - body[-1]))


def seeds(text):
    lo, _, hi = text.partition("..")
    return list(range(int(lo), int(hi or lo) + 1))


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
    if args.route is None:
        args.route = (
            ";".join(f"{x},{y}" for x, y in course_route()) if args.terrain == "course" else ROUTE
        )
    route = parse_route(args.route)
    jobs = [
        (
            args.terrain,
            s,
            args.period,
            route,
            not args.turning,
            args.level,
            args.auto_gait,
            args.seconds,
        )
        for s in args.seeds
    ]
    with ProcessPoolExecutor() as ex:
        logs = list(ex.map(walk, jobs))
    both = stride_fit(logs)
    print(f"{args.terrain}, p = {args.period}, route {args.route}, seeds {args.seeds}")
    print("seed   own fit x, y    end error: as walked -> with the fit of all")
    for s, log in zip(args.seeds, logs):
        x, y = stride_fit([log])
        before, after = end_error(log, (1.0, 1.0)), end_error(log, both)
        print(f"{s:<6} {x:.3f}, {y:.3f}    {before:.3f} m -> {after:.3f} m")
    print(f"all: --pose-stride {both[0]:.3f},{both[1]:.3f}")


if __name__ == "__main__":
    main()
