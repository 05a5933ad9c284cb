"""Figures (PNG, matplotlib without a display)."""

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from .params import LEGS  # noqa: E402


def gait_diagram(panels, path, dt=None):
    """Swing/stance bars, one panel per (title, swing[n, 6]) in panels; swing drawn black."""
    fig, axes = plt.subplots(len(panels), 1, figsize=(10, 1.0 + 1.3 * len(panels)), squeeze=False)
    for ax, (title, swing) in zip(axes[:, 0], panels):
        n = len(swing)
        for row in range(len(LEGS)):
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


ZOOM_S = 3.0  # s: fast signals (feet, joints, CPG) are shown over the walk's last seconds
FB_COLOURS = {1: "#fdd0a2", 2: "#e5f5e0", 3: "#c6dbef", 4: "#dadaeb"}  # S1..S4
FB_NAMES = {1: "S1 fast depress", 2: "S2 hold", 3: "S3 slow elevate", 4: "S4 slow depress"}


def _twin_legend(ax, twin, **kw):
    """One legend on ax for the lines of ax and of its twin axis."""
    ax.legend(
        *[a + b for a, b in zip(ax.get_legend_handles_labels(), twin.get_legend_handles_labels())],
        **kw,
    )


def body_feedback_figure(log, params, title, save):
    """Heading hold and levelling (ours): what the IMU said and what each did about it."""
    import numpy as np

    t = log["t"]
    fig, (ah, al) = plt.subplots(2, 1, figsize=(10, 5.5), sharex=True)
    yaw = np.degrees(np.unwrap(log["rpy"][:, 2]) - log["rpy"][0, 2])
    ah.plot(t, yaw, lw=0.9, color="C0", label="heading from the start (IMU)")
    ah.set_ylabel("heading (deg)")
    ac = ah.twinx()
    ac.plot(
        t,
        np.degrees(log["yaw_correction"]),
        lw=0.8,
        color="C3",
        label="heading hold's yaw-rate correction",
    )
    ac.set_ylabel("correction (deg/s)")
    _twin_legend(ah, ac, fontsize=8, loc="upper right")
    for i, lab in enumerate(("roll", "pitch")):
        al.plot(t, np.degrees(log["rpy"][:, i]), lw=0.9, label=lab)
    al.set_ylabel("angle (deg)")
    ao = al.twinx()
    for leg, ls in ((0, "-"), (3, "--"), (2, ":"), (5, "-.")):
        ao.plot(
            t,
            log["dz_level"][:, leg] * params.lift * 1000,
            lw=0.7,
            ls=ls,
            color="0.35",
            label=f"{LEGS[leg]} levelling offset",
        )
    ao.set_ylabel("foot offset (mm, + up)")
    _twin_legend(
        al, ao, fontsize=7, loc="lower center", bbox_to_anchor=(0.5, 1.0), ncol=6, frameon=False
    )
    al.set_xlabel("time (s)")
    ah.set_title(
        f"{title}: body-level feedback (ours)"
        + ("" if params.heading_hold else ", heading hold off")
        + ("" if params.level else ", levelling off"),
        fontsize=9,
        loc="left",
    )
    fig.tight_layout()
    save(fig, "body")


