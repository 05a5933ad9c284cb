"""`hexapod gaits` and the implementation switch, as a user runs them."""
import json
import os
import subprocess
import sys

from hexapod.cli import main


def test_gaits_json_and_png(tmp_path, capsys):
    assert main(["gaits", "--period", "4", "--period", "1", "--json", "--out",
                 str(tmp_path)]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert doc["command"] == "gaits" and doc["settings"]["periods"] == [4, 1]
    rows = {r["period"]: r for r in doc["results"]["gaits"]}
    assert rows[4]["measured_period"] == 36 and rows[4]["swing_steps"] == [9] * 6
    assert rows[1]["stands_still"]
    png = tmp_path / "gaits.png"
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_gaits_table_text(capsys):
    assert main(["gaits", "--period", "5", "--out", ""]) == 0
    out = capsys.readouterr().out
    assert "tetrapod" in out and " 55 " in out and "#" in out


def test_pure_python_switch():
    code = "import hexapod; print(hexapod.IMPLEMENTATION)"
    for env, want in (("1", "reference"), ("0", "c")):
        out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                             env={**os.environ, "HEXAPOD_PUREPYTHON": env}, check=True)
        assert out.stdout.strip() == want


def test_walk_json_and_report(tmp_path, capsys):
    assert main(["walk", "--gait", "tetrapod", "--seconds", "3", "--terrain", "rough",
                 "--seed", "4", "--switch-to", "6", "--at", "1.5", "--json",
                 "--out", str(tmp_path)]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert doc["command"] == "walk" and doc["settings"]["terrain"]["seed"] == 4
    m = doc["results"]
    assert m["forward_distance_m"] > 0.05 and not m["fell"]
    for f in ("log.npz", "metrics.json", "gait.png", "path.png", "height.png",
              "attitude.png", "foot_z.png", "forces.png", "joints.png", "cpg.png"):
        assert (tmp_path / f).stat().st_size > 0


def test_walk_rejects_bad_switch(capsys):
    assert main(["walk", "--seconds", "2", "--switch-to", "8"]) == 2
    assert main(["walk", "--seconds", "2", "--switch-to", "8", "--at", "5"]) == 2
    err = capsys.readouterr().err.splitlines()
    assert err == ["hexapod walk: error: --switch-to and --at go together",
                   "hexapod walk: error: --at 5: must lie within the walk (< --seconds 2)"]


def test_experiment_gaits_short(tmp_path, capsys):
    assert main(["experiment", "gaits", "--seconds", "2", "--json", "--out",
                 str(tmp_path)]) == 0
    res = json.loads(capsys.readouterr().out)["results"]["gaits"]["summary"]
    speeds = [res[f"p = {p}"]["speed_m_s"][0] for p in (4, 5, 6, 8, 9)]
    assert speeds == sorted(speeds, reverse=True) and abs(res["p = 1"]["speed_m_s"][0]) < 1e-3
    assert (tmp_path / "gaits.png").stat().st_size > 0
