"""Running the firmware: the mps2 image in QEMU, or the host build, on a scripted bus
(bus input from a file, commands and telemetry on the command channel)."""

import ctypes
import os
import re
import signal
import subprocess
import tempfile
from dataclasses import dataclass
from pathlib import Path

from .build import FirmwareError

QEMU = "qemu-system-arm"


def qemu_argv(elf, command_pipe, bus_device=None):
    """The QEMU command line of an mps2-an385 image: -icount shift=0 (one instruction per
    ns, so SysTick counts instructions), semihosting for the exit, the servo bus on UART0
    (stdio) or, for a FIL image, on the serial device bus_device, which the image opens
    by semihosting (firmware/boards/mps2_an385/board.c says why); UART1 = the command
    channel (the pipe pair command_pipe.in/.out)."""
    semihosting = "enable=on,target=native" + ("" if bus_device is None else f",arg={bus_device}")
    return [
        QEMU,
        "-M",
        "mps2-an385",
        "-display",
        "none",
        "-monitor",
        "none",
        "-semihosting-config",
        semihosting,
        "-icount",
        "shift=0",
        "-kernel",
        str(elf),
        "-serial",
        "stdio" if bus_device is None else "null",
        "-chardev",
        f"pipe,id=cmd,path={command_pipe}",
        "-serial",
        "chardev:cmd",
    ]


def _die_with_parent():
    """In the child before exec: SIGKILL it when the process that started it dies, however
    that dies (Linux's PR_SET_PDEATHSIG; elsewhere the `finally` below has to do)."""
    try:
        libc = ctypes.CDLL(None, use_errno=True)
        libc.prctl(1, signal.SIGKILL)  # PR_SET_PDEATHSIG
    except (OSError, AttributeError):
        pass


def start_qemu(argv, **popen):
    """Start a qemu_argv command line (Popen's keywords) in a session of its own (a Ctrl-C
    meant for us is ours to pass on), to die with us however we die. FirmwareError if QEMU
    is missing. Whoever starts it stops it: kill_qemu."""
    try:
        return subprocess.Popen(argv, start_new_session=True, preexec_fn=_die_with_parent, **popen)
    except FileNotFoundError:
        raise FirmwareError(f"{QEMU} not found: install qemu-system-arm") from None


def kill_qemu(p):
    if p.poll() is None:
        os.killpg(p.pid, signal.SIGKILL)
        p.wait()


def run_qemu_argv(argv, timeout, what="QEMU", stdin=None, stdout=None, stderr=None, text=False):
    """Run a qemu_argv command line to its end, at most `timeout` s; returns
    (returncode, stderr). QEMU outlives nothing: it is killed if we stop for any reason
    first: an exception, a signal turned into one (the CLI's SIGTERM and SIGHUP), or our
    death. FirmwareError if QEMU is missing or `what` did not finish in time."""
    p = start_qemu(argv, stdin=stdin, stdout=stdout, stderr=stderr, text=text)
    try:
        _, err = p.communicate(timeout=timeout)
    except subprocess.TimeoutExpired:
        raise FirmwareError(f"{what} did not finish within {timeout} s") from None
    finally:
        kill_qemu(p)
    return p.returncode, err


@dataclass
class Run:
    """A scripted firmware run's outputs."""

    bus: bytes  # everything the firmware sent on the servo bus
    telemetry: str  # the command channel's output
    returncode: int

    def costs(self):
        """{p: (steps, mean, max)} instructions per controller step, from the report."""
        return {
            int(m[1]): (int(m[2]), int(m[3]), int(m[4]))
            for m in re.finditer(r"C p=(\d+) steps=(\d+) mean=(\d+) max=(\d+)", self.telemetry)
        }

    def stack(self):
        m = re.search(r"S stack=(\d+)", self.telemetry)
        return int(m[1]) if m else None


def run_qemu(elf, bus_in, commands="", timeout=120, qemu_args=()):
    """The mps2 image in QEMU, bus input from bus_in, commands from `commands`; qemu_args:
    more of QEMU's options (bench/firmware.py's trace)."""
    with tempfile.TemporaryDirectory() as tmp:
        d = Path(tmp)
        (d / "cmd.in").write_text(commands)
        (d / "cmd.out").write_text("")
        (d / "bus.in").write_bytes(bus_in)
        with open(d / "bus.in", "rb") as fin, open(d / "bus.out", "wb") as fout:
            code, _ = run_qemu_argv(
                [*qemu_argv(elf, d / "cmd"), *qemu_args],
                timeout,
                stdin=fin,
                stdout=fout,
                stderr=subprocess.PIPE,
            )
        return Run((d / "bus.out").read_bytes(), (d / "cmd.out").read_text(), code)


def run_host(exe, bus_in, commands="", ticks=0, timeout=120, stall_at=None):
    """The host build on a scripted bus (bus_in), commands and ticks; stall_at makes the
    board report a stall at that tick."""
    with tempfile.TemporaryDirectory() as tmp:
        d = Path(tmp)
        (d / "bus.in").write_bytes(bus_in)
        (d / "cmd.in").write_text(commands)
        env = dict(
            os.environ,
            HX_BUS_IN=str(d / "bus.in"),
            HX_BUS_OUT=str(d / "bus.out"),
            HX_CMD_IN=str(d / "cmd.in"),
            HX_TICKS=str(ticks),
        )
        if stall_at is not None:
            env["HX_STALL_AT"] = str(stall_at)
        r = subprocess.run([str(exe)], env=env, capture_output=True, text=True, timeout=timeout)
        return Run((d / "bus.out").read_bytes(), r.stdout + r.stderr, r.returncode)
