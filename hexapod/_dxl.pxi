# Cython binding of csrc/dxl.c (included by _core.pyx). hexapod/dxl.py gives these the
# names of hexapod/reference/dxl.py, whose argument checks they share.
from libc.stdint cimport uint8_t, uint16_t, uint32_t

from .reference import dxl as _ref

cdef extern from "dxl.h":
    enum:
        DXL_MAX_PACKET
    ctypedef struct dxl_packet:
        uint8_t id
        uint8_t inst
        uint8_t error
        uint16_t nparams
        uint8_t params[512]
    ctypedef struct dxl_decoder:
        int proto
        uint32_t skipped, bad_crc, overlong, gap, gaps
    uint16_t dxl_crc16(uint16_t crc, const uint8_t *data, size_t n)
    int dxl_encode(int proto, uint8_t *buf, size_t cap, uint8_t id, uint8_t inst,
                   const uint8_t *params, size_t n)
    int dxl_encode_status(int proto, uint8_t *buf, size_t cap, uint8_t id, uint8_t err,
                          const uint8_t *params, size_t n)
    int dxl_read "dxl_read"(int proto, uint8_t *buf, size_t cap, uint8_t id, uint16_t addr,
                            uint16_t len)
    int c_dxl_write "dxl_write"(int proto, uint8_t *buf, size_t cap, uint8_t id, uint16_t addr,
                                const uint8_t *data, size_t n)
    int c_dxl_reg_write "dxl_reg_write"(int proto, uint8_t *buf, size_t cap, uint8_t id,
                                        uint16_t addr, const uint8_t *data, size_t n)
    int c_dxl_reset "dxl_reset"(int proto, uint8_t *buf, size_t cap, uint8_t id, uint8_t option)
    int c_dxl_reboot "dxl_reboot"(uint8_t *buf, size_t cap, uint8_t id)
    int c_dxl_sync_write "dxl_sync_write"(int proto, uint8_t *buf, size_t cap, uint16_t addr,
                                          uint16_t len, const uint8_t *ids,
                                          const uint8_t *data, size_t n)
    int c_dxl_sync_read "dxl_sync_read"(uint8_t *buf, size_t cap, uint16_t addr, uint16_t len,
                                        const uint8_t *ids, size_t n, int fast)
    int c_dxl_bulk_read "dxl_bulk_read"(int proto, uint8_t *buf, size_t cap, const uint8_t *ids,
                                        const uint16_t *addrs, const uint16_t *lens, size_t n)
    int c_dxl_bulk_write "dxl_bulk_write"(uint8_t *buf, size_t cap, const uint8_t *ids,
                                          const uint16_t *addrs, const uint16_t *lens,
                                          const uint8_t *data, size_t n)
    void dxl_decoder_init(dxl_decoder *d, int proto)
    void dxl_decoder_set_gap(dxl_decoder *d, uint32_t gap)
    int dxl_feed(dxl_decoder *d, uint8_t byte, uint32_t now, dxl_packet *out)
    int dxl_next(dxl_decoder *d, dxl_packet *out)


cdef bytes _out(uint8_t *buf, int r):
    _ref.check(r)
    return buf[:r]


def dxl_crc16_(data, crc=0):
    cdef bytes b = bytes(data)
    return dxl_crc16(crc, b, len(b))


def dxl_encode_(proto, ident, inst, params=b""):
    cdef uint8_t buf[512]
    _ref._proto(proto)
    _ref._u8(ident, inst)
    cdef bytes p = bytes(params)
    return _out(buf, dxl_encode(proto, buf, sizeof(buf), ident, inst, p, len(p)))


def dxl_encode_status_(proto, ident, err, params=b""):
    cdef uint8_t buf[512]
    _ref._proto(proto)
    _ref._u8(ident, err)
    cdef bytes p = bytes(params)
    return _out(buf, dxl_encode_status(proto, buf, sizeof(buf), ident, err, p, len(p)))


def dxl_read_(proto, ident, addr, length):
    cdef uint8_t buf[512]
    _ref._proto(proto)
    _ref._u8(ident)
    _ref._u16(addr, length)
    return _out(buf, dxl_read(proto, buf, sizeof(buf), ident, addr, length))


