"""`hexapod experiment adaptive`: the body-level feedback (ours, docs/spec.md section 11)
against the paper's controller. Heading hold, levelling and both, each paired seed by
seed with the paper controller on both rough terrains (p = 5 and 8), and on flat ground
(one walk each: flat ground has no seed). The same runs as `hexapod sweep --grid
period=5,8 --grid terrain=rough,smooth --grid seed=1..N --grid body=paper,heading,level,both
--grid start_patch=0 --pair body`, on rough ground from the first step (START_PATCH); they
are kept in OUTDIR/adaptive/ (a rerun resumes)."""

import math
import os

import numpy as np

from .paired import pair, pair_figure
from .runs import require_all
from .sweep import expand, run_sweep

VARIANTS = ("paper", "heading", "level", "both")
# rough ground from the first step: with the terrains' flat start (0.35 m, 17.5 mm below
# the blocks' mean) the variant that walks further climbs off it within the 20 s and its
# height compares worse for that alone (docs/simulation.md, "Body-level feedback")
START_PATCH = 0.0
# the acceptance bounds (docs/simulation.md): roll + pitch rms ratio per terrain, |drift|
ATTITUDE_BOUND = {"rough": 0.5, "smooth": 0.75}
DRIFT_BOUND_DEG = 5.0
HEIGHT_BOUND = 1.1
FLAT_ATTITUDE_BOUND = 1.02  # "does not raise roll/pitch": within 2 % (a feature that does
#                             nothing on flat ground measures 1.00x +- a few tenths of a %)


def _mean(runs, f):
    """Mean over runs of f(metrics), f a metric's name or a function of the metrics."""
    get = (lambda m: m[f]) if isinstance(f, str) else f
    return float(np.mean([get(m) for m in runs]))


def attitude(m):
    return m["roll_rms_deg"] + m["pitch_rms_deg"]


def summarize(runs):
    """{(terrain, period): {variant: row}} with each row's means over the seeds and its
    ratios to the paper controller's (paired: the same seeds), falls and new falls."""
    by: dict[tuple, dict] = {}
    for r in runs:
        c = r["config"]
        by.setdefault((c["terrain"], c["period"]), {}).setdefault(c["body"], {})[c["seed"]] = r[
            "metrics"
        ]
    out = {}
    for group, variants in sorted(by.items()):
        base = variants["paper"]
        rows = {}
        for v in VARIANTS:
            ms = variants.get(v, {})
            common = sorted(set(ms) & set(base))
            a, b = [base[s] for s in common], [ms[s] for s in common]

            def ratio(f, a=a, b=b):  # NaN where the paper's is 0 (flat ground's ground sd)
                base_mean = _mean(a, f)
                return _mean(b, f) / base_mean if base_mean else math.nan

            rows[v] = {
                "seeds": len(common),
                "attitude_deg": _mean(b, attitude),
                "attitude_ratio": ratio(attitude),
                "drift_abs_deg": _mean(b, lambda m: abs(m["heading_drift_deg"])),
                "speed_ratio": ratio("speed_m_s"),
                "z_detrended_sd_mm": _mean(b, "z_detrended_sd_m") * 1e3,
                "z_detrended_ratio": ratio("z_detrended_sd_m"),
                "over_feet_sd_mm": _mean(b, "height_footprint_sd_m") * 1e3,
                "ground_sd_mm": _mean(b, "ground_detrended_sd_m") * 1e3,
                "ground_ratio": ratio("ground_detrended_sd_m"),
                "distance_m": _mean(b, "forward_distance_m"),
                "height_mm": _mean(b, "height_footprint_mean_m") * 1e3,
                "height_ratio": ratio("height_footprint_mean_m"),
                "slip_mm_s": _mean(b, "stance_slip_mm_s"),
                "falls": sum(m["fell"] for m in b),
                "new_falls": sum(m["fell"] and not base[s]["fell"] for s, m in zip(common, b)),
            }
        out[group] = rows
    return out


def format_summary(summary):
    head = (
        f"{'terrain':<7} {'p':>2} {'variant':<8} {'roll+pitch deg':>15} {'x paper':>8} "
        f"{'|drift| deg':>11} {'speed x':>8} {'z detr sd mm':>13} {'x':>5} "
        f"{'height mm':>10} {'x':>6} {'over feet sd':>12} {'ground sd':>9} {'x':>5} "
        f"{'dist m':>7} {'slip mm/s':>10} "
        f"{'falls (new)':>12}"
    )
    lines = [head]
    for (terrain, p), rows in summary.items():
        for v, r in rows.items():
            lines.append(
                f"{terrain:<7} {p:>2} {v:<8} {r['attitude_deg']:>15.2f} "
                f"{r['attitude_ratio']:>8.2f} {r['drift_abs_deg']:>11.1f} "
                f"{r['speed_ratio']:>8.2f} {r['z_detrended_sd_mm']:>13.2f} "
                f"{r['z_detrended_ratio']:>5.2f} {r['height_mm']:>10.1f} "
                f"{r['height_ratio']:>6.3f} {r['over_feet_sd_mm']:>12.2f} "
                f"{r['ground_sd_mm']:>9.2f} {r['ground_ratio']:>5.2f} "
                f"{r['distance_m']:>7.2f} {r['slip_mm_s']:>10.1f} "
                f"{r['falls']:>6} ({r['new_falls']})"
            )
    return "\n".join(lines)


