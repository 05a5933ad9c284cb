"""The control loop in the simulation three ways, side by side in one run: the host
controller straight on the simulation, the host controller over the servo bus (ServoBus,
BusRobot, a pseudo-terminal, SimServos), and the firmware image in QEMU on that bus. For
each: the wall time of one walk (the least of --repeat runs, the three loops taken in
turn so that a busy spell on the machine falls on all of them), its real-time factor
(simulated s per wall s) and its speed as a share of the host loop's; QEMU's start-up
(the image already built) included. Beside them, the ceiling the pseudo-terminal puts on
the bus loops: the round trip of a bare pty between two threads (the emulator's own
select/read/write, no work at either end) times the replies a cycle the walk had,
added to the host loop's cycle. `--json` for one JSON object."""

import argparse
import json
import os
import select
import statistics
import threading
import time
import tty

from hexapod.firmware.fil import image
from hexapod.sim import Terrain
from hexapod.walks import BLEND, WARMUP, Walk, run_walk

LOOPS = ("host", "bus", "firmware")
REQUEST, REPLY = 8, 25  # bytes of a servo READ and of its status (RX-28, 19 bytes read)


def pty_round_trip_s(n=2000, batches=5):
    """The median over `batches` of the mean round trip of a pseudo-terminal: this thread
    writes a request and waits for the reply, which a second thread, blocked in select(),
    reads and answers at once (as the emulator's does)."""
    master, slave = os.openpty()
    tty.setraw(master)
    tty.setraw(slave)

    def answer():
        for _ in range(n * batches):
            got = 0
            while got < REQUEST:
                select.select([master], [], [])
                got += len(os.read(master, 4096))
            os.write(master, bytes(REPLY))

    def wait_reply():
        got = 0
        while got < REPLY:
            select.select([slave], [], [])
            got += len(os.read(slave, 4096))

    th = threading.Thread(target=answer, daemon=True)
    th.start()
    means = []
    try:
        for _ in range(batches):
            t = time.perf_counter()
            for _ in range(n):
                os.write(slave, bytes(REQUEST))
                wait_reply()
            means.append((time.perf_counter() - t) / n)
        th.join()
    finally:
        os.close(master)
        os.close(slave)
    return statistics.median(means)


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
            if controller != "host":  # the replies a cycle: each one round trip
                bus = m["bus"]
                out[controller]["replies_per_cycle"] = bus["replies"] / bus["frames"]
    rt = pty_round_trip_s()
    host = min(walls["host"])
    steps = int(round(args.seconds / 0.02))
    for k in LOOPS:
        wall = min(walls[k])
        out[k] |= {
            "wall_s": wall,
            "walls_s": walls[k],
            "realtime_factor": args.seconds / wall,
            "vs_host": host / wall,
        }
        if "replies_per_cycle" in out[k]:  # the host loop plus nothing but the round trips
            out[k]["ceiling_vs_host"] = host / (host + steps * out[k]["replies_per_cycle"] * rt)
    if args.json:
        print(
            json.dumps(
                {
                    "seconds": args.seconds,
                    "terrain": args.terrain,
                    "pty_round_trip_us": rt * 1e6,
                    "loops": out,
                },
                indent=1,
            )
        )
        return
    print(
        f"one {args.seconds:g} s tetrapod walk on {args.terrain} ground (seed 1), "
        f"the least of {max(1, args.repeat)} runs:"
    )
    print(
        f"  {'loop':<9} {'wall s':>7} {'x real time':>12} {'x host':>7} {'distance m':>11}"
        f" {'replies a cycle':>16} {'ceiling x host':>15}"
    )
    for k, r in out.items():
        extra = ""
        if "ceiling_vs_host" in r:
            extra = f" {r['replies_per_cycle']:>16.1f} {r['ceiling_vs_host']:>15.2f}"
        print(
            f"  {k:<9} {r['wall_s']:>7.2f} {r['realtime_factor']:>12.1f} "
            f"{r['vs_host']:>7.2f} {r['distance_m']:>11.3f}{extra}"
        )
    print(
        f"  a bare pty round trip between two threads: {rt * 1e6:.0f} us; the ceiling is the "
        "host loop's cycle with only the replies' round trips added"
    )


if __name__ == "__main__":
    main()
