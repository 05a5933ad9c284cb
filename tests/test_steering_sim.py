"""Steering in the simulation on flat ground (docs/simulation.md): for each gait tested,
turning in place, sidestepping and walking backwards at 60 % of the gait's limits reach
the command: yaw rate within 15 %, body velocity within 20 %, less than 2 deg/s of
unwanted turn. The full table is `hexapod experiment steering`."""

import pytest

from hexapod.experiments.steering import cases, judge
from hexapod.walks import Walk, run_walk

WANTED = ("turn right 60 %", "sidestep left 60 %", "backwards 60 %", "arc R 0.5 m")


@pytest.mark.parametrize("period", [4, 5, 8])
@pytest.mark.parametrize("case", WANTED)
def test_walk_follows_the_command(period, case):
    c = dict(cases(period))[case]
    row = judge(c, run_walk(Walk(period=period, seconds=8.0, command=c))[1])
    assert row["ok"], row