def obstacles_drawn(ax, terrain, log):
    """The obstacles (grey), where the IR sensors saw something (dots) and where a
    collision began (red crosses), on a top view."""
    import numpy as np
    from matplotlib.patches import Circle, Rectangle

    from .sim import ir

    for o in terrain.obstacle_list():
        if o.kind == "box":
            c, s = np.cos(o.yaw), np.sin(o.yaw)
            corner = (o.x - (c * o.sx - s * o.sy) / 2, o.y - (s * o.sx + c * o.sy) / 2)
            ax.add_patch(
                Rectangle(corner, o.sx, o.sy, angle=np.degrees(o.yaw), color="0.55", zorder=1)
            )
        else:
            ax.add_patch(Circle((o.x, o.y), o.sx, color="0.35", zorder=1))
    if "ir" in log:
        k, leg = np.nonzero(np.isfinite(log["ir"]))
        half = np.where(leg % 3 == 2, 1, 0)  # the hind legs' sensors ride the hind half
        dirs = ir.directions([1, 1, 1, -1, -1, -1])[leg]
        world = np.einsum("nij,nj->ni", log["halves"][k, half, :, :3], dirs)
        hits = log["skeleton"][k, leg, 0] + world * log["ir"][k, leg][:, None]
        ax.plot(hits[:, 0], hits[:, 1], ".", ms=1.5, color="C1", label="IR saw")
    if "collision" in log:
        c = log["collision"].astype(bool)
        begin = np.flatnonzero(c & ~np.concatenate([[False], c[:-1]]))
        b = log["body"][begin]
        ax.plot(b[:, 0], b[:, 1], "x", color="red", ms=6, label=f"collision ({len(begin)})")


