"""Controller throughput, measured side by side in one run: C batch path, C per-step
path, pure-Python reference. Prints steps/s and ratios (`--json` for one JSON object)."""

import argparse
import json
import platform
import time

import numpy as np

from hexapod import Params, _core, reference


def rate(fn, steps, repeat):
    """Best steps/s over `repeat` runs (the least disturbed by the shared machine)."""
    best = 0.0
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        best = max(best, steps / (time.perf_counter() - t0))
    return best


def main():
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--steps", type=int, default=20000, help="steps per C measurement")
    ap.add_argument("--ref-steps", type=int, default=2000, help="steps per reference run")
    ap.add_argument("--repeat", type=int, default=5)
    ap.add_argument("--json", action="store_true")
    args = ap.parse_args()

    rng = np.random.default_rng(0)
    par = Params()
    load = par.leg_load
    forces = rng.uniform(0.0, 2.0 * load, (args.steps, 6))
    periods = np.repeat(np.array([4, 5, 6, 8, 9], np.int32), -(-args.steps // 5))[: args.steps]

    def c_batch():
        _core.Controller(par, 4).run(forces, periods)

    def c_step():
        ctl = _core.Controller(par, 4)
        for f in forces.tolist():
            ctl.step(f)

    def ref_batch():
        reference.Controller(par, 4).run(forces[: args.ref_steps], periods[: args.ref_steps])

    r = {
        "c_batch_steps_per_s": rate(c_batch, args.steps, args.repeat),
        "c_step_steps_per_s": rate(c_step, args.steps, args.repeat),
        "reference_steps_per_s": rate(ref_batch, args.ref_steps, max(1, args.repeat // 2)),
    }
    r["c_batch_us_per_step"] = 1e6 / r["c_batch_steps_per_s"]
    r["c_step_us_per_step"] = 1e6 / r["c_step_steps_per_s"]
    r["reference_us_per_step"] = 1e6 / r["reference_steps_per_s"]
    r["ratio_c_batch_over_reference"] = r["c_batch_steps_per_s"] / r["reference_steps_per_s"]
    r["ratio_c_step_over_reference"] = r["c_step_steps_per_s"] / r["reference_steps_per_s"]
    r["ratio_c_batch_over_c_step"] = r["c_batch_steps_per_s"] / r["c_step_steps_per_s"]
    r["machine"] = f"{platform.machine()} {platform.processor() or ''}".strip()
    r["steps"], r["ref_steps"], r["repeat"] = args.steps, args.ref_steps, args.repeat
    if args.json:
        print(json.dumps(r, indent=2))
        return
    print(f"{'path':<22} {'steps/s':>12} {'us/step':>9}")
    for name, key in [
        ("C batch (run)", "c_batch"),
        ("C per step (step)", "c_step"),
        ("reference (run)", "reference"),
    ]:
        print(f"{name:<22} {r[key + '_steps_per_s']:>12,.0f} {r[key + '_us_per_step']:>9.2f}")
    print(
        f"\nC batch / reference: {r['ratio_c_batch_over_reference']:,.0f}x   "
        f"C step / reference: {r['ratio_c_step_over_reference']:,.0f}x   "
        f"C batch / C step: {r['ratio_c_batch_over_c_step']:.1f}x"
    )


if __name__ == "__main__":
    main()
