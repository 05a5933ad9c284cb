"""ServoBus: a Dynamixel bus master over pyserial, Protocol 1.0 or 2.0.

Every transaction flushes stale input, sends one packet and waits for the status of the
addressed servo until its timeout; a reply with a bad checksum or none at all is retried
a bounded number of times, then raises. Servo error bits raise ServoError with names.
A port that goes away (adapter unplugged) raises BusClosed from every call; reopen()
tries the same path again (an adapter that comes back under the same name).
"""

from __future__ import annotations

import math
import os
import select
import termios
import time
from collections.abc import Iterator

import serial

from .. import dxl
from . import tables


class BusError(Exception):
    """Anything that went wrong on the bus."""


class BusTimeout(BusError):
    """No reply within the timeout, after every retry."""

    pass


class BusChecksumError(BusError):
    """Replies came, but none with a good checksum / CRC."""

    pass


class BusClosed(BusError):
    """The port is gone (unplugged adapter, closed pseudo-terminal): nothing can be sent."""


class ServoError(BusError):
    """A servo answered with error bits set (names in .names, its reply in .data)."""

    def __init__(self, ident, protocol, err, data=b""):
        self.ident, self.err, self.data = ident, err, data
        self.names = tables.error_names(protocol, err)
        super().__init__(
            f"servo {ident} reports {', '.join(self.names) or hex(err)} (error byte 0x{err:02x})"
        )


