"""A fixed set of simulated walks (host, bus, firmware; flat, rough, smooth) whose metrics
and logs tests/golden/walks.json records to the bit, so that moving code around cannot
change a walk unseen (tests/test_golden_walks.py). `python tools/golden.py --walks`
rewrites the record, only for a change of behaviour that is meant."""

import hashlib
import json

import numpy as np

CASES = {
    "host-flat-p4": dict(controller="host", period=4),
    "host-rough-p5-body": dict(
        controller="host", period=5, terrain=("rough", 7), heading_hold=True, level=True
    ),
    "host-smooth-p4-course-switch": dict(
        controller="host",
        period=4,
        terrain=("smooth", 3),
        course=((0.0, 0.02, 0.05, 0.2), (1.8, 0.0, 0.04, -0.1)),
        switch=(8, 2.2),
    ),
    "bus-flat-p4": dict(controller="bus", period=4),
    "bus-rough-p5-missing": dict(
        controller="bus", period=5, terrain=("rough", 7), faults={"missing": [5], "drop": 0.02}
    ),
    "firmware-flat-p4": dict(controller="firmware", period=4),
    "firmware-rough-p5-body": dict(
        controller="firmware",
        period=5,
        terrain=("rough", 7),
        heading_hold=True,
        level=True,
        command=(0.0, 0.04, 0.1),
    ),
}
SECONDS = 3.0


def walk_of(case):
    """The case as a hexapod.walks.Walk."""
    from hexapod import Params, Terrain, Walk

    kind, seed = case.get("terrain", ("flat", 0))
    to, at = case.get("switch", (None, None))
    return Walk(
        period=case["period"],
        seconds=SECONDS,
        terrain=Terrain(kind, seed),
        params=Params(heading_hold=bool(case.get("heading_hold")), level=bool(case.get("level"))),
        controller=case["controller"],
        command=case.get("command"),
        course=case.get("course"),
        switch_to=to,
        switch_at=at,
        faults=case.get("faults"),
    )


def digest(a):
    a = np.ascontiguousarray(a)
    return hashlib.sha256(str(a.dtype).encode() + str(a.shape).encode() + a.tobytes()).hexdigest()[
        :16
    ]


def record(log, metrics):
    """What the record holds of a walk: its metrics (floats as JSON writes them: every bit)
    and a digest of each log array. Not the firmware's cost line ("C p=... max=..."): in
    the loop, when a UART interrupt lands inside a step depends on the host's timing, and
    the worst step's count moves by tens of instructions under load (bench/firmware.py
    measures the cost on scripted runs, where it repeats)."""
    metrics = json.loads(json.dumps(metrics))
    if "firmware" in metrics:
        metrics["firmware"] = [line for line in metrics["firmware"] if not line.startswith("C ")]
    return {"metrics": metrics, "log": {k: digest(v) for k, v in sorted(log.items())}}
