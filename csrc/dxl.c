/* Dynamixel Protocol 1.0 / 2.0 codec (see dxl.h). Protocol facts: docs/bus.md. */
#include "dxl.h"

#include <string.h>

uint16_t dxl_crc16(uint16_t crc, const uint8_t *data, size_t n)
{
    size_t i;
    int b;
    for (i = 0; i < n; i++) { /* CRC-16/BUYPASS: poly 0x8005, MSB first, init 0 */
        crc ^= (uint16_t)(data[i] << 8);
        for (b = 0; b < 8; b++)
            crc = (uint16_t)((crc & 0x8000u) ? ((unsigned)crc << 1) ^ 0x8005u
                                             : (unsigned)crc << 1);
    }
    return crc;
}

static int encode1(uint8_t *buf, size_t cap, uint8_t id, uint8_t inst, const uint8_t *params,
                   size_t n)
{
    size_t i;
    unsigned sum;
    if (id > DXL_BROADCAST || n > 253)
        return DXL_EINVAL;
    if (cap < n + 6)
        return DXL_ETOOBIG;
    buf[0] = 0xFF;
    buf[1] = 0xFF;
    buf[2] = id;
    buf[3] = (uint8_t)(n + 2);
    buf[4] = inst;
    sum = (unsigned)id + buf[3] + inst;
    for (i = 0; i < n; i++) {
        buf[5 + i] = params[i];
        sum += params[i];
    }
    buf[5 + n] = (uint8_t)(~sum & 0xFFu);
    return (int)(n + 6);
}

/* P2: header, then INST (and ERR) and params with FF FF FD -> FF FF FD FD stuffing */
static int encode2(uint8_t *buf, size_t cap, uint8_t id, const uint8_t *head, size_t nhead,
                   const uint8_t *params, size_t n)
{
    size_t k = 7, i, len;
    uint16_t crc;
    if (id == 0xFD || id == 0xFF)
        return DXL_EINVAL;
    if (cap > DXL_MAX_PACKET) /* never more than the decoder accepts */
        cap = DXL_MAX_PACKET;
    if (cap < 10)
        return DXL_ETOOBIG;
    buf[0] = 0xFF;
    buf[1] = 0xFF;
    buf[2] = 0xFD;
    buf[3] = 0x00;
    buf[4] = id;
    for (i = 0; i < nhead + n; i++) {
        uint8_t b = i < nhead ? head[i] : params[i - nhead];
        if (k + 3 > cap) /* this byte, maybe a stuffing byte, and the CRC */
            return DXL_ETOOBIG;
        buf[k++] = b;
        if (b == 0xFD && k - 7 >= 3 && buf[k - 2] == 0xFF && buf[k - 3] == 0xFF) {
            if (k + 3 > cap)
                return DXL_ETOOBIG;
            buf[k++] = 0xFD;
        }
    }
    len = k - 7 + 2;
    if (len > 0xFFFF)
        return DXL_ETOOBIG;
    buf[5] = (uint8_t)(len & 0xFF);
    buf[6] = (uint8_t)(len >> 8);
    crc = dxl_crc16(0, buf, k);
    buf[k++] = (uint8_t)(crc & 0xFF);
    buf[k++] = (uint8_t)(crc >> 8);
    return (int)k;
}

int dxl_encode(int proto, uint8_t *buf, size_t cap, uint8_t id, uint8_t inst,
               const uint8_t *params, size_t n)
{
    if (proto == 1)
        return encode1(buf, cap, id, inst, params, n);
    if (proto == 2)
        return encode2(buf, cap, id, &inst, 1, params, n);
    return DXL_EINVAL;
}

int dxl_encode_status(int proto, uint8_t *buf, size_t cap, uint8_t id, uint8_t err,
                      const uint8_t *params, size_t n)
{
    uint8_t head[2];
    if (proto == 1)
        return encode1(buf, cap, id, err, params, n);
    if (proto != 2)
        return DXL_EINVAL;
    head[0] = DXL_STATUS;
    head[1] = err;
    return encode2(buf, cap, id, head, 2, params, n);
}

/* little-endian address and length fields: 1 byte each in P1, 2 in P2 */
static size_t put_field(int proto, uint8_t *p, uint16_t v)
{
    p[0] = (uint8_t)(v & 0xFF);
    if (proto == 1)
        return 1;
    p[1] = (uint8_t)(v >> 8);
    return 2;
}

static int fits_p1(int proto, uint16_t v) { return proto != 1 || v <= 0xFF; }

int dxl_ping(int proto, uint8_t *buf, size_t cap, uint8_t id)
{
    return dxl_encode(proto, buf, cap, id, DXL_PING, NULL, 0);
}

int dxl_read(int proto, uint8_t *buf, size_t cap, uint8_t id, uint16_t addr, uint16_t len)
{
    uint8_t p[4];
    size_t k;
    if (!fits_p1(proto, addr) || !fits_p1(proto, len))
        return DXL_EINVAL;
    k = put_field(proto, p, addr);
    k += put_field(proto, p + k, len);
    return dxl_encode(proto, buf, cap, id, DXL_READ, p, k);
}

