/* QEMU's mps2-an385 (Cortex-M3): CMSDK UART0 is the servo bus, UART1 the command and
 * telemetry channel; the foot forces come from the foot-sensor node on the bus. SysTick
 * runs free at 25 MHz (one count = 40 instructions under -icount shift=0) for cost.
 * TICKS > 0 (a build option) runs that many ticks back to back, reading every reply
 * without a timeout, then exits through semihosting: the scripted runs of the tests.
 * TICKS = 0 runs forever at the real tick rate. Memory is held to the LPC1752's.
 * FIL = 1 (with TICKS, a walk in the loop: docs/firmware.md): the bus is the simulated
 * robot's pseudo-terminal (hexapod/bus/sim_servos.py), which escapes 0xFD as 0xFD 0xFD
 * and sends 0xFD 0x00 where the line stays silent past any reply timeout: the timeout,
 * in no clock at all, so that the walk does not depend on how fast the host is. It is
 * reached through semihosting (its path is QEMU's semihosting argument), a packet or
 * what has come in of a reply per call, not through UART0: QEMU 7.2 feeds a UART one
 * byte per turn of its main loop, about 70 us a byte, most of a walk's time. */
#include "board.h"

#ifndef TICKS
#define TICKS 0
#endif
#ifndef FIL
#define FIL 0
#endif
#define FIL_ESCAPE 0xFDu

#define UART0 0x40004000u
#define UART1 0x40005000u
#define REG(a) (*(volatile uint32_t *)(a))
#define UART_DATA(u) REG((u) + 0x00)
#define UART_STATE(u) REG((u) + 0x04)
#define UART_CTRL(u) REG((u) + 0x08)
#define UART_BAUDDIV(u) REG((u) + 0x10)
#define SYST_CSR REG(0xE000E010u)
#define SYST_RVR REG(0xE000E014u)
#define SYST_CVR REG(0xE000E018u)
#define CLOCK 25000000u
#define TICK_COUNTS (CLOCK / 50u) /* 20 ms */
#define STALL_TICKS 5u

static volatile uint32_t wraps;
#if TICKS
static uint32_t ticks_done;
#endif
static uint32_t next_tick, last_kick;

void board_systick(void) { wraps++; }

static void uart_init(uint32_t u, uint32_t baud)
{
    UART_BAUDDIV(u) = CLOCK / baud;
    UART_CTRL(u) = 3u; /* TX and RX enable */
}

#if FIL
static void bus_open(void);
#endif

void board_init(void)
{
    uart_init(UART0, 1000000u);
    uart_init(UART1, 115200u);
#if FIL
    bus_open();
#endif
    SYST_RVR = 0xFFFFFFu;
    SYST_CVR = 0;
    SYST_CSR = 7u; /* enable, interrupt on wrap, processor clock */
    next_tick = board_cycles();
}

uint32_t board_cycles(void)
{
    uint32_t w, v;
    do {
        w = wraps;
        v = SYST_CVR;
    } while (w != wraps);
    return (w << 24) + (0xFFFFFFu - v);
}

uint32_t board_cycles_scale(void) { return 40u; } /* instructions per 25 MHz count */

int board_tick_wait(void)
{
#if TICKS
    return ticks_done++ < (uint32_t)TICKS;
#else
    next_tick += TICK_COUNTS;
    while ((int32_t)(board_cycles() - next_tick) < 0)
        ;
    return 1;
#endif
}

static void putc_uart(uint32_t u, uint8_t c)
{
    while (UART_STATE(u) & 1u) /* TX full */
        ;
    UART_DATA(u) = c;
}

#if FIL
/* semihosting: operation r0 on the parameter block r1; returns r0 */
static uint32_t semihost(uint32_t op, volatile uint32_t *block)
{
    register uint32_t r0 __asm__("r0") = op;
    register volatile uint32_t *r1 __asm__("r1") = block;
    __asm__ volatile("bkpt 0xab" : "+r"(r0) : "r"(r1) : "memory");
    return r0;
}

