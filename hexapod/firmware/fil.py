"""Firmware in the loop, the firmware's side (docs/firmware.md): the FIL image of a walk
and QEMU running it with its servo bus on a serial device (the simulated robot's
pseudo-terminal, hexapod.bus.sim_servos). The walk driver is hexapod.walks.firmware."""

import hashlib
import subprocess
import tempfile
from pathlib import Path

from ..power import SEAT_Z, PowerLimits, ticks
from .build import build
from .qemu import qemu_argv, run_qemu_argv


def firmware_command(command):
    """A velocity command (m/s, m/s, rad/s) as the firmware takes it. Returns (ints,
    floats): the integer mm/s, mm/s and mrad/s it is built with, and those back in the
    API's units, the command the firmware computes with."""
    ints = tuple(int(round(v * 1000.0)) for v in command)
    return ints, tuple(v / 1000.0 for v in ints)


def firmware_route(route):
    """A route ((x, y), ... m), or a map's points, as the firmware takes it: (ints,
    floats), the integer mm it is built with and those back in metres, what it walks."""
    ints = tuple(int(round(v * 1000.0)) for xy in route for v in xy)
    back = tuple(v / 1000.0 for v in ints)
    return ints, tuple(zip(back[::2], back[1::2]))


def guard_defs(limits: PowerLimits, dt: float) -> dict[str, str]:
    """firmware/main.c's HX_GUARD_* for the guard `limits` (hexapod.power): each level as
    the lowest present voltage (0.1 V) not under it, as the bus master compares a reading
    / 10 with it; the hold and the sit-down in ticks."""

    def level(v):
        return next(d for d in range(256) if not d / 10.0 < limits.cells * v)

    hold, sit = ticks(limits, dt)
    return {
        "HX_GUARD_WARN": str(level(limits.warning_v)),
        "HX_GUARD_CRIT": str(level(limits.critical_v)),
        "HX_GUARD_HOLD": str(hold),
        "HX_GUARD_SIT": str(sit),
        "HX_GUARD_SLOW": str(limits.slow_period),
        "HX_GUARD_SEAT_Z": repr(SEAT_Z),
    }


def image(
    period,
    ticks,
    warmup,
    blend,
    command=None,
    heading_hold=False,
    level=False,
    route=None,
    avoid=False,
    nav=False,
    crab=False,
    guard=None,
    dt=0.02,
    incline=False,
    auto_gait=False,
    pose_stride=(1.0, 1.0),
    avoid_memory=False,
    avoid_plan=False,
    obstacle_map=None,
):
    """The FIL image of a walk (built once per setting, then reused). command: integer
    mm/s, mm/s, mrad/s; heading_hold, level: the body-level feedback's switches
    (docs/spec.md section 11), incline the inclination posture's and auto_gait the gait
    by the sensed ground's (section 15); route: integer mm x0, y0, x1, ... for the
    navigator, with avoid its obstacle avoidance (section 14), avoid_memory the
    avoidance's memory, avoid_plan its plan and obstacle_map the points of a map given
    to it (integer mm x0, y0, ..., as firmware_route makes them); nav: the pose estimate
    and the navigator without a route, for routes given on the command channel; guard:
    the power guard's PowerLimits (hexapod.power), for control steps of dt; pose_stride:
    the odometry's calibration (Params.pose_stride_x, _y), passed as exact hex floats."""
    defs = f"-DHX_WARMUP={warmup} -DHX_BLEND={blend} -DHX_PERIOD={period} -DFIL=1"
    variant = f"fil-p{period}-w{warmup}-b{blend}"
    if nav and route is None:
        defs += " -DHX_NAV=1"
        variant += "-nav"
    if command is not None:
        defs += " -DHX_COMMAND=" + ",".join(map(str, command))
        variant += "-v" + "_".join(map(str, command))
    if heading_hold or level:
        defs += f" -DHX_HEADING_HOLD={int(heading_hold)} -DHX_LEVEL={int(level)}"
        variant += f"-h{int(heading_hold)}l{int(level)}"
    if incline:
        defs += " -DHX_INCLINE=1"
        variant += "-i"
    if auto_gait:
        defs += " -DHX_AUTO_GAIT=1"
        variant += "-ag"
    if route is not None:
        text = ",".join(map(str, route))
        defs += f" -DHX_ROUTE={text} -DHX_AVOID={int(avoid)} -DHX_NAV_CRAB={int(crab)}"
        defs += f" -DHX_AVOID_MEMORY={int(avoid_memory)} -DHX_AVOID_PLAN={int(avoid_plan)}"
        digest = hashlib.sha256(text.encode()).hexdigest()[:10]
        variant += f"-r{digest}a{int(avoid)}" + ("m" if avoid_memory else "")
        variant += "p" if avoid_plan else ""
        variant += "c" if crab else ""
    if obstacle_map:  # none given, or no obstacles: no map (C has no empty array)
        text = ",".join(map(str, obstacle_map))
        defs += f" -DHX_MAP={text}"
        variant += "-k" + hashlib.sha256(text.encode()).hexdigest()[:10]
    if pose_stride != (1.0, 1.0):
        text = ",".join(float(v).hex() for v in pose_stride)
        defs += f" -DHX_POSE_STRIDE={text}"
        variant += "-s" + hashlib.sha256(text.encode()).hexdigest()[:10]
    if guard is not None:
        g = guard_defs(guard, dt)
        defs += " -DHX_GUARD=1" + "".join(f" -D{k}={v}" for k, v in g.items())
        variant += "-g" + hashlib.sha256(str(sorted(g.items())).encode()).hexdigest()[:10]
    return build("mps2_an385", ticks=ticks, variant=variant, make_vars=[f"DEFS={defs}"])


def run_qemu_on(elf, bus_path, timeout):
    """QEMU with the image's bus on the serial device bus_path. Returns (returncode, telemetry)."""
    with tempfile.TemporaryDirectory() as tmp:
        d = Path(tmp)
        (d / "cmd.in").write_text("")
        (d / "cmd.out").write_text("")
        code, err = run_qemu_argv(
            qemu_argv(elf, d / "cmd", bus_device=bus_path),
            timeout,
            what="the firmware walk",
            stdin=subprocess.DEVNULL,
            stdout=subprocess.DEVNULL,
            stderr=subprocess.PIPE,
            text=True,
        )
        return code, (d / "cmd.out").read_text() + err
