"""The live console (hexapod.console; docs/logs.md, "The console"): the session the
browser drives, checked as the CLI checks its options, and the real thing in a headless
Chromium: the robot on screen, a slider that moves it, a clean end."""

import math
import os
import re
import shutil
import signal
import socket
import subprocess
import sys
import time

import numpy as np
import pytest

from hexapod.console.session import Session
from hexapod.firmware import FirmwareError
from hexapod.walks import Walk, run_walk
from hexapod.walks.course import check_course

from .test_faults import HEXAPOD, qemu_running


def walk(session, seconds):
    for _ in range(int(seconds / session.params.dt)):
        session.step()


@pytest.fixture
def session():
    s = Session(4)
    yield s
    s.close()


@pytest.mark.parametrize(
    "command",
    [(math.nan, 0.0, 0.0), (0.0, math.inf, 0.0), (0.0, 0.0, -math.inf), (11.0, 0.0, 0.0)],
)
def test_a_bad_command_is_refused_as_the_cli_refuses_it(session, command):
    before = session.command
    with pytest.raises(ValueError) as e:
        session.set_command(*command)
    with pytest.raises(ValueError) as cli:
        check_course([(0.0, *command)])
    assert str(e.value) == str(cli.value)
    assert session.command == before
    walk(session, 0.2)  # and the walk goes on
    assert session.t == pytest.approx(0.2)


def test_bad_periods_waypoints_and_switches_are_refused(session):
    for bad in (0, 13, 4.5, math.nan):
        with pytest.raises(ValueError):
            session.set_period(bad)
    for x, y in ((math.nan, 1.0), (0.0, math.inf)):
        with pytest.raises(ValueError):
            session.add_waypoint(x, y)
    with pytest.raises(ValueError):
        session.set_switch("torque", True)
    assert session.period == 4 and session.route == ()


def test_the_sideways_command_moves_the_robot_sideways(session):
    walk(session, 3.0)
    assert abs(session.speed()[0]) < 0.02 and session.speed()[1] > 0.03
    session.set_command(0.15, 0.0, 0.0)
    walk(session, 3.0)
    vx, vy = session.speed()
    assert vx > 0.05 and abs(vy) < 0.03


def test_a_switch_restarts_the_controller_and_the_walk_goes_on(session, tmp_path):
    walk(session, 2.0)
    y = session.rows[-1]["body"][1]
    session.set_switch("level", True)
    assert session.params.level
    walk(session, 3.0)
    assert session.t == pytest.approx(5.0)
    assert session.rows[-1]["body"][1] > y + 0.1  # still walking forwards
    assert not np.isnan(session.rows[-1]["dz_level"]).any()


def test_a_waypoint_hands_the_steering_to_the_navigator(session):
    session.add_waypoint(0.0, 0.6)
    walk(session, 12.0)
    row = session.rows[-1]
    assert row["nav_state"] == 2  # arrived, by its own estimate (docs/simulation.md)
    assert math.hypot(row["pose"][0], row["pose"][1] - 0.6) <= session.params.nav_arrive
    assert 0.3 < row["body"][1] < 0.6 and abs(row["body"][0]) < 0.05


def test_crabbing_walks_a_clicked_waypoint_sideways(session):
    session.set_switch("nav_crab", True)
    session.add_waypoint(0.5, 0.0)
    walk(session, 12.0)
    row = session.rows[-1]
    assert row["nav_state"] == 2 and abs(math.degrees(row["rpy"][2])) < 5
    assert 0.3 < row["body"][0] < 0.6 and abs(row["body"][1]) < 0.1


def test_save_writes_what_was_walked_as_a_walk(session, tmp_path):
    with pytest.raises(ValueError, match="walk at least"):
        session.save(str(tmp_path))
    walk(session, 4.0)
    session.set_period(5)
    walk(session, 1.0)
    r = session.save(str(tmp_path))
    assert {"log.npz", "metrics.json", "walk.mcap"} <= set(os.listdir(tmp_path))
    assert len(r.log["t"]) == 250 and r.log["t"][0] == 0.0
    assert set(r.log["period"]) == {4, 5}
    assert r.metrics["console"] == [[4.0, "period", 5]]
    assert r.metrics["forward_distance_m"] > 0.2


def test_over_the_bus_it_walks_the_same_way():
    s = Session(4, controller="bus")
    try:
        walk(s, 2.0)
        assert s.rows[-1]["body"][1] > 0.1
        assert "joints_sim" in s.rows[-1]
    finally:
        s.close()


def test_a_robot_without_the_truth_is_drawn_from_its_joints_and_imu(session):
    """On real servos the console draws the URDF's kinematics at the measured angles,
    turned by the IMU: on the simulation, where both exist, the two drawings agree."""
    from hexapod.console.server import _drawn_from_joints

    walk(session, 3.0)
    row = session.rows[-1]
    halves, skeleton = _drawn_from_joints(session.params, row)
    assert np.abs(halves[:, :, :3] - row["halves"][:, :, :3]).max() < 1e-9
    centre, true_centre = halves[:, :, 3].mean(axis=0), row["halves"][:, :, 3].mean(axis=0)
    # the legs relative to the body: within the feet's springs and ODE's joint error
    assert np.abs((skeleton - centre) - (row["skeleton"] - true_centre)).max() < 0.005


