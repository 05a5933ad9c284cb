"""Dynamixel Protocol 1.0 / 2.0 codec: mirror of csrc/dxl.c, byte for byte.

Encoders return the packet as bytes (ValueError where the C returns DXL_E*); the
Decoder takes any byte stream and returns the good packets in it, resynchronising
after garbage and on gaps in time (the caller's clock) exactly as the C decoder does.
"""
from collections import namedtuple

MAX_PACKET = 512
BROADCAST = 0xFE
ETOOBIG, EINVAL = -1, -2
PING, READ, WRITE, REG_WRITE, ACTION, RESET = 0x01, 0x02, 0x03, 0x04, 0x05, 0x06
REBOOT, CLEAR, STATUS = 0x08, 0x10, 0x55
SYNC_READ, SYNC_WRITE, FAST_SYNC_READ, BULK_READ, BULK_WRITE = 0x82, 0x83, 0x8A, 0x92, 0x93

Packet = namedtuple("Packet", "id inst error params")


def check(code):
    """The C codec's error codes as exceptions; a length passes through."""
    if code == ETOOBIG:
        raise ValueError("packet too big for the codec (512 bytes on the wire at most)")
    if code == EINVAL:
        raise ValueError("invalid argument for this protocol (ID, address, length or size)")
    return code


def crc16(data, crc=0):
    for byte in data:  # CRC-16/BUYPASS: poly 0x8005, MSB first, init 0
        crc ^= byte << 8
        for _ in range(8):
            crc = ((crc << 1) ^ 0x8005 if crc & 0x8000 else crc << 1) & 0xFFFF
    return crc


def _encode1(ident, inst, params):
    if ident > BROADCAST or len(params) > 253:
        return EINVAL
    body = bytes([ident, len(params) + 2, inst]) + bytes(params)
    return b"\xff\xff" + body + bytes([~sum(body) & 0xFF])


def _encode2(ident, head, params):
    if ident in (0xFD, 0xFF):
        return EINVAL
    cap = MAX_PACKET
    out = bytearray(b"\xff\xff\xfd\x00") + bytes([ident, 0, 0])
    for b in bytes(head) + bytes(params):
        if len(out) + 3 > cap:  # this byte, maybe a stuffing byte, and the CRC
            return ETOOBIG
        out.append(b)
        if b == 0xFD and len(out) - 7 >= 3 and out[-2] == 0xFF and out[-3] == 0xFF:
            if len(out) + 3 > cap:
                return ETOOBIG
            out.append(0xFD)
    n = len(out) - 7 + 2
    out[5], out[6] = n & 0xFF, n >> 8
    crc = crc16(out)
    out += bytes([crc & 0xFF, crc >> 8])
    return bytes(out)


def _u8(*vals):
    for v in vals:
        if not 0 <= v <= 0xFF:
            raise ValueError(f"{v} does not fit a byte")


def _u16(*vals):
    for v in vals:
        if not 0 <= v <= 0xFFFF:
            raise ValueError(f"{v} does not fit 16 bits")


def _gap(gap):
    if not (isinstance(gap, int) and 0 <= gap <= 0xFFFFFFFF):
        raise ValueError(f"gap must be an integer in 0..2**32-1 (0: no gap rule), got {gap!r}")


def _proto(proto):
    if proto not in (1, 2):
        raise ValueError(f"protocol must be 1 or 2, got {proto!r}")


def encode(proto, ident, inst, params=b""):
    _proto(proto)
    _u8(ident, inst)
    r = _encode1(ident, inst, params) if proto == 1 else _encode2(ident, [inst], params)
    return r if isinstance(r, bytes) else check(r)


def encode_status(proto, ident, err, params=b""):
    _proto(proto)
    _u8(ident, err)
    r = _encode1(ident, err, params) if proto == 1 else _encode2(ident, [STATUS, err], params)
    return r if isinstance(r, bytes) else check(r)


def _field(proto, v):
    return bytes([v & 0xFF]) if proto == 1 else bytes([v & 0xFF, v >> 8])


def _fits(proto, *vals):
    _u16(*vals)
    if proto == 1 and any(v > 0xFF for v in vals):
        check(EINVAL)


def ping(proto, ident):
    return encode(proto, ident, PING)


def read(proto, ident, addr, length):
    _proto(proto)
    _fits(proto, addr, length)
    return encode(proto, ident, READ, _field(proto, addr) + _field(proto, length))


def _write_like(proto, ident, inst, addr, data):
    _proto(proto)
    _fits(proto, addr)
    if len(data) + 2 > MAX_PACKET:
        check(EINVAL)
    return encode(proto, ident, inst, _field(proto, addr) + bytes(data))


def write(proto, ident, addr, data):
    return _write_like(proto, ident, WRITE, addr, data)


def reg_write(proto, ident, addr, data):
    return _write_like(proto, ident, REG_WRITE, addr, data)


def action(proto, ident):
    return encode(proto, ident, ACTION)


def reset(proto, ident, option=0):
    _u8(option)
    return encode(proto, ident, RESET, bytes([option]) if proto == 2 else b"")


def reboot(ident):
    return encode(2, ident, REBOOT)


def sync_write(proto, addr, length, ids, data):
    """One packet writing `length` bytes at `addr` of each servo in ids; data = n * length."""
    _proto(proto)
    _fits(proto, addr, length)
    _u8(*ids)
    if len(data) != len(ids) * length:
        raise ValueError(f"sync_write needs {len(ids) * length} data bytes, got {len(data)}")
    if 4 + len(ids) * (1 + length) > MAX_PACKET:
        check(EINVAL)
    p = _field(proto, addr) + _field(proto, length)
    for i, ident in enumerate(ids):
        p += bytes([ident]) + bytes(data[i * length:(i + 1) * length])
    return encode(proto, BROADCAST, SYNC_WRITE, p)