def walk_report(log, params, metrics, outdir, title, terrain=None, route=None):
    """The walk's figures (docs/simulation.md lists what each shows). Returns
    {name: file name} of those written."""
    import os

    import numpy as np

    from .sim.metrics import measured_stance

    t = log["t"]
    files = {}

    def save(fig, name):
        fig.savefig(os.path.join(outdir, name + ".png"), dpi=110)
        plt.close(fig)
        files[name] = name + ".png"

    stance = measured_stance(log, params)
    n = min(len(t), 300)
    gait_diagram(
        [
            (f"{title}: controller swing, last {n} steps (black bars: swing)", log["swing"][-n:]),
            (
                "swing measured by the foot sensors (force <= F_L x static load)",
                (~stance[-n:]).astype(np.int8),
            ),
        ],
        os.path.join(outdir, "gait.png"),
        dt=params.dt,
    )
    files["gait"] = "gait.png"

    # the path: to scale over the ground, and its sideways part stretched
    body = log["body"]
    seen = body[:, :2]  # what the top view must show: the path, and any estimate of it
    if "pose_error_m_per_m" in metrics:
        seen = np.vstack([seen, log["pose"][:, :2] + body[0, :2]])
    if route is not None:  # planned from the start through the waypoints
        plan = np.vstack([[0.0, 0.0], route]) + body[0, :2]
        seen = np.vstack([seen, plan])
    fig, (top, side) = plt.subplots(1, 2, figsize=(10, 6), width_ratios=[1, 1.2])
    if terrain is not None and terrain.regions():  # outdoor: its surfaces, shaded
        img, extent, how = outdoor_image(terrain, top)
        top.imshow(img, origin="lower", interpolation=how, extent=extent)
    elif terrain is not None and terrain.kind != "flat":
        if terrain.kind == "rough":
            img, extent, how = (
                terrain_grid(terrain),
                (*terrain.x_range, *terrain.y_range),
                "nearest",
            )
        else:
            xs, ys, h = terrain.grid()
            img, extent, how = h.T * 1000, (xs[0], xs[-1], ys[0], ys[-1]), "bilinear"
        im = top.imshow(
            img,
            origin="lower",
            cmap="YlOrBr",
            vmin=0,
            vmax=terrain.max_height * 1000,
            interpolation=how,
            extent=extent,
        )
        fig.colorbar(
            im,
            ax=top,
            label=f"{'cell' if terrain.kind == 'rough' else 'ground'} height (mm)",
            shrink=0.6,
        )
    if route is not None:
        top.plot(plan[:, 0], plan[:, 1], ":", lw=1.0, color="0.3", label="route")
        top.plot(plan[1:, 0], plan[1:, 1], "kx", ms=7)
    if terrain is not None and terrain.obstacle_list():
        obstacles_drawn(top, terrain, log)
    top.plot(body[:, 0], body[:, 1], lw=1.2, color="C0", label="true path")
    if "pose_error_m_per_m" in metrics:  # the controller's own estimate, from the start
        est = log["pose"][:, :2] + body[0, :2]
        top.plot(est[:, 0], est[:, 1], "--", lw=1.0, color="C3", label="estimated")
    # what was walked and planned, not the whole terrain or every obstacle along it
    top.set_xlim(seen[:, 0].min() - 0.3, seen[:, 0].max() + 0.3)
    top.set_ylim(seen[:, 1].min() - 0.3, seen[:, 1].max() + 0.3)
    top.plot(*body[0, :2], "go", label="start")
    top.plot(*body[-1, :2], "rs", label="end")
    top.set_aspect("equal", adjustable="box")
    top.set_xlabel("x (m, right)")
    top.set_ylabel("y (m, forward)")
    top.set_title("top view, to scale", fontsize=9)
    top.legend(fontsize=8, loc="lower right")
    side.plot((body[:, 0] - body[0, 0]) * 100, body[:, 1] - body[0, 1], lw=1.2)
    side.axvline(0, color="0.6", lw=0.8)
    side.set_xlabel("sideways from the start (cm): stretched")
    side.set_ylabel("forward from the start (m)")
    side.set_title(
        f"lateral deviation {metrics['lateral_deviation_m'] * 100:+.1f} cm, "
        f"heading {metrics['heading_drift_deg']:+.1f} deg",
        fontsize=9,
    )
    fig.suptitle(
        f"{title}: {metrics['forward_distance_m']:.2f} m in the window, "
        f"straightness {metrics['straightness']:.3f}",
        fontsize=10,
    )
    fig.tight_layout()
    save(fig, "path")

    if "command" in log:
        velocity_figure(log, params, title, save)

    def series(name, rows, ylabel, zoom=False, ylines=()):
        k = slice(max(0, len(t) - int(ZOOM_S / params.dt)), None) if zoom else slice(None)
        fig, ax = plt.subplots(figsize=(10, 3.2))
        for y, lab in rows:
            ax.plot(t[k], y[k], lw=0.9, label=lab)
        for y in ylines:
            ax.axhline(y, color="0.6", lw=0.7, ls="--")
        ax.set_xlabel("time (s)")
        ax.set_ylabel(ylabel)
        ax.legend(fontsize=8, loc="upper right", ncol=min(3, len(rows)))
        ax.set_title(title + (f", last {ZOOM_S:g} s" if zoom else ""), fontsize=9, loc="left")
        fig.tight_layout()
        save(fig, name)

    if (params.heading_hold or params.level) and "dz_level" in log:
        body_feedback_figure(log, params, title, save)
    if "battery" in log:
        power_figure(log, title, save)

    series("height", [(body[:, 2] * 1000, "body centre z above z = 0")], "height (mm)")
    series(
        "attitude",
        [
            (np.degrees(log["rpy"][:, i]), lab)
            for i, lab in enumerate(("roll (about y)", "pitch (about x)", "yaw (about z)"))
        ],
        "angle (deg)",
    )

    # one foot: height and force, each on its own axis
    k = slice(max(0, len(t) - int(ZOOM_S / params.dt)), None)
    fig, (az, af) = plt.subplots(2, 1, figsize=(10, 4.5), sharex=True)
    az.plot(t[k], log["feet"][k, 0, 2] * 1000, lw=0.9)
    az.set_ylabel("RF foot z (mm, world)")
    af.plot(t[k], log["forces"][k, 0], lw=0.9, color="C1")
    af.axhline(params.f_low * params.leg_load, color="0.6", ls="--", lw=0.7)
    af.set_ylabel("RF force (N)")
    af.set_xlabel("time (s)")
    _shade_swing(az, t[k], log["swing"][k, 0])
    _shade_swing(af, t[k], log["swing"][k, 0])
    az.set_title(
        f"{title}, last {ZOOM_S:g} s (grey: the controller's swing; dashed: F_L)",
        fontsize=9,
        loc="left",
    )
    fig.tight_layout()
    save(fig, "foot_z")

    # all six foot forces, the feedback state behind each
    fig, axes = plt.subplots(6, 1, figsize=(10, 9), sharex=True)
    for i, ax in enumerate(axes):
        fb = log["fb_state"][k, i]
        for state, colour in FB_COLOURS.items():
            on = fb == state
            ax.fill_between(
                t[k],
                0,
                1,
                where=on,
                color=colour,
                transform=ax.get_xaxis_transform(),
                step="mid",
                linewidth=0,
                label=FB_NAMES[state] if i == 0 else None,
            )
        ax.plot(t[k], log["forces"][k, i], lw=0.9, color="k")
        for f in (params.f_low, params.f_high):
            ax.axhline(f * params.leg_load, color="0.5", ls="--", lw=0.6)
        ax.set_ylabel(f"{LEGS[i]} (N)")
    axes[-1].set_xlabel("time (s)")
    axes[0].set_title(
        f"{title}: foot forces, last {ZOOM_S:g} s; behind them the feedback "
        "state (white: swing or off); dashed: F_L and F_H",
        fontsize=9,
        loc="left",
    )
    fig.legend(*axes[0].get_legend_handles_labels(), loc="lower center", ncol=4, fontsize=8)
    fig.tight_layout(rect=(0, 0.03, 1, 1))
    save(fig, "forces")

    # joint targets against the servos' measured angles, RF and LH
    fig, axes = plt.subplots(3, 2, figsize=(10, 6.5), sharex=True)
    for col, leg in enumerate((0, 5)):
        for j, name in enumerate(("TC", "CTr", "FTi")):
            ax = axes[j, col]
            q = 3 * leg + j
            ax.plot(t[k], np.degrees(log["joints_target"][k, q]), lw=1.0, label="target")
            ax.plot(
                t[k], np.degrees(log["joints_measured"][k, q]), lw=1.0, ls="--", label="measured"
            )
            ax.set_ylabel(f"{LEGS[leg]} {name} (deg)")
    axes[0, 0].legend(fontsize=8)
    for ax in axes[-1]:
        ax.set_xlabel("time (s)")
    fig.suptitle(f"{title}: joint targets and measured angles, last {ZOOM_S:g} s", fontsize=10)
    fig.tight_layout()
    save(fig, "joints")

    # the CPG's state and the six leg signals it becomes
    fig, (ax, am, al) = plt.subplots(
        3, 1, figsize=(10, 7), sharex=True, height_ratios=[1, 0.6, 1.4]
    )
    ax.plot(t[k], log["cpg"][k, 0], lw=0.9, label="x1")
    ax.plot(t[k], log["cpg"][k, 1], lw=0.9, label="x2")
    ax.set_ylabel("neuron outputs")
    ax.legend(fontsize=8, loc="upper right")
    am.plot(t[k], log["cpg"][k, 2], lw=0.9, color="C2")
    am.set_ylabel("mu")
    for i in range(6):
        al.plot(t[k], log["signal"][k, i], lw=0.9, label=LEGS[i])
    al.set_ylabel("leg signal")
    al.set_xlabel("time (s)")
    al.legend(fontsize=8, ncol=6, loc="upper right")
    ax.set_title(
        f"{title}: CPG state and leg signals (rising = swing), last {ZOOM_S:g} s",
        fontsize=9,
        loc="left",
    )
    fig.tight_layout()
    save(fig, "cpg")
    return files


