"""Which ODE stepper: body height standing and walking, joint tracking error and
real-time factor for dWorldStep and dWorldQuickStep at several step sizes, side by side
(the evidence for SimConfig's default, docs/simulation.md). `--json` for the rows."""

import argparse
import json
import time

import numpy as np

from hexapod import Params
from hexapod.sim import SimConfig, SimRobot
from hexapod.walks import Walk, run_walk

CASES = [
    ("world", 0.005, 20),
    ("world", 0.0025, 20),
    ("world", 0.01, 20),
    ("quick", 0.005, 20),
    ("quick", 0.005, 100),
    ("quick", 0.002, 20),
    ("quick", 0.001, 20),
]


def standing_height(cfg, seconds=2.0):
    par = Params()
    with SimRobot(par, config=cfg) as robot:
        for _ in range(int(seconds / par.dt)):
            robot.advance()
        return float(robot.body_position()[2]), float(robot.foot_forces().sum())


def main():
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--seconds", type=float, default=8.0)
    ap.add_argument("--json", action="store_true")
    args = ap.parse_args()
    par = Params()
    predicted = -par.neutral_z + 0.01  # foot sphere radius; spring compression not included
    rows = []
    for stepper, h, it in CASES:
        cfg = SimConfig(stepper=stepper, physics_dt=h, quick_iterations=it)
        z, fsum = standing_height(cfg)
        t0 = time.perf_counter()
        log, m = run_walk(Walk(period=4, seconds=args.seconds, config=cfg))
        wall = time.perf_counter() - t0
        err = log["joints_measured"][100:, :18] - log["joints_target"][100:, :18]
        rows.append(
            {
                "stepper": stepper,
                "physics_dt": h,
                "iterations": it,
                "standing_height_mm": z * 1000,
                "standing_error_mm": (z - predicted) * 1000,
                "standing_force_sum_N": fsum,
                "walk_height_mean_mm": m["height_mean_m"] * 1000,
                "walk_height_sd_mm": m["height_sd_m"] * 1000,
                "tracking_rms_deg": float(np.degrees(np.sqrt(np.mean(err**2)))),
                "gait_agreement": m["gait_agreement"],
                "speed_cm_s": m["speed_m_s"] * 100,
                "fell": m["fell"],
                "real_time_factor": args.seconds / wall,
            }
        )
    if args.json:
        print(json.dumps(rows, indent=1))
        return
    print(
        f"weight {par.total_mass * par.gravity:.2f} N, predicted standing height "
        f"{predicted * 1000:.1f} mm (less the foot-spring compression, ~3 mm)"
    )
    print(
        f"{'stepper':<7} {'dt ms':>5} {'it':>3} {'stand mm':>8} {'F sum N':>7} {'walk mm':>7} "
        f"{'sd mm':>5} {'track deg':>9} {'agree %':>7} {'cm/s':>5} {'RTF':>5}"
    )
    for r in rows:
        print(
            f"{r['stepper']:<7} {r['physics_dt'] * 1000:>5.1f} {r['iterations']:>3} "
            f"{r['standing_height_mm']:>8.1f} {r['standing_force_sum_N']:>7.2f} "
            f"{r['walk_height_mean_mm']:>7.1f} {r['walk_height_sd_mm']:>5.2f} "
            f"{r['tracking_rms_deg']:>9.2f} {r['gait_agreement'] * 100:>7.1f} "
            f"{r['speed_cm_s']:>5.1f} {r['real_time_factor']:>5.1f}"
            + ("  FELL" if r["fell"] else "")
        )


if __name__ == "__main__":
    main()
