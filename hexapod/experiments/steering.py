"""The steering experiment (docs/simulation.md): on flat ground, for p = 4, 5 and 8, turns
in place, sidesteps, walking backwards and arcs, each a fraction of the gait's limits
(hexapod.command); commanded against measured, a table and a figure; and one walk
through a course of commands with its path."""

import math
import os

import numpy as np

from ..params import Params
from ..velocity_limits import command_limits
from ..walks import Walk, run_walk
from .runs import run_walks

PERIODS = (4, 5, 8)
YAW_TOLERANCE, SPEED_TOLERANCE, UNWANTED_TURN_DEG_S = 0.15, 0.20, 2.0


def cases(period, params=None):
    """(name, (vx, vy, yaw_rate)) for one gait: fractions of its limits (default Params)."""
    lim = command_limits(params if params is not None else Params(), period)
    v, w = lim["speed_m_s"], lim["yaw_rate_rad_s"]
    arc = 0.4 * v
    full = 0.999  # "at the limit": exactly 1 can round to a stride 1 ulp long, saturated
    return [
        ("turn left 30 %", (0.0, 0.0, 0.3 * w)),
        ("turn left 60 %", (0.0, 0.0, 0.6 * w)),
        ("turn left 90 %", (0.0, 0.0, 0.9 * w)),
        ("turn right 60 %", (0.0, 0.0, -0.6 * w)),
        ("turn left at limit", (0.0, 0.0, full * w)),
        ("forward 60 %", (0.0, 0.6 * v, 0.0)),
        ("backwards 60 %", (0.0, -0.6 * v, 0.0)),
        ("forward at limit", (0.0, full * v, 0.0)),
        ("sidestep right 60 %", (0.6 * v, 0.0, 0.0)),
        ("sidestep left 60 %", (-0.6 * v, 0.0, 0.0)),
        ("sidestep at limit", (full * v, 0.0, 0.0)),
        ("diagonal 60 %", (0.6 * v / math.sqrt(2), 0.6 * v / math.sqrt(2), 0.0)),
        ("arc R 0.5 m", (0.0, arc, arc / 0.5)),
        ("arc back R 1 m", (0.0, -arc, arc / 1.0)),
    ]


def judge(c, m):
    """The row of one walk: commanded, measured, errors and whether it passes the
    tolerances of docs/simulation.md."""
    v_cmd = np.array(c[:2])
    v = np.array(m["velocity_body_m_s"])
    w_cmd, w = math.degrees(c[2]), m["body_yaw_rate_deg_s"]
    row = {
        "command": [c[0], c[1], w_cmd],
        "measured": [float(v[0]), float(v[1]), w],
        "saturated": m["command_saturated"],
        "fell": m["fell"],
    }
    ok = not m["fell"] and m["command_saturated"] == 0.0
    if np.linalg.norm(v_cmd) > 0:
        row["speed_error"] = float(np.linalg.norm(v - v_cmd) / np.linalg.norm(v_cmd))
        ok &= row["speed_error"] <= SPEED_TOLERANCE
    if w_cmd != 0:
        row["yaw_error"] = abs(w - w_cmd) / abs(w_cmd)
        ok &= row["yaw_error"] <= YAW_TOLERANCE
    else:
        row["unwanted_turn_deg_s"] = abs(w)
        ok &= row["unwanted_turn_deg_s"] < UNWANTED_TURN_DEG_S
    row["ok"] = bool(ok)
    return row


# the course of the one long walk: (t s, vx, vy m/s, yaw rate deg/s)
COURSE = (
    (0.0, 0.0, 0.12, 0.0),
    (4.0, 0.0, 0.08, 25.0),
    (8.0, 0.08, 0.0, 0.0),
    (11.0, 0.0, -0.08, 0.0),
    (14.0, -0.05, 0.05, -20.0),
    (18.0, 0.0, 0.0, -35.0),
)
COURSE_SECONDS = 22.0


def steering(engine, seeds=20, seconds=10.0, outdir="out/experiments"):
    """Run the experiment on the engine (no seeds: flat ground); returns (summary, text,
    figure path)."""
    plan = [(p, name, c) for p in PERIODS for name, c in cases(p)]
    ms = run_walks(
        engine,
        [
            {
                "period": p,
                "seconds": seconds,
                "vx": c[0],
                "vy": c[1],
                "yaw_rate_deg_s": math.degrees(c[2]),
            }
            for p, _, c in plan
        ],
        label="steering",
    )
    rows = [{"period": p, "case": name, **judge(c, m)} for (p, name, c), m in zip(plan, ms)]
    course = Walk(
        period=4,
        seconds=COURSE_SECONDS,
        course=tuple((t, vx, vy, math.radians(w)) for t, vx, vy, w in COURSE),
    )
    log, course_m = engine.call(run_walk, course)
    fig = os.path.join(outdir, "steering.png")
    figure(rows, fig)
    course_figure(log, os.path.join(outdir, "steering-course.png"))
    summary = {
        "runs": rows,
        "passed": sum(r["ok"] for r in rows),
        "total": len(rows),
        "course": {
            "rows": COURSE,
            "metrics": course_m,
            "figure": os.path.join(outdir, "steering-course.png"),
        },
    }
    return summary, table(rows, seconds), fig


