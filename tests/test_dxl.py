"""Dynamixel codec: test vectors, C = Python byte for byte, decoders that survive any
byte stream and agree on what they accept."""

import re
from pathlib import Path

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from hexapod import dxl as C
from hexapod.reference import dxl as R

ROOT = Path(__file__).resolve().parent.parent
CODECS = [C, R]


def test_vectors():
    for m in CODECS:
        assert m.write(1, 1, 0x0C, b"\x64\xaa") == bytes.fromhex("FFFF0105030C64AADC")
        assert m.crc16(b"123456789") == 0xFEE8
        assert m.ping(2, 1) == bytes.fromhex("FFFFFD000103000119 4E".replace(" ", ""))
        # stuffing: FF FF FD in the params gains an FD, LEN counts it, CRC covers it
        pkt = m.write(2, 1, 116, b"\xff\xff\xfd\x01")
        assert pkt[7:15] == bytes.fromhex("0374 00FFFFFDFD01".replace(" ", ""))
        assert pkt[5] | pkt[6] << 8 == len(pkt) - 7


def test_constants_match_the_header():
    h = (ROOT / "csrc" / "dxl.h").read_text()
    for name in (
        "PING",
        "READ",
        "WRITE",
        "REG_WRITE",
        "ACTION",
        "RESET",
        "REBOOT",
        "CLEAR",
        "STATUS",
        "SYNC_READ",
        "SYNC_WRITE",
        "FAST_SYNC_READ",
        "BULK_READ",
        "BULK_WRITE",
    ):
        assert int(re.search(rf"DXL_{name} = (0x[0-9A-F]+)", h).group(1), 16) == getattr(R, name)
    assert int(re.search(r"#define DXL_MAX_PACKET (\d+)", h).group(1)) == R.MAX_PACKET


magic = st.sampled_from([b"\xff\xff\xfd", b"\xff\xff\xfd\xfd", b"\xff\xff", b"\xfd", b"\xff"])
payload = st.lists(st.one_of(magic, st.binary(max_size=8)), max_size=40).map(b"".join)
ident = st.one_of(st.integers(0, 255), st.sampled_from([0, 1, 0xFD, 0xFE, 0xFF]))


def same(f, *args):
    """f of both codecs: equal bytes, or both ValueError."""
    out = []
    for m in CODECS:
        try:
            out.append(getattr(m, f)(*args))
        except ValueError:
            out.append(ValueError)
    assert out[0] == out[1], (f, args, out)
    return out[0]


@settings(max_examples=600, deadline=None)
@given(st.sampled_from([1, 2]), ident, st.integers(0, 255), payload)
def test_encode_equal_and_roundtrip(proto, i, inst, params):
    pkt = same("encode", proto, i, inst, params)
    st_pkt = same("encode_status", proto, i, inst, params)
    for p, want in ((pkt, (i, inst, 0, params)), (st_pkt, None)):
        if p is ValueError or (want and proto == 2 and inst == R.STATUS):
            continue  # (an "instruction" 0x55 is a status packet in P2)
        for m in CODECS:
            got = m.Decoder(proto).feed(p)
            assert len(got) == 1
            if want:
                assert tuple(got[0]) == want
            elif proto == 2:
                assert tuple(got[0]) == (i, R.STATUS, inst, params)


@settings(max_examples=300, deadline=None)
@given(
    st.sampled_from([1, 2]),
    ident,
    st.integers(0, 0x1FF),
    st.integers(0, 0x1FF),
    payload,
    st.lists(st.integers(0, 255), max_size=30),
    st.integers(0, 6),
    st.booleans(),
)
def test_every_instruction_equal(proto, i, addr, length, data, ids, option, fast):
    same("ping", proto, i)
    same("read", proto, i, addr, length)
    same("write", proto, i, addr, data)
    same("reg_write", proto, i, addr, data)
    same("action", proto, i)
    same("reset", proto, i, option)
    same("reboot", i)
    n = len(ids)
    same("sync_write", proto, addr, option, ids, (data * (n * option + 1))[: n * option])
    same("sync_read", addr, length, ids, fast)
    same("bulk_read", proto, [(x, addr, length) for x in ids])
    same("bulk_write", [(x, addr, data[:k]) for k, x in enumerate(ids)])


def test_bad_arguments_raise():
    for m in CODECS:
        for bad in [
            lambda: m.encode(3, 1, 1),
            lambda: m.encode(1, 256, 1),
            lambda: m.read(1, 1, 300, 2),
            lambda: m.encode(1, 1, 1, bytes(254)),
            lambda: m.encode(2, 1, 1, bytes(600)),
            lambda: m.sync_write(1, 30, 2, [1], b"x"),
        ]:
            with pytest.raises(ValueError):
                bad()


def packets():
    return st.builds(
        lambda p, i, inst, prm: (p, i, inst, prm),
        st.sampled_from([1, 2]),
        st.integers(0, 252),
        st.integers(0, 255),
        payload,
    )


