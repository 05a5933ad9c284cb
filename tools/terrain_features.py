"""What the robot's own senses say about the ground, per gait cycle: the groundwork of
issue 23's terrain classifier (docs/simulation.md, "Sensing the ground").

Walks every gait straight ahead on each outdoor surface and the slope (seeds 101.., the
classifier's fitting seeds: no test and no experiment uses them), then cuts each log
into gait cycles (p (2p + 1) steps) and computes, from what the controller has (the
foot forces, its own swing flags, the IMU's roll and pitch):

  tilt    the mean pitch, deg (a slope)
  pitch   pitch rms about that mean, deg;  roll  the same for the roll
  spread  the sd of the stance legs' forces, in static leg loads
  irr     irregularity: the mean over the legs of the change of each leg's stance peak
          force from the last cycle, in leg loads (regular ground repeats itself)

and prints mean +- sd per gait and ground. Run by hand:
`python tools/terrain_features.py [--seeds N] [--cache DIR]` (about 4 minutes on 2 cores).
"""

import argparse
import os
from concurrent.futures import ProcessPoolExecutor

import numpy as np

from hexapod import Params
from hexapod.gaits import gait_period
from hexapod.params import GAITS
from hexapod.sim import Terrain
from hexapod.sim.regions import PLATEAU, RAMP, SLOPE_RUN_IN
from hexapod.walks import Walk, run_walk

SURFACES = ("granite", "gravel", "grass", "tile", "slope")
FIRST_SEED = 101
KEEP = ("t", "forces", "rpy", "swing", "body")
P = Params()


def walk(job):
    kind, p, seed, cache = job
    path = os.path.join(cache, f"{kind}_{p}_{seed}.npz")
    if not os.path.exists(path):
        # long enough to walk over the whole slope at the gait's speed
        seconds = 40.0 if kind != "slope" else 1.5 + 5.0 / (0.9 * speed(p))
        log, _ = run_walk(Walk(period=p, seconds=seconds, terrain=Terrain(kind, seed)))
        np.savez(path, **{k: log[k] for k in KEEP})
    return path


def speed(p):
    from hexapod.velocity_limits import command_limits

    return command_limits(P, p)["speed_m_s"]


def ground(kind, y):
    """The label of a cycle that began with the body at y: the surface, or on the slope
    terrain its part (None near a crease, where a cycle straddles two)."""
    if kind != "slope":
        return kind
    top, down = SLOPE_RUN_IN + RAMP, SLOPE_RUN_IN + RAMP + PLATEAU
    if SLOPE_RUN_IN + 0.2 < y < top - 0.2:
        return "ramp up"
    if down + 0.2 < y < down + RAMP - 0.2:
        return "ramp down"
    return "plateau" if top + 0.2 < y < down - 0.2 else None


def cycles(log, p, skip=100):
    """The features of each whole gait cycle after `skip` steps (the hand-over)."""
    n, L = len(log["t"]), gait_period(p)
    prev, out = None, []
    for a in range(skip, n - L, L):
        f = log["forces"][a : a + L] / P.leg_load
        stance = ~log["swing"][a : a + L].astype(bool)
        peak = np.array([f[stance[:, i], i].max() if stance[:, i].any() else 0 for i in range(6)])
        roll, pitch = np.degrees(log["rpy"][a : a + L, :2].T)
        row = {
            "tilt": pitch.mean(),
            "pitch": pitch.std(),
            "roll": roll.std(),
            "spread": f[stance].std(),
            "irr": np.abs(peak - prev).mean() if prev is not None else np.nan,
            "y": log["body"][a, 1],
        }
        prev = peak
        out.append(row)
    return out


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--seeds", type=int, default=2)
    ap.add_argument("--cache", default="out/terrain-features")
    args = ap.parse_args()
    os.makedirs(args.cache, exist_ok=True)
    jobs = [
        (kind, p, seed, args.cache)
        for kind in SURFACES
        for p in GAITS.values()
        for seed in range(FIRST_SEED, FIRST_SEED + args.seeds)
    ]
    with ProcessPoolExecutor() as ex:
        paths = list(ex.map(walk, jobs))
    table: dict = {}
    for (kind, p, _, _), path in zip(jobs, paths):
        with np.load(path) as z:
            log = {k: z[k] for k in KEEP}
        for c in cycles(log, p):
            label = ground(kind, c["y"])
            if label is not None:
                table.setdefault((p, label), []).append(c)
    keys = ("tilt", "pitch", "roll", "spread", "irr")
    print(f"{'p':>2} {'ground':<9} {'cycles':>6} " + " ".join(f"{k:>13}" for k in keys))
    for (p, label), rows in sorted(table.items()):
        cells = [np.array([r[k] for r in rows], float) for k in keys]
        print(
            f"{p:>2} {label:<9} {len(rows):>6} "
            + " ".join(f"{np.nanmean(c):6.2f} +-{np.nanstd(c):5.2f}" for c in cells)
        )


if __name__ == "__main__":
    main()
