"""The gait table of docs/spec.md section 3, measured from the controller alone (no robot).

For a period p: run from reset with no force readings' influence (feedback
off), find when the swing/stance pattern becomes periodic, the period, swing
length per leg, and which legs swing together, in order.
"""

import numpy as np

from .params import LEGS, NLEGS, Params


def gait_period(p):
    """Gait period in steps: one swing window plus p - 1 stance windows of 2p + 1."""
    return p * (2 * p + 1)


def run_controller(core, p, steps, params=None, periods=None):
    params = params if params is not None else Params(feedback=False)
    ctl = core.Controller(params, p)
    return ctl.run(np.zeros((steps, NLEGS)), periods)


def periodic_from(pattern, period):
    """First step t0 with pattern[t] == pattern[t + period] for every later t; None if never."""
    n = len(pattern)
    if n <= period:
        return None
    same = np.all(pattern[:-period] == pattern[period:], axis=1)
    bad = np.flatnonzero(~same)
    t0 = 0 if len(bad) == 0 else int(bad[-1]) + 1
    return t0 if t0 < n - 2 * period else None


def smallest_period(pattern, tail, pmax=400):
    """Smallest P for which the last `tail` steps repeat with period P (None if none)."""
    seg = pattern[-tail:]
    for P in range(1, min(pmax, tail // 2) + 1):
        if np.array_equal(seg[:-P], seg[P:]):
            return P
    return None


def swing_intervals(swing_cycle):
    """Per leg, (onset, length) of its swing within one cycle (cyclic); None if no swing."""
    out: list[tuple[int, int] | None] = []
    n = len(swing_cycle)
    for leg in range(NLEGS):
        col = swing_cycle[:, leg].astype(bool)
        if not col.any():
            out.append(None)
            continue
        onsets = [t for t in range(n) if col[t] and not col[t - 1]]
        out.append((onsets[0], int(col.sum())) if onsets else (0, n))
    return out


def swing_groups(intervals, cycle):
    """Legs whose swing onsets lie within a quarter swing of each other, in order of onset."""
    legs = sorted((iv[0], leg) for leg, iv in enumerate(intervals) if iv is not None)
    groups: list[dict] = []
    for onset, leg in legs:
        for g in groups:
            o0, length = g["onset"], intervals[g["legs"][0]][1]
            d = min((onset - o0) % cycle, (o0 - onset) % cycle)
            if d <= length / 4:
                g["legs"].append(leg)
                break
        else:
            groups.append({"onset": onset, "legs": [leg]})
    return [[LEGS[leg] for leg in g["legs"]] for g in groups]


def analyze(core, p, steps=3000, params=None):
    """Measured gait of period p: a dict for the table, the JSON and the tests."""
    res = run_controller(core, p, steps, params)
    swing = res["swing"]
    P = gait_period(p)
    measured = smallest_period(swing, tail=min(steps // 2, 1200))
    t0 = periodic_from(swing, measured) if measured else None
    row = {
        "period": p,
        "gait_period": P,
        "measured_period": measured,
        "periodic_from": t0,
        "mu_final": float(res["mu"][-1]),
    }
    if measured is None or not swing[-measured:].any():
        row.update(swing_steps=[0] * NLEGS, groups=[], stands_still=not swing[-P:].any())
        return row, res
    cycle = swing[-measured:]
    iv = swing_intervals(cycle)
    row.update(
        swing_steps=[0 if v is None else v[1] for v in iv],
        groups=swing_groups(iv, measured),
        stands_still=False,
    )
    return row, res


def rotate_to(groups, leg="RH"):
    """The cyclic group order started at the group holding `leg`."""
    for i, g in enumerate(groups):
        if leg in g:
            return groups[i:] + groups[:i]
    return groups
