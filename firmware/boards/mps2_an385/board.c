/* QEMU's mps2-an385 (Cortex-M3): CMSDK UART0 is the servo bus, UART1 the command and
 * telemetry channel; the foot forces come from the foot-sensor node on the bus. SysTick
 * runs free at 25 MHz (one count = 40 instructions under -icount shift=0) for cost.
 * TICKS > 0 (a build option) runs that many ticks back to back, reading every reply
 * without a timeout, then exits through semihosting: the scripted runs of the tests.
 * TICKS = 0 runs forever at the real tick rate. Memory is held to the LPC1752's.
 * FIL = 1 (with TICKS, a walk in the loop: docs/firmware.md): UART0 is the simulated bus
 * (hexapod/bus/simbus.py), which escapes 0xFD as 0xFD 0xFD and sends 0xFD 0x00 where
 * the line stays silent past any reply timeout: the timeout, in no clock at all, so that
 * the walk does not depend on how fast the host is. */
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
#define UART_INTCLEAR(u) REG((u) + 0x0C)
#define UART_BAUDDIV(u) REG((u) + 0x10)
#define UART_RX_INT 2u          /* INTCLEAR's receive bit; CTRL's enable is this << 2 */
#define NVIC_ISER0 REG(0xE000E100u)
#define UART0_RX_IRQ (1u << 0)  /* AN385: UART 0's receive interrupt is IRQ 0 */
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

void board_init(void)
{
    uart_init(UART0, 1000000u);
    uart_init(UART1, 115200u);
#if FIL
    UART_CTRL(UART0) |= UART_RX_INT << 2; /* to wake WFI (rx_wait) */
    NVIC_ISER0 = UART0_RX_IRQ;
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

void board_bus_write(const uint8_t *p, size_t n)
{
    while (n--)
        putc_uart(UART0, *p++);
}

#if FIL
/* UART 0's receive interrupt: only to wake WFI in rx_wait */
static void uart0_rx(void) { UART_INTCLEAR(UART0) = UART_RX_INT; }

__attribute__((section(".vectors.irq"), used)) void (*const irq_vectors[1])(void) = {
    uart0_rx,
};

/* the next byte on the bus. Between bytes the core sleeps (WFI) instead of polling, so
 * that QEMU gives its host core back while the simulated robot steps. PRIMASK is set
 * over the test and the WFI: a byte that comes between them leaves the interrupt
 * pending, which wakes WFI all the same (ARMv7-M), and is taken once PRIMASK clears. */
static uint8_t rx_wait(void)
{
    while (!(UART_STATE(UART0) & 2u)) {
        __asm__ volatile("cpsid i" ::: "memory");
        if (!(UART_STATE(UART0) & 2u))
            __asm__ volatile("wfi" ::: "memory");
        __asm__ volatile("cpsie i" ::: "memory");
    }
    return (uint8_t)UART_DATA(UART0);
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
