"""The fixed inputs of the golden-output test (tests/test_golden.py, tools/golden.py)."""

import hashlib

import numpy as np

from hexapod import Params

STEPS = 800


def forces(seed, steps=STEPS):
    """Loads that drive every feedback state: around the static load, feet in the air,
    hard steps, and readings that are not readings (NaN, inf, negative)."""
    rng = np.random.default_rng(seed)
    load = Params().leg_load
    f = rng.uniform(0.0, 2.2, (steps, 6)) * load
    f[rng.random(f.shape) < 0.1] = 0.0
    f[rng.random(f.shape) < 0.02] = np.nan
    f[rng.random(f.shape) < 0.01] = -0.5
    f[rng.random(f.shape) < 0.01] = np.inf
    return f


def schedule(*pairs, steps=STEPS):
    """Periods per step: (from step, period), ..."""
    p = np.zeros(steps, np.int32)
    for start, period in pairs:
        p[start:] = period
    return p


def commands(*rows, steps=STEPS):
    """Commands per step: (at step, vx, vy, yaw_rate), ...; NaN rows between them."""
    c = np.full((steps, 3), np.nan)
    for t, *v in rows:
        c[t] = v
    return c


def imu(seed, steps=STEPS):
    """IMU roll, pitch, yaw (rad): swaying body, a heading that drifts through +-pi, and
    readings that are not readings (NaN, inf, beyond 2 pi)."""
    rng = np.random.default_rng(seed)
    t = np.arange(steps) * 0.02
    a = np.stack(
        [
            0.05 * np.sin(2.1 * t) + rng.normal(0, 0.01, steps),
            0.04 * np.cos(1.3 * t) + rng.normal(0, 0.01, steps),
            (2.9 + 0.01 * np.cumsum(rng.normal(0.3, 1, steps)) + np.pi) % (2 * np.pi) - np.pi,
        ],
        axis=1,
    )
    a[rng.random(a.shape) < 0.02] = np.nan
    a[rng.random(a.shape) < 0.005] = np.inf
    a[rng.random(a.shape) < 0.005] = 7.0
    return a


BODY = dict(heading_hold=True, level=True)

CASES = {
    **{f"p{p}": (Params(), p, forces(p), None) for p in (1, 4, 5, 6, 8, 9)},
    "switch-6-8": (Params(), 6, forces(68), schedule((0, 6), (400, 8))),
    "switch-4-9-5": (Params(), 4, forces(495), schedule((0, 4), (250, 9), (550, 5))),
    "forward-model": (Params(model=1), 4, forces(40), None),
    "semicircle": (Params(swing_profile=1), 5, forces(50), None),
    "no-feedback": (Params(feedback=False), 8, forces(80), None),
    "latch-reset": (Params(latch_reset=True), 6, forces(60), schedule((0, 6), (300, 8))),
    "paper-rates": (Params(r_fast=0.3, r_slow=0.1), 5, forces(51), None),
    # steering (docs/spec.md section 10): turns, sidesteps, reversal, saturation, clamping
    "steer-4": (
        Params(),
        4,
        forces(41),
        None,
        commands(
            (50, 0.0, 0.1, 0.0),
            (150, 0.05, 0.0, 0.4),
            (300, -0.3, -0.2, 0.0),
            (450, 0.0, 0.0, -1e6),
            (600, 0.02, -0.08, 0.2),
        ),
    ),
    "steer-switch-5-8": (
        Params(),
        5,
        forces(58),
        schedule((0, 5), (350, 8), (600, 4)),
        commands((10, -0.03, 0.05, -0.1), (500, 0.1, 0.0, 0.0)),
    ),
    # body-level feedback (ours, section 11): on, with and without a command, and off
    # with the IMU fed (it must change nothing then)
    "body-5": (Params(**BODY), 5, forces(52), None, None, imu(52)),
    "body-steer-switch-8-4": (
        Params(**BODY, level_ki=40.0, level_kp=1.0, level_tau=0.1),
        8,
        forces(84),
        schedule((0, 8), (500, 4)),
        commands((100, 0.0, 0.04, 0.2), (400, 0.02, 0.0, -0.1)),
        imu(84),
    ),
    "body-heading-only-4": (Params(heading_hold=True), 4, forces(44), None, None, imu(44)),
    "body-level-only-9": (
        Params(level=True, feedback=False, level_rate=0.03),
        9,
        forces(94),
        None,
        None,
        imu(94),
    ),
    "body-off-imu-6": (Params(), 6, forces(6), None, None, imu(6)),
    # the pose estimate (ours, section 14), with heading hold and a command
    "pose-steer-5": (
        Params(pose=True, heading_hold=True),
        5,
        forces(55),
        None,
        commands((50, 0.02, 0.03, 0.2)),
        imu(55),
    ),
}


def digests(core, params, period, f, periods, cmds=None, imu=None):
    """{field: sha256 of its bytes} of core.Controller(params, period).run(f, periods,
    cmds, imu)."""
    res = core.Controller(params, period).run(f, periods, cmds, imu)
    return {
        k: hashlib.sha256(np.ascontiguousarray(v).tobytes()).hexdigest()
        for k, v in sorted(res.items())
    }
