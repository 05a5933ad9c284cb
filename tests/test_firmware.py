"""The firmware: both boards build warning-free, the LPC1752 image is bootable and fits,
and the mps2 build in QEMU puts on its bus exactly the bytes of the host build and of
the Python model of the loop. Needs the ARM toolchain and QEMU (installed by .ci/run)."""

import math
import os
import shutil
import struct
import subprocess

import numpy as np
import pytest

from hexapod import firmware as fw
from hexapod.firmware.fil import guard_defs
from hexapod.firmware.mirror import Firmware, half, script
from hexapod.params import Params
from hexapod.power import PowerLimits, seated

pytestmark = pytest.mark.skipif(
    shutil.which("arm-none-eabi-gcc") is None or shutil.which("qemu-system-arm") is None,
    reason="needs gcc-arm-none-eabi and qemu-system-arm (.ci/run installs them)",
)

CRP_LOCKS = {0x12345678, 0x87654321, 0x43218765, 0x4E697370}
TICKS = 2400
P = Params()
LOAD = P.total_mass * P.gravity / 6


def scenario():
    """2400 ticks: gait changes, velocity commands (turns, sidesteps, a saturated one),
    feedback events, NaN and negative readings, servo faults, stop and run, an invalid
    command."""
    rng = np.random.default_rng(2024)
    f = rng.uniform(0.5, 2.5, (TICKS, 6)) * LOAD
    f[rng.random(f.shape) < 0.15] = 0.0  # feet in the air: S1
    f[400:460, 1] = 5 * LOAD  # a hard step: S3
    f[rng.random(f.shape) < 0.02] = np.nan  # no reading
    f[rng.random(f.shape) < 0.02] = -0.37  # load cells below zero
    f[1000:1010] = np.nan  # the node's sensors all out
    # (tick, servo): overload, overheating (the backbone's: no leg to cut), angle limit
    errors = {(700, 17): 1 << 5, (1500, 19): 1 << 2, (1501, 2): 1 << 1}
    # the hostile lines first: QEMU's UART takes in about a byte a tick, and their errors
    # must all be out before the first scheduled command answers (the model has no time)
    commands = (
        HOSTILE
        + "@2100 g0\n"
        + "".join(
            f"@{t} {c}\n"
            for t, c in [
                (200, "v 0 50 0"),
                (260, "v 30 -20 250"),
                (300, "g5"),
                (600, "g6"),
                (900, "g8"),
                (1000, "v -40 0 -300"),
                (1200, "g9"),
                (1300, "v 0 0 0"),
                (1500, "s"),
                (1550, "r"),
                (1700, "v 10000 -10000 10000"),
            ]
        )
        + "@1800 g4\n"
    )
    return script(f, servo_errors=errors), commands


# Lines that once acted (wrapped numbers, prefixes, cut-off lines, far-future schedules
# blocking later ones): every one is refused whole now, or runs in tick order.
HOSTILE = (
    "g4294967300\nstatus\nreset\ng5" + " " * 60 + "\n@4294967296 g5\n@12 g5 x\n"
    "g 5\n@abc g5\n@ g5\ntt\n@4000000000 s\n@2200 g8\n"
)


@pytest.fixture(scope="module")
def images():
    return {
        "mps2": fw.build("mps2_an385", ticks=TICKS),
        "host": fw.build("host"),
        "lpc": fw.build("lpc1752"),
    }


def test_both_boards_build_warning_free(images):
    for board in ("lpc1752", "mps2_an385"):
        r = subprocess.run(
            [
                "make",
                "-C",
                str(fw.source_tree() / "firmware"),
                f"BOARD={board}",
                f"BUILD=build/check-{board}",
                "-B",
                f"-j{os.cpu_count() or 1}",
            ],
            capture_output=True,
            text=True,
        )
        assert r.returncode == 0, r.stderr
        assert "warning" not in (r.stdout + r.stderr).lower()


