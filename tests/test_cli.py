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
    rows = {r["period"]: r for r in doc["gaits"]}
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
