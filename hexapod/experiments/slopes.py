"""`hexapod experiment slopes`: the steepest slope each gait climbs up, walks over and
down without a fall or a slide back: the paper's controller, with levelling, and with
the inclination posture (ours; docs/spec.md section 15, docs/simulation.md "Slopes").
The slope terrain: a flat run-in, a 1.5 m ramp up at the angle, a 1 m plateau, the ramp
down. One walk per gait, angle and setting: the ramp has no bumps, so seeds would only
repeat it. Each walk lasts twice the time the gait's stride would take over the whole
slope on flat ground."""

import os

import numpy as np

from ..params import Params
from ..sim.regions import SLOPE_END
from ..sim.stability import CLEAR_OF_SLOPE
from ..velocity_limits import command_limits
from .runs import run_walks

ANGLES = (10, 15, 20, 25, 30)  # deg
PERIODS = (4, 5, 6, 8, 9)
SETTINGS = {"paper": {}, "level": {"level": True}, "incline": {"incline": True}}
SLIDE_LIMIT = 0.05  # m: the body this far below its furthest point on a ramp has slid


def walk_seconds(period):
    """Twice the gait's stride time over the slope and clear of it, plus the hand-over."""
    speed = command_limits(Params(), period)["speed_m_s"]
    return round(1.5 + 2 * (SLOPE_END + CLEAR_OF_SLOPE + 0.5) / speed, 1)


def outcome(m):
    """'fell', 'slid', 'stuck' (never over the slope in its time) or 'ok'."""
    if m["fell"]:
        return "fell"
    if m["slide_back_m"] > SLIDE_LIMIT:
        return "slid"
    return "ok" if m["slope_crossed"] else "stuck"


def summarize(plan, ms):
    """{(setting, p): {angle: metrics-with-outcome}} and the steepest 'ok' per row."""
    table: dict = {}
    for (setting, p, a), m in zip(plan, ms):
        table.setdefault((setting, p), {})[a] = {**m, "outcome": outcome(m)}
    steepest = {}
    for row, cells in table.items():
        ok = [a for a in sorted(cells) if cells[a]["outcome"] == "ok"]
        # the steepest below which every angle passed: a pass above a failure is luck
        fails = [a for a in sorted(cells) if cells[a]["outcome"] != "ok"]
        steepest[row] = max([a for a in ok if not fails or a < fails[0]], default=None)
    return table, steepest


def format_summary(table, steepest):
    lines = [
        "slope capability: outcome and the least NESM on the ramps (mm) per angle",
        f"{'gait':<16}" + "".join(f"{a:>14}" for a in ANGLES) + "   steepest ok",
    ]
    for (setting, p), cells in table.items():
        row = f"p={p} {setting:<11}"
        for a in ANGLES:
            c = cells[a]
            nesm = c.get("slope_nesm_min_m")
            row += f"{c['outcome']:>8}" + (
                f" {nesm * 1000:>5.0f}" if nesm is not None else "      "
            )
        s = steepest[(setting, p)]
        lines.append(row + f"   {s} deg" if s is not None else row + "   none")
    return "\n".join(lines)


def figure(table, steepest, path):
    from ..plots import plt

    colours = {"ok": (0.55, 0.8, 0.55), "slid": (0.95, 0.8, 0.4), "stuck": (0.8, 0.8, 0.8)}
    colours["fell"] = (0.9, 0.45, 0.4)
    rows = list(table)
    img = np.array([[colours[table[r][a]["outcome"]] for a in ANGLES] for r in rows])
    fig, ax = plt.subplots(figsize=(7, 0.45 * len(rows) + 1.4))
    ax.imshow(img, aspect="auto")
    for i, r in enumerate(rows):
        for j, a in enumerate(ANGLES):
            c = table[r][a]
            nesm = c.get("slope_nesm_min_m")
            text = c["outcome"] + (f"\n{nesm * 1000:.0f} mm" if nesm is not None else "")
            ax.text(j, i, text, ha="center", va="center", fontsize=7)
    ax.set_xticks(range(len(ANGLES)), [f"{a} deg" for a in ANGLES])
    ax.set_yticks(range(len(rows)), [f"p={p} {s}" for s, p in rows])
    ax.set_title("up, over and down the slope (cell: outcome, least NESM on the ramps)", fontsize=9)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def slopes(engine, seeds=20, seconds=10.0, outdir="out/experiments"):
    """Every gait at every angle, with and without levelling (seeds and seconds unused:
    see the module's docstring)."""
    plan = [(s, p, a) for s in SETTINGS for p in PERIODS for a in ANGLES]
    configs = [
        {
            "terrain": "slope",
            "slope_deg": float(a),
            "period": p,
            "seconds": walk_seconds(p),
            "energy": True,
            **SETTINGS[s],
        }
        for s, p, a in plan
    ]
    ms = run_walks(engine, configs, label="slopes")
    table, steepest = summarize(plan, ms)
    path = os.path.join(outdir, "slopes.png")
    figure(table, steepest, path)
    summary = {
        "steepest_ok_deg": {f"p={p} {s}": v for (s, p), v in steepest.items()},
        "cells": {
            f"p={p} {s} {a}": {
                k: c[k]
                for k in (
                    "outcome",
                    "slope_time_s",
                    "slide_back_m",
                    "slope_nesm_min_m",
                    "slope_nesm_unstable",
                    "specific_resistance",
                )
            }
            for (s, p), cells in table.items()
            for a, c in cells.items()
        },
    }
    return summary, format_summary(table, steepest), path