def test_lpc_image_boots_and_fits(images):
    elf = images["lpc"]
    s = fw.size(elf)
    assert s.flash <= 64 * 1024
    assert s.ram + 2048 <= 16 * 1024 - 32  # the stack reserve, the boot ROM's 32 bytes
    image = (elf.parent / "hexapod.bin").read_bytes()
    assert len(image) <= 64 * 1024
    words = struct.unpack_from("<8I", image)
    assert sum(words) & 0xFFFFFFFF == 0, "vector checksum (word 7) invalid"
    assert words[0] == 0x10000000 + 16 * 1024 - 32  # initial SP: top of RAM below IAP area
    crp = struct.unpack_from("<I", image, 0x2FC)[0]
    assert crp not in CRP_LOCKS and crp == 0xFFFFFFFF
    syms = nm(elf)
    assert syms["crp_word"] == 0x2FC
    assert syms["_estack"] - syms["_sstack"] >= 2048


def nm(elf):
    out = subprocess.run(
        ["arm-none-eabi-nm", str(elf)], capture_output=True, text=True, check=True
    ).stdout
    return {
        line.split()[-1]: int(line.split()[0], 16)
        for line in out.splitlines()
        if len(line.split()) == 3
    }


def test_no_heap_no_libm_but_sqrt(images):
    for elf in (images["lpc"], images["mps2"]):
        syms = set(nm(elf))
        assert not syms & {"malloc", "free", "calloc", "realloc", "_sbrk", "_malloc_r"}
        libm = {
            "exp",
            "expf",
            "tanh",
            "tanhf",
            "sin",
            "sinf",
            "cos",
            "cosf",
            "atan",
            "atan2",
            "atan2f",
            "acos",
            "acosf",
            "asin",
            "asinf",
            "pow",
            "log",
            "sqrtf",
        }
        assert not syms & libm, syms & libm
        assert "sqrt" in syms and "_impure_ptr" not in syms


def test_qemu_host_and_python_put_the_same_bytes_on_the_bus(images):
    bus_in, commands = scenario()
    py = Firmware().run(bus_in, commands, TICKS)
    host = fw.run_host(images["host"], bus_in, commands, TICKS)
    qemu = fw.run_qemu(images["mps2"], bus_in, commands)
    assert qemu.returncode == 0 and host.returncode == 0, qemu.telemetry + host.telemetry
    assert len(py) > 100_000
    assert host.bus == py, first_difference(host.bus, py)
    assert qemu.bus == py, first_difference(qemu.bus, py)
    model = Firmware()
    model.run(bus_in, commands, TICKS)
    assert responses(qemu.telemetry) == responses(host.telemetry) == responses(model.out)
    v = supply_lines(qemu.telemetry.splitlines())
    assert v == supply_lines(host.telemetry.splitlines()) == supply_lines(model.out) == ["V 120"]
    # the scenario did what it says
    for t in ("F leg 5 torque off", "ok p=9", "stopped", "running", "error: period", "ok v"):
        assert t in qemu.telemetry
    assert qemu.telemetry.count("ok v") == 5
    assert set(qemu.costs()) == {4, 5, 6, 8, 9}


def responses(telemetry):
    """The command channel's answers and warnings (no banner, telemetry, supply voltage,
    cost or stack lines: the supply's come at their ticks, the model answers commands at
    once). telemetry: the channel's text, or the model's lines."""
    lines = telemetry.splitlines() if isinstance(telemetry, str) else telemetry
    return [
        line for line in lines if not line.startswith(("hexapod firmware", "T ", "V ", "C ", "S "))
    ]


def supply_lines(lines):
    return [line for line in lines if line.startswith("V ")]


