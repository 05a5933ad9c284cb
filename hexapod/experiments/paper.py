"""The paper's section-4 experiments (docs/spec.md section 8) in the simulation, each a
side-by-side comparison with a figure, run on the engine (hexapod.experiments.engine). The
rough-ground one is paired seed by seed (hexapod.experiments.paired)."""

import os

import numpy as np

from .. import plots
from ..params import MODEL_FORWARD
from ..sim.metrics import measured_stance
from ..walks import Walk, run_walk
from .paired import format_pairs, pair, pair_figure
from .runs import require_all, run_walks
from .sweep import expand, run_sweep

KEYS = [
    ("speed_m_s", "speed", 100, "cm/s", 2),
    ("straightness", "straightness", 1, "", 4),
    ("lateral_deviation_m", "lateral dev", 100, "cm", 2),
    ("lateral_sway_rms_m", "sway rms", 1000, "mm", 2),
    ("heading_drift_deg", "heading", 1, "deg", 2),
    ("height_sd_m", "height sd", 1000, "mm", 2),
    ("roll_rms_deg", "roll rms", 1, "deg", 2),
    ("pitch_rms_deg", "pitch rms", 1, "deg", 2),
    ("gait_agreement", "gait agree", 100, "%", 1),
]


def summarize(groups):
    """{label: [metrics, ...]} -> {label: {key: (mean, sd), 'falls': n, 'n': n}}."""
    out = {}
    for label, ms in groups.items():
        row: dict = {
            k: (float(np.mean([m[k] for m in ms])), float(np.std([m[k] for m in ms])))
            for k, *_ in KEYS
        }
        row["falls"] = sum(m["fell"] for m in ms)
        row["n"] = len(ms)
        out[label] = row
    return out


def format_table(summary, keys=None):
    keys = keys or [k for k, *_ in KEYS]
    meta = {k: (name, scale, unit, digits) for k, name, scale, unit, digits in KEYS}
    labels = list(summary)
    w = max(14, *(len(label) for label in labels))
    lines = [
        f"{'':<{w}} "
        + " ".join(f"{meta[k][0] + (' ' + meta[k][2] if meta[k][2] else ''):>20}" for k in keys)
        + "  falls"
    ]
    for label in labels:
        r = summary[label]
        cells = []
        for k in keys:
            m, s = r[k]
            _, sc, _, d = meta[k]
            cells.append(f"{m * sc:>9.{d}f}" + (f" ({s * sc:.{d}f})" if r["n"] > 1 else ""))
        lines.append(
            f"{label:<{w}} " + " ".join(f"{c:>20}" for c in cells) + f"  {r['falls']}/{r['n']}"
        )
    return "\n".join(lines)


def bar_figure(summary, keys, path, title):
    from ..plots import plt  # pyplot on the Agg backend

    meta = {k: (name, scale, unit) for k, name, scale, unit, _ in KEYS}
    fig, axes = plt.subplots(1, len(keys), figsize=(3.2 * len(keys), 3.2), squeeze=False)
    labels = list(summary)
    for ax, k in zip(axes[0], keys):
        name, sc, unit = meta[k]
        m = [summary[lab][k][0] * sc for lab in labels]
        s = [summary[lab][k][1] * sc for lab in labels]
        many = [summary[lab]["n"] > 1 for lab in labels]
        ax.bar(
            range(len(labels)),
            m,
            color="0.55",  # an sd only where there is one
            yerr=[v if n else 0.0 for v, n in zip(s, many)] if any(many) else None,
            capsize=4,
        )
        ax.set_xticks(range(len(labels)), labels, rotation=30, ha="right", fontsize=8)
        ax.set_title(f"{name} ({unit})" if unit else name, fontsize=9)
    n = {summary[lab]["n"] for lab in labels}
    fig.suptitle(
        title + ("" if n == {1} else "  (bars: mean, whiskers: sd over seeds)"), fontsize=10
    )
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def _table(name, groups, keys, title, outdir):
    """One summarised comparison: its summary, text and bar figure."""
    summary = summarize(groups)
    fig = os.path.join(outdir, f"{name}.png")
    bar_figure(summary, keys, fig, title)
    return summary, title + "\n" + format_table(summary), fig


def gaits(engine, seeds=20, seconds=10.0, outdir="out/experiments"):
    """The five gaits and standing still on flat ground (paper section 4.1)."""
    ps = [1, 4, 5, 6, 8, 9]
    ms = run_walks(engine, [{"period": p, "seconds": seconds} for p in ps], label="gaits")
    return _table(
        "gaits",
        {f"p = {p}": [m] for p, m in zip(ps, ms)},
        ["speed_m_s", "gait_agreement", "straightness", "height_sd_m"],
        "gaits on flat ground: speed falls as p rises; p = 1 stands still",
        outdir,
    )


