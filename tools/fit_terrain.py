"""Fit the auto gait's terrain thresholds (Params.terrain_*; csrc/hx_terrain.c) on the
course walked in each fixed gait with the sensing on and the switching off
(terrain_hold so long it never acts), on the fitting seeds 101.. (no test or experiment
uses them). Each classified cycle is labelled by the segment under the body: granite,
tile and the plateau are firm, the ramps a slope. Prints the features per gait and
ground, the fitted values (paste them into hexapod/params.py and csrc/hx_ctrl.c), and
their per-cycle accuracy on the fitting walks. Run by hand:
`python tools/fit_terrain.py [--seeds N]` (about 10 minutes on 2 cores)."""

import argparse
from concurrent.futures import ProcessPoolExecutor

import numpy as np

from hexapod import Params
from hexapod.experiments.config import walk_from_config
from hexapod.experiments.course import config
from hexapod.params import GAITS, TERRAIN_NAMES
from hexapod.reference.hx_terrain import classify
from hexapod.sim.regions import SENSED
from hexapod.walks import run_walk

FIRST_SEED = 101


def cycles(job):
    """(p, segment, tilt, rock, irr) of each classified cycle of one course walk."""
    name, seed = job
    w = walk_from_config(config(name, seed, auto_gait=True, terrain_hold=1000))
    log, _ = run_walk(w)
    feat, body, period = log["terrain_features"], log["body"], log["period"]
    ends = np.flatnonzero(np.any(np.diff(feat, axis=0) != 0, axis=1)) + 1
    out = []
    for k in ends:
        seg = w.terrain.segment_at(body[k, 0], body[k, 1])
        if seg is not None:
            out.append((int(period[k - 1]), seg, *feat[k]))
    return out


def accuracy(rows, **thresholds):
    """The share of rows the core's decision list (the reference's) classifies right
    with these Params thresholds."""
    par = Params().replace(**thresholds)
    right = sum(
        TERRAIN_NAMES[classify(par, p, t, rock, irr)] == SENSED[seg]
        for p, seg, t, rock, irr in rows
    )
    return right / len(rows)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--seeds", type=int, default=2)
    args = ap.parse_args()
    jobs = [(n, s) for n in GAITS for s in range(FIRST_SEED, FIRST_SEED + args.seeds)]
    with ProcessPoolExecutor() as ex:
        rows = [r for part in ex.map(cycles, jobs) for r in part]
    print(f"{len(rows)} cycles; per gait and ground: n, median tilt, rock (rad), irregularity")
    for p in sorted({r[0] for r in rows}):
        for seg in SENSED:
            sel = np.array([r[2:] for r in rows if r[0] == p and r[1] == seg])
            if len(sel):
                q = np.median(sel, axis=0)
                lo, hi = np.percentile(sel[:, 2], [10, 90])
                print(
                    f"  p={p} {seg:<10} {len(sel):>4} {q[0]:+.3f} {q[1]:.4f} {q[2]:.3f} "
                    f"(irr 10-90 %: {lo:.3f}-{hi:.3f})"
                )
    calm = {
        p: float(np.median([r[3] for r in rows if r[0] == p and r[1] in ("tile", "plateau")]))
        for p in sorted({r[0] for r in rows})
        if any(r[0] == p and r[1] in ("tile", "plateau") for r in rows)
    }
    calm_fields = {f"terrain_calm{p}": v for p, v in calm.items()}
    best = max(
        (
            accuracy(
                rows,
                terrain_rough=float(rough),
                terrain_bumpy=float(bumpy),
                terrain_soft=float(soft),
                **calm_fields,
            ),
            rough,
            bumpy,
            soft,
        )
        for rough in np.arange(0.12, 0.41, 0.02)
        for bumpy in np.arange(0.04, 0.25, 0.02)
        if bumpy < rough
        for soft in np.arange(1.0, 2.01, 0.1)
    )
    acc, rough, bumpy, soft = best
    print(f"fitted: terrain_rough={rough:.2f} terrain_bumpy={bumpy:.2f} terrain_soft={soft:.1f}")
    print("        " + " ".join(f"terrain_calm{p}={v:.4f}" for p, v in calm.items()))
    print(
        f"per-cycle accuracy on the fitting walks: {acc:.3f} ({len(rows)} cycles); "
        f"classes {TERRAIN_NAMES[1:]}"
    )


if __name__ == "__main__":
    main()
