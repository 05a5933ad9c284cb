/* Dynamixel Protocol 1.0 / 2.0 packet codec, shared by the firmware and the host.
 *
 * Encoders write a whole packet into a caller's buffer and return its length, or a
 * negative DXL_E* code (buffer too small, bad argument); nothing is written past cap.
 * The decoder takes bytes one at a time, resynchronises after garbage, checks the
 * checksum (P1) or CRC-16 (P2), removes P2 byte stuffing and bounds every length.
 * A gap rule resynchronises on silence as real masters and servos do: the caller gives
 * each byte's time (any unit, its own clock: the codec knows no time) and a bound; a
 * packet with two bytes the bound or more apart is dropped (the held bytes before the
 * gap are searched again for whole packets). No heap; the Python mirror
 * (hexapod/reference/dxl.py) behaves byte for byte alike. */
#ifndef DXL_H
#define DXL_H

#include <stddef.h>
#include <stdint.h>

#define DXL_MAX_PACKET 512      /* bytes of one packet on the wire, stuffing included */
#define DXL_MAX_PARAMS DXL_MAX_PACKET /* decoded parameter bytes (always fewer) */
#define DXL_BROADCAST 0xFE

enum { DXL_ETOOBIG = -1, DXL_EINVAL = -2 };

enum {
    DXL_PING = 0x01, DXL_READ = 0x02, DXL_WRITE = 0x03, DXL_REG_WRITE = 0x04,
    DXL_ACTION = 0x05, DXL_RESET = 0x06, /* P2: FACTORY_RESET */
    DXL_REBOOT = 0x08, DXL_CLEAR = 0x10, DXL_STATUS = 0x55, DXL_SYNC_READ = 0x82,
    DXL_SYNC_WRITE = 0x83, DXL_FAST_SYNC_READ = 0x8A, DXL_BULK_READ = 0x92,
    DXL_BULK_WRITE = 0x93
};

uint16_t dxl_crc16(uint16_t crc, const uint8_t *data, size_t n);

/* any instruction: id, inst and its parameter bytes */
int dxl_encode(int proto, uint8_t *buf, size_t cap, uint8_t id, uint8_t inst,
               const uint8_t *params, size_t n);
/* a status packet (P1: ERR in the instruction's place; P2: INST 0x55, ERR) */
int dxl_encode_status(int proto, uint8_t *buf, size_t cap, uint8_t id, uint8_t err,
                      const uint8_t *params, size_t n);

int dxl_ping(int proto, uint8_t *buf, size_t cap, uint8_t id);
int dxl_read(int proto, uint8_t *buf, size_t cap, uint8_t id, uint16_t addr, uint16_t len);
int dxl_write(int proto, uint8_t *buf, size_t cap, uint8_t id, uint16_t addr,
              const uint8_t *data, size_t n);
int dxl_reg_write(int proto, uint8_t *buf, size_t cap, uint8_t id, uint16_t addr,
                  const uint8_t *data, size_t n);
int dxl_action(int proto, uint8_t *buf, size_t cap, uint8_t id);
int dxl_reset(int proto, uint8_t *buf, size_t cap, uint8_t id, uint8_t option); /* P1: no option */
int dxl_reboot(uint8_t *buf, size_t cap, uint8_t id);                             /* P2 only */
/* n servos, each `len` data bytes at `addr`: ids[n], data[n * len] */
int dxl_sync_write(int proto, uint8_t *buf, size_t cap, uint16_t addr, uint16_t len,
                   const uint8_t *ids, const uint8_t *data, size_t n);
int dxl_sync_read(uint8_t *buf, size_t cap, uint16_t addr, uint16_t len, const uint8_t *ids,
                  size_t n, int fast);                                           /* P2 only */
/* bulk read of n (id, addr, len) entries: P1 1-byte addr and len (MX/X), P2 16-bit */
int dxl_bulk_read(int proto, uint8_t *buf, size_t cap, const uint8_t *ids,
                  const uint16_t *addrs, const uint16_t *lens, size_t n);
/* bulk write of n entries: ids, addrs, lens, then the data of all, in order (P2 only) */
int dxl_bulk_write(uint8_t *buf, size_t cap, const uint8_t *ids, const uint16_t *addrs,
                   const uint16_t *lens, const uint8_t *data, size_t n);

typedef struct {
    uint8_t id;
    uint8_t inst;          /* P1: instruction, or ERR of a status; P2: instruction (0x55 status) */
    uint8_t error;         /* P2 status: ERR; else 0 */
    uint16_t nparams;
    uint8_t params[DXL_MAX_PARAMS];
} dxl_packet;

typedef struct {
    int proto;
    uint16_t n;            /* bytes held in buf */
    uint8_t buf[DXL_MAX_PACKET];
    uint32_t skipped;      /* bytes dropped while looking for a header */
    uint32_t bad_crc;      /* complete packets with a wrong checksum / CRC */
    uint32_t overlong;     /* headers announcing more than DXL_MAX_PACKET */
    uint32_t gap;          /* two bytes of a packet are less than this apart; 0: no rule */
    uint32_t last;         /* time of the last byte held */
    uint16_t cut;          /* the first `cut` held bytes came before a gap */
    uint32_t gaps;         /* gaps that cut held bytes short */
} dxl_decoder;

void dxl_decoder_init(dxl_decoder *d, int proto);
/* the gap rule: no packet continues across a silence of `gap` or more time units
 * (uint32 arithmetic, so the caller's clock may wrap); 0: off */
void dxl_decoder_set_gap(dxl_decoder *d, uint32_t gap);
/* one byte in at time `now`; 1 if it completed a packet (in *out), else 0 */
int dxl_feed(dxl_decoder *d, uint8_t byte, uint32_t now, dxl_packet *out);
/* 1 while packets complete in the held bytes remain (after a resync), else 0 */
int dxl_next(dxl_decoder *d, dxl_packet *out);

#endif
