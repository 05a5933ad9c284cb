"""Figures (PNG, matplotlib without a display)."""
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from .params import LEGS  # noqa: E402


def gait_diagram(panels, path, dt=None):
    """Swing/stance bars, one panel per (title, swing[n, 6]) in panels; swing drawn black."""
    fig, axes = plt.subplots(len(panels), 1, figsize=(10, 1.0 + 1.3 * len(panels)),
                             squeeze=False)
    for ax, (title, swing) in zip(axes[:, 0], panels):
        n = len(swing)
        for row, leg in enumerate(LEGS):
            col = swing[:, row].astype(bool)
            starts = [t for t in range(n) if col[t] and (t == 0 or not col[t - 1])]
            bars = []
            for s in starts:
                e = s
                while e < n and col[e]:
                    e += 1
                bars.append((s, e - s))
            ax.broken_barh(bars, (row - 0.4, 0.8), color="black")
        ax.set_yticks(range(len(LEGS)), LEGS)
        ax.set_ylim(len(LEGS) - 0.5, -0.5)
        ax.set_xlim(0, n)
        ax.set_title(title, fontsize=10, loc="left")
        ax.set_xlabel("step" if dt is None else f"step (dt = {dt} s)")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