def _side_by_side(name, engine, seconds, key, variants, keys, title, outdir):
    """p = 4 and 8, each with the walk setting `key` at each of `variants` {label: value}."""
    plan = [
        (f"p={p} {label}", {"period": p, "seconds": seconds, key: value})
        for p in (4, 8)
        for label, value in variants.items()
    ]
    ms = run_walks(engine, [c for _, c in plan], label=name)
    return _table(name, {label: [m] for (label, _), m in zip(plan, ms)}, keys, title, outdir)


def ik(engine, seeds=20, seconds=10.0, outdir="out/experiments"):
    """Inverse kinematics against the forward model (paper Fig. 12)."""
    return _side_by_side(
        "ik",
        engine,
        seconds,
        "model",
        {"IK": 0, "forward model": MODEL_FORWARD},
        ["straightness", "lateral_sway_rms_m", "lateral_deviation_m", "roll_rms_deg"],
        "inverse kinematics vs forward model, flat ground (paper Fig. 12)",
        outdir,
    )


def feedback_flat(engine, seeds=20, seconds=10.0, outdir="out/experiments"):
    """Force feedback on and off on flat ground (paper video II)."""
    return _side_by_side(
        "feedback-flat",
        engine,
        seconds,
        "feedback",
        {"feedback on": 1, "feedback off": 0},
        ["straightness", "height_sd_m", "roll_rms_deg", "pitch_rms_deg", "gait_agreement"],
        "force feedback on flat ground (paper video II)",
        outdir,
    )


def feedback_rough(engine, seeds=20, seconds=20.0, outdir="out/experiments"):
    """The paper's rough-ground claim, paired: feedback on minus off, seed by seed, for
    p = 5 and 8 on both rough terrains (docs/simulation.md). The same as `hexapod sweep
    --grid period=5,8 --grid terrain=rough,smooth --grid seed=1..N --grid feedback=0,1
    --pair feedback`; its runs are kept in OUTDIR/feedback-rough/ (a rerun resumes)."""
    grid = {
        "period": [5, 8],
        "terrain": ["rough", "smooth"],
        "seed": list(range(1, seeds + 1)),
        "feedback": [False, True],
    }
    res = require_all(
        run_sweep(
            expand(grid, {"seconds": seconds}),
            engine,
            out=os.path.join(outdir, "feedback-rough"),
            label="feedback-rough",
        )
    )
    pairs = pair(res["runs"], "feedback")
    fig = pair_figure(pairs, os.path.join(outdir, "feedback-rough.png"))
    title = (
        f"force feedback on rough ground, paired over {seeds} seeds, {seconds:g} s "
        "(paper Figs 13-16): feedback on minus off"
    )
    return {"pairs": pairs}, title + "\n" + format_pairs(pairs), fig


def transition(engine, seeds=20, seconds=16.0, outdir="out/experiments"):
    """6 -> 8 while walking (at least 16 s): compare the two seconds around the switch
    with steady walking."""
    seconds = max(seconds, 16.0)
    at = seconds / 2
    w = Walk(period=6, seconds=seconds, switch_to=8, switch_at=at)
    log, m = engine.call(run_walk, w)
    dt = w.params.dt
    k = int(at / dt)
    win = int(2.0 / dt)

    def stats(sl):
        z = log["body"][sl, 2]
        rp = np.degrees(np.abs(log["rpy"][sl, :2])).max()
        return {
            "height_min_mm": float(z.min() * 1000),
            "height_sd_mm": float(z.std() * 1000),
            "max_tilt_deg": float(rp),
        }

    before = stats(slice(k - 3 * win, k - win))
    around = stats(slice(k - win // 2, k + 3 * win // 2))
    after = stats(slice(len(log["t"]) - 2 * win, None))
    summary = {
        "before (steady p=6)": before,
        "switch (-1 s .. +3 s)": around,
        "after (p=8)": after,
        "fell": m["fell"],
    }
    lines = [
        f"gait transition 6 -> 8 at {at:.1f} s while walking (paper Fig. 4)",
        f"{'':<24} {'min height mm':>14} {'height sd mm':>13} {'max tilt deg':>13}",
    ]
    for label in ("before (steady p=6)", "switch (-1 s .. +3 s)", "after (p=8)"):
        r = summary[label]
        lines.append(
            f"{label:<24} {r['height_min_mm']:>14.1f} {r['height_sd_mm']:>13.2f} "
            f"{r['max_tilt_deg']:>13.2f}"
        )
    lines.append(f"fell: {'yes' if m['fell'] else 'no'}")
    fig = os.path.join(outdir, "transition.png")
    sl = slice(k - win, k + 4 * win)
    plots.gait_diagram(
        [
            (f"controller swing, switch 6 -> 8 at step {win}", log["swing"][sl]),
            (
                "swing measured by the foot sensors",
                (~measured_stance(log, w.params)[sl]).astype(np.int8),
            ),
        ],
        fig,
        dt=dt,
    )
    return summary, "\n".join(lines), fig
