"""Sweep throughput on the Dask engine: runs per second on 1 and on 2 local workers, side
by side in one run, and the speedup. Each cluster is started and warmed up (one run per
worker: imports, ODE loaded) before the clock starts. `--json` for one JSON object."""

import argparse
import json
import time

from hexapod.experiments.engine import Engine
from hexapod.experiments.sweep import expand


def rate(workers, configs):
    with Engine(workers=workers) as e:
        e.run(configs[:workers], label=f"warm-up {workers}")
        t = time.perf_counter()
        ran = e.run(configs, label=f"{workers} worker(s)")
        dt = time.perf_counter() - t
    if any(err for _, _, err in ran):
        raise SystemExit(f"a run failed: {[err for _, _, err in ran if err][0]}")
    return len(configs) / dt, dt


def main():
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--runs", type=int, default=16, help="walks per measurement")
    ap.add_argument("--seconds", type=float, default=5.0, help="length of each walk, s")
    ap.add_argument("--json", action="store_true")
    args = ap.parse_args()
    configs = expand(
        {"terrain": ["flat", "rough"], "seed": list(range(args.runs // 2))},
        {"period": 5, "seconds": args.seconds},
    )
    (r1, t1), (r2, t2) = rate(1, configs), rate(2, configs)
    out = {
        "runs": len(configs),
        "walk_seconds": args.seconds,
        "runs_per_s_1_worker": r1,
        "runs_per_s_2_workers": r2,
        "speedup": r2 / r1,
        "elapsed_s": [t1, t2],
    }
    if args.json:
        print(json.dumps(out, indent=1))
        return
    print(f"{len(configs)} walks of {args.seconds:g} s (p = 5, flat and rough):")
    print(f"  1 worker : {r1:6.2f} runs/s ({t1:.1f} s)")
    print(f"  2 workers: {r2:6.2f} runs/s ({t2:.1f} s)")
    print(f"  speedup  : {r2 / r1:.2f}x")


if __name__ == "__main__":
    main()
