"""Body-level feedback (ours, docs/spec.md section 11) in the simulated walk: the walk
feeds the simulated IMU to the controller and logs what the features did; the switches
through the walk and sweep commands, with their usage errors."""
import numpy as np
import pytest

from hexapod import Params, cli
from hexapod.experiments.config import normalize, walk_of
from hexapod.sim import Terrain
from hexapod.sim.walk import Walk, run_walk


def test_a_walk_feeds_the_imu_to_both_features():
    par = Params(heading_hold=True, level=True)
    log, m = run_walk(Walk(period=8, seconds=6, terrain=Terrain("rough", 2), params=par))
    assert not (log["flags"] & 16).any()  # the sim's IMU: always a reading
    yaw = np.unwrap(log["rpy"][:, 2]) - log["rpy"][0, 2]
    # turned left of the held heading -> a right turn, and the reverse
    assert np.corrcoef(yaw[50:], log["yaw_correction"][50:])[0, 1] < -0.8
    lz = log["dz_level"]
    assert np.abs(lz).max() > 0.05 and (np.abs(lz) <= par.level_max).all()
    assert not m["fell"]


def test_the_switches_as_sweep_keys():
    assert walk_of({"body": "both"}).params == Params(heading_hold=True, level=True)
    assert walk_of({"body": "level"}).params == Params(level=True)
    assert walk_of({"body": "paper"}).params == Params()
    assert walk_of({"heading_hold": "on"}).params.heading_hold is True
    for bad, msg in (({"body": "all"}, "body"), ({"body": "both", "level": 1}, "one or")):
        with pytest.raises(ValueError, match=msg):
            normalize(bad)


@pytest.mark.parametrize("argv, msg", [
    (["walk", "--heading-hold", "--forward-model"], "--heading-hold steers"),
    (["walk", "--controller", "firmware", "--no-feedback"], "image's parameters"),
    (["sweep", "--grid", "level=0,1", "--level", "--out", ""], "one or the other"),
])
def test_usage_errors(argv, msg, capsys):
    assert cli.main(argv) == 2
    assert msg in capsys.readouterr().err


def test_a_firmware_walk_refuses_other_parameters():
    with pytest.raises(ValueError, match="only heading_hold and level"):
        Walk(controller="firmware", params=Params(level=True, level_kp=1.0))
    Walk(controller="firmware", params=Params(level=True, heading_hold=True))