def test_command_channel_is_strict(images):
    """Each hostile line gets its error and changes nothing; the schedule runs in tick
    order whatever order it came in; QEMU, the host build and the model answer alike."""
    ticks = 120
    bus_in = script(np.full((ticks, 6), LOAD))
    commands = HOSTILE + "@90 g6\n@30 s\n@60 r\n@30 t\n@31 t\n" + V_HOSTILE + "@95 v -7 8 -9\n"
    model = Firmware()
    py = model.run(bus_in, commands, ticks)
    host = fw.run_host(images["host"], bus_in, commands, ticks)
    assert host.bus == py, first_difference(host.bus, py)
    assert (
        responses(host.telemetry)
        == responses(model.out)
        == [
            "error: period 1..12",
            "error: unknown command",
            "error: unknown command",
            "error: line too long",
            "error: @<tick> <command>",
            "error: period 1..12",
            "error: period 1..12",
            "error: @<tick> <command>",
            "error: @<tick> <command>",
            "error: unknown command",
        ]
        + ["error: v <vx mm/s> <vy mm/s> <yaw mrad/s>, each -10000..10000"] * 8
        + ["stopped", "running", "ok p=6", "ok v"]
    )
    # telemetry on at 30, off at 31: exactly one T line, for tick 30
    assert [t for t in host.telemetry.splitlines() if t.startswith("T ")] == [
        "T 30 p=4 flags=0 faults=0"
    ]
    assert model.st.p == 6 and model.running
    assert model.st.cmd == [-0.007, 0.008, -0.009]


BODY_DEFS = "DEFS=-DHX_HEADING_HOLD=1 -DHX_LEVEL=1"


def test_body_feedback_qemu_host_and_python_agree():
    """Heading hold and levelling on (ours, docs/spec.md section 11): the IMU read from the
    node's registers with the forces, swaying and turning through +-pi, with readings
    the node marks as none; QEMU, the host build and the model put the same bytes on the
    bus, and the features change them."""
    ticks = 600
    rng = np.random.default_rng(13)
    t = np.arange(ticks) * P.dt
    rpy = np.stack(
        [
            0.06 * np.sin(2.3 * t),
            0.05 * np.cos(1.7 * t),
            (3.0 + 0.4 * t + np.pi) % (2 * np.pi) - np.pi,
        ],
        axis=1,
    )
    rpy[rng.random(rpy.shape) < 0.03] = np.nan
    f = rng.uniform(0.3, 2.5, (ticks, 6)) * LOAD
    bus_in = script(f, rpy)
    commands = "@150 g5\n@300 v 0 40 200\n@450 g8\n"
    model, py, _ = all_three_agree(
        "body", BODY_DEFS, P.replace(heading_hold=True, level=True), bus_in, commands, ticks
    )
    assert py != Firmware().run(bus_in, commands, ticks)
    assert model.st.yaw_corr != 0.0 and any(model.st.dzl)


def test_the_power_guard_qemu_host_and_python_agree():
    """HX_GUARD (ours, docs/power.md): the servos' supply 15.0 V, then 14.3 V from tick
    100 (under the 4S warning level, 14.4), 13.5 V from tick 300 (under the critical, 13.6):
    the slow wave 25 ticks after the first low reading is in, the sit-down 25 after the
    second, seated 75 later and every servo's torque off; the same bytes from all three."""
    ticks = 500
    volts = np.full(ticks, 150)
    volts[100:], volts[300:] = 143, 135
    bus_in = script(np.full((ticks, 6), LOAD), volts=volts)
    limits = PowerLimits()
    defs = "DEFS=-DHX_GUARD=1" + "".join(f" -D{k}={v}" for k, v in guard_defs(limits, P.dt).items())
    model, py, h = all_three_agree("guard", defs, P, bus_in, "", ticks, limits)
    said = [line for line in h.telemetry.splitlines() if line.startswith("P ")]
    assert (
        said
        == [line for line in model.out if line.startswith("P ")]
        == [
            "P warning: supply 143: slow gait",
            "P critical: sitting down",
            "P seated: torque off",
        ]
    )
    assert model.st.p == 9 and model.all_off
    off = Firmware()
    off.torque(1, 19, 0)
    assert py.count(bytes(off.tx)) == 1  # every servo limp, once
    seat = Firmware()
    seat.send_goals(seated(P))
    assert py.rfind(bytes(seat.tx)) > len(py) - 200  # the last goals: the seat
    assert py != Firmware().run(bus_in, "", ticks)


# velocity commands that are not one: short, trailing text, out of range, doubled signs
# or spaces, no space after v, a wrapping number
V_HOSTILE = (
    "v 1 2\nv 1 2 3 \nv 10001 0 0\nv --1 0 0\nv 1  2 3\nv1 2 3\nv 4294967297 0 0\nv 1 2 +3\n"
)


