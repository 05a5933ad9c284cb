"""`hexapod gaits` and the implementation switch, as a user runs them."""

import json
import math
import os
import re
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from hexapod.cli import main


def test_gaits_json_and_png(tmp_path, capsys):
    assert main(["gaits", "--period", "4", "--period", "1", "--json", "--out", str(tmp_path)]) == 0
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
        out = subprocess.run(
            [sys.executable, "-c", code],
            capture_output=True,
            text=True,
            env={**os.environ, "HEXAPOD_PUREPYTHON": env},
            check=True,
        )
        assert out.stdout.strip() == want


def test_walk_json_and_report(tmp_path, capsys):
    assert (
        main(
            [
                "walk",
                "--gait",
                "tetrapod",
                "--seconds",
                "3",
                "--terrain",
                "rough",
                "--seed",
                "4",
                "--switch-to",
                "6",
                "--at",
                "1.5",
                "--json",
                "--out",
                str(tmp_path),
            ]
        )
        == 0
    )
    doc = json.loads(capsys.readouterr().out)
    assert doc["command"] == "walk" and doc["settings"]["terrain"]["seed"] == 4
    m = doc["results"]
    assert m["forward_distance_m"] > 0.05 and not m["fell"]
    for f in (
        "log.npz",
        "metrics.json",
        "gait.png",
        "path.png",
        "height.png",
        "attitude.png",
        "foot_z.png",
        "forces.png",
        "joints.png",
        "cpg.png",
        "velocity.png",
    ):
        assert (tmp_path / f).stat().st_size > 0


def test_walk_with_a_command(capsys):
    """Degrees per second on the command line, radians in the settings."""
    assert (
        main(["walk", "--seconds", "4", "--vx", "-0.05", "--yaw-rate", "10", "--json", "--out", ""])
        == 0
    )
    doc = json.loads(capsys.readouterr().out)
    assert doc["settings"]["command"] == [-0.05, 0.0, pytest.approx(math.radians(10))]
    m = doc["results"]
    assert m["command_body_m_s"] == pytest.approx([-0.05, 0.0], abs=1e-9)
    assert m["command_yaw_rate_deg_s"] == pytest.approx(10.0)
    assert m["velocity_body_m_s"][0] < -0.04 and 8.5 < m["body_yaw_rate_deg_s"] < 11.5


