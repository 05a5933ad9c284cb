"""The paper's outdoor course (its section 4.3; docs/spec.md section 15), walked along its
route by the navigator with each way of choosing the gait: every fixed gait, the paper's
hand schedule as an oracle that knows the ground under the body (regions.PAPER_GAITS),
and the robot's own choice by the ground it senses (auto gait, csrc/hx_terrain.c; it
starts in tripod, as the oracle). `hexapod course` walks one; `hexapod experiment
course` walks them all over seeds, side by side.

Ours, and stated: the course's surfaces and sizes (docs/spec.md section 15); the pose
estimate gets the simulation's truth every POSE_FIX_S (the robot's own odometry does
not finish a route: docs/simulation.md, "Routes and the pose estimate"); the navigator
moves on within ARRIVE_M of a waypoint, less than the 0.15 m a waypoint is judged by, so
that a waypoint the navigator counts as reached is inside that tolerance, not on its
edge (at 0.15 m courses were lost by a millimetre: docs/simulation.md, "Every way of
choosing the gait"); the walk ends at COURSE_SECONDS, the paper's ten minutes, or a
second after the navigator arrives or gives up."""

import os

import numpy as np

from ..params import GAITS
from ..sim.regions import PAPER_GAITS, course_route
from .runs import run_walks

COURSE_SECONDS = 600.0
POSE_FIX_S = 1.0
ARRIVE_M = 0.10  # Params.nav_arrive on the course
PAPER = "paper"  # the paper's hand schedule
AUTO = "auto"  # the gait by the ground the robot senses (Params.auto_gait)
# variant -> its config's keys: the oracle starts in the granite's gait
VARIANTS: dict[str, dict] = {
    AUTO: {"auto_gait": True, "period": PAPER_GAITS["granite"]},
    PAPER: {"ground_gaits": "paper", "period": PAPER_GAITS["granite"]},
    **{name: {"period": p} for name, p in GAITS.items()},
}
FIRST_SEED = 7001  # the experiment's seeds: 7001.. (no test and no tuning uses them)


def route_text():
    return ";".join(f"{x!r}:{y!r}" for x, y in course_route())


def config(variant, seed, slope_deg=15.0, seconds=COURSE_SECONDS, **params):
    """The walk config (hexapod.experiments.config) of one variant on one course seed;
    params: Params fields (heading_hold, level, nav_crab, ...)."""
    if variant not in VARIANTS:
        raise ValueError(f"gait choice {variant!r}: one of {', '.join(VARIANTS)}")
    return {
        "terrain": "course",
        "seed": seed,
        "slope_deg": float(slope_deg),
        "seconds": float(seconds),
        "route": route_text(),
        "pose_fix_s": POSE_FIX_S,
        "nav_arrive": ARRIVE_M,
        "energy": True,
        "end_with_route": True,
        **VARIANTS[variant],
        **params,
    }


def summarize(plan, ms):
    """{variant: row}: completions, falls, the median time of those completed, the median
    specific resistance, and each seed's outcome."""
    by: dict = {}
    for (variant, seed), m in zip(plan, ms):
        by.setdefault(variant, []).append((seed, m))
    out = {}
    for variant, runs in by.items():
        times = [m["course_time_s"] for _, m in runs if m["course_completed"]]
        sr = [m["specific_resistance"] for _, m in runs if m.get("specific_resistance")]
        out[variant] = {
            "n": len(runs),
            "completed": sum(m["course_completed"] for _, m in runs),
            "falls": sum(bool(m["fell"]) for _, m in runs),
            "median_time_s": float(np.median(times)) if times else None,
            "median_specific_resistance": float(np.median(sr)) if sr else None,
            **_sensing(runs),
            "per_seed": {
                str(seed): {
                    "completed": m["course_completed"],
                    "time_s": m["course_time_s"],
                    "waypoints": m["waypoints_reached"],
                    "fell": m["fell"],
                }
                for seed, m in runs
            },
        }
    return out


def _sensing(runs):
    """The auto gait's medians over seeds: per-cycle accuracy, switch latency."""
    acc = [m["classification_accuracy"] for _, m in runs if m.get("classification_accuracy")]
    lat = [m["switch_latency_cycles"] for _, m in runs if m.get("switch_latency_cycles")]
    if not acc:
        return {}
    return {
        "median_accuracy": float(np.median(acc)),
        "median_latency_cycles": float(np.median(lat)) if lat else None,
        "switches_missed": sum(m["switches_missed"] for _, m in runs),
    }


def format_summary(summary):
    lines = [
        f"{'gait choice':<16}{'completed':>11}{'falls':>7}{'median time':>13}"
        f"{'spec. resistance':>18}{'accuracy':>10}{'latency':>9}"
    ]
    for variant, r in summary.items():
        t = f"{r['median_time_s']:.0f} s" if r["median_time_s"] is not None else "-"
        sr = r["median_specific_resistance"]
        acc, lat = r.get("median_accuracy"), r.get("median_latency_cycles")
        lines.append(
            f"{variant:<16}{r['completed']:>5} of {r['n']:<3}{r['falls']:>7}{t:>13}"
            + (f"{sr:>18.2f}" if sr is not None else f"{'-':>18}")
            + (f"{acc:>10.3f}{lat:>9.2f}" if acc is not None and lat is not None else "")
        )
    return "\n".join(lines)


def figure(summary, path):
    from ..plots import plt

    names = list(summary)
    fig, (a, b) = plt.subplots(1, 2, figsize=(9, 3.4))
    a.bar(range(len(names)), [summary[v]["completed"] / summary[v]["n"] for v in names])
    a.set_ylabel("courses completed (share)")
    a.set_ylim(0, 1.05)
    for v_i, v in enumerate(names):
        ts = [r["time_s"] for r in summary[v]["per_seed"].values() if r["completed"]]
        b.plot([v_i] * len(ts), ts, "o", color="C0", alpha=0.6)
    b.set_ylabel("course time of those completed (s)")
    for ax in (a, b):
        ax.set_xticks(range(len(names)), names, rotation=30, ha="right", fontsize=8)
    fig.suptitle("the outdoor course: each way of choosing the gait", fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def course(engine, seeds=20, seconds=COURSE_SECONDS, outdir="out/experiments"):
    """Every variant on course seeds FIRST_SEED.. (seconds: at least the course's ten
    minutes, whatever is given)."""
    plan = [(v, s) for v in VARIANTS for s in range(FIRST_SEED, FIRST_SEED + seeds)]
    walk_s = max(seconds, COURSE_SECONDS)
    ms = run_walks(engine, [config(v, s, seconds=walk_s) for v, s in plan], label="course")
    summary = summarize(plan, ms)
    path = os.path.join(outdir, "course.png")
    figure(summary, path)
    text = f"the outdoor course, seeds {FIRST_SEED}-{FIRST_SEED + seeds - 1}\n"
    return summary, text + format_summary(summary), path
