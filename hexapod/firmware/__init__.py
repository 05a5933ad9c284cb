"""Build, size and run the firmware (firmware/), for the tests, the bench and users:
`hexapod firmware build|size|run`. A scripted run feeds a bus-input script to the mps2
build in QEMU (bus on UART0 = stdio, commands and telemetry on UART1 = a file pair)
or to the host build, and returns what the firmware put on the bus."""
import os
import re
import subprocess
import tempfile
from dataclasses import dataclass
from pathlib import Path

QEMU = "qemu-system-arm"


class FirmwareError(RuntimeError):
    """A firmware build or run failed, or a tool it needs is missing."""
    pass


def source_tree():
    """The checkout the firmware is built from: this package's own tree (editable install,
    or run from the checkout), or $HEXAPOD_SOURCE. An installed wheel has no firmware/ or
    csrc/: the firmware is built from sources, for a board, with a cross compiler."""
    for root in (os.environ.get("HEXAPOD_SOURCE"), Path(__file__).resolve().parents[2]):
        if root and (Path(root) / "firmware" / "Makefile").is_file() and (
                Path(root) / "csrc" / "hx.h").is_file():
            return Path(root)
    raise FirmwareError("the firmware is built from a source checkout (firmware/ and csrc/), "
                        "which this installation does not have: clone the repository and "
                        "run from it, or set HEXAPOD_SOURCE to its path")


def build(board="lpc1752", ticks=0, variant="", make_vars=()):
    """make BOARD=board TICKS=ticks into build/<board>[-t<ticks>][-<variant>] with extra
    make variables; the path of the image (ELF, or the host program)."""
    sub = board + (f"-t{ticks}" if ticks else "") + (f"-{variant}" if variant else "")
    fw = source_tree() / "firmware"
    cmd = ["make", "-s", "-C", str(fw), f"BOARD={board}", f"TICKS={ticks}",
           f"BUILD=build/{sub}", *make_vars]
    try:
        r = subprocess.run(cmd, capture_output=True, text=True)
    except FileNotFoundError:
        raise FirmwareError("`make` not found: install make (and gcc-arm-none-eabi for the "
                            "boards)") from None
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
        r = subprocess.run(["arm-none-eabi-size", str(elf)], capture_output=True, text=True,
                           check=True)
    except FileNotFoundError:
        raise FirmwareError("arm-none-eabi-size not found: install gcc-arm-none-eabi") from None
    text, data, bss = map(int, r.stdout.splitlines()[1].split()[:3])
    return Sizes(text, data, bss)


@dataclass
class Run:
    """A scripted firmware run's outputs."""
    bus: bytes            # everything the firmware sent on the servo bus
    telemetry: str        # the command channel's output
    returncode: int

    def costs(self):
        """{p: (steps, mean, max)} instructions per controller step, from the report."""
        return {int(m[1]): (int(m[2]), int(m[3]), int(m[4])) for m in re.finditer(
            r"C p=(\d+) steps=(\d+) mean=(\d+) max=(\d+)", self.telemetry)}

    def stack(self):
        m = re.search(r"S stack=(\d+)", self.telemetry)
        return int(m[1]) if m else None


def run_qemu(elf, bus_in, commands="", timeout=120):
    """The mps2 image in QEMU (-icount shift=0: one instruction per ns, so SysTick counts
    instructions), bus input from bus_in, commands from `commands`."""
    with tempfile.TemporaryDirectory() as d:
        d = Path(d)
        (d / "cmd.in").write_text(commands)
        (d / "cmd.out").write_text("")
        (d / "bus.in").write_bytes(bus_in)
        with open(d / "bus.in", "rb") as fin, open(d / "bus.out", "wb") as fout:
            try:
                r = subprocess.run(
                    ["timeout", str(timeout), QEMU, "-M", "mps2-an385", "-display", "none",
                     "-monitor", "none", "-semihosting-config", "enable=on,target=native",
                     "-icount", "shift=0", "-kernel", str(elf), "-serial", "stdio",
                     "-chardev", f"pipe,id=cmd,path={d / 'cmd'}", "-serial", "chardev:cmd"],
                    stdin=fin, stdout=fout, stderr=subprocess.PIPE, timeout=timeout + 10)
            except FileNotFoundError:
                raise FirmwareError(f"{QEMU} not found: install qemu-system-arm") from None
        if r.returncode == 124:
            raise FirmwareError(f"QEMU did not finish within {timeout} s")
        return Run((d / "bus.out").read_bytes(), (d / "cmd.out").read_text(), r.returncode)


def run_host(exe, bus_in, commands="", ticks=0, timeout=120, stall_at=None):
    """The host build on a scripted bus (bus_in), commands and ticks; stall_at makes the
    board report a stall at that tick."""
    with tempfile.TemporaryDirectory() as d:
        d = Path(d)
        (d / "bus.in").write_bytes(bus_in)
        (d / "cmd.in").write_text(commands)
        env = dict(os.environ, HX_BUS_IN=str(d / "bus.in"), HX_BUS_OUT=str(d / "bus.out"),
                   HX_CMD_IN=str(d / "cmd.in"), HX_TICKS=str(ticks))
        if stall_at is not None:
            env["HX_STALL_AT"] = str(stall_at)
        r = subprocess.run([str(exe)], env=env, capture_output=True, text=True,
                           timeout=timeout)
        return Run((d / "bus.out").read_bytes(), r.stdout + r.stderr, r.returncode)