def power_figure(log, title, save):
    """The pack's terminal voltage (and the lowest servo supply) with the per-cell warning
    and critical levels, the current drawn, the state of charge; brownouts marked."""
    import numpy as np

    from .power import PowerLimits

    t, (v, a, soc, cells) = log["t"], log["battery"].T
    cells, limits = cells[0], PowerLimits()
    fig, (ax, ax_a) = plt.subplots(2, 1, figsize=(10, 5), sharex=True)
    ax.plot(t, v, lw=1, label="pack, terminal")
    ax.plot(t, log["servo_v"].min(axis=1), lw=0.8, label="lowest servo supply")
    for level, lab in ((limits.warning_v, "warning"), (limits.critical_v, "critical")):
        ax.axhline(cells * level, color="0.5", lw=0.7, ls="--")
        ax.text(t[0], cells * level, f" {lab} ({level:g} V a cell)", fontsize=7, va="bottom")
    for k in np.flatnonzero(log["servo_reset"].any(axis=1)):
        ax.axvline(t[k], color="red", lw=0.8)
    ax.set_ylabel("V")
    ax.legend(fontsize=8, loc="upper right")
    ax.set_title(f"{title}: battery (red: a servo browned out)", fontsize=9, loc="left")
    ax_a.plot(t, a, lw=0.8, color="C2", label="current")
    ax_a.set_ylabel("A")
    ax_a.set_xlabel("time (s)")
    twin = ax_a.twinx()
    twin.plot(t, soc * 100, lw=1, color="C3", label="state of charge")
    twin.set_ylabel("%")
    _twin_legend(ax_a, twin, fontsize=8, loc="upper right")
    fig.tight_layout()
    save(fig, "power")


