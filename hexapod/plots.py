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


def walk_report(log, params, metrics, outdir, title):
    """The walk's figures: gait diagram (controller vs foot sensors), body path, body
    height, roll/pitch/yaw, one foot's z trace. Returns the file names written."""
    import os

    import numpy as np

    from .sim.metrics import measured_stance

    t = log["t"]
    files = {}
    stance = measured_stance(log, params)
    n = min(len(t), 300)
    gait_diagram([(f"{title}: controller swing (last {n} steps)", log["swing"][-n:]),
                  ("swing measured by the foot sensors (force <= F_L x static load)",
                   (~stance[-n:]).astype(np.int8))],
                 os.path.join(outdir, "gait.png"), dt=params.dt)
    files["gait"] = "gait.png"

    fig, ax = plt.subplots(figsize=(5, 6))
    ax.plot(log["body"][:, 0], log["body"][:, 1], lw=1)
    ax.plot(log["body"][0, 0], log["body"][0, 1], "go", label="start")
    ax.plot(log["body"][-1, 0], log["body"][-1, 1], "rs", label="end")
    ax.set_xlabel("x (m, right)")
    ax.set_ylabel("y (m, forward)")
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_title(f"body path: {metrics['forward_distance_m']:.2f} m, "
                 f"straightness {metrics['straightness']:.3f}", fontsize=9)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(os.path.join(outdir, "path.png"), dpi=110)
    plt.close(fig)
    files["path"] = "path.png"

    def series(name, ys, labels, ylabel):
        fig, ax = plt.subplots(figsize=(9, 3))
        for y, lab in zip(ys, labels):
            ax.plot(t, y, lw=0.8, label=lab)
        ax.set_xlabel("time (s)")
        ax.set_ylabel(ylabel)
        ax.legend(fontsize=8, loc="upper right")
        ax.set_title(title, fontsize=9, loc="left")
        fig.tight_layout()
        fig.savefig(os.path.join(outdir, name + ".png"), dpi=110)
        plt.close(fig)
        files[name] = name + ".png"

    series("height", [log["body"][:, 2] * 1000], ["body centre z"], "height (mm)")
    series("attitude", [np.degrees(log["rpy"][:, i]) for i in range(3)],
           ["roll", "pitch", "yaw"], "angle (deg)")
    series("foot_z", [log["feet"][:, 0, 2] * 1000, log["forces"][:, 0]],
           ["RF foot z (mm, world)", "RF foot force (N)"], "mm / N")
    return files