static int write_like(int proto, uint8_t *buf, size_t cap, uint8_t id, uint8_t inst,
                      uint16_t addr, const uint8_t *data, size_t n)
{
    uint8_t p[DXL_MAX_PARAMS];
    size_t k;
    if (!fits_p1(proto, addr) || n + 2 > sizeof p)
        return DXL_EINVAL;
    k = put_field(proto, p, addr);
    memcpy(p + k, data, n);
    return dxl_encode(proto, buf, cap, id, inst, p, k + n);
}

int dxl_write(int proto, uint8_t *buf, size_t cap, uint8_t id, uint16_t addr,
              const uint8_t *data, size_t n)
{
    return write_like(proto, buf, cap, id, DXL_WRITE, addr, data, n);
}

int dxl_reg_write(int proto, uint8_t *buf, size_t cap, uint8_t id, uint16_t addr,
                  const uint8_t *data, size_t n)
{
    return write_like(proto, buf, cap, id, DXL_REG_WRITE, addr, data, n);
}

int dxl_action(int proto, uint8_t *buf, size_t cap, uint8_t id)
{
    return dxl_encode(proto, buf, cap, id, DXL_ACTION, NULL, 0);
}

int dxl_reset(int proto, uint8_t *buf, size_t cap, uint8_t id, uint8_t option)
{
    return dxl_encode(proto, buf, cap, id, DXL_RESET, &option, proto == 2 ? 1 : 0);
}

int dxl_reboot(uint8_t *buf, size_t cap, uint8_t id)
{
    return dxl_encode(2, buf, cap, id, DXL_REBOOT, NULL, 0);
}

int dxl_sync_write(int proto, uint8_t *buf, size_t cap, uint16_t addr, uint16_t len,
                   const uint8_t *ids, const uint8_t *data, size_t n)
{
    uint8_t p[DXL_MAX_PARAMS];
    size_t k, i;
    if (!fits_p1(proto, addr) || !fits_p1(proto, len) || 4 + n * (1u + len) > sizeof p)
        return DXL_EINVAL;
    k = put_field(proto, p, addr);
    k += put_field(proto, p + k, len);
    for (i = 0; i < n; i++) {
        p[k++] = ids[i];
        memcpy(p + k, data + i * len, len);
        k += len;
    }
    return dxl_encode(proto, buf, cap, DXL_BROADCAST, DXL_SYNC_WRITE, p, k);
}

int dxl_sync_read(uint8_t *buf, size_t cap, uint16_t addr, uint16_t len, const uint8_t *ids,
                  size_t n, int fast)
{
    uint8_t p[DXL_MAX_PARAMS];
    size_t k;
    if (4 + n > sizeof p)
        return DXL_EINVAL;
    k = put_field(2, p, addr);
    k += put_field(2, p + k, len);
    memcpy(p + k, ids, n);
    return dxl_encode(2, buf, cap, DXL_BROADCAST, fast ? DXL_FAST_SYNC_READ : DXL_SYNC_READ,
                      p, k + n);
}

int dxl_bulk_read(int proto, uint8_t *buf, size_t cap, const uint8_t *ids,
                  const uint16_t *addrs, const uint16_t *lens, size_t n)
{
    uint8_t p[DXL_MAX_PARAMS];
    size_t k = 0, i;
    if (1 + 5 * n > sizeof p)
        return DXL_EINVAL;
    if (proto == 1)
        p[k++] = 0x00;
    for (i = 0; i < n; i++) {
        if (proto == 1) { /* [len, id, addr] */
            if (lens[i] > 0xFF || addrs[i] > 0xFF)
                return DXL_EINVAL;
            p[k++] = (uint8_t)lens[i];
            p[k++] = ids[i];
            p[k++] = (uint8_t)addrs[i];
        } else {          /* [id, addr16, len16] */
            p[k++] = ids[i];
            k += put_field(2, p + k, addrs[i]);
            k += put_field(2, p + k, lens[i]);
        }
    }
    return dxl_encode(proto, buf, cap, DXL_BROADCAST, DXL_BULK_READ, p, k);
}

int dxl_bulk_write(uint8_t *buf, size_t cap, const uint8_t *ids, const uint16_t *addrs,
                   const uint16_t *lens, const uint8_t *data, size_t n)
{
    uint8_t p[DXL_MAX_PARAMS];
    size_t k = 0, i, off = 0;
    for (i = 0; i < n; i++) {
        if (k + 5 + lens[i] > sizeof p)
            return DXL_EINVAL;
        p[k++] = ids[i];
        k += put_field(2, p + k, addrs[i]);
        k += put_field(2, p + k, lens[i]);
        memcpy(p + k, data + off, lens[i]);
        k += lens[i];
        off += lens[i];
    }
    return dxl_encode(2, buf, cap, DXL_BROADCAST, DXL_BULK_WRITE, p, k);
}