def all_three_agree(variant, defs, params, bus_in, commands, ticks, guard=None):
    """An image built with defs run in QEMU and on the host, and the model with params
    (and guard): the same bytes on the bus. Returns (model, its bytes, the host run)."""
    mps2 = fw.build("mps2_an385", ticks=ticks, variant=variant, make_vars=[defs])
    host = fw.build("host", variant=variant, make_vars=[defs])
    model = Firmware(params, guard)
    py = model.run(bus_in, commands, ticks)
    h = fw.run_host(host, bus_in, commands, ticks)
    q = fw.run_qemu(mps2, bus_in, commands)
    assert q.returncode == 0 and h.returncode == 0, q.telemetry + h.telemetry
    assert h.bus == py, first_difference(h.bus, py)
    assert q.bus == py, first_difference(q.bus, py)
    return model, py, h


def first_difference(a, b):
    k = next((i for i in range(min(len(a), len(b))) if a[i] != b[i]), min(len(a), len(b)))
    return f"first difference at byte {k} of {len(a)} / {len(b)}"


def test_a_build_with_other_variables_is_built_again():
    """make sees the sources' times, not DEFS: fw.build must not hand back the image of
    the variables a directory was last built with."""
    a = fw.build("host", variant="vars-check", make_vars=["DEFS=-DHX_PERIOD=4"]).read_bytes()
    b = fw.build("host", variant="vars-check", make_vars=["DEFS=-DHX_PERIOD=6"]).read_bytes()
    c = fw.build("host", variant="vars-check", make_vars=["DEFS=-DHX_PERIOD=4"]).read_bytes()
    assert a != b and a == c


def test_ubsan_host_run(tmp_path):
    """The loop with undefined-behaviour checks, float-to-int overflow included, on
    inputs at the edges (huge and NaN forces, every error bit)."""
    exe = fw.build(
        "host",
        variant="ubsan",
        make_vars=[
            "HOST_CFLAGS=-fsanitize=undefined,float-cast-overflow -fno-sanitize-recover=all"
        ],
    )
    assert exe.parent.name == "host-ubsan"
    syms = subprocess.run(["nm", str(exe)], capture_output=True, text=True).stdout
    assert "__ubsan_handle" in syms  # the checked build, not the plain one
    f = np.full((600, 6), LOAD)
    f[::3] = 327.67
    f[1::3] = -327.67
    f[2::7] = np.nan
    bus_in = script(f, servo_errors={(t, i): 0x7F for t in range(0, 600, 5) for i in half(t)})
    r = fw.run_host(exe, bus_in, "@100 g12\n@200 g1\n@300 g7\n", 600)
    assert r.returncode == 0, r.telemetry
    assert "runtime error" not in r.telemetry
    assert r.bus == Firmware().run(bus_in, "@100 g12\n@200 g1\n@300 g7\n", 600)


def test_a_stall_stops_the_robot_in_the_safe_stance(images):
    """The stall handler, reached on the host board (HX_STALL_AT): from that tick the
    goals are the safe stance until `r`; host and model put the same bytes out."""
    ticks, stall = 120, 40
    bus_in = script(np.full((ticks, 6), LOAD))
    host = fw.run_host(images["host"], bus_in, "@90 r\n", ticks, stall_at=stall)
    model = Firmware()
    py = model.run(bus_in, "@90 r\n", ticks, stall_at=stall)
    assert host.bus == py, first_difference(host.bus, py)
    assert "W stall: safe stance" in host.telemetry
    assert responses(host.telemetry) == responses(model.out) == ["W stall: safe stance", "running"]
    free = Firmware().run(bus_in, "", ticks)
    assert py != free  # the stall changed what the servos were sent


def test_model_goal_ticks_round_and_clamp():
    from hexapod.firmware.mirror import to_ticks

    assert to_ticks(0.0) == 512
    assert to_ticks(10.0) == 1023 and to_ticks(math.inf) == 1023
    assert to_ticks(-10.0) == 0 and to_ticks(math.nan) == 0
    from hexapod.firmware.mirror import TICKS_PER_RAD

    assert to_ticks(0.6 / TICKS_PER_RAD) == 513 and to_ticks(0.4 / TICKS_PER_RAD) == 512