def _servos(missing=None):
    from hexapod.bus import calibration
    from hexapod.bus.emulator import Emulator, Faults
    from hexapod.bus.master import ServoBus

    emu = Emulator(1, faults=Faults(missing=missing) if missing else None).__enter__()
    return emu, (ServoBus(emu.path, protocol=1, timeout=0.02), calibration.default(1), 0.0)


def _settled(emu, item, quiet_s=0.1, within_s=3.0):
    """The 19 servos' item once it has not changed for quiet_s (the emulator's thread
    takes a packet a little after it is written); fails if it keeps changing."""
    end = time.monotonic() + within_s
    last = [emu.devices[i].get(item) for i in range(1, 20)]
    while time.monotonic() < end:
        time.sleep(quiet_s)
        now = [emu.devices[i].get(item) for i in range(1, 20)]
        if now == last:
            return now
        last = now
    raise AssertionError(f"still changing after {within_s} s")


@pytest.mark.serial  # the servos are pinged with a 20 ms timeout
def test_on_servos_it_walks_stands_when_not_stepped_and_ends_with_the_torque_off():
    from hexapod.bus import tables

    emu, servos = _servos()
    try:
        s = Session(4, controller="servos", servos=servos)
        goal = tables.RX28.goal_position
        torque = tables.RX28.torque_enable
        assert [emu.devices[i].get(torque) for i in range(1, 20)] == [1] * 19
        walk(s, 0.5)
        moved = _settled(emu, goal)  # the last SYNC_WRITE may still be on its way in
        time.sleep(0.3)  # no browser: no steps, so no goals: the robot stands
        assert [emu.devices[i].get(goal) for i in range(1, 20)] == moved
        with pytest.raises(ValueError, match="needs the simulation"):
            s.save("/nonexistent")
        s.close()
        assert s.torque.safe and [emu.devices[i].get(torque) for i in range(1, 20)] == [0] * 19
    finally:
        emu.__exit__(None, None, None)


@pytest.mark.serial
def test_on_servos_a_missing_one_stops_it_before_any_torque():
    from hexapod.bus import tables
    from hexapod.bus.master import BusError

    emu, servos = _servos(missing={7})
    try:
        with pytest.raises(BusError, match=r"servo\(s\) \[7\] do not answer"):
            Session(4, controller="servos", servos=servos)
        assert not servos[0].ser.is_open
        assert [emu.devices[i].get(tables.RX28.torque_enable) for i in range(1, 20)] == [0] * 19
    finally:
        emu.__exit__(None, None, None)


# --- under the firmware ------------------------------------------------------------------
needs_firmware = pytest.mark.skipif(
    shutil.which("arm-none-eabi-gcc") is None or shutil.which("qemu-system-arm") is None,
    reason="needs gcc-arm-none-eabi and qemu-system-arm (.ci/run installs them)",
)


@needs_firmware
def test_under_the_firmware_it_walks_the_firmware_walk_tick_for_tick():
    """A cycle per step, each cycle's goals checked against the core's here as it goes;
    and the whole stream the one `hexapod walk --controller firmware` sends."""
    s = Session(5, controller="firmware")
    try:
        walk(s, 2.0)
        live = np.array(s.robot.bus.goals[: len(s.rows)])  # the next cycle's are in too
        assert s.rows[-1]["body"][1] > 0.08
    finally:
        s.close()
    log, _ = run_walk(Walk(period=5, seconds=2.0, controller="firmware", command=s.command))
    assert live.shape == log["goals"].shape == (100, 19)
    assert np.array_equal(live, log["goals"])


@needs_firmware
def test_under_the_firmware_commands_reach_both_at_the_tick_it_takes_them():
    """Velocity, gait and a route on the firmware's command channel; the core here takes
    each at the tick the firmware said it did (or the next step's goals would differ)."""
    s = Session(4, controller="firmware")
    try:
        walk(s, 0.5)
        s.set_command(0.04, 0.0, 0.0)
        s.set_period(5)
        walk(s, 2.0)
        assert s.speed()[0] > 0.02 and s.rows[-1]["period"] == 5
        with pytest.raises(ValueError, match="built into its image"):
            s.set_switch("level", True)
        x, y = s.rows[-1]["pose"][:2]
        s.add_waypoint(x, y + 0.2)
        for _ in range(50):  # the channel takes a byte a tick: "w X Y" and "n", 13 ticks
            if s.step()["nav_state"] == 1:  # going
                break
        with pytest.raises(ValueError, match="route to the end"):
            s.set_command(0.0, 0.0, 0.0)
        for _ in range(1500):
            if s.step()["nav_state"] == 2:  # arrived
                break
        assert s.rows[-1]["nav_state"] == 2
        s.set_command(0.0, 0.0, 0.0)  # the velocity is the user's again
        walk(s, 0.3)
        assert s.robot.refused == [] and s.robot.pending == []
        assert [e[1] for e in s.events] == ["command", "period", "route", "command"]
    finally:
        s.close()


