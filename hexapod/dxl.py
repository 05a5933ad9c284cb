"""The Dynamixel codec: csrc/dxl.c through the binding, or hexapod/reference/dxl.py when
HEXAPOD_PUREPYTHON=1 (or the extension is missing). Both have this API and give the
same bytes."""

from ._select import core
from .reference.dxl import (
    ACTION,
    BROADCAST,
    BULK_READ,
    BULK_WRITE,
    CLEAR,
    FAST_SYNC_READ,
    MAX_PACKET,
    PING,
    READ,
    REBOOT,
    REG_WRITE,
    RESET,
    STATUS,
    SYNC_READ,
    SYNC_WRITE,
    WRITE,
    Packet,
)

if core.IMPLEMENTATION == "reference":
    from .reference.dxl import (
        Decoder,
        action,
        bulk_read,
        bulk_write,
        crc16,
        encode,
        encode_status,
        ping,
        read,
        reboot,
        reg_write,
        reset,
        sync_read,
        sync_write,
        write,
    )

    IMPLEMENTATION = "reference"
else:
    IMPLEMENTATION = "c"
    crc16 = core.dxl_crc16_
    encode = core.dxl_encode_
    encode_status = core.dxl_encode_status_
    read = core.dxl_read_
    reset = core.dxl_reset_
    reboot = core.dxl_reboot_
    sync_write = core.dxl_sync_write_
    sync_read = core.dxl_sync_read_
    bulk_read = core.dxl_bulk_read_
    bulk_write = core.dxl_bulk_write_
    Decoder = core.DxlDecoder  # type: ignore[misc]  # the reference's is the declared type

    def ping(proto, ident):
        return encode(proto, ident, PING)

    def action(proto, ident):
        return encode(proto, ident, ACTION)

    def write(proto, ident, addr, data):
        return core.dxl_write_(proto, ident, addr, data)

    def reg_write(proto, ident, addr, data):
        return core.dxl_write_(proto, ident, addr, data, reg=True)


__all__ = [
    "ACTION",
    "BROADCAST",
    "BULK_READ",
    "BULK_WRITE",
    "CLEAR",
    "FAST_SYNC_READ",
    "MAX_PACKET",
    "PING",
    "READ",
    "REBOOT",
    "REG_WRITE",
    "RESET",
    "STATUS",
    "SYNC_READ",
    "SYNC_WRITE",
    "WRITE",
    "Packet",
    "Decoder",
    "action",
    "bulk_read",
    "bulk_write",
    "crc16",
    "encode",
    "encode_status",
    "ping",
    "read",
    "reboot",
    "reg_write",
    "reset",
    "sync_read",
    "sync_write",
    "write",
    "IMPLEMENTATION",
]