def test_walk_with_a_course(tmp_path, capsys):
    course = tmp_path / "course.csv"
    course.write_text("t,vx,vy,yaw_rate\n# turn, then back off\n0,0,0,20\n2,0,-0.05,0\n")
    assert main(["walk", "--seconds", "4", "--commands", str(course), "--json", "--out", ""]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert doc["settings"]["course"] == [
        [0.0, 0.0, 0.0, pytest.approx(math.radians(20))],
        [2.0, 0.0, -0.05, 0.0],
    ]
    assert doc["results"]["command_body_m_s"][1] < 0


@pytest.mark.parametrize(
    "rows, message",
    [
        ("0,0,0\n", "line 1: want t, vx, vy, yaw_rate (numbers)"),
        ("0,0,x,0\n", "line 1: want t, vx, vy, yaw_rate"),
        ("0,0,0,0\n1,0,0,nan\n", "command row 2: want 4 finite numbers"),
        ("1,0,0,0\n0.5,0,0,0\n", "command row 2: times must rise from 0"),
        ("0,0,0,0\n9,0,0,0\n", "a row at t = 9 s, after the walk's end"),
        ("# nothing\n", "no commands in the course"),
    ],
)
def test_walk_rejects_a_bad_course(tmp_path, capsys, rows, message):
    course = tmp_path / "c.csv"
    course.write_text(rows)
    assert main(["walk", "--seconds", "3", "--commands", str(course), "--out", ""]) == 2
    err = capsys.readouterr().err
    assert message in err and len(err.splitlines()) == 1


def test_walk_rejects_bad_commands(tmp_path, capsys):
    assert main(["walk", "--seconds", "3", "--vx", "0.1", "--forward-model"]) == 2
    assert main(["walk", "--seconds", "3", "--vx", "0.1", "--commands", "x.csv"]) == 2
    assert main(["walk", "--seconds", "3", "--commands", str(tmp_path / "none.csv")]) == 2
    err = capsys.readouterr().err.splitlines()
    assert "need the inverse kinematics" in err[0]
    assert "exclude each other" in err[1]
    assert "No such file" in err[2]
    for bad in ("nan", "inf", "11"):
        with pytest.raises(SystemExit):
            main(["walk", "--vy", bad])


def test_walk_refuses_avoidance_out_of_order(capsys):
    """Each layer of the avoidance needs the one below: a line, exit 2, before the walk."""
    route = ["walk", "--seconds", "2", "--route", "0,1", "--out", ""]
    assert main([*route, "--avoid-memory"]) == 2
    assert main([*route, "--avoid", "--avoid-plan"]) == 2
    err = capsys.readouterr().err.splitlines()
    assert len(err) == 2 and "needs avoid" in err[0] and "needs avoid_memory" in err[1]


def test_walk_rejects_bad_switch(capsys):
    assert main(["walk", "--seconds", "2", "--switch-to", "8"]) == 2
    assert main(["walk", "--seconds", "2", "--switch-to", "8", "--at", "5"]) == 2
    err = capsys.readouterr().err.splitlines()
    assert err == [
        "hexapod walk: error: --switch-to and --at go together",
        "hexapod walk: error: --at 5: must lie within the walk (< --seconds 2)",
    ]


def test_experiment_gaits_short(tmp_path, capsys):
    assert main(["experiment", "gaits", "--seconds", "2", "--json", "--out", str(tmp_path)]) == 0
    res = json.loads(capsys.readouterr().out)["results"]["gaits"]["summary"]
    speeds = [res[f"p = {p}"]["speed_m_s"][0] for p in (4, 5, 6, 8, 9)]
    assert speeds == sorted(speeds, reverse=True) and abs(res["p = 1"]["speed_m_s"][0]) < 1e-3
    assert (tmp_path / "gaits.png").stat().st_size > 0


def test_walk_over_the_bus(capsys):
    assert (
        main(
            [
                "walk",
                "--seconds",
                "3",
                "--controller",
                "bus",
                "--fault",
                "drop=0.05",
                "--json",
                "--out",
                "",
            ]
        )
        == 0
    )
    doc = json.loads(capsys.readouterr().out)
    assert doc["settings"]["controller"] == "bus"
    bus = doc["results"]["bus"]
    assert bus["frames"] == 150 and bus["dropped"] > 0 and bus["master_retries"] > 0


@pytest.mark.parametrize(
    "fault, says",
    [
        ("bogus", "one of drop=RATE"),
        ("drop=2", "out of range"),
        ("missing=20", "out of range"),
        ("node-silent=1", "one of drop=RATE"),
    ],
)
def test_walk_rejects_bad_faults(capsys, fault, says):
    assert main(["walk", "--seconds", "3", "--controller", "bus", "--fault", fault]) == 2
    assert says in capsys.readouterr().err


def test_the_cli_bounds_of_a_walk_are_the_library_s():
    """cli/_args.py keeps its own copy (so that --help loads no simulation)."""
    from hexapod.cli import _args
    from hexapod.walks import MAX_SECONDS, MIN_MEASURED_S

    assert (_args.MIN_SECONDS, _args.MAX_SECONDS) == (MIN_MEASURED_S, MAX_SECONDS)


@pytest.mark.parametrize(
    "content",
    [b"t,vx,vy,yaw\n0," + b"9" * 200_000 + b",0,0\n", b"\xff\xfe\x00\x01binary\n"],
    ids=["a 200 KB field", "not text"],
)
def test_a_course_file_that_is_no_csv_is_one_line_naming_it(tmp_path, capsys, content):
    course = tmp_path / "course.csv"
    course.write_bytes(content)
    assert main(["walk", "--seconds", "3", "--course", str(course), "--out", ""]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and str(course) in err and len(err) < 300, err


def test_emulate_link_into_a_missing_directory_is_a_usage_error(tmp_path, capsys):
    assert main(["emulate", "--link", str(tmp_path / "no" / "such" / "port")]) == 2
    assert "--link" in capsys.readouterr().err


def test_an_experiment_needs_a_directory_for_its_figures(capsys):
    assert main(["experiment", "gaits", "--out", ""]) == 2  # before any cluster starts
    assert "--out" in capsys.readouterr().err


def test_emulate_half_duplex_is_the_plain_emulators(capsys):
    assert main(["emulate", "--sim", "--half-duplex"]) == 2
    assert "--half-duplex" in capsys.readouterr().err


@pytest.mark.skipif(
    shutil.which("arm-none-eabi-gcc") is None or shutil.which("qemu-system-arm") is None,
    reason="needs gcc-arm-none-eabi and qemu-system-arm (.ci/run installs them)",
)
def test_firmware_run_takes_a_command_typed_without_its_newline(capsys):
    assert main(["firmware", "run", "--ticks", "60", "--commands", "g5"]) == 0
    assert "ok p=5" in capsys.readouterr().out  # the gait change was acted on


def test_a_negative_number_in_any_notation_is_a_value():
    from hexapod.cli import build_parser

    args = build_parser().parse_args(
        ["walk", "--vy", "-5e-2", "--vx", "-.01", "--yaw-rate", "-1E1"]
    )
    assert (args.vy, args.vx, args.yaw_rate) == (-0.05, -0.01, -10.0)


def test_a_course_beyond_the_command_line_bounds_is_refused(tmp_path, capsys):
    course = tmp_path / "course.csv"
    course.write_text("0,1e300,0,0\n")
    assert main(["walk", "--seconds", "3", "--course", str(course), "--out", ""]) == 2
    assert "within 10 m/s" in capsys.readouterr().err


def test_the_report_says_when_the_command_was_saturated():
    from hexapod.report import metrics_table

    m = json.loads((Path(__file__).parent / "golden" / "walks.json").read_text())
    metrics = dict(m["host-flat-p4"]["metrics"], command_saturated=0.25)
    assert re.search(r"command saturated +in 25.0 % of the steps", metrics_table(metrics))
    assert "saturated" not in metrics_table(m["host-flat-p4"]["metrics"])


def test_the_program_ends_with_its_status_whatever_signal_comes_after(monkeypatch):
    """hexapod.cli.run: a KeyboardInterrupt that escapes main (a second one, raised while
    it said the first) is still exit 130, and once main returned no signal is acted on."""
    import signal

    import hexapod.cli as cli

    old = {s: signal.getsignal(s) for s in (signal.SIGINT, signal.SIGTERM, signal.SIGHUP)}
    try:

        def interrupted_twice():
            raise KeyboardInterrupt

        monkeypatch.setattr(cli, "main", interrupted_twice)
        assert cli.run() == 130
        assert all(signal.getsignal(s) == signal.SIG_IGN for s in old)
        monkeypatch.setattr(cli, "main", lambda: 0)
        assert cli.run() == 0
    finally:
        for s, h in old.items():
            signal.signal(s, h)


def test_walk_takes_the_odometrys_calibration(capsys):
    """--pose-stride X,Y: the Params' pose_stride_x, _y; anything but two numbers in
    (0, 2] is a usage error naming the option."""
    from hexapod.cli import build_parser
    from hexapod.cli.walk import walk_from_args

    argv = ["walk", "--route", "0,1", "--pose-stride", "0.95,0.9", "--out", ""]
    par = walk_from_args(build_parser().parse_args(argv)).params
    assert (par.pose_stride_x, par.pose_stride_y) == (0.95, 0.9)
    for bad in ("0,1", "1,2.5", "1", "a,b", "nan,1"):
        with pytest.raises(SystemExit):
            main(["walk", "--pose-stride", bad])
        assert "--pose-stride" in capsys.readouterr().err