@needs_firmware
def test_under_the_firmware_a_dead_image_is_a_clear_error_and_nothing_is_left():
    s = Session(4, controller="firmware")
    try:
        walk(s, 0.1)
        qemu = s.robot.qemu
        qemu.kill()
        with pytest.raises(FirmwareError, match=r"the firmware ended \(status -9\) at tick"):
            walk(s, 1.0)
    finally:
        s.close()
    assert qemu.poll() is not None


@needs_firmware
def test_the_firmware_console_ends_on_a_signal_with_qemu(tmp_path):
    """`hexapod console --controller firmware`: served, then SIGTERM: its status, one
    line, no QEMU left."""
    pytest.importorskip("viser", reason="the console extra (viser) is not installed")
    marker = b"-w1000-b25-nav"  # the live image's build directory
    p = subprocess.Popen(
        HEXAPOD
        + [
            "console",
            "--controller",
            "firmware",
            "--port",
            str(_free_port()),
            "--gait",
            "wave-slow",
        ],
        stdout=subprocess.DEVNULL,
        stderr=subprocess.PIPE,
        text=True,
    )
    try:
        line = p.stderr.readline()
        assert line.startswith("console: http://127.0.0.1:"), line
        assert qemu_running(marker)
        p.send_signal(signal.SIGTERM)
        err = p.stderr.read()
        assert p.wait(timeout=30) == 128 + signal.SIGTERM
    finally:
        p.kill()
    assert "Traceback" not in err and err.strip().endswith("stopped by SIGTERM"), err
    assert _wait(lambda: not qemu_running(marker), 5)


# --- the browser ---------------------------------------------------------------------------
def _free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _browser():
    pytest.importorskip("viser", reason="the console extra (viser) is not installed")
    webdriver = pytest.importorskip("selenium.webdriver", reason="selenium is not installed")
    driver = shutil.which("chromedriver")
    if not (shutil.which("chromium") and driver):
        pytest.skip("no chromium and chromedriver here (Debian: apt-get install chromium-driver)")
    from selenium.webdriver.chrome.service import Service

    options = webdriver.ChromeOptions()
    for a in ("--headless=new", "--no-sandbox", "--disable-dev-shm-usage"):
        options.add_argument(a)
    options.add_argument("--window-size=800,500")
    options.add_argument("--enable-unsafe-swiftshader")  # WebGL in software: no GPU here
    return webdriver.Chrome(service=Service(driver), options=options)


def _status(browser):
    m = re.search(r"speed x ([-+][0-9.]+), y ([-+][0-9.]+) m/s", browser.page_source)
    return (float(m.group(1)), float(m.group(2))) if m else None


def _wait(what, timeout):
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        v = what()
        if v:
            return v
        time.sleep(0.25)
    return what()


def _robot_pixels(png):
    """Pixels of the robot's blue in the 3D view (the GUI panel, right, is left out)."""
    import imageio.v3 as iio

    img = iio.imread(png).astype(int)[:, :440, :3]
    r, g, b = img[..., 0], img[..., 1], img[..., 2]
    return int(((b > r + 50) & (b > g + 20)).sum())


@pytest.mark.serial
def test_the_console_in_a_headless_browser(tmp_path):
    browser = _browser()
    port = _free_port()
    cmd = [sys.executable, "-m", "hexapod", "console", "--port", str(port), "--seconds", "300"]
    proc = subprocess.Popen(
        cmd + ["--out", str(tmp_path)], stderr=subprocess.PIPE, text=True, start_new_session=True
    )
    try:
        line = proc.stderr.readline()
        assert f"127.0.0.1:{port}" in line, line
        browser.get(f"http://127.0.0.1:{port}")
        # walking forwards at the start, seen on the page
        assert _wait(lambda: (_status(browser) or (0, 0))[1] > 0.03, 60), browser.page_source[:300]
        png = str(tmp_path / "console.png")  # the robot drawn, once WebGL (software) has
        assert _wait(lambda: browser.save_screenshot(png) and _robot_pixels(png) > 500, 60)
        # the vx slider (the first) to its end: the robot walks to its right
        from selenium.webdriver.common.by import By
        from selenium.webdriver.common.keys import Keys

        vx = browser.find_elements(By.CSS_SELECTOR, "[role=slider]")[0]
        vx.click()
        vx.send_keys(Keys.END)
        assert _wait(lambda: (_status(browser) or (0, 0))[0] > 0.04, 60), _status(browser)
        browser.quit()
        browser = None
        time.sleep(1.0)
        proc.send_signal(signal.SIGINT)
        _, err = proc.communicate(timeout=30)
        assert proc.returncode == 130, err
        assert "Traceback" not in err
    finally:
        if browser is not None:
            browser.quit()
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
            proc.wait()


def test_without_viser_the_command_says_what_to_install(monkeypatch, capsys):
    from hexapod.cli import main

    monkeypatch.setitem(sys.modules, "viser", None)  # import viser raises ImportError
    assert main(["console", "--seconds", "1"]) == 2
    err = capsys.readouterr().err
    assert "pip install 'hexapod[console]'" in err and "Traceback" not in err
