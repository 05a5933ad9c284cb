"""The live console's pace, measured side by side in one run (docs/logs.md, "The
console"): the control steps' real-time factor and the scene frames sent per second while
serving, with no browser and with a headless Chromium drawing the scene (WebGL in
software: no GPU here) in a small and a large window, on this machine's cores; with the
controller in this process and under the firmware in QEMU (where the toolchain is). The
walk's own cost per step is printed beside them, so that what the serving adds shows."""

import argparse
import itertools
import json
import shutil
import threading
import time

from hexapod.console.server import SCENE_HZ, Console
from hexapod.console.session import Session
from hexapod.sim.terrain import Terrain

WINDOWS = (None, "800,600", "1280,760")  # no browser; a headless Chromium of these sizes


def step_cost(terrain, controller, n=250):
    s = Session(4, terrain, controller=controller)
    try:
        t0 = time.perf_counter()
        for _ in range(n):
            s.step()
        return (time.perf_counter() - t0) / n
    finally:
        s.close()


def serve(terrain, controller, seconds, port, browser, window=None):
    s = Session(4, terrain, controller=controller)
    console = Console(s, port=port)
    chrome = None
    if browser:
        from selenium import webdriver
        from selenium.webdriver.chrome.service import Service

        options = webdriver.ChromeOptions()
        for a in ("--headless=new", "--no-sandbox", "--disable-dev-shm-usage"):
            options.add_argument(a)
        options.add_argument("--enable-unsafe-swiftshader")
        options.add_argument(f"--window-size={window}")
        chrome = webdriver.Chrome(service=Service(shutil.which("chromedriver")), options=options)
        threading.Thread(target=chrome.get, args=(console.url,), daemon=True).start()
        while not console.server.get_clients():
            time.sleep(0.1)
    try:
        return console.run(seconds, need_browser=False)
    finally:
        if chrome is not None:
            chrome.quit()
        s.close()


def main():
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--seconds", type=float, default=20.0, help="wall time served per row")
    ap.add_argument("--port", type=int, default=8099)
    ap.add_argument("--json", action="store_true", help="the rows as JSON")
    args = ap.parse_args()
    rows = []
    have_browser = bool(shutil.which("chromium") and shutil.which("chromedriver"))
    have_firmware = bool(shutil.which("arm-none-eabi-gcc") and shutil.which("qemu-system-arm"))
    if not args.json:
        print(f"scene frames at most {SCENE_HZ:g}/s; the control step is 20 ms of robot time")
        print(
            f"{'controller':<10} {'terrain':<8} {'browser':<10} {'step cost':>10} "
            f"{'real time':>10} {'frames/s':>9}"
        )
    for controller, kind in itertools.product(
        ("host", "firmware") if have_firmware else ("host",), ("flat", "rough")
    ):
        terrain = Terrain(kind, 3)
        cost = step_cost(terrain, controller)
        for browser in WINDOWS if have_browser else (None,):
            st = serve(terrain, controller, args.seconds, args.port, browser is not None, browser)
            rows.append(
                {
                    "controller": controller,
                    "terrain": kind,
                    "browser_window": browser,
                    "step_cost_s": cost,
                    "real_time_factor": st.real_time_factor,
                    "frames_per_s": st.frames_per_s,
                }
            )
            if args.json:
                continue
            print(
                f"{controller:<10} {kind:<8} {browser or 'none':<10} {cost * 1e3:>8.1f} ms "
                f"{st.real_time_factor:>9.2f}x {st.frames_per_s:>9.1f}"
            )
    if args.json:
        print(json.dumps(rows, indent=2))
    if not args.json and not have_browser:
        print("(no chromium and chromedriver: the browser rows are left out)")
    if not args.json and not have_firmware:
        print("(no gcc-arm-none-eabi and qemu-system-arm: the firmware rows are left out)")


if __name__ == "__main__":
    main()
