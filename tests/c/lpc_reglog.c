/* The LPC1752 board code on the host, its register accesses logged: built with
 * boards/lpc1752/board.c and -DBOARD_REGLOG by tests/test_lpc_board.py, which checks
 * the log against the datasheet's addresses, values and order rules.
 *
 * Log lines: "W addr value" (a write), "R addr value" (a read and what the model
 * answered), "F addr" (a complete feed sequence: PLL0 or WDT), "T" (a SysTick).
 * The model answers as the part would for this code: the main oscillator is ready once
 * enabled, PLL0 locks once enabled by a feed, UART transmitters are always empty; every
 * other register reads back its last write (0 after reset, RSID = argv[1]). */
#include <stdio.h>
#include <stdlib.h>

#include "board.h"

#define SCS 0x400FC1A0u
#define PLL0CON 0x400FC080u
#define PLL0CFG 0x400FC084u
#define PLL0STAT 0x400FC088u
#define PLL0FEED 0x400FC08Cu
#define RSID 0x400FC180u
#define WDFEED 0x40000008u
#define UART_LSR_OFFSET 0x14u

void board_systick(void);

static struct { uint32_t addr, value; } regs[128];
static int nregs;
static uint32_t pll_on, pll_cfg, feed_step[2]; /* PLL0 as the last feed latched it */

static uint32_t *cell(uint32_t addr)
{
    int i;
    for (i = 0; i < nregs; i++)
        if (regs[i].addr == addr)
            return &regs[i].value;
    if (nregs == 128) {
        fprintf(stderr, "reglog: too many registers\n");
        exit(2);
    }
    regs[nregs].addr = addr;
    regs[nregs].value = 0;
    return &regs[nregs++].value;
}

static void feed(uint32_t addr, uint32_t v, int k)
{
    if (v == 0xAAu) {
        feed_step[k] = 1;
    } else if (v == 0x55u && feed_step[k]) {
        feed_step[k] = 0;
        printf("F %08x\n", addr);
        if (k == 0) { /* PLL0CON and PLL0CFG take effect */
            pll_on = *cell(PLL0CON) & 3u;
            pll_cfg = *cell(PLL0CFG);
        }
    } else {
        feed_step[k] = 0; /* a broken sequence */
    }
}

void reglog_write(uint32_t addr, uint32_t value)
{
    printf("W %08x %08x\n", addr, value);
    if (addr == PLL0FEED)
        feed(addr, value, 0);
    else if (addr == WDFEED)
        feed(addr, value, 1);
    else if (addr == RSID)
        *cell(addr) &= ~value; /* write 1 to clear */
    else
        *cell(addr) = value;
}

uint32_t reglog_read(uint32_t addr)
{
    uint32_t v = *cell(addr);
    if (addr == SCS && (v & (1u << 5)))
        v |= 1u << 6; /* OSCSTAT */
    if (addr == PLL0STAT)
        v = (pll_cfg & 0x00FF7FFFu) | (pll_on & 1u) << 24 | (pll_on & 2u) << 24 |
            (pll_on & 1u) << 26; /* PLLE0_STAT, PLLC0_STAT, PLOCK0 */
    if ((addr & 0xFFu) == UART_LSR_OFFSET && (addr == 0x4000C014u || addr == 0x40010014u))
        v = 0x60u; /* THRE, TEMT: nothing received */
    printf("R %08x %08x\n", addr, v);
    return v;
}

void reglog_idle(void)
{
    printf("T\n");
    board_systick();
}

int main(int argc, char **argv)
{
    int i;
    *cell(RSID) = argc > 1 ? (uint32_t)strtoul(argv[1], 0, 0) : 1u; /* POR by default */
    board_init();
    printf("# init done, watchdog reset %d\n", board_watchdog_reset());
    for (i = 0; i < 3; i++) {
        board_tick_wait();
        board_watchdog_kick();
        board_bus_write((const uint8_t *)"\xff\xff", 2);
        board_cmd_write("ok", 2);
    }
    return 0;
}
