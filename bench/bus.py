"""Servo-bus speed over a pseudo-terminal, measured side by side in one run: round trips
per second of our ServoBus and of ROBOTIS' DynamixelSDK against the emulator (return
delay 0, the emulator in its own process), and one full control cycle (SYNC_WRITE of 18
goals + foot-sensor read) with the emulator paced at 1 Mbps, next to the wire-time model
of the wire. A busy machine makes replies late: every side counts its timeouts (and
ServoBus its retries) and reports them instead of stopping."""

import argparse
import json
import time

import dynamixel_sdk as sdk

from hexapod import dxl
from hexapod.bus import tables
from hexapod.bus.emulator import EmulatorProcess
from hexapod.bus.master import BusTimeout, ServoBus

sdk.port_handler.LATENCY_TIMER = 1


def zero_delays(path, proto):
    with ServoBus(path, protocol=proto) as bus:
        for i in range(1, 20):
            bus.write_int(i, tables.TABLES[proto].return_delay, 0)


def ours(path, proto, n):
    """(round trips per second, failed reads, retries)."""
    tab = tables.TABLES[proto]
    failed = 0
    with ServoBus(path, protocol=proto) as bus:
        t0 = time.perf_counter()
        for k in range(n):
            try:
                bus.read(1 + k % 18, tab.present_position.addr, 2)
            except BusTimeout:
                failed += 1
        return n / (time.perf_counter() - t0), failed, bus.stats["retries"]


def theirs(path, proto, n):
    """(round trips per second, failed reads): the SDK does not retry."""
    tab = tables.TABLES[proto]
    port = sdk.PortHandler(path)
    port.openPort()
    ph = sdk.PacketHandler(float(proto))
    failed = 0
    try:
        t0 = time.perf_counter()
        for k in range(n):
            _, comm, _ = ph.read2ByteTxRx(port, 1 + k % 18, tab.present_position.addr)
            failed += comm != sdk.COMM_SUCCESS
        return n / (time.perf_counter() - t0), failed
    finally:
        port.closePort()


def cycle(path, proto, n):
    """Mean and best time of SYNC_WRITE(18 goals) + READ of the node's 18 sensor bytes,
    over the cycles whose read was answered; and how many were not."""
    tab = tables.TABLES[proto]
    size = tab.goal_position.size
    goals = {i: tab.centre.to_bytes(size, "little") for i in range(1, 19)}
    times, failed = [], 0
    with ServoBus(path, protocol=proto) as bus:
        for _ in range(n):
            t0 = time.perf_counter()
            bus.sync_write(tab.goal_position.addr, size, goals)
            try:
                bus.read(tables.NODE_ID, tables.NODE_SENSORS.addr, tables.NODE_SENSORS.size)
            except BusTimeout:
                failed += 1
                continue
            times.append(time.perf_counter() - t0)
    return sum(times) / len(times), min(times), failed


def wire_model(proto, baud):
    """Bytes of the cycle on the wire x 10 bits / baud (return delays 0)."""
    tab = tables.TABLES[proto]
    size = tab.goal_position.size
    sw = len(
        dxl.sync_write(proto, tab.goal_position.addr, size, list(range(1, 19)), bytes(18 * size))
    )
    rd = len(dxl.read(proto, tables.NODE_ID, tables.NODE_SENSORS.addr, tables.NODE_SENSORS.size))
    st = len(dxl.encode_status(proto, tables.NODE_ID, 0, bytes(tables.NODE_SENSORS.size)))
    return (sw + rd + st) * 10 / baud, sw + rd + st


def main():
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--n", type=int, default=500, help="round trips per measurement")
    ap.add_argument("--rounds", type=int, default=3)
    ap.add_argument("--json", action="store_true")
    args = ap.parse_args()
    rows = []
    for proto in (1, 2):
        with EmulatorProcess(proto) as em:
            zero_delays(em.path, proto)
            r_ours = r_sdk = 0.0
            fail_ours = fail_sdk = retries = 0
            for _ in range(args.rounds):  # alternate, keep the best of each: less noise
                r, f, k = ours(em.path, proto, args.n)
                r_ours, fail_ours, retries = max(r_ours, r), fail_ours + f, retries + k
                r, f = theirs(em.path, proto, args.n)
                r_sdk, fail_sdk = max(r_sdk, r), fail_sdk + f
        with EmulatorProcess(proto, baud=1_000_000, pace=True) as em:
            mean, best, fail_cycle = cycle(em.path, proto, max(50, args.n // 5))
        model, nbytes = wire_model(proto, 1_000_000)
        rows.append(
            {
                "protocol": proto,
                "servobus_round_trips_per_s": r_ours,
                "sdk_round_trips_per_s": r_sdk,
                "ratio_ours_over_sdk": r_ours / r_sdk,
                "servobus_failed_reads": fail_ours,
                "servobus_retries": retries,
                "sdk_failed_reads": fail_sdk,
                "reads_per_side": args.n * args.rounds,
                "paced_cycle_ms_mean": mean * 1e3,
                "paced_cycle_ms_best": best * 1e3,
                "paced_cycles_unanswered": fail_cycle,
                "wire_model_ms": model * 1e3,
                "cycle_bytes": nbytes,
                "cycle_over_model": mean / model,
            }
        )
    if args.json:
        print(json.dumps(rows, indent=1))
        return
    for r in rows:
        print(
            f"Protocol {r['protocol']}.0: ServoBus {r['servobus_round_trips_per_s']:,.0f} "
            f"round trips/s, DynamixelSDK {r['sdk_round_trips_per_s']:,.0f} "
            f"(ours/SDK {r['ratio_ours_over_sdk']:.2f}x); failed reads of "
            f"{r['reads_per_side']}: ours {r['servobus_failed_reads']} "
            f"({r['servobus_retries']} retries), SDK {r['sdk_failed_reads']}; paced 1 Mbps "
            f"cycle {r['paced_cycle_ms_mean']:.3f} ms mean, {r['paced_cycle_ms_best']:.3f} "
            f"best, wire model {r['wire_model_ms']:.3f} ms ({r['cycle_bytes']} bytes): "
            f"{r['cycle_over_model']:.2f}x ({r['paced_cycles_unanswered']} unanswered)"
        )


if __name__ == "__main__":
    main()