/* ---- decoder ---------------------------------------------------------------------- */

void dxl_decoder_init(dxl_decoder *d, int proto)
{
    memset(d, 0, sizeof *d);
    d->proto = proto;
}

void dxl_decoder_set_gap(dxl_decoder *d, uint32_t gap) { d->gap = gap; }

static void drop(dxl_decoder *d, uint16_t k)
{
    memmove(d->buf, d->buf + k, (size_t)(d->n - k));
    d->n = (uint16_t)(d->n - k);
    d->cut = (uint16_t)(d->cut > k ? d->cut - k : 0);
}

/* P1 at buf[0]: -1 not a packet here, 0 incomplete, else its length (checksum good) */
static int frame1(dxl_decoder *d)
{
    const uint8_t *b = d->buf;
    unsigned sum = 0, i, total;
    if (b[0] != 0xFF || (d->n > 1 && b[1] != 0xFF) || (d->n > 2 && b[2] == 0xFF))
        return -1;
    if (d->n < 4)
        return 0;
    if (b[3] < 2)
        return -1;
    total = b[3] + 4u;
    if (d->n < total)
        return 0;
    for (i = 2; i < total - 1; i++)
        sum += b[i];
    if ((uint8_t)(~sum & 0xFFu) != b[total - 1]) {
        d->bad_crc++;
        return -1;
    }
    return (int)total;
}

static int frame2(dxl_decoder *d)
{
    const uint8_t *b = d->buf;
    unsigned len, total;
    if (b[0] != 0xFF || (d->n > 1 && b[1] != 0xFF) || (d->n > 2 && b[2] != 0xFD) ||
        (d->n > 3 && b[3] != 0x00) || (d->n > 4 && (b[4] == 0xFD || b[4] == 0xFF)))
        return -1; /* FF FF FD FD (a stuffed run) is not a header */
    if (d->n < 7)
        return 0;
    len = b[5] | (unsigned)b[6] << 8;
    if (len < 3)
        return -1;
    total = 7 + len;
    if (total > DXL_MAX_PACKET) {
        d->overlong++;
        return -1;
    }
    if (d->n < total)
        return 0;
    if (dxl_crc16(0, b, total - 2) != (b[total - 2] | (unsigned)b[total - 1] << 8)) {
        d->bad_crc++;
        return -1;
    }
    return (int)total;
}

/* fill *out from the verified packet at buf[0..total); 0 if its body is malformed */
static int unpack(const dxl_decoder *d, unsigned total, dxl_packet *out)
{
    const uint8_t *b = d->buf;
    uint8_t body[DXL_MAX_PACKET];
    unsigned i, m = 0, head;
    int skip = 0;
    out->id = b[d->proto == 1 ? 2 : 4];
    out->error = 0;
    if (d->proto == 1) {
        out->inst = b[4];
        out->nparams = (uint16_t)(total - 6);
        memcpy(out->params, b + 5, out->nparams);
        return 1;
    }
    for (i = 7; i < total - 2; i++) { /* remove stuffing: FF FF FD FD -> FF FF FD */
        if (skip) {
            skip = 0;
            if (b[i] == 0xFD)
                continue;
        }
        body[m++] = b[i];
        if (m >= 3 && body[m - 3] == 0xFF && body[m - 2] == 0xFF && body[m - 1] == 0xFD)
            skip = 1;
    }
    if (m < 1)
        return 0;
    out->inst = body[0];
    head = 1;
    if (out->inst == DXL_STATUS) {
        if (m < 2)
            return 0;
        out->error = body[1];
        head = 2;
    }
    out->nparams = (uint16_t)(m - head);
    memcpy(out->params, body + head, out->nparams);
    return 1;
}

int dxl_next(dxl_decoder *d, dxl_packet *out)
{
    while (d->n > 0) {
        int t = d->proto == 1 ? frame1(d) : frame2(d);
        if (d->cut && (t == 0 || t > (int)d->cut))
            t = -1; /* begun before a gap, not complete before it: cut short */
        if (t == 0)
            return 0;
        if (t < 0) {
            d->skipped++;
            drop(d, 1);
            continue;
        }
        if (unpack(d, (unsigned)t, out)) {
            drop(d, (uint16_t)t);
            return 1;
        }
        d->skipped++;
        drop(d, 1);
    }
    return 0;
}

int dxl_feed(dxl_decoder *d, uint8_t byte, uint32_t now, dxl_packet *out)
{
    if (d->gap && d->n > 0 && (uint32_t)(now - d->last) >= d->gap) {
        d->gaps++; /* no packet continues across the gap; whole ones before it still count */
        d->cut = d->n;
    }
    d->last = now;
    if (d->n == DXL_MAX_PACKET) { /* cannot happen with bounded frames; stay safe */
        d->skipped++;
        drop(d, 1);
    }
    d->buf[d->n++] = byte;
    return dxl_next(d, out);
}