def verdicts(summary):
    """The issue's bounds, checked on the summary: [(what, passed)]."""
    out = []
    for (terrain, p), rows in summary.items():
        if terrain in ATTITUDE_BOUND:
            b = ATTITUDE_BOUND[terrain]
            ratio = rows["level"]["attitude_ratio"]
            out.append((f"{terrain} p={p}: levelling roll+pitch {ratio:.2f}x <= {b}x", ratio <= b))
            out.append(
                (
                    f"{terrain} p={p}: both |drift| {rows['both']['drift_abs_deg']:.1f} deg "
                    f"< {DRIFT_BOUND_DEG:g}",
                    rows["both"]["drift_abs_deg"] < DRIFT_BOUND_DEG,
                )
            )
        else:
            for v in VARIANTS[1:]:
                out.append(
                    (
                        f"{terrain} p={p}: {v} speed {rows[v]['speed_ratio']:.3f}x >= 0.95x",
                        rows[v]["speed_ratio"] >= 0.95,
                    )
                )
                ratio = rows[v]["attitude_ratio"]
                out.append(
                    (
                        f"{terrain} p={p}: {v} roll+pitch {ratio:.3f}x <= {FLAT_ATTITUDE_BOUND}",
                        ratio <= FLAT_ATTITUDE_BOUND,
                    )
                )
        for v in VARIANTS[1:]:
            r = rows[v]
            out.append((f"{terrain} p={p}: {v} new falls {r['new_falls']}", r["new_falls"] == 0))
            for k in ("z_detrended_ratio", "height_ratio"):
                out.append(
                    (
                        f"{terrain} p={p}: {v} {k.replace('_ratio', '')} {r[k]:.3f}x <= "
                        f"{HEIGHT_BOUND}x",
                        r[k] <= HEIGHT_BOUND,
                    )
                )
    return out


def summary_figure(summary, path):
    from ..plots import plt  # pyplot on the Agg backend

    panels = [
        ("attitude_ratio", "roll + pitch rms, x paper"),
        ("drift_abs_deg", "|heading drift|, deg"),
        ("z_detrended_ratio", "z detrended sd, x paper"),
        ("speed_ratio", "speed, x paper"),
    ]
    groups = list(summary)
    fig, axes = plt.subplots(1, len(panels), figsize=(3.6 * len(panels), 3.4))
    width = 0.8 / len(VARIANTS)
    for ax, (k, title) in zip(axes, panels):
        for i, v in enumerate(VARIANTS):
            ax.bar(
                np.arange(len(groups)) + (i - 1.5) * width,
                [summary[g][v][k] for g in groups],
                width,
                label=v,
                color=f"C{i}",
            )
        if k.endswith("ratio"):
            ax.axhline(1.0, color="0.4", lw=0.8)
        ax.set_xticks(
            range(len(groups)),
            [f"{t} p={p}" for t, p in groups],
            rotation=30,
            ha="right",
            fontsize=8,
        )
        ax.set_title(title, fontsize=9)
    axes[0].legend(fontsize=7)
    fig.suptitle(
        "body-level feedback (ours) against the paper's controller: means over the paired seeds",
        fontsize=10,
    )
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def adaptive(engine, seeds=20, seconds=20.0, outdir="out/experiments"):
    """Heading hold and levelling (ours) against the paper's controller, paired on rough
    and smooth ground, and on flat ground; returns (summary, text, figure path)."""
    rough = expand(
        {
            "period": [5, 8],
            "terrain": ["rough", "smooth"],
            "seed": list(range(1, seeds + 1)),
            "body": list(VARIANTS),
        },
        {"seconds": seconds, "start_patch": START_PATCH},
    )
    flat = expand(
        {"period": [5, 8], "terrain": ["flat"], "body": list(VARIANTS)}, {"seconds": seconds}
    )
    res = require_all(
        run_sweep(rough + flat, engine, out=os.path.join(outdir, "adaptive"), label="adaptive")
    )
    summary = summarize(res["runs"])
    pairs = [
        p
        for p in pair([r for r in res["runs"] if r["config"]["terrain"] != "flat"], "body")
        if p["other"] == "both"
    ]
    fig = summary_figure(summary, os.path.join(outdir, "adaptive.png"))
    pair_figure(pairs, os.path.join(outdir, "adaptive-paired.png"))
    checks = verdicts(summary)
    title = (
        f"body-level feedback (ours) vs the paper's controller, {seeds} seeds paired on "
        f"rough ground, {seconds:g} s (figures: adaptive.png, adaptive-paired.png)"
    )
    text = (
        title
        + "\n"
        + format_summary(summary)
        + "\n\nbounds (docs/simulation.md):\n"
        + "\n".join(f"  {'ok  ' if ok else 'MISS'} {what}" for what, ok in checks)
    )
    return (
        {
            "summary": {f"{t} p={p}": rows for (t, p), rows in summary.items()},
            "checks": [{"what": w, "ok": ok} for w, ok in checks],
        },
        text,
        fig,
    )