def table(rows, seconds):
    lines = [
        f"steering on flat ground, {seconds:g} s walks: commanded vs measured (body frame; "
        f"pass: yaw within {YAW_TOLERANCE:.0%}, speed within {SPEED_TOLERANCE:.0%}, "
        f"unwanted turn < {UNWANTED_TURN_DEG_S:g} deg/s)",
        f"{'p':>2} {'case':<20} {'vx':>6} {'vy':>6} {'yaw':>6}   {'vx':>6} {'vy':>6} "
        f"{'yaw':>6}  {'speed err':>9} {'yaw err':>7} {'stray':>6}  ok",
        f"{'':<23} {'commanded (cm/s, deg/s)':<22}   {'measured':<21}",
    ]
    for r in rows:
        c, m = r["command"], r["measured"]
        se = f"{r['speed_error']:.1%}" if "speed_error" in r else "-"
        ye = f"{r['yaw_error']:.1%}" if "yaw_error" in r else "-"
        st = f"{r['unwanted_turn_deg_s']:.2f}" if "unwanted_turn_deg_s" in r else "-"
        lines.append(
            f"{r['period']:>2} {r['case']:<20} {c[0] * 100:>6.2f} {c[1] * 100:>6.2f} "
            f"{c[2]:>6.2f}   {m[0] * 100:>6.2f} {m[1] * 100:>6.2f} {m[2]:>6.2f}  "
            f"{se:>9} {ye:>7} {st:>6}  {'yes' if r['ok'] else 'NO'}"
        )
    lines.append(
        f"{sum(r['ok'] for r in rows)} of {len(rows)} within the tolerances "
        "(stray: yaw rate of a walk commanded not to turn, deg/s)"
    )
    return "\n".join(lines)


def figure(rows, path):
    from ..plots import plt  # pyplot on the Agg backend

    fig, (aw, av) = plt.subplots(1, 2, figsize=(10, 4.6))
    for p, colour in zip(PERIODS, ("C0", "C1", "C2")):
        rp = [r for r in rows if r["period"] == p]
        turn = [r for r in rp if r["command"][2] != 0]
        aw.plot(
            [r["command"][2] for r in turn],
            [r["measured"][2] for r in turn],
            "o",
            color=colour,
            label=f"p = {p}",
        )
        move = [r for r in rp if "speed_error" in r]
        av.plot(
            [math.hypot(*r["command"][:2]) * 100 for r in move],
            [math.hypot(*r["measured"][:2]) * 100 for r in move],
            "o",
            color=colour,
            label=f"p = {p}",
        )
    for ax, tol, unit in (
        (aw, YAW_TOLERANCE, "yaw rate (deg/s)"),
        (av, SPEED_TOLERANCE, "speed (cm/s)"),
    ):
        lo, hi = ax.get_xlim()
        x = np.linspace(min(lo, 0), hi, 2)
        ax.plot(x, x, color="k", lw=0.8)
        ax.fill_between(
            x, x * (1 - tol), x * (1 + tol), color="0.85", zorder=0, label=f"+-{tol:.0%}"
        )
        ax.set_xlabel(f"commanded {unit}")
        ax.set_ylabel(f"measured {unit}")
        ax.legend(fontsize=8)
    aw.set_title("turns and arcs", fontsize=9)
    av.set_title("translation: forward, backwards, sideways, diagonal, arcs", fontsize=9)
    fig.suptitle("steering on flat ground: commanded against measured", fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def course_figure(log, path):
    from ..plots import plt  # pyplot on the Agg backend

    body, yaw, t = log["body"], log["rpy"][:, 2], log["t"]
    starts = [row[0] for row in COURSE] + [t[-1]]
    fig, ax = plt.subplots(figsize=(7, 7))
    for i, row in enumerate(COURSE):
        k = (t >= starts[i]) & (t <= starts[i + 1])
        ax.plot(
            body[k, 0],
            body[k, 1],
            lw=1.6,
            color=f"C{i}",
            label=f"{row[0]:g} s: vx {row[1]:+.2f} vy {row[2]:+.2f} m/s, yaw {row[3]:+g} deg/s",
        )
    every = int(1.0 / (t[1] - t[0]))
    ax.quiver(
        body[::every, 0],
        body[::every, 1],
        -np.sin(yaw[::every]),
        np.cos(yaw[::every]),
        angles="xy",
        scale=25,
        width=0.004,
        color="0.3",
    )
    ax.plot(*body[0, :2], "go")
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.legend(fontsize=8, loc="best")
    ax.set_title("p = 4, flat: a course of commands (arrows: heading, once a second)", fontsize=9)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
