"""The C core on its own: its contract under AddressSanitizer/UBSan, and its imports."""

import shutil
import subprocess
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
CORE = sorted(str(p) for p in (ROOT / "csrc").glob("hx_*.c"))
ALL_C = sorted(str(p) for p in (ROOT / "csrc").glob("*.c"))
FLAGS = ["-std=c99", "-ffp-contract=off", "-fno-math-errno", "-Wall", "-Wextra", "-Werror"]

pytestmark = pytest.mark.skipif(shutil.which("gcc") is None, reason="needs gcc")


def test_contract_under_sanitizers(tmp_path):
    exe = tmp_path / "test_core"
    subprocess.run(
        [
            "gcc",
            *FLAGS,
            "-O1",
            "-g",
            "-fsanitize=address,undefined",
            "-fno-sanitize-recover=all",
            f"-I{ROOT / 'csrc'}",
            *CORE,
            str(ROOT / "tests" / "c" / "test_core.c"),
            "-lm",
            "-o",
            str(exe),
        ],
        check=True,
    )
    run = subprocess.run([str(exe)], capture_output=True, text=True, timeout=120)
    assert run.returncode == 0, run.stdout + run.stderr
    assert run.stdout.strip().endswith("OK (0 failures)")


def test_dxl_decoder_under_sanitizers(tmp_path):
    exe = tmp_path / "fuzz_dxl"
    subprocess.run(
        [
            "gcc",
            *FLAGS,
            "-O1",
            "-g",
            "-fsanitize=address,undefined",
            "-fno-sanitize-recover=all",
            f"-I{ROOT / 'csrc'}",
            str(ROOT / "csrc" / "dxl.c"),
            str(ROOT / "tests" / "c" / "fuzz_dxl.c"),
            "-o",
            str(exe),
        ],
        check=True,
    )
    run = subprocess.run([str(exe)], capture_output=True, text=True, timeout=300)
    assert run.returncode == 0, run.stdout + run.stderr
    assert run.stdout.strip().endswith("OK")


def test_core_needs_nothing_but_sqrt(tmp_path):
    """No libm but sqrt, no heap, no stdio: the undefined symbols of the core's objects
    (the codec may use memcpy/memmove/memset, which every C runtime has)."""
    undefined = set()
    for src in ALL_C:
        obj = tmp_path / (Path(src).stem + ".o")
        subprocess.run(["gcc", *FLAGS, "-O2", "-c", src, "-o", str(obj)], check=True)
        nm = subprocess.run(["nm", "-u", str(obj)], capture_output=True, text=True, check=True)
        undefined |= {line.split()[-1] for line in nm.stdout.splitlines() if line.strip()}
    internal = {n for n in undefined if n.startswith(("hx_", "dxl_"))}
    assert undefined - internal <= {"sqrt", "memcpy", "memmove", "memset"}, undefined - internal
