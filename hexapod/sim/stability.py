"""Static stability and the cost of transport, from a walk's log (ours; docs/spec.md
section 15, docs/simulation.md "Slopes" and "Cost of transport").

The normalised energy stability margin (NESM; Hirose, Tsukagoshi and Yoneda 2001, after
Messuri and Klein 1985): tipped about an edge of the support polygon (the stance feet's
contact points), the centre of mass moves on a circle about that edge; the NESM is the
least rise to the top of such a circle over the polygon's edges, in metres (the energy
over m g). Positive: statically stable. With the centre of mass outside the polygon
seen from above, it is that rise about the edge it has crossed, negative. Unlike the
static stability margin it counts height, so it falls as a slope steepens."""

import math

import numpy as np

from .regions import SLOPE_END, SLOPE_RUN_IN
from .robot import RobotModel

CONTACT_N = 0.5  # N on a foot's spring: it carries weight (what the video marks)
CONTACT_GAP = 0.002  # m: a foot this near the ground stands on it (the support polygon's)
CLEAR_OF_SLOPE = 0.4  # m: the body centre this far past the ramp's foot has every foot off it


def centre_of_mass(skeleton, halves, par):
    """The robot's centre of mass per step, world frame [n, 3]: the body halves' centres
    and each link's mass at the middle of its capsule (coxa TC-CTr, femur CTr-FTi,
    tibia FTi-foot), the foot's at its centre; skeleton [n, 6, 4, 3], halves [n, 2, 3, 4]
    as the log holds them."""
    body = halves[:, :, :, 3].sum(axis=1) * (par.body_mass / 2)
    links = (
        par.coxa_mass * (skeleton[:, :, 0] + skeleton[:, :, 1]) / 2
        + par.femur_mass * (skeleton[:, :, 1] + skeleton[:, :, 2]) / 2
        + par.tibia_mass * (skeleton[:, :, 2] + skeleton[:, :, 3]) / 2
        + par.foot_mass * skeleton[:, :, 3]
    ).sum(axis=1)
    return (body + links) / par.total_mass


def _hull(points):
    """Indices of the convex hull of 2D points, counter-clockwise (Andrew's chain)."""
    order = sorted(range(len(points)), key=lambda i: (points[i][0], points[i][1]))

    def cross(o, a, b):
        return (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])

    chain: list[int] = []
    for pass_ in (order, order[::-1]):
        part: list[int] = []
        for i in pass_:
            while len(part) >= 2 and cross(points[part[-2]], points[part[-1]], points[i]) <= 0:
                part.pop()
            part.append(i)
        chain += part[:-1]
    return chain


def nesm(contacts, com):
    """The NESM (m) of one step: contacts [k, 3], the stance feet's contact points;
    com [3]. NaN with fewer than three feet down, or all of them in a line."""
    if len(contacts) < 3:
        return math.nan
    hull = _hull(contacts[:, :2])
    if len(hull) < 3:
        return math.nan
    best, outside = math.inf, False
    for a, b in zip(hull, hull[1:] + hull[:1]):
        p, q = contacts[a], contacts[b]
        e = (q - p) / np.linalg.norm(q - p)
        r = com - p
        along = r @ e
        radius = float(np.linalg.norm(r - along * e))
        rise = float(p[2] + along * e[2] + radius * math.sqrt(max(0.0, 1 - e[2] ** 2)) - com[2])
        left = (q[0] - p[0]) * (com[1] - p[1]) - (q[1] - p[1]) * (com[0] - p[0])
        if left < 0:  # beyond this edge, seen from above
            if not outside or rise < best:
                best, outside = rise, True
        elif not outside:
            best = min(best, rise)
    return -best if outside else best


def nesm_series(log, par, terrain):
    """The NESM of every step of a log [n], over the feet within CONTACT_GAP of the
    ground by the simulation's truth. Not by the foot springs: a lightly loaded foot
    (0.3-0.5 N) still holds the robot up, and a foot just lifted rings on its spring
    (up to 1.4 N measured 3 mm above the ground)."""
    feet = log["feet"]
    points = feet - np.array([0.0, 0.0, RobotModel.FOOT_RADIUS])
    stance = points[..., 2] - terrain.heights(feet[..., 0], feet[..., 1]) < CONTACT_GAP
    com = centre_of_mass(log["skeleton"], log["halves"], par)
    return np.array([nesm(points[k][stance[k]], com[k]) for k in range(len(com))])


def stability_metrics(log, par, terrain, start):
    """nesm_min_m and nesm_median_m over the window from step `start`, the share of its
    steps with the NESM <= 0 or fewer than three feet down; and on the slope terrain
    its slope_metrics."""
    every = nesm_series(log, par, terrain)
    s = every[start:]
    known = s[np.isfinite(s)]
    return {
        "nesm_min_m": float(known.min()) if len(known) else None,
        "nesm_median_m": float(np.median(known)) if len(known) else None,
        "nesm_unstable": float(np.mean(~(s > 0))) if len(s) else 0.0,
        **(slope_metrics(log, every, par.dt) if terrain.kind == "slope" else {}),
    }


def energy_metrics(log, par, start, path):
    """The joints' positive work over the window (energy_j), its mean power, and the
    specific resistance E / (m g d), d the path walked (m); None for a path under 1 cm."""
    work = log["work_j"][start:]
    e = float(work[-1] - work[0])
    seconds = (len(work) - 1) * par.dt
    return {
        "energy_j": e,
        "mechanical_power_w": e / seconds if seconds > 0 else 0.0,
        "specific_resistance": (
            e / (par.total_mass * par.gravity * path) if path >= 0.01 else None
        ),
    }


def slope_metrics(log, nesm_all, dt):
    """On the slope terrain: whether the body went up, over and down (`slope_crossed`:
    its centre CLEAR_OF_SLOPE past the ramp down's foot), the time from the ramp's foot
    (`slope_time_s`), the furthest it slid back down (`slide_back_m`: below its own
    furthest point so far, while on the ramps), the least NESM there and the share of
    its steps there with the NESM <= 0 or fewer than three feet down; from the log's
    start (the robot is on the flat run-in until then)."""
    y = log["body"][:, 1]
    on = (y >= SLOPE_RUN_IN) & (y <= SLOPE_END + CLEAR_OF_SLOPE)
    past = np.flatnonzero(y > SLOPE_END + CLEAR_OF_SLOPE)
    begun = np.flatnonzero(y >= SLOPE_RUN_IN)
    known = nesm_all[on & np.isfinite(nesm_all)]
    return {
        "slope_nesm_unstable": float(np.mean(~(nesm_all[on] > 0))) if on.any() else 0.0,
        "slope_crossed": bool(len(past)),
        "slope_time_s": float((past[0] - begun[0]) * dt) if len(past) else None,
        "slide_back_m": float((np.maximum.accumulate(y) - y)[on].max()) if on.any() else 0.0,
        "slope_nesm_min_m": float(known.min()) if len(known) else None,
    }
