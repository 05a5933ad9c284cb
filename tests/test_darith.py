"""The ARM boards' own double add, subtract, multiply and compares
(firmware/boards/common/darith.S) against libgcc's, and their polynomials
(firmware/boards/common/dpoly.S) against the C's loop (csrc/hx_poly.c), on the Cortex-M3
in QEMU: firmware/check/darith_check.c compares them bit for bit on every pair of 52 edge
values, on 200,000 pairs from each of its eleven draws and on 50,000 polynomials from
each of its eight (the check image prints what it compared and the first mismatches).
The core's calls reach them in every ARM image, so the firmware's bit-identity tests run
through them too."""

import re
import shutil
import subprocess

import pytest

from hexapod import firmware as fw
from hexapod.firmware.qemu import run_qemu

pytestmark = pytest.mark.skipif(
    shutil.which("arm-none-eabi-gcc") is None or shutil.which("qemu-system-arm") is None,
    reason="needs gcc-arm-none-eabi and qemu-system-arm (.ci/run installs them)",
)


def test_add_subtract_multiply_compare_and_the_polynomials_match_bit_for_bit():
    elf = fw.build("mps2_an385", variant="darith-check", make_vars=["MAIN=check/darith_check.c"])
    run = run_qemu(elf, b"", timeout=300)
    assert "darith pairs=" in run.telemetry, run.telemetry
    pairs = int(run.telemetry.split("pairs=")[1].split()[0])
    assert pairs == 52 * 52 + 11 * 200_000
    assert int(run.telemetry.split("polynomials=")[1].split()[0]) == 8 * 50_000
    assert "mismatches=0" in run.telemetry, run.telemetry
    assert run.returncode == 0


def test_the_images_link_ours_before_libgcc():
    """The robot's image: the core's calls go to the wrappers, and libgcc's routines stay
    only for the wrappers' branches out to them (by address: objdump may name a routine
    by any of its aliases, __adddf3 for __aeabi_dadd); the polynomials are the boards'
    (the C's loop is not linked in)."""
    elf = fw.build("lpc1752")
    syms = subprocess.run(
        ["arm-none-eabi-nm", str(elf)], capture_output=True, text=True, check=True
    ).stdout
    addr = {
        f[2]: int(f[0], 16) for f in (line.split() for line in syms.splitlines()) if len(f) == 3
    }
    names = [f"__aeabi_d{op}" for op in ("add", "sub", "mul", "cmpeq", "cmplt", "cmple")]
    names += ["__aeabi_dcmpge", "__aeabi_dcmpgt"]
    dis = subprocess.run(
        ["arm-none-eabi-objdump", "-d", str(elf)], capture_output=True, text=True, check=True
    ).stdout
    branches = [(op, int(a, 16)) for op, a in re.findall(r"\s(b\S*)\s+([0-9a-f]+) <", dis)]
    libgcc = {addr[name] for name in names}
    for name in names:
        assert ("bl", addr[f"__wrap_{name}"]) in branches
    assert not [op for op, a in branches if a in libgcc and op == "bl"]
    assert [op for op, a in branches if a in libgcc]  # the wrappers' ways out are there
    assert ("bl", addr["__wrap_hx_horner"]) in branches and "hx_horner" not in addr
