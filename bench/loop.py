"""The control loop in the simulation three ways, side by side in one run: the host
controller straight on the simulation, the host controller over the servo bus (ServoBus,
BusRobot, a pseudo-terminal, SimServos), and the firmware image in QEMU on that bus. For
each: the wall time of one walk (the least of --repeat runs, the three loops taken in
turn so that a busy spell on the machine falls on all of them), its real-time factor
(simulated s per wall s) and its speed as a share of the host loop's; QEMU's start-up
(the image already built) included. `--json` for one JSON object."""

import argparse
import json
import time

from hexapod.firmware.fil import image
from hexapod.sim import Terrain
from hexapod.walks import BLEND, WARMUP, Walk, run_walk

LOOPS = ("host", "bus", "firmware")


def main():
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--seconds", type=float, default=20.0, help="length of each walk, s")
    ap.add_argument("--terrain", default="rough", choices=["flat", "rough", "smooth"])
    ap.add_argument("--repeat", type=int, default=3, help="runs of each loop; the least counts")
    ap.add_argument("--json", action="store_true")
    args = ap.parse_args()
    image(5, int(round(args.seconds / 0.02)), WARMUP, BLEND)  # built before the clock
    walls: dict[str, list[float]] = {k: [] for k in LOOPS}
    out = {}
    for _ in range(max(1, args.repeat)):
        for controller in LOOPS:
            w = Walk(
                period=5,
                seconds=args.seconds,
                terrain=Terrain(args.terrain, 1),
                controller=controller,
            )
            t = time.perf_counter()
            _, m = run_walk(w)
            walls[controller].append(time.perf_counter() - t)
            out[controller] = {"distance_m": m["forward_distance_m"]}
    host = min(walls["host"])
    for k in LOOPS:
        wall = min(walls[k])
        out[k] |= {
            "wall_s": wall,
            "walls_s": walls[k],
            "realtime_factor": args.seconds / wall,
            "vs_host": host / wall,
        }
    if args.json:
        print(
            json.dumps({"seconds": args.seconds, "terrain": args.terrain, "loops": out}, indent=1)
        )
        return
    print(
        f"one {args.seconds:g} s tetrapod walk on {args.terrain} ground (seed 1), "
        f"the least of {max(1, args.repeat)} runs:"
    )
    print(f"  {'loop':<9} {'wall s':>7} {'x real time':>12} {'x host':>7} {'distance m':>11}")
    for k, r in out.items():
        print(
            f"  {k:<9} {r['wall_s']:>7.2f} {r['realtime_factor']:>12.1f} "
            f"{r['vs_host']:>7.2f} {r['distance_m']:>11.3f}"
        )


if __name__ == "__main__":
    main()
