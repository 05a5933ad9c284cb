"""The paper's controller pinned bit for bit: both builds reproduce the recorded
digests of every output field on fixed inputs (every gait, gait switches, the forward
model, the semicircle swing, feedback off, the latch-reset variant, the paper's rates,
and two steering schedules; with no command set, the paper's controller to the bit).
A change that moves any output by one bit fails here, even one made the same way in C
and in Python. tools/golden.py rewrites the record, for a change that is meant."""

import json
from pathlib import Path

import numpy as np
import pytest

from tests.golden_cases import CASES, digests

GOLDEN = json.loads((Path(__file__).parent / "golden" / "controller.json").read_text())


@pytest.mark.parametrize("name", sorted(CASES))
def test_outputs_match_the_record(core, name):
    got = digests(core, *CASES[name])
    want = GOLDEN[name]
    assert got.keys() == want.keys()
    assert [k for k in want if got[k] != want[k]] == [], f"{name}: these fields changed"


def test_the_record_covers_every_case():
    assert set(GOLDEN) == set(CASES)


def test_the_imu_changes_nothing_with_the_body_feedback_off():
    """The record's case that feeds the IMU with both features off is its paper case."""
    (par, period, forces, *_), (par6, period6, forces6, *_) = CASES["body-off-imu-6"], CASES["p6"]
    assert (par, period) == (par6, period6) and np.array_equal(forces, forces6, equal_nan=True)
    assert GOLDEN["body-off-imu-6"] == GOLDEN["p6"]
