"""`hexapod experiment transport`: the cost of transport, the specific resistance
E / (m g d) with E the joints' positive mechanical work (docs/spec.md section 15), of
every gait on flat ground and each outdoor surface, 20 s straight walks over seeds (ours;
docs/simulation.md, "Cost of transport"). AMOS II's published 9.1-25.0 (Manoonpong et
al. 2013) is electrical and not comparable one to one: see the docs."""

import os

import numpy as np

from ..params import GAITS
from .runs import run_walks

SURFACES = ("flat", "granite", "gravel", "grass", "tile")
SECONDS = 20.0


def transport(engine, seeds=20, seconds=SECONDS, outdir="out/experiments"):
    """Every gait on every surface, `seeds` seeds each (flat ground: one walk)."""
    plan = [
        (kind, name, seed)
        for kind in SURFACES
        for name in GAITS
        for seed in (range(1, seeds + 1) if kind != "flat" else (0,))
    ]
    configs = [
        {"terrain": kind, "seed": seed, "period": GAITS[name], "seconds": seconds, "energy": True}
        for kind, name, seed in plan
    ]
    ms = run_walks(engine, configs, label="transport")
    table: dict = {}
    for (kind, name, _), m in zip(plan, ms):
        cell = table.setdefault(name, {}).setdefault(kind, {"sr": [], "speed": [], "falls": 0})
        if m["specific_resistance"] is not None:
            cell["sr"].append(m["specific_resistance"])
        cell["speed"].append(m["speed_m_s"])
        cell["falls"] += bool(m["fell"])
    summary = {
        name: {
            kind: {
                "specific_resistance": float(np.median(c["sr"])) if c["sr"] else None,
                "speed_m_s": float(np.median(c["speed"])),
                "falls": c["falls"],
                "n": len(c["speed"]),
            }
            for kind, c in row.items()
        }
        for name, row in table.items()
    }
    path = os.path.join(outdir, "transport.png")
    figure(summary, path)
    return summary, format_table(summary, seeds), path


def format_table(summary, seeds):
    lines = [
        f"specific resistance (median over {seeds} seeds; flat: one walk), mechanical",
        f"{'gait':<12}" + "".join(f"{k:>10}" for k in SURFACES),
    ]
    for name, row in summary.items():
        cells = [row[k]["specific_resistance"] for k in SURFACES]
        lines.append(
            f"{name:<12}" + "".join(f"{c:>10.2f}" if c is not None else f"{'-':>10}" for c in cells)
        )
    return "\n".join(lines)


def figure(summary, path):
    from ..plots import plt

    fig, ax = plt.subplots(figsize=(7, 3.6))
    width = 0.8 / len(SURFACES)
    names = list(summary)
    for i, kind in enumerate(SURFACES):
        values = [summary[n][kind]["specific_resistance"] or 0.0 for n in names]
        ax.bar(
            np.arange(len(names)) + (i - (len(SURFACES) - 1) / 2) * width, values, width, label=kind
        )
    ax.set_xticks(range(len(names)), names)
    ax.set_ylabel("specific resistance (mechanical)")
    ax.legend(fontsize=8, ncol=len(SURFACES))
    ax.set_title("cost of transport per gait and surface (20 s walks)", fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
