"""The ARM boards' own double comparisons (firmware/boards/common/dcmp.c), built for the
host and held to its hardware's comparisons: every pair of edge values (zeros, subnormals,
the normal range's ends, infinities, NaNs of either sign and any payload), random bit
patterns, and neighbours one bit pattern apart."""

import ctypes
import shutil
import struct
import subprocess

import numpy as np
import pytest

from hexapod.firmware import source_tree

pytestmark = pytest.mark.skipif(shutil.which("gcc") is None, reason="needs gcc")

OPS = {
    "eq": lambda a, b: a == b,
    "lt": lambda a, b: a < b,
    "le": lambda a, b: a <= b,
    "ge": lambda a, b: a >= b,
    "gt": lambda a, b: a > b,
}
EDGES = [
    0x0000000000000000,  # +0
    0x0000000000000001,  # least subnormal
    0x000FFFFFFFFFFFFF,  # greatest subnormal
    0x0010000000000000,  # least normal
    0x3FF0000000000000,  # 1
    0x3FF0000000000001,
    0x7FEFFFFFFFFFFFFF,  # greatest finite
    0x7FF0000000000000,  # inf
    0x7FF0000000000001,  # signalling NaN
    0x7FF8000000000000,  # quiet NaN
    0x7FFFFFFFFFFFFFFF,
    0x00000000FFFFFFFF,  # a low word only
    0x0000000100000000,  # a high word only
]
EDGES += [u | 1 << 63 for u in EDGES]


@pytest.fixture(scope="module")
def dcmp(tmp_path_factory):
    lib = tmp_path_factory.mktemp("dcmp") / "dcmp.so"
    src = source_tree() / "firmware" / "boards" / "common" / "dcmp.c"
    subprocess.run(
        ["gcc", "-std=c99", "-O2", "-Wall", "-Werror", "-shared", "-fPIC", str(src), "-o", lib],
        check=True,
    )
    so = ctypes.CDLL(str(lib))
    fns = {}
    for name in OPS:
        f = getattr(so, f"__aeabi_dcmp{name}")
        f.argtypes, f.restype = [ctypes.c_double, ctypes.c_double], ctypes.c_int
        fns[name] = f
    return fns


def double(u):
    return struct.unpack("<d", struct.pack("<Q", u))[0]


def check(dcmp, pairs):
    for ua, ub in pairs:
        a, b = double(int(ua)), double(int(ub))
        for name, op in OPS.items():
            assert dcmp[name](a, b) == op(a, b), (name, hex(ua), hex(ub))


def test_every_pair_of_edge_values(dcmp):
    check(dcmp, [(a, b) for a in EDGES for b in EDGES])


def test_random_bit_patterns_and_their_neighbours(dcmp):
    rng = np.random.default_rng(7)
    u = rng.integers(0, 2**64, 20_000, dtype=np.uint64)
    v = rng.integers(0, 2**64, 20_000, dtype=np.uint64)
    check(dcmp, zip(u, v))
    check(dcmp, zip(u, u + np.uint64(1)))  # one apart (wrapping through the sign, too)
    check(dcmp, zip(u, u ^ np.uint64(1 << 63)))  # the same magnitude, the other sign
