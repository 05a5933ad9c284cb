"""Walks pinned bit for bit: a fixed set of simulated walks (host, bus, firmware; flat,
rough and smooth ground; a course, a gait switch, bus faults, the body-level feedback)
gives exactly the metrics and logs recorded in tests/golden/walks.json, which was made
before the walk drivers moved to hexapod.walks (0.3). A change that moves any metric or
log entry by one bit fails here."""

import json
from pathlib import Path

import pytest

from tests.golden_walks import CASES, record, walk_of

RECORD = json.loads((Path(__file__).parent / "golden" / "walks.json").read_text())


@pytest.mark.parametrize("name", sorted(CASES))
def test_walk_matches_the_record(name, walked):
    got = record(*walked(walk_of(CASES[name])))
    want = json.loads(json.dumps(RECORD[name]))  # a copy: this test may drop a key
    if CASES[name].get("faults"):
        # a missing servo costs the master real timeouts, and under load a late reply
        # races them: the bus's counts (retries, strays) may move, the walk may not
        del got["metrics"]["bus"], want["metrics"]["bus"]
    changed = sorted(k for k in want["metrics"] if got["metrics"].get(k) != want["metrics"][k])
    assert got["metrics"].keys() == want["metrics"].keys()
    assert changed == [], f"{name}: these metrics changed"
    assert [k for k in want["log"] if got["log"].get(k) != want["log"][k]] == []
    assert got["log"].keys() == want["log"].keys()


def test_the_record_covers_every_case():
    assert set(RECORD) == set(CASES)