#define SYS_OPEN 0x01u
#define SYS_WRITE 0x05u
#define SYS_READ 0x06u
#define SYS_GET_CMDLINE 0x15u
#define OPEN_RW_BINARY 3u /* "r+b" */

static int32_t bus_fd = -1;
static uint8_t rx_buf[64];
static uint32_t rx_len, rx_at;

/* the bus device named by QEMU's semihosting argument; board_exit(3) if there is none */
static void bus_open(void)
{
    static char path[128];
    volatile uint32_t cmd[2] = {(uint32_t)path, sizeof path};
    if (semihost(SYS_GET_CMDLINE, cmd) != 0u || cmd[1] == 0u)
        board_exit(3);
    volatile uint32_t open[3] = {(uint32_t)path, OPEN_RW_BINARY, cmd[1]};
    bus_fd = (int32_t)semihost(SYS_OPEN, open);
    if (bus_fd < 0)
        board_exit(3);
}

void board_bus_write(const uint8_t *p, size_t n)
{
    while (n) {
        volatile uint32_t w[3] = {(uint32_t)bus_fd, (uint32_t)p, n};
        uint32_t left = semihost(SYS_WRITE, w); /* bytes not written */
        if (left >= n)
            board_exit(3); /* the host side is gone */
        p += n - left;
        n = left;
    }
}

/* the next byte on the bus: a read returns what has come, at least a byte */
static uint8_t rx_wait(void)
{
    while (rx_at == rx_len) {
        volatile uint32_t r[3] = {(uint32_t)bus_fd, (uint32_t)rx_buf, sizeof rx_buf};
        uint32_t left = semihost(SYS_READ, r); /* bytes not read */
        if (left >= sizeof rx_buf)
            board_exit(3); /* end of file: the host side is gone */
        rx_len = sizeof rx_buf - left;
        rx_at = 0;
    }
    return rx_buf[rx_at++];
}

int board_bus_getc(uint8_t *c, uint32_t timeout_us)
{
    (void)timeout_us;
    *c = rx_wait();
    if (*c == FIL_ESCAPE && rx_wait() == 0u)
        return 0; /* silent past the timeout */
    return 1;
}
#else
void board_bus_write(const uint8_t *p, size_t n)
{
    while (n--)
        putc_uart(UART0, *p++);
}

int board_bus_getc(uint8_t *c, uint32_t timeout_us)
{
    uint32_t t0 = board_cycles(), limit = timeout_us * (CLOCK / 1000000u);
    while (!(UART_STATE(UART0) & 2u)) /* RX full */
        if (!TICKS && board_cycles() - t0 > limit)
            return 0;
    *c = (uint8_t)UART_DATA(UART0);
    return 1;
}
#endif

int board_forces(double force[6])
{
    (void)force;
    return 0; /* on the bus: the foot-sensor node */
}

int board_cmd_getc(uint8_t *c)
{
    if (!(UART_STATE(UART1) & 2u))
        return 0;
    *c = (uint8_t)UART_DATA(UART1);
    return 1;
}

void board_cmd_write(const char *s, size_t n)
{
    while (n--)
        putc_uart(UART1, (uint8_t)*s++);
}

void board_watchdog_kick(void) { last_kick = board_cycles(); }

int board_watchdog_reset(void) { return 0; }

int board_stalled(void)
{
    return !TICKS && board_cycles() - last_kick > STALL_TICKS * TICK_COUNTS;
}

void board_exit(int code)
{
    /* semihosting SYS_EXIT_EXTENDED: ADP_Stopped_ApplicationExit with the status */
    volatile uint32_t block[2] = {0x20026u, (uint32_t)code};
    register uint32_t r0 __asm__("r0") = 0x20u;
    register volatile uint32_t *r1 __asm__("r1") = block;
    __asm__ volatile("bkpt 0xab" : : "r"(r0), "r"(r1) : "memory");
    for (;;)
        ;
}