def dxl_write_(proto, ident, addr, data, reg=False):
    cdef uint8_t buf[512]
    _ref._proto(proto)
    _ref._u8(ident)
    _ref._u16(addr)
    cdef bytes d = bytes(data)
    if reg:
        return _out(buf, c_dxl_reg_write(proto, buf, sizeof(buf), ident, addr, d, len(d)))
    return _out(buf, c_dxl_write(proto, buf, sizeof(buf), ident, addr, d, len(d)))


def dxl_reset_(proto, ident, option=0):
    cdef uint8_t buf[512]
    _ref._proto(proto)
    _ref._u8(ident, option)
    return _out(buf, c_dxl_reset(proto, buf, sizeof(buf), ident, option))


def dxl_reboot_(ident):
    cdef uint8_t buf[512]
    _ref._u8(ident)
    return _out(buf, c_dxl_reboot(buf, sizeof(buf), ident))


def dxl_sync_write_(proto, addr, length, ids, data):
    cdef uint8_t buf[512]
    _ref._proto(proto)
    _ref._u16(addr, length)
    _ref._u8(*ids)
    cdef bytes i = bytes(ids), d = bytes(data)
    if len(d) != len(i) * length:
        raise ValueError(f"sync_write needs {len(i) * length} data bytes, got {len(d)}")
    return _out(buf, c_dxl_sync_write(proto, buf, sizeof(buf), addr, length, i, d, len(i)))


def dxl_sync_read_(addr, length, ids, fast=False):
    cdef uint8_t buf[512]
    _ref._u16(addr, length)
    _ref._u8(*ids)
    cdef bytes i = bytes(ids)
    return _out(buf, c_dxl_sync_read(buf, sizeof(buf), addr, length, i, len(i), 1 if fast else 0))


def dxl_bulk_read_(proto, entries):
    cdef uint8_t buf[512]
    cdef uint8_t ids[128]
    cdef uint16_t addrs[128]
    cdef uint16_t lens[128]
    _ref._proto(proto)
    if len(entries) > 128:
        _ref.check(-2)
    for k, (ident, addr, length) in enumerate(entries):
        _ref._u8(ident)
        _ref._u16(addr, length)
        ids[k], addrs[k], lens[k] = ident, addr, length
    return _out(buf, c_dxl_bulk_read(proto, buf, sizeof(buf), ids, addrs, lens, len(entries)))


def dxl_bulk_write_(entries):
    cdef uint8_t buf[512]
    cdef uint8_t ids[128]
    cdef uint16_t addrs[128]
    cdef uint16_t lens[128]
    if len(entries) > 128:
        _ref.check(-2)
    data = b""
    for k, (ident, addr, d) in enumerate(entries):
        _ref._u8(ident)
        _ref._u16(addr, len(d))
        ids[k], addrs[k], lens[k] = ident, addr, len(d)
        data += bytes(d)
    cdef bytes dd = data
    return _out(buf, c_dxl_bulk_write(buf, sizeof(buf), ids, addrs, lens, dd, len(entries)))


cdef class DxlDecoder:
    """The C decoder: feed(bytes, now) -> the complete good packets (same as
    reference.dxl, gap rule included)."""
    cdef dxl_decoder d
    cdef dxl_packet pkt
    cdef readonly int proto

    def __init__(self, proto, gap=0):
        _ref._proto(proto)
        _ref._gap(gap)
        self.proto = proto
        dxl_decoder_init(&self.d, proto)
        dxl_decoder_set_gap(&self.d, gap)

    @property
    def skipped(self):
        return self.d.skipped

    @property
    def bad_crc(self):
        return self.d.bad_crc

    @property
    def overlong(self):
        return self.d.overlong

    @property
    def gaps(self):
        return self.d.gaps

    cdef object _packet(self):
        return _ref.Packet(self.pkt.id, self.pkt.inst, self.pkt.error,
                           self.pkt.params[:self.pkt.nparams])

    def next(self):
        return self._packet() if dxl_next(&self.d, &self.pkt) else None

    def feed_byte(self, uint8_t byte, uint32_t now=0):
        return self._packet() if dxl_feed(&self.d, byte, now, &self.pkt) else None

    def feed(self, data, uint32_t now=0):
        cdef const uint8_t[:] b = bytes(data)
        cdef Py_ssize_t i
        out = []
        for i in range(b.shape[0]):
            if dxl_feed(&self.d, b[i], now, &self.pkt):
                out.append(self._packet())
                while dxl_next(&self.d, &self.pkt):
                    out.append(self._packet())
        return out
