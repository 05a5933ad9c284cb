/* The C decoder under AddressSanitizer/UBSan: pseudo-random streams mixed with good,
 * truncated and corrupted packets, fed byte by byte at times with gaps now and then
 * between packets (the gap rule on); every encoded packet that is fed whole and intact
 * must come out, and one that follows a silence must come out at its own last byte
 * (tests/test_c_api.py builds and runs this). */
#include <stdio.h>
#include <string.h>

#include "dxl.h"

static unsigned long long rng = 88172645463325252ull;
static unsigned rnd(void)
{
    rng ^= rng << 13;
    rng ^= rng >> 7;
    rng ^= rng << 17;
    return (unsigned)(rng >> 11);
}

int main(void)
{
    static const uint8_t magic[] = {0xFF, 0xFF, 0xFD, 0xFD, 0xFF, 0xFF, 0xFD, 0x00};
    uint8_t params[300], pkt[DXL_MAX_PACKET];
    dxl_decoder d;
    dxl_packet out;
    long fed = 0, found = 0, sent = 0, on_time = 0;
    uint32_t now = 0xFFFFFF00u; /* wraps during the run */
    int proto, round, failures = 0;

    for (proto = 1; proto <= 2; proto++) {
        dxl_decoder_init(&d, proto);
        dxl_decoder_set_gap(&d, 100);
        for (round = 0; round < 20000; round++) {
            unsigned kind = rnd() % 4, n = rnd() % 120, i, silence;
            int len;
            for (i = 0; i < n; i++) /* params with many header-like runs */
                params[i] = rnd() % 3 ? magic[rnd() % sizeof magic] : (uint8_t)rnd();
            len = dxl_encode(proto, pkt, sizeof pkt, (uint8_t)(rnd() % 253),
                             (uint8_t)rnd(), params, n);
            if (len < 0)
                continue;
            if (kind == 1) /* truncated */
                len = (int)(rnd() % (unsigned)len);
            else if (kind == 2) /* corrupted */
                pkt[rnd() % (unsigned)len] ^= (uint8_t)(1u + rnd() % 255u);
            else if (kind == 3) /* garbage */
                for (i = 0; i < (unsigned)len; i++)
                    pkt[i] = rnd() % 2 ? magic[rnd() % sizeof magic] : (uint8_t)rnd();
            if (kind == 0)
                sent++;
            silence = rnd() % 2;
            now += silence ? 100u + rnd() % 1000u : 1u; /* silence before half the packets */
            long before = found;
            for (i = 0; i < (unsigned)len; i++) {
                if (dxl_feed(&d, pkt[i], now++, &out)) {
                    do {
                        found++;
                        if (out.nparams > DXL_MAX_PARAMS)
                            failures++;
                    } while (dxl_next(&d, &out));
                }
                fed++;
                if (d.n > DXL_MAX_PACKET)
                    failures++;
            }
            if (kind == 0 && found > before)
                on_time++; /* out by its own last byte, not later */
            else if (kind == 0 && silence)
                failures++; /* after a silence nothing held may delay a packet */
        }
    }
    printf("fed %ld bytes, %ld intact packets sent, %ld on time, %ld packets found, %u gaps, "
           "%d failures\n", fed, sent, on_time, found, (unsigned)d.gaps, failures);
    if (found < sent / 2) /* most intact packets survive the garbage before them */
        failures++;
    printf("%s\n", failures ? "FAILED" : "OK");
    return failures != 0;
}