class ServoBus:
    """A Dynamixel bus master on one serial port (module docstring); a context manager."""

    def __init__(
        self,
        port: str,
        baudrate: int = 1_000_000,
        protocol: int = 1,
        timeout: float = 0.02,
        retries: int = 2,
        echo: bool = False,
        status_return_level: int = 2,
    ):
        if protocol not in (1, 2):
            raise ValueError("protocol must be 1 or 2")
        if not (isinstance(timeout, (int, float)) and math.isfinite(timeout) and timeout > 0):
            raise ValueError(f"timeout must be a finite number of seconds > 0, got {timeout!r}")
        if not (isinstance(retries, int) and retries >= 0):
            raise ValueError(f"retries must be an integer >= 0, got {retries!r}")
        self.port, self.baudrate = port, baudrate
        self.protocol, self.timeout, self.retries, self.echo = protocol, timeout, retries, echo
        self.status_return_level = status_return_level  # of the servos: 2 = answer writes
        self.ser = self._open()
        self.decoder = dxl.Decoder(protocol)
        self._early: list[dxl.Packet] = []  # replies that came with an adapter's echo
        self._request: dxl.Packet | None = (
            None  # our last request decoded: what an echo of it looks like
        )
        self.stats = {"sent": 0, "retries": 0, "timeouts": 0, "bad_crc": 0, "echoes": 0, "stray": 0}

    def _open(self):
        try:
            return serial.Serial(self.port, self.baudrate, timeout=self.timeout, write_timeout=1.0)
        except (serial.SerialException, OSError, ValueError) as e:
            raise BusError(f"cannot open {self.port}: {e}") from None

    def close(self) -> None:
        """Close the port (a port that is already gone is fine)."""
        try:
            self.ser.close()
        except (OSError, termios.error, serial.SerialException):
            pass  # a port that is gone is closed enough

    def reopen(self, wait_s: float = 2.0) -> None:
        """Open the same port again, trying for up to wait_s (an adapter unplugged and
        back, or a link that points to a new device); BusClosed if it does not come."""
        self.close()
        deadline = time.monotonic() + wait_s
        while True:
            try:
                self.ser = self._open()
                self.decoder = dxl.Decoder(self.protocol)
                return
            except BusError as e:
                if time.monotonic() >= deadline:
                    raise BusClosed(
                        f"{self.port} is gone and did not come back within {wait_s:g} s ({e})"
                    ) from None
                time.sleep(0.05)

    def answers_writes(self, ident: int) -> bool:
        """Whether `ident` sends a status after a write (the foot-sensor node never does)."""
        level = (
            tables.NODE_STATUS_RETURN_DEFAULT
            if ident == tables.NODE_ID
            else self.status_return_level
        )
        return level >= 2

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()

    # --- transport: select() and os.read on the port's fd (pyserial reconfigures the port
    # on every timeout change, which costs more than the whole transaction) -----------
    def _lost(self, e):
        return BusClosed(f"{self.port}: the port is gone ({e})")

    def _send(self, pkt):
        try:
            self.ser.reset_input_buffer()
            fd = self.ser.fileno()
        except (termios.error, OSError, serial.SerialException, ValueError) as e:
            raise self._lost(e) from None
        self.decoder = dxl.Decoder(self.protocol)  # nothing stale can answer this request
        self._request = None
        view = memoryview(pkt)
        while view:
            try:
                view = view[os.write(fd, view) :]
            except BlockingIOError:
                if not select.select([], [fd], [], 1.0)[1]:
                    raise BusTimeout("the port does not take data (1 s)") from None
            except OSError as e:
                raise self._lost(e) from None
        self.stats["sent"] += 1
        if self.echo:  # adapters that hear themselves: swallow our own bytes
            self._read_exact(len(pkt))
        elif self.protocol == 1:  # a P1 request and a status look alike: know our echo
            self._request = dxl.Packet(pkt[2], pkt[4], 0, bytes(pkt[5:-1]))

    def _chunks(self, deadline):
        """Bytes as they arrive until the deadline. A read that finds nothing (another
        program took the bytes) waits on; a port that went away raises BusClosed."""
        try:
            fd = self.ser.fileno()
        except (serial.SerialException, ValueError) as e:
            raise self._lost(e) from None
        while True:
            left = deadline - time.monotonic()
            if left <= 0:
                return
            try:
                ready, _, _ = select.select([fd], [], [], left)
                data = os.read(fd, 4096) if ready else b""
            except BlockingIOError:
                continue
            except (OSError, ValueError) as e:
                raise self._lost(e) from None
            if data:
                yield data
            elif ready:
                time.sleep(0.0005)  # readable yet empty: do not spin

    def _read_exact(self, n):
        got = b""
        for chunk in self._chunks(time.monotonic() + self.timeout):
            got += chunk
            if len(got) >= n:
                break
        for pkt in self.decoder.feed(got[n:]):  # anything after the echo is the reply
            self._early.append(pkt)
        return got[:n]

    def _receive(self, ids, nparams=None):
        """Status packets from `ids`, in any order, until all came or the timeout. With
        nparams, a status without error carrying another number of bytes is not the
        answer (another program on the line, or a late reply to an earlier request)."""
        want, got = set(ids), {}
        bad0 = self.decoder.bad_crc

        def take(packets):
            for pkt in packets:
                if pkt == self._request:  # our own request heard back: not a status
                    self._request = None
                    self.stats["echoes"] += 1
                elif pkt.id in want and (self.protocol == 1 or pkt.inst == dxl.STATUS):
                    err = pkt.inst if self.protocol == 1 else pkt.error
                    if nparams is None or err or len(pkt.params) == nparams:
                        got[pkt.id] = pkt
                    else:
                        self.stats["stray"] += 1
            return not want - set(got)

        pending, self._early = self._early, []
        if not take(pending):
            for chunk in self._chunks(time.monotonic() + self.timeout):
                if take(self.decoder.feed(chunk)):
                    break
        return got, self.decoder.bad_crc - bad0

    def transact(self, pkt: bytes, ids: list[int], nparams: int | None = None) -> dict:
        """Send pkt, return {id: status} for ids (retrying), or raise BusTimeout /
        BusChecksumError / ServoError. nparams: the bytes a good answer carries."""
        if len(set(ids)) != len(ids):
            raise ValueError(f"servo IDs repeat in one request: {list(ids)}")
        for attempt in range(self.retries + 1):
            self._send(pkt)
            got, bad = self._receive(ids, nparams)
            if len(got) == len(ids):
                break
            self.stats["bad_crc"] += bad
            if attempt < self.retries:
                self.stats["retries"] += 1
        else:
            missing = sorted(set(ids) - set(got))
            if bad:
                raise BusChecksumError(
                    f"corrupted reply from servo(s) {missing} after {self.retries + 1} attempts"
                )
            self.stats["timeouts"] += 1
            raise BusTimeout(
                f"no reply from servo(s) {missing} within {self.timeout * 1000:.0f}"
                f" ms ({self.retries + 1} attempts)"
            )
        for ident in ids:
            err = got[ident].inst if self.protocol == 1 else got[ident].error
            if err:
                raise ServoError(ident, self.protocol, err, got[ident].params)
        return got

    # --- instructions ------------------------------------------------------------------
    def ping(self, ident: int) -> int | None:
        """Model number of servo `ident` (BusTimeout if it does not answer; None if it
        answers PING but not READ, as a P1 servo at status return level 0 does)."""
        pkt = self.transact(dxl.ping(self.protocol, ident), [ident])[ident]
        if self.protocol == 2:
            return int.from_bytes(pkt.params[:2], "little")
        try:
            return int.from_bytes(self.read(ident, 0, 2), "little")
        except BusTimeout:
            return None

    def scan(self, ids=range(0, 253)) -> Iterator[tuple[int, int | None]]:
        """(id, model number) of every servo that answers, as they answer (a generator:
        what was found stays found if the port goes away later)."""
        for ident in ids:
            try:
                yield ident, self.ping(ident)
            except (BusTimeout, BusChecksumError):
                pass

    def read(self, ident: int, addr: int, length: int) -> bytes:
        """`length` bytes of servo `ident`'s control table at `addr`."""
        pkt = self.transact(dxl.read(self.protocol, ident, addr, length), [ident], length)[ident]
        if len(pkt.params) != length:
            raise BusError(f"servo {ident} sent {len(pkt.params)} bytes, asked for {length}")
        return pkt.params

    def read_int(self, ident: int, item: tables.Item) -> int:
        """A control-table item (tables.py) as an unsigned integer."""
        return int.from_bytes(self.read(ident, item.addr, item.size), "little")

    def write(self, ident: int, addr: int, data: bytes) -> None:
        """Write and wait for the status (broadcast, or servos set not to answer writes:
        no status)."""
        pkt = dxl.write(self.protocol, ident, addr, bytes(data))
        if ident == dxl.BROADCAST or not self.answers_writes(ident):
            self._send(pkt)
        else:
            self.transact(pkt, [ident])

    def write_int(self, ident: int, item: tables.Item, value: int) -> None:
        """Write a control-table item as an integer of its size."""
        self.write(ident, item.addr, int(value).to_bytes(item.size, "little"))

    def sync_write(self, addr: int, length: int, values: dict[int, bytes]) -> None:
        """values: {id: bytes of `length`}; one packet, no reply."""
        ids = list(values)
        self._send(
            dxl.sync_write(
                self.protocol, addr, length, ids, b"".join(bytes(values[i]) for i in ids)
            )
        )

    def sync_write_int(self, item: tables.Item, values: dict[int, int]) -> None:
        """values: {id: int} for control-table item `item`; one packet, no reply."""
        self.sync_write(
            item.addr,
            item.size,
            {i: int(v).to_bytes(item.size, "little") for i, v in values.items()},
        )

    def sync_read(self, addr: int, length: int, ids) -> dict[int, bytes]:
        """{id: bytes} of `length` at `addr` from each of ids (Protocol 2.0)."""
        if self.protocol != 2:
            raise BusError("SYNC_READ is a Protocol 2.0 instruction")
        got = self.transact(dxl.sync_read(addr, length, list(ids)), list(ids), length)
        return {i: got[i].params for i in ids}

    def bulk_read(self, entries) -> dict[int, bytes]:
        """entries: (id, addr, length); {id: bytes} (P1: MX-series servos only)."""
        got = self.transact(dxl.bulk_read(self.protocol, list(entries)), [e[0] for e in entries])
        return {e[0]: got[e[0]].params for e in entries}