def torque_bursts(bus):
    """The firmware's torque packets, grouped into the bursts it sends back to back (no
    other request between): [[packet bytes, ...], ...]."""
    from hexapod import dxl

    bursts, dec, k = [], dxl.Decoder(1), 0
    for pkt in dec.feed(bus, 0):
        n = 6 + len(pkt.params)
        raw, k = bus[k : k + n], k + n
        if pkt.inst in (dxl.WRITE, dxl.SYNC_WRITE) and pkt.params[0] == 24:  # TORQUE_ENABLE
            if not bursts or bursts[-1][1] != k - n:
                bursts.append([[], 0])
            bursts[-1][0].append(raw)
            bursts[-1][1] = k
    return [b for b, _ in bursts]


def test_torque_reaches_every_servo_on_a_half_duplex_bus(images):
    """The firmware's torque commands at power-on and for a faulted leg, on a bus where
    servos answer at status return level 2 after the RX-28's default return delay
    (500 us) and talkers that overlap garble each other: every servo's torque as
    commanded (19 WRITEs back to back once lost about half of them)."""
    import time

    from hexapod.bus.emulator import Emulator

    bus_in, commands = scenario()
    host = fw.run_host(images["host"], bus_in, commands, 720)  # at 700 servo 17 overloads
    on, off = torque_bursts(host.bus)
    leg5_off = [0 if 16 <= i <= 18 else 1 for i in range(1, 20)]
    with Emulator(1, 1_000_000, half_duplex=True) as em:
        fd = os.open(em.path, os.O_RDWR | os.O_NOCTTY)
        try:
            for burst, want in ((on, [1] * 19), (off, leg5_off)):
                os.write(fd, b"".join(burst))
                deadline = time.monotonic() + 2.0
                while em.stats["packets"] < len(burst) and time.monotonic() < deadline:
                    time.sleep(0.005)
                time.sleep(0.01)  # the longest status is out in ~0.6 ms
                got = [em.devices[i].get(em.devices[i].spec.torque_enable) for i in range(1, 20)]
                assert got == want, f"torque {got}, garbled {em.stats['garbled']}"
                em.stats["packets"] = 0
        finally:
            os.close(fd)
    assert em.stats["garbled"] == 0


NAV_DEFS = "DEFS=-DHX_NAV=1 -DHX_AVOID=1"


def test_a_route_over_the_command_channel_qemu_host_and_python_agree():
    """An image built with the navigator and avoidance (ours, docs/spec.md section 14):
    waypoints given by "w" lines, handed over by "n", IR distances read from the node
    (some near, some nothing), hostile route lines refused whole: QEMU, the host build and
    the model put the same bytes on the bus and say the same on the command channel."""
    ticks = 600
    rng = np.random.default_rng(22)
    f = rng.uniform(0.5, 2.0, (ticks, 6)) * LOAD
    ir = rng.uniform(0.05, 0.35, (ticks, 6))
    ir[rng.random(ir.shape) < 0.6] = np.nan
    bus_in = script(f, ir=ir)
    commands = (
        "w 1\nw 1 2 3\nw 1000000001 0\nn 3\nw -0 5\n"  # the last is a waypoint: -0 is 0
        + "@100 w 0 300\n@100 w 300 300\n@101 n\n@102 n\n@300 w 0 0\n@301 n\n"
    )
    model, py, h = all_three_agree(
        "nav", NAV_DEFS, P.replace(pose=True, nav=True, avoid=True), bus_in, commands, ticks
    )
    said = [line for line in h.telemetry.splitlines() if line.startswith(("ok", "error"))]
    assert (
        said == responses(model.out)[: len(said)]
        and "ok n" in said
        and "error: route refused" in said
    )
    assert said.count("error: w <x mm> <y mm>, each -1000000000..1000000000") == 3
    assert py != Firmware(P.replace(pose=True, nav=True)).run(bus_in, commands, ticks)  # avoid