@settings(max_examples=400, deadline=None)
@given(
    st.sampled_from([1, 2]),
    st.lists(
        st.one_of(st.binary(max_size=40), magic, st.just(b"\xff\xff\xfd\x00\x01\xff\xff")),
        max_size=30,
    ),
    st.lists(st.tuples(st.integers(0, 252), st.integers(0, 255), payload), max_size=6),
    st.integers(1, 7),
)
def test_decoders_survive_any_stream_and_agree(proto, junk, good, chunk):
    stream = b""
    for k, j in enumerate(junk):
        stream += j
        if k < len(good):
            try:
                stream += R.encode(proto, *good[k])
            except ValueError:
                pass
    c, r = C.Decoder(proto), R.Decoder(proto)
    got_c, got_r = [], []
    for k in range(0, len(stream), chunk):  # arbitrary chunking changes nothing
        got_c += c.feed(stream[k : k + chunk])
        got_r += r.feed(stream[k : k + chunk])
    assert got_c == got_r
    assert (c.skipped, c.bad_crc, c.overlong) == (r.skipped, r.bad_crc, r.overlong)


@settings(max_examples=300, deadline=None)
@given(
    st.sampled_from([1, 2]),
    st.binary(min_size=1, max_size=400),
    st.lists(st.integers(0, 2**32 - 1), min_size=1, max_size=60),
    st.sampled_from([0, 1, 7, 1000, 2**32 - 1]),
    st.integers(1, 9),
)
def test_decoders_agree_on_the_gap_rule(proto, junk, times, gap, chunk):
    """The same bytes at the same (wrapping, arbitrary) times give the same packets and
    counts in C and Python, whatever the bound."""
    stream = junk + R.ping(proto, 3) + junk[:20] + R.read(proto, 5, 36, 2)
    c, r = C.Decoder(proto, gap=gap), R.Decoder(proto, gap=gap)
    got_c, got_r = [], []
    for n, k in enumerate(range(0, len(stream), chunk)):
        now = times[n % len(times)]
        got_c += c.feed(stream[k : k + chunk], now)
        got_r += r.feed(stream[k : k + chunk], now)
    assert got_c == got_r
    assert (c.skipped, c.bad_crc, c.overlong, c.gaps) == (r.skipped, r.bad_crc, r.overlong, r.gaps)


@pytest.mark.parametrize("proto", [1, 2])
def test_stray_header_recovers_within_one_packet(proto):
    """Half a header that announces a long packet swallows what follows (252 bytes in
    P1, 480 in P2) unless a gap separates them; with the gap rule the very next packet
    is found, and a packet cut by a gap is dropped."""
    stray = b"\xff\xff\x05\xff" if proto == 1 else b"\xff\xff\xfd\x00\x05\xe0\x01"
    pings = [R.ping(proto, i) for i in range(1, 6)]
    for m in CODECS:
        d = m.Decoder(proto)
        d.feed(stray, 0)
        assert d.feed(b"".join(pings), 10_000) == []  # no gap rule: all five swallowed
        d = m.Decoder(proto, gap=5_000)
        d.feed(stray, 0)
        assert [p.id for p in d.feed(b"".join(pings), 10_000)] == [1, 2, 3, 4, 5]
        assert d.gaps == 1
        d.feed(pings[0][:4], 20_000)  # bytes just under the bound apart: one packet
        assert [p.id for p in d.feed(pings[0][4:], 24_999)] == [1] and d.gaps == 1
        d.feed(pings[0][:4], 30_000)  # a packet cut in two by silence: dropped
        assert [p.id for p in d.feed(pings[0][4:] + pings[1], 35_000)] == [2]
        assert d.gaps == 2
        with pytest.raises(ValueError):
            m.Decoder(proto, gap=-1)


@settings(max_examples=300, deadline=None)
@given(
    st.sampled_from([1, 2]),
    st.lists(st.tuples(st.integers(0, 252), st.integers(0, 255), payload), min_size=1, max_size=5),
    st.lists(st.binary(max_size=20).map(lambda b: b.replace(b"\xff", b"")), min_size=5, max_size=5),
)
def test_finds_every_packet_between_garbage(proto, good, junk):
    """Garbage without 0xFF cannot start a header: every packet is found, in order."""
    stream, want = b"", []
    for (i, inst, prm), j in zip(good, junk):
        if proto == 2 and inst == R.STATUS:
            continue  # an "instruction" 0x55 is a status packet in P2
        try:
            pkt = R.encode(proto, i, inst, prm)
        except ValueError:
            continue
        stream += j + pkt
        want.append((i, inst, 0, prm))
    for m in CODECS:
        assert [tuple(p) for p in m.Decoder(proto).feed(stream)] == want


def test_corrupted_and_truncated_packets_are_rejected():
    for m in CODECS:
        for proto in (1, 2):
            pkt = bytearray(m.write(proto, 3, 30, b"\x01\x02"))
            for k in range(2, len(pkt)):
                bad = bytearray(pkt)
                bad[k] ^= 0x10
                d = m.Decoder(proto)
                assert d.feed(bytes(bad)) == [] or proto == 2 and k in (5, 6)
            d = m.Decoder(proto)
            assert d.feed(bytes(pkt[:-1])) == []
            assert len(d.feed(bytes(pkt))) == 1  # the next good packet after the stub


def test_overlong_header_is_bounded():
    for m in CODECS:
        d = m.Decoder(2)
        assert d.feed(b"\xff\xff\xfd\x00\x01\xff\xff" + bytes(100) + m.ping(2, 7))[0].id == 7
        assert d.overlong >= 1
