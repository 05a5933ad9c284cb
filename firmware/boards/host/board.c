/* The host build of the firmware loop against a scripted board: bus replies are read
 * from the file $HX_BUS_IN (end of file = silence, a timeout), bus bytes written to
 * $HX_BUS_OUT, commands read from $HX_CMD_IN (optional), telemetry to stdout, and the
 * loop runs $HX_TICKS ticks; $HX_STALL_AT=N reports a stall at tick N (the stall
 * handler's test). Compared byte for byte with the QEMU build and Python. */
#include <stdio.h>
#include <stdlib.h>

#include "board.h"

static FILE *bus_in, *bus_out, *cmd_in;
static long ticks_left, tick_now, stall_at = -1;

static FILE *open_env(const char *var, const char *mode, int required)
{
    const char *path = getenv(var);
    FILE *f = path ? fopen(path, mode) : NULL;
    if (!f && required) {
        fprintf(stderr, "host board: set %s to a file (%s)\n", var, path ? path : "unset");
        exit(2);
    }
    return f;
}

void board_init(void)
{
    const char *t = getenv("HX_TICKS");
    bus_in = open_env("HX_BUS_IN", "rb", 1);
    bus_out = open_env("HX_BUS_OUT", "wb", 1);
    cmd_in = open_env("HX_CMD_IN", "rb", 0);
    const char *s = getenv("HX_STALL_AT");
    ticks_left = t ? atol(t) : 0;
    stall_at = s ? atol(s) : -1;
}

int board_tick_wait(void)
{
    tick_now++;
    return ticks_left-- > 0;
}

void board_bus_write(const uint8_t *p, size_t n) { fwrite(p, 1, n, bus_out); }

int board_bus_getc(uint8_t *c, uint32_t timeout_us)
{
    int v = fgetc(bus_in);
    (void)timeout_us;
    if (v == EOF)
        return 0;
    *c = (uint8_t)v;
    return 1;
}

int board_forces(double force[6])
{
    (void)force;
    return 0;
}

int board_cmd_getc(uint8_t *c)
{
    int v = cmd_in ? fgetc(cmd_in) : EOF;
    if (v == EOF)
        return 0;
    *c = (uint8_t)v;
    return 1;
}

void board_cmd_write(const char *s, size_t n) { fwrite(s, 1, n, stdout); }
uint32_t board_cycles(void) { return 0; }
uint32_t board_cycles_scale(void) { return 0; }
void board_watchdog_kick(void) {}
int board_watchdog_reset(void) { return 0; }

int board_stalled(void) { return tick_now - 1 == stall_at; }

void board_exit(int code)
{
    fclose(bus_out);
    fflush(stdout);
    exit(code);
}
