"""The firmware (firmware/) for the tests, the bench and users, `hexapod firmware
build|size|run`: building it from a source checkout (build), running it in QEMU or as
the host build on a scripted bus (qemu), the image and QEMU run of firmware in the loop
(fil), and the Python mirror of main.c's loop (mirror)."""

from .build import FLASH_BYTES, RAM_BYTES, FirmwareError, Sizes, build, size, source_tree
from .qemu import QEMU, Run, run_host, run_qemu

__all__ = [
    "FLASH_BYTES",
    "RAM_BYTES",
    "FirmwareError",
    "Sizes",
    "build",
    "size",
    "source_tree",
    "QEMU",
    "Run",
    "run_host",
    "run_qemu",
]
