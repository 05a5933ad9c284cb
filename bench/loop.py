"""The control loop in the simulation three ways, side by side in one run: the host
controller straight on the simulation, the host controller over the servo bus (ServoBus,
BusRobot, a pseudo-terminal, SimServos), and the firmware image in QEMU on that bus. For
each: the wall time of one walk and its real-time factor (simulated s per wall s), start-up
(QEMU, the image already built) included. `--json` for one JSON object."""

import argparse
import json
import time

from hexapod.firmware.fil import image
from hexapod.sim import Terrain
from hexapod.walks import BLEND, WARMUP, Walk, run_walk


def main():
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--seconds", type=float, default=20.0, help="length of each walk, s")
    ap.add_argument("--terrain", default="rough", choices=["flat", "rough", "smooth"])
    ap.add_argument("--json", action="store_true")
    args = ap.parse_args()
    image(5, int(round(args.seconds / 0.02)), WARMUP, BLEND)  # built before the clock
    out = {}
    for controller in ("host", "bus", "firmware"):
        w = Walk(
            period=5, seconds=args.seconds, terrain=Terrain(args.terrain, 1), controller=controller
        )
        t = time.perf_counter()
        _, m = run_walk(w)
        wall = time.perf_counter() - t
        out[controller] = {
            "wall_s": wall,
            "realtime_factor": args.seconds / wall,
            "distance_m": m["forward_distance_m"],
        }
    if args.json:
        print(
            json.dumps({"seconds": args.seconds, "terrain": args.terrain, "loops": out}, indent=1)
        )
        return
    print(f"one {args.seconds:g} s tetrapod walk on {args.terrain} ground (seed 1):")
    print(f"  {'loop':<9} {'wall s':>7} {'x real time':>12} {'distance m':>11}")
    for k, r in out.items():
        print(
            f"  {k:<9} {r['wall_s']:>7.2f} {r['realtime_factor']:>12.1f} {r['distance_m']:>11.3f}"
        )


if __name__ == "__main__":
    main()
