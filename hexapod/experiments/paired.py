"""Paired comparisons: seed by seed, the difference of every metric between two values of
one key, with its mean, a bootstrap 95 % interval and how many seeds improve. Seed-to-seed
spread on rough ground is far larger than the effects in question (docs/simulation.md),
so means over seeds compared side by side cannot tell an effect from noise."""

import numpy as np

# metric, label, scale, unit, better (+1 higher, -1 lower, 0 neither), of its magnitude
METRICS = [
    ("speed_m_s", "speed", 100, "cm/s", +1, False),
    ("straightness", "straightness", 1, "", +1, False),
    ("heading_drift_deg", "|heading drift|", 1, "deg", -1, True),
    ("lateral_deviation_m", "|lateral dev|", 100, "cm", -1, True),
    ("roll_rms_deg", "roll rms", 1, "deg", -1, False),
    ("pitch_rms_deg", "pitch rms", 1, "deg", -1, False),
    ("z_detrended_sd_m", "z detrended sd", 1000, "mm", -1, False),
    ("height_footprint_mean_m", "height over feet", 1000, "mm", 0, False),
    ("height_sd_m", "height sd (cell)", 1000, "mm", -1, False),
    ("gait_agreement", "gait agreement", 100, "%", +1, False),
    ("stance_slip_mm_s", "stance slip", 1, "mm/s", -1, False),
]
BOOTSTRAP = 10_000


def bootstrap_ci(d, rng, n=BOOTSTRAP):
    """Percentile 95 % interval of the mean of d, resampling seeds."""
    if len(d) < 2:
        return [float("nan")] * 2
    means = d[rng.integers(len(d), size=(n, len(d)))].mean(axis=1)
    return [float(np.percentile(means, 2.5)), float(np.percentile(means, 97.5))]


def pair(runs, by, seed_key="seed"):
    """Paired differences of each metric, value of `by` minus its first value, per group
    of the other keys; [{group, base, other, seeds, metrics: {name: {...}}}]."""
    values = list(dict.fromkeys(r["config"][by] for r in runs))
    if len(values) < 2:
        raise ValueError(f"--pair {by}: needs at least two values of {by} in the grid")
    groups: dict[tuple, dict] = {}
    for r in runs:
        c = r["config"]
        g = tuple(sorted((k, v) for k, v in c.items() if k not in (by, seed_key)))
        groups.setdefault(g, {}).setdefault(c[by], {})[c.get(seed_key)] = r["metrics"]
    rng = np.random.default_rng(0)  # the interval repeats too
    out = []
    for g, by_value in groups.items():
        base = by_value.get(values[0], {})
        for other in values[1:]:
            rows = by_value.get(other, {})
            seeds = sorted(set(base) & set(rows))
            if not seeds:
                continue
            item = {
                "group": dict(g),
                "by": by,
                "base": values[0],
                "other": other,
                "seeds": seeds,
                "metrics": {},
            }
            for name, _, _, _, better, magnitude in METRICS:
                if any(name not in base[s] or name not in rows[s] for s in seeds):
                    continue
                a = np.array([base[s][name] for s in seeds], float)
                b = np.array([rows[s][name] for s in seeds], float)
                if magnitude:
                    a, b = np.abs(a), np.abs(b)
                d = b - a
                item["metrics"][name] = {
                    "base": a.tolist(),
                    "other": b.tolist(),
                    "mean": float(d.mean()),
                    "ci95": bootstrap_ci(d, rng),
                    "improved": int(np.sum(d * better > 0)) if better else None,
                }
            out.append(item)
    return out


def _label(group):
    return ", ".join(f"{k}={v}" for k, v in group.items() if k != "seconds") or "all"


def format_pairs(pairs):
    meta = {m[0]: m[1:] for m in METRICS}
    lines = []
    for p in pairs:
        lines.append(
            f"{_label(p['group'])}: {p['by']} = {p['other']} minus {p['by']} = "
            f"{p['base']}, {len(p['seeds'])} seeds paired"
        )
        lines.append(
            f"  {'metric':<22} {'base':>9} {'other':>9} {'diff':>9} {'95 % interval':>21}  improved"
        )
        for name, r in p["metrics"].items():
            label, scale, unit, better, _ = meta[name]
            lo, hi = (v * scale for v in r["ci95"])
            imp = f"{r['improved']}/{len(p['seeds'])}" if better else "-"
            lines.append(
                f"  {label + (' ' + unit if unit else ''):<22} "
                f"{np.mean(r['base']) * scale:>9.3f} {np.mean(r['other']) * scale:>9.3f} "
                f"{r['mean'] * scale:>+9.3f} [{lo:>+9.3f}, {hi:>+9.3f}]  {imp:>8}"
            )
    return "\n".join(lines)


def pair_figure(
    pairs,
    path,
    names=(
        "straightness",
        "heading_drift_deg",
        "roll_rms_deg",
        "pitch_rms_deg",
        "z_detrended_sd_m",
        "gait_agreement",
    ),
):
    """One row per pairing, one panel per metric: each seed a line from base to other."""
    from ..plots import plt  # pyplot on the Agg backend

    meta = {m[0]: m[1:] for m in METRICS}
    names = [n for n in names if pairs and n in pairs[0]["metrics"]]
    fig, axes = plt.subplots(
        len(pairs), len(names), figsize=(2.6 * len(names), 2.4 * len(pairs)), squeeze=False
    )
    for row, p in zip(axes, pairs):
        for ax, name in zip(row, names):
            r = p["metrics"][name]
            label, scale, unit, better, _ = meta[name]
            a, b = np.array(r["base"]) * scale, np.array(r["other"]) * scale
            for x, y in zip(a, b):
                colour = "0.6" if not better or x == y else ("C2" if (y - x) * better > 0 else "C3")
                ax.plot([0, 1], [x, y], color=colour, lw=0.8, marker="o", ms=2.5)
            lo, hi = (v * scale for v in r["ci95"])
            ax.set_title(
                f"{label}\n{r['mean'] * scale:+.2f} [{lo:+.2f}, {hi:+.2f}]"
                + (f" {r['improved']}/{len(a)} better" if better else ""),
                fontsize=7.5,
            )
            ax.set_xticks([0, 1], [f"{p['by']}={p['base']}", f"{p['by']}={p['other']}"], fontsize=7)
            ax.set_xlim(-0.2, 1.2)
            ax.tick_params(axis="y", labelsize=7)
            if unit:
                ax.set_ylabel(unit, fontsize=7)
        row[0].annotate(
            _label(p["group"]), (0, 1.32), xycoords="axes fraction", fontsize=8, fontweight="bold"
        )
    fig.suptitle(
        "paired by seed (green: better, red: worse); titles: mean difference "
        "[bootstrap 95 % interval]",
        fontsize=9,
    )
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path
