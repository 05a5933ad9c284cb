"""Building the firmware (firmware/) from a source checkout, and the images' sizes against
the LPC1752's memories."""

import fcntl
import os
import subprocess
from dataclasses import dataclass
from pathlib import Path

FLASH_BYTES = 65536  # LPC1752: 64 KB of flash
RAM_BYTES = 16352  # 16 KB of SRAM less its top 32 bytes, the boot ROM's (lpc1752.ld)


class FirmwareError(RuntimeError):
    """A firmware build or run failed, or a tool it needs is missing."""


def source_tree():
    """The checkout the firmware is built from: this package's own tree (editable install,
    or run from the checkout), or $HEXAPOD_SOURCE. An installed wheel has no firmware/ or
    csrc/: the firmware is built from sources, for a board, with a cross compiler."""
    for root in (os.environ.get("HEXAPOD_SOURCE"), Path(__file__).resolve().parents[2]):
        if (
            root
            and (Path(root) / "firmware" / "Makefile").is_file()
            and (Path(root) / "csrc" / "hx.h").is_file()
        ):
            return Path(root)
    raise FirmwareError(
        "the firmware is built from a source checkout (firmware/ and csrc/), "
        "which this installation does not have: clone the repository and "
        "run from it, or set HEXAPOD_SOURCE to its path"
    )


def build(board="lpc1752", ticks=0, variant="", make_vars=()):
    """make BOARD=board TICKS=ticks into build/<board>[-t<ticks>][-<variant>] with extra
    make variables, one make at a time per build directory (the workers of a sweep, or
    of a test run, may ask for the same image at once). make sees the sources' times,
    not its variables: a directory last built with other variables (DEFS=...) is built
    again whole (make -B), so that an image is never a stale one. Returns the path of
    the image (ELF, or the host program)."""
    sub = board + (f"-t{ticks}" if ticks else "") + (f"-{variant}" if variant else "")
    fw = source_tree() / "firmware"
    cmd = [
        "make",
        "-s",
        f"-j{os.cpu_count() or 1}",  # a dozen files, each its own compiler
        "-C",
        str(fw),
        f"BOARD={board}",
        f"TICKS={ticks}",
        f"BUILD=build/{sub}",
        *make_vars,
    ]
    lock = fw / "build" / f".{sub}.lock"
    stamp = fw / "build" / f".{sub}.vars"  # the variables it was last built with
    wanted = "\n".join(make_vars)
    try:
        lock.parent.mkdir(parents=True, exist_ok=True)
        with open(lock, "w") as f:
            fcntl.flock(f, fcntl.LOCK_EX)
            same = stamp.is_file() and stamp.read_text() == wanted
            if not same:  # until this build succeeds, whatever is there is of neither
                stamp.unlink(missing_ok=True)
            r = subprocess.run(cmd + ([] if same else ["-B"]), capture_output=True, text=True)
            if r.returncode == 0:
                stamp.write_text(wanted)
    except FileNotFoundError:
        raise FirmwareError(
            "`make` not found: install make (and gcc-arm-none-eabi for the boards)"
        ) from None
    if r.returncode != 0:
        raise FirmwareError(f"firmware build failed ({' '.join(cmd)}):\n{r.stdout}{r.stderr}")
    return fw / "build" / sub / ("hexapod" if board == "host" else "hexapod.elf")


@dataclass
class Sizes:
    """Section sizes of an image (bytes)."""

    text: int
    data: int
    bss: int

    @property
    def flash(self):
        return self.text + self.data

    @property
    def ram(self):
        return self.data + self.bss


def size(elf):
    """Sizes of an ARM image (arm-none-eabi-size)."""
    try:
        r = subprocess.run(
            ["arm-none-eabi-size", str(elf)], capture_output=True, text=True, check=True
        )
    except FileNotFoundError:
        raise FirmwareError("arm-none-eabi-size not found: install gcc-arm-none-eabi") from None
    text, data, bss = map(int, r.stdout.splitlines()[1].split()[:3])
    return Sizes(text, data, bss)