def velocity_figure(log, params, title, save):
    """Commanded (the velocity in effect) against measured body-frame velocity and yaw
    rate; the measured one is averaged over one gait cycle."""
    import numpy as np

    from .sim.metrics import body_velocity

    t = log["t"]
    p = int(np.median(log["period"]))
    cycle = max(1, p * (2 * p + 1))
    v = body_velocity(log["body"], log["rpy"][:, 2], params.dt)
    kernel = np.ones(cycle) / cycle
    smooth = [np.convolve(v[:, i], kernel, mode="same") for i in range(3)]
    tm = 0.5 * (t[1:] + t[:-1])
    valid = slice(cycle // 2, len(tm) - cycle // 2)
    fig, axes = plt.subplots(3, 1, figsize=(10, 6.5), sharex=True)
    rows = (
        ("vx (right)", "cm/s", 100.0),
        ("vy (forward)", "cm/s", 100.0),
        ("yaw rate", "deg/s", np.degrees(1.0)),
    )
    for i, (ax, (lab, unit, scale)) in enumerate(zip(axes, rows)):
        ax.plot(t, log["command"][:, i] * scale, lw=1.2, color="k", label="commanded (in effect)")
        ax.plot(
            tm[valid],
            smooth[i][valid] * scale,
            lw=1.0,
            color="C3",
            label=f"measured (mean over a gait cycle, {cycle} steps)",
        )
        ax.set_ylabel(f"{lab} ({unit})")
    axes[0].legend(fontsize=8, loc="upper right")
    axes[-1].set_xlabel("time (s)")
    axes[0].set_title(f"{title}: body velocity in the body frame", fontsize=9, loc="left")
    fig.tight_layout()
    save(fig, "velocity")


def outdoor_image(terrain, ax):
    """(the surfaces' colours shaded by height, as an image sampled every 1 cm; its
    extent; its interpolation) of an outdoor terrain, each region's surface named on
    `ax`."""
    import numpy as np

    from .sim.regions import SURFACES

    (x0, x1), (y0, y1) = terrain.x_range, terrain.y_range
    gx, gy = np.meshgrid(np.arange(x0, x1, 0.01), np.arange(y0, y1, 0.01))
    names = terrain.surface_at(gx, gy)
    shade = 0.75 + 0.25 * terrain.heights(gx, gy) / max(terrain.top(), 1e-9)
    img = np.ones(gx.shape + (3,))
    for name, s in SURFACES.items():
        img[names == name] = s.colour
    img *= shade[..., None]
    for r in terrain.regions():
        if r.y1 - r.y0 > 0.3:
            label = r.surface if r.z0 == r.z1 else f"{r.surface} {terrain.slope_deg:g} deg"
            ax.text(
                (r.x0 + r.x1) / 2,
                (r.y0 + r.y1) / 2,
                label,
                ha="center",
                va="center",
                fontsize=7,
                color="0.2",
                rotation=90,
                clip_on=True,  # the view is cut to the path: the names beyond it hidden
                in_layout=False,
            )
    return img, (x0, x1, y0, y1), "nearest"


def terrain_grid(terrain):
    """The terrain's cell heights (mm) as an image: rows y, columns x, over its ranges."""
    import numpy as np

    nx = int(round((terrain.x_range[1] - terrain.x_range[0]) / terrain.cell))
    ny = int(round((terrain.y_range[1] - terrain.y_range[0]) / terrain.cell))
    grid = np.zeros((ny, nx))
    for x, y, h in terrain.cells():
        i = int((y - terrain.y_range[0]) // terrain.cell)
        j = int((x - terrain.x_range[0]) // terrain.cell)
        grid[i, j] = h * 1000
    return grid


def _shade_swing(ax, t, swing):
    ax.fill_between(
        t,
        0,
        1,
        where=swing.astype(bool),
        color="0.85",
        step="mid",
        transform=ax.get_xaxis_transform(),
        linewidth=0,
    )


def course_timeline(log, params, terrain, path, title):
    """The outdoor course over time: the segment under the body (and, with the auto
    gait, the ground it sensed: firm as granite, a slope as the ramp), the gait's period,
    the body's pitch and its speed (over 1 s)."""
    import numpy as np

    from .sim.regions import SURFACES

    t, body = log["t"], log["body"]
    names = [terrain.segment_at(x, y) for x, y in body[:, :2]]
    order = list(dict.fromkeys(n for n in names if n is not None))
    shade = {"ramp up": 0.85, "plateau": 1.0, "ramp down": 0.7}

    def colour(n):
        base = np.array(SURFACES["ramp" if n in shade else n].colour)
        return base * shade.get(n, 1.0)

    fig, axes = plt.subplots(4, 1, figsize=(10, 7), sharex=True, height_ratios=[0.5, 1, 1, 1])
    band = np.array([[colour(n) if n is not None else (1.0, 1.0, 1.0) for n in names]])
    rows = ["ground"]
    if "terrain" in log:  # beneath it, what the auto gait sensed (the ground's colours)
        from .params import TERRAIN_NAMES

        like = {"firm": "granite", "gravel": "gravel", "grass": "grass", "slope": "ramp up"}
        sensed = [TERRAIN_NAMES[int(c)] for c in log["terrain"]]
        band = np.vstack(
            [band, [[colour(like[c]) if c in like else (1.0, 1.0, 1.0) for c in sensed]]]
        )
        rows.append("sensed")
    axes[0].imshow(band, aspect="auto", extent=(t[0], t[-1], 0, len(rows)), interpolation="nearest")
    axes[0].set_yticks([len(rows) - 0.5 - i for i in range(len(rows))], rows)
    handles = [plt.Rectangle((0, 0), 1, 1, color=colour(n)) for n in order]
    axes[0].legend(
        handles,
        order,
        ncol=len(order),
        fontsize=7,
        loc="lower center",
        bbox_to_anchor=(0.5, 1.0),
        frameon=False,
    )
    axes[1].step(t, log["period"], where="post", color="k", lw=1)
    axes[1].set_ylabel("period p")
    axes[1].set_yticks([4, 5, 6, 8, 9])
    axes[2].plot(t, np.degrees(log["rpy"][:, 1]), lw=0.6, color="C1")
    axes[2].set_ylabel("pitch (deg)")
    k = max(1, int(round(1.0 / params.dt)))
    v = np.linalg.norm(body[k:, :2] - body[:-k, :2], axis=1) / (k * params.dt)
    axes[3].plot(t[k:], v * 100, lw=0.8, color="C0")
    axes[3].set_ylabel("speed (cm/s, 1 s)")
    axes[3].set_xlabel("time (s)")
    fig.suptitle(title, fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
