"""Body-level feedback (ours, docs/spec.md section 11) in the simulated walk: the walk
feeds the simulated IMU to the controller and logs what the features did; the switches
through the walk and sweep commands, with their usage errors."""

import numpy as np
import pytest

from hexapod import Params, cli
from hexapod.experiments.config import normalized_config, walk_from_config
from hexapod.params import FLAG_IMU_REJECTED
from hexapod.sim import Terrain
from hexapod.walks import Walk, run_walk


def test_a_walk_feeds_the_imu_to_both_features():
    par = Params(heading_hold=True, level=True)
    log, m = run_walk(Walk(period=8, seconds=6, terrain=Terrain("rough", 2), params=par))
    assert not (log["flags"] & FLAG_IMU_REJECTED).any()  # the sim's IMU: always a reading
    yaw = np.unwrap(log["rpy"][:, 2]) - log["rpy"][0, 2]
    # turned left of the held heading -> a right turn, and the reverse
    assert np.corrcoef(yaw[50:], log["yaw_correction"][50:])[0, 1] < -0.8
    lz = log["dz_level"]
    assert np.abs(lz).max() > 0.05 and (np.abs(lz) <= par.level_max).all()
    assert not m["fell"]


def test_the_switches_as_sweep_keys():
    assert walk_from_config({"body": "both"}).params == Params(heading_hold=True, level=True)
    assert walk_from_config({"body": "level"}).params == Params(level=True)
    assert walk_from_config({"body": "paper"}).params == Params()
    assert walk_from_config({"heading_hold": "on"}).params.heading_hold is True
    for bad, msg in (({"body": "all"}, "body"), ({"body": "both", "level": 1}, "one or")):
        with pytest.raises(ValueError, match=msg):
            normalized_config(bad)


@pytest.mark.parametrize(
    "argv, msg",
    [
        (["walk", "--heading-hold", "--forward-model"], "--heading-hold steers"),
        (["walk", "--controller", "firmware", "--no-feedback"], "image's parameters"),
        (["sweep", "--grid", "level=0,1", "--level", "--out", ""], "one or the other"),
    ],
)
def test_usage_errors(argv, msg, capsys):
    assert cli.main(argv) == 2
    assert msg in capsys.readouterr().err


def test_a_firmware_walk_refuses_other_parameters():
    with pytest.raises(
        ValueError,
        match="only heading_hold, level, incline, auto_gait, a route, avoid, avoid_memory",
    ):
        Walk(controller="firmware", params=Params(level=True, level_kp=1.0))
    Walk(controller="firmware", params=Params(level=True, heading_hold=True))


def test_the_adaptive_summary_pairs_seeds_and_counts_new_falls():
    """hexapod/experiments/adaptive.py on made-up runs: ratios of means over the seeds
    both variants have, falls that the paper controller did not have on that seed."""
    from hexapod.experiments.adaptive import VARIANTS, summarize, verdicts

    def run(body, seed, rms, fell=False):
        m = {
            "roll_rms_deg": rms,
            "pitch_rms_deg": rms,
            "heading_drift_deg": -seed,
            "speed_m_s": 0.1,
            "z_detrended_sd_m": 0.004,
            "height_footprint_sd_m": 0.003,
            "ground_detrended_sd_m": 0.002,
            "forward_distance_m": 1.0,
            "height_footprint_mean_m": 0.11,
            "stance_slip_mm_s": 10.0,
            "fell": fell,
        }
        return {
            "config": {"terrain": "rough", "period": 5, "body": body, "seed": seed},
            "metrics": m,
        }

    runs = [run("paper", s, 2.0, fell=s == 1) for s in (1, 2)]
    runs += [run(v, s, 0.5, fell=s == 1 or v == "both") for v in VARIANTS[1:] for s in (1, 2)]
    runs.append(run("level", 3, 0.1))  # no paper run on seed 3: left out of the pairing
    rows = summarize(runs)[("rough", 5)]
    assert rows["level"]["seeds"] == 2 and rows["level"]["attitude_ratio"] == 0.25
    assert rows["level"]["drift_abs_deg"] == 1.5
    assert (rows["level"]["falls"], rows["level"]["new_falls"]) == (1, 0)
    assert (rows["both"]["falls"], rows["both"]["new_falls"]) == (2, 1)
    checks = dict(verdicts({("rough", 5): rows}))
    assert [ok for what, ok in checks.items() if "new falls" in what] == [True, True, False]
