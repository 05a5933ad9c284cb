"""Force-feedback rates swept in the simulation: the evidence behind the defaults of
R_FAST / R_SLOW (docs/simulation.md). Flat ground and rough ground over seeds, for a
tripod and a wave gait; prints mean (sd) per setting, `--json` for the raw rows."""

import argparse
import json
from concurrent.futures import ProcessPoolExecutor

import numpy as np

from hexapod import Params
from hexapod.sim import Terrain
from hexapod.walks import Walk, run_walk

SETTINGS = [
    ("off", 0, 0.3, 0.1),
    ("paper 0.3/0.1", 1, 0.3, 0.1),
    ("0.12/0.04", 1, 0.12, 0.04),
    ("0.06/0.02", 1, 0.06, 0.02),
    ("0.03/0.01", 1, 0.03, 0.01),
    ("0.012/0.004", 1, 0.012, 0.004),
]
KEYS = [
    "gait_agreement",
    "height_sd_m",
    "roll_rms_deg",
    "pitch_rms_deg",
    "straightness",
    "speed_m_s",
]


def one(job):
    name, fb, rf, rs, p, kind, seed, seconds = job
    par = Params(feedback=fb, r_fast=rf, r_slow=rs)
    _, m = run_walk(Walk(period=p, seconds=seconds, params=par, terrain=Terrain(kind, seed)))
    return {
        "setting": name,
        "p": p,
        "terrain": kind,
        "seed": seed,
        "fell": m["fell"],
        **{k: m[k] for k in KEYS},
    }


def main():
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--seeds", type=int, default=5)
    ap.add_argument("--seconds", type=float, default=8.0)
    ap.add_argument("--periods", type=int, nargs="+", default=[4, 8])
    ap.add_argument("--json", action="store_true")
    args = ap.parse_args()
    jobs = [
        (n, fb, rf, rs, p, "flat", 0, args.seconds)
        for n, fb, rf, rs in SETTINGS
        for p in args.periods
    ]
    jobs += [
        (n, fb, rf, rs, p, "rough", s, args.seconds)
        for n, fb, rf, rs in SETTINGS
        for p in args.periods
        for s in range(args.seeds)
    ]
    with ProcessPoolExecutor(2) as ex:
        rows = list(ex.map(one, jobs))
    if args.json:
        print(json.dumps(rows, indent=1))
        return
    print(
        f"{'setting':<14} {'p':>2} {'terrain':<7} {'agree %':>8} {'h sd mm':>8} "
        f"{'roll rms':>8} {'pitch rms':>9} {'straight':>8} {'cm/s':>6} falls"
    )
    for n, *_ in SETTINGS:
        for p in args.periods:
            for kind in ("flat", "rough"):
                sel = [
                    r for r in rows if r["setting"] == n and r["p"] == p and r["terrain"] == kind
                ]
                a = {k: np.array([r[k] for r in sel]) for k in KEYS}

                def ms(k, scale=1.0, fmt="{:.2f}", a=a):
                    v = a[k] * scale
                    return fmt.format(v.mean()) + ("" if len(v) == 1 else f"({v.std():.2f})")

                print(
                    f"{n:<14} {p:>2} {kind:<7} {ms('gait_agreement', 100, '{:.1f}'):>8} "
                    f"{ms('height_sd_m', 1000):>8} {ms('roll_rms_deg'):>8} "
                    f"{ms('pitch_rms_deg'):>9} {ms('straightness', 1, '{:.3f}'):>8} "
                    f"{ms('speed_m_s', 100, '{:.1f}'):>6} {sum(r['fell'] for r in sel)}"
                )


if __name__ == "__main__":
    main()
