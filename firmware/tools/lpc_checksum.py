"""Patch the LPC17xx boot checksum into a firmware .bin: word 7 becomes the two's
complement of the sum of words 0-6, so that words 0-7 add up to 0 (the boot ROM runs
the image only then). Usage: lpc_checksum.py IMAGE.bin [--check]"""

import struct
import sys


def checksum_ok(data):
    return sum(struct.unpack_from("<8I", data)) & 0xFFFFFFFF == 0


def patch(path):
    with open(path, "r+b") as f:
        data = bytearray(f.read(32))
        if len(data) < 32:
            sys.exit(f"{path}: shorter than a vector table")
        words = struct.unpack_from("<7I", data)
        struct.pack_into("<I", data, 28, (-sum(words)) & 0xFFFFFFFF)
        f.seek(0)
        f.write(data)


if __name__ == "__main__":
    if len(sys.argv) < 2:
        sys.exit(__doc__)
    if "--check" in sys.argv:
        with open(sys.argv[1], "rb") as f:
            sys.exit(0 if checksum_ok(f.read(32)) else 1)
    patch(sys.argv[1])