def sync_read(addr, length, ids, fast=False):
    _u16(addr, length)
    _u8(*ids)
    if 4 + len(ids) > MAX_PACKET:
        check(EINVAL)
    return encode(2, BROADCAST, FAST_SYNC_READ if fast else SYNC_READ,
                  _field(2, addr) + _field(2, length) + bytes(ids))


def bulk_read(proto, entries):
    """entries: (id, addr, length) per servo."""
    _proto(proto)
    if 1 + 5 * len(entries) > MAX_PACKET:
        check(EINVAL)
    p = b"\x00" if proto == 1 else b""
    for ident, addr, length in entries:
        _u8(ident)
        _u16(addr, length)
        if proto == 1:
            if length > 0xFF or addr > 0xFF:
                check(EINVAL)
            p += bytes([length, ident, addr])
        else:
            p += bytes([ident]) + _field(2, addr) + _field(2, length)
    return encode(proto, BROADCAST, BULK_READ, p)


def bulk_write(entries):
    """entries: (id, addr, data) per servo (P2 only)."""
    p = b""
    for ident, addr, data in entries:
        _u8(ident)
        _u16(addr, len(data))
        if len(p) + 5 + len(data) > MAX_PACKET:
            check(EINVAL)
        p += bytes([ident]) + _field(2, addr) + _field(2, len(data)) + bytes(data)
    return encode(2, BROADCAST, BULK_WRITE, p)


class Decoder:
    """Byte-stream decoder for one protocol; feed() returns the complete good packets.
    gap: two bytes of one packet come less than `gap` time units apart (the caller's
    clock, given to feed); no packet continues across a longer silence, and the bytes
    held before it are searched again for whole packets. 0: no gap rule."""

    def __init__(self, proto, gap=0):
        _proto(proto)
        _gap(gap)
        self.proto, self.gap = proto, gap
        self.buf = bytearray()
        self.skipped = self.bad_crc = self.overlong = self.gaps = 0
        self.last = 0
        self.cut = 0  # the first `cut` held bytes came before a gap

    def _frame1(self):
        b, n = self.buf, len(self.buf)
        if b[0] != 0xFF or (n > 1 and b[1] != 0xFF) or (n > 2 and b[2] == 0xFF):
            return -1
        if n < 4:
            return 0
        if b[3] < 2:
            return -1
        total = b[3] + 4
        if n < total:
            return 0
        if (~sum(b[2:total - 1]) & 0xFF) != b[total - 1]:
            self.bad_crc += 1
            return -1
        return total

    def _frame2(self):
        b, n = self.buf, len(self.buf)
        if (b[0] != 0xFF or (n > 1 and b[1] != 0xFF) or (n > 2 and b[2] != 0xFD)
                or (n > 3 and b[3] != 0x00) or (n > 4 and b[4] in (0xFD, 0xFF))):
            return -1  # FF FF FD FD (a stuffed run) is not a header
        if n < 7:
            return 0
        length = b[5] | b[6] << 8
        if length < 3:
            return -1
        total = 7 + length
        if total > MAX_PACKET:
            self.overlong += 1
            return -1
        if n < total:
            return 0
        if crc16(b[:total - 2]) != (b[total - 2] | b[total - 1] << 8):
            self.bad_crc += 1
            return -1
        return total

    def _unpack(self, total):
        b = self.buf
        ident = b[2 if self.proto == 1 else 4]
        if self.proto == 1:
            return Packet(ident, b[4], 0, bytes(b[5:total - 1]))
        body = bytearray()
        skip = False
        for c in b[7:total - 2]:  # remove stuffing: FF FF FD FD -> FF FF FD
            if skip:
                skip = False
                if c == 0xFD:
                    continue
            body.append(c)
            if len(body) >= 3 and body[-3] == 0xFF and body[-2] == 0xFF and body[-1] == 0xFD:
                skip = True
        if len(body) < 1:
            return None
        if body[0] == STATUS:
            if len(body) < 2:
                return None
            return Packet(ident, STATUS, body[1], bytes(body[2:]))
        return Packet(ident, body[0], 0, bytes(body[1:]))

    def next(self):
        """The next complete packet among the held bytes, or None."""
        while self.buf:
            t = self._frame1() if self.proto == 1 else self._frame2()
            if self.cut and (t == 0 or t > self.cut):
                t = -1  # begun before a gap, not complete before it: cut short
            if t == 0:
                return None
            if t > 0:
                pkt = self._unpack(t)
                if pkt is not None:
                    self._drop(t)
                    return pkt
            self.skipped += 1
            self._drop(1)
        return None

    def _drop(self, k):
        del self.buf[:k]
        self.cut = max(0, self.cut - k)

    def feed_byte(self, byte, now=0):
        """One byte in at time `now` (uint32); the packet it completed, or None (dxl_feed)."""
        if self.gap and self.buf and (now - self.last) & 0xFFFFFFFF >= self.gap:
            self.gaps += 1  # no packet continues across the gap
            self.cut = len(self.buf)
        self.last = now
        if len(self.buf) == MAX_PACKET:
            self.skipped += 1
            self._drop(1)
        self.buf.append(byte)
        return self.next()

    def feed(self, data, now=0):
        """Bytes that arrived together at time `now`; the packets they completed."""
        out = []
        for byte in bytes(data):
            pkt = self.feed_byte(byte, now)
            if pkt is not None:
                out.append(pkt)
                while (pkt := self.next()) is not None:
                    out.append(pkt)
        return out
