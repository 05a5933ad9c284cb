/* NXP LPC1752 (Cortex-M3, 100 MHz, no FPU, LQFP80): UART1 in RS-485 mode with automatic
 * direction control at 1 Mbps is the servo bus (TXD1 P0.15, RXD1 P0.16, RTS1 P0.22 to
 * the transceiver's DE and /RE, active high), UART0 (115200, P0.2/P0.3, also the ISP
 * port) the command channel, SysTick the 20 ms control tick, the watchdog (WDT) a reset
 * into the safe stance should the loop stop. The six foot forces come from the
 * foot-sensor node on the bus (ID 100), as on the QEMU twin: the LQFP80 bonds out only
 * six ADC inputs, two of them on UART0's pins (docs/firmware.md, "Pin plan").
 * Register values: docs/firmware.md, from NXP UM10360 and public LPC17xx headers;
 * tests/test_lpc_board.py checks each write and its order on a logged host build.
 */
#include "board.h"

/* Every register access goes through RD / WR: on the target plain volatile accesses;
 * built with BOARD_REGLOG (tests/c/lpc_reglog.c) each one is logged and answered by a
 * model of the part, so the tests can check addresses, values and their order. */
#ifdef BOARD_REGLOG
uint32_t reglog_read(uint32_t addr);
void reglog_write(uint32_t addr, uint32_t value);
void reglog_idle(void);
#define RD(a) reglog_read(a)
#define WR(a, v) reglog_write((a), (v))
#define IDLE() reglog_idle()
#define IRQ_OFF() ((void)0)
#define IRQ_ON() ((void)0)
#else
#define RD(a) (*(volatile uint32_t *)(a))
#define WR(a, v) (*(volatile uint32_t *)(a) = (v))
#define IDLE() __asm__ volatile("wfi")
#define IRQ_OFF() __asm__ volatile("cpsid i" ::: "memory")
#define IRQ_ON() __asm__ volatile("cpsie i" ::: "memory")
#endif
#define SET(a, v) WR((a), RD(a) | (v))

#define SC 0x400FC000u
#define FLASHCFG (SC + 0x000u)
#define PLL0CON (SC + 0x080u)
#define PLL0CFG (SC + 0x084u)
#define PLL0STAT (SC + 0x088u)
#define PLL0FEED (SC + 0x08Cu)
#define PCONP (SC + 0x0C4u)
#define CCLKCFG (SC + 0x104u)
#define CLKSRCSEL (SC + 0x10Cu)
#define RSID (SC + 0x180u)
#define SCS (SC + 0x1A0u)
#define PCLKSEL0 (SC + 0x1A8u)
#define PINSEL0 0x4002C000u
#define PINSEL1 0x4002C004u
#define WDMOD 0x40000000u
#define WDTC 0x40000004u
#define WDFEED 0x40000008u
#define WDCLKSEL 0x40000010u
#define UART0 0x4000C000u
#define UART1 0x40010000u
#define U_RBR_THR_DLL(u) ((u) + 0x00u)
#define U_DLM(u) ((u) + 0x04u)
#define U_FCR(u) ((u) + 0x08u)
#define U_LCR(u) ((u) + 0x0Cu)
#define U_LSR(u) ((u) + 0x14u)
#define U_FDR(u) ((u) + 0x28u)
#define U1_RS485CTRL (UART1 + 0x4Cu)
#define U1_RS485DLY (UART1 + 0x54u)
#define SYST_CSR 0xE000E010u
#define SYST_RVR 0xE000E014u
#define SYST_CVR 0xE000E018u

#define CCLK 100000000u
#define STALL_TICKS 5u          /* ticks without a kick: the loop goes to the safe stance */
#define WDT_TIMEOUT_US 500000u  /* no kick for 0.5 s (25 ticks): the WDT resets the part */

/* code read protection word at 0x2FC: 0xFFFFFFFF = none (never CRP1-3 or NO_ISP) */
__attribute__((section(".crp"), used)) const uint32_t crp_word = 0xFFFFFFFFu;

static volatile uint32_t ticks, since_kick, stalled;
static uint32_t seen;

void board_systick(void)
{
    ticks++;
    if (++since_kick > STALL_TICKS)
        stalled = 1;
}

static void pll_feed(void)
{
    WR(PLL0FEED, 0xAA);
    WR(PLL0FEED, 0x55);
}

static void clock_100mhz(void)
{
    WR(FLASHCFG, (RD(FLASHCFG) & 0xFFFu) | (4u << 12)); /* 5 CPU clocks: before raising the clock */
    SET(SCS, 1u << 5);                               /* main oscillator (12 MHz) on */
    while (!(RD(SCS) & (1u << 6)))
        ;
    WR(PLL0CON, 1u); /* disconnect, then disable */
    pll_feed();
    WR(PLL0CON, 0u);
    pll_feed();
    /* peripheral clocks while PLL0 is off: errata PCLKSELx.1, a PCLKSEL write with PLL0
     * connected may not take effect (UART1 would stay at CCLK/4: 250 kbps). UART1 =
     * CCLK (100 MHz / 16 / 5 / 1.25 = 1 Mbps exactly), UART0 = CCLK/4 */
    WR(PCLKSEL0, (RD(PCLKSEL0) & ~((3u << 6) | (3u << 8))) | (1u << 8));
    WR(CLKSRCSEL, 1u);                  /* PLL0 from the main oscillator */
    WR(PLL0CFG, (25u - 1u) | (2u - 1u) << 16); /* M = 25, N = 2: FCCO = 300 MHz */
    pll_feed();
    WR(PLL0CON, 1u);
    pll_feed();
    WR(CCLKCFG, 3u - 1u);               /* CCLK = FCCO / 3 = 100 MHz */
    while (!(RD(PLL0STAT) & (1u << 26))) /* lock */
        ;
    WR(PLL0CON, 3u); /* enable and connect */
    pll_feed();
}

static void uart_init(uint32_t u, uint32_t dl, uint32_t fdr)
{
    WR(U_LCR(u), 0x83u); /* 8N1, divisor latch */
    WR(U_RBR_THR_DLL(u), dl & 0xFFu);
    WR(U_DLM(u), dl >> 8);
    WR(U_FDR(u), fdr);
    WR(U_LCR(u), 0x03u);
    WR(U_FCR(u), 0x07u); /* FIFOs on and cleared */
}

static void wdt_feed(void)
{
    IRQ_OFF(); /* the two feed writes must not be split by an interrupt */
    WR(WDFEED, 0xAAu);
    WR(WDFEED, 0x55u);
    IRQ_ON();
}

static int reset_by_wdt;

void board_init(void)
{
    reset_by_wdt = (RD(RSID) >> 2) & 1u; /* WDTR */
    WR(RSID, 1u << 2);                    /* clear it for the next reset */
    clock_100mhz();
    SET(PCONP, (1u << 3) | (1u << 4));    /* UART0, UART1 */
    /* TXD0 P0.2, RXD0 P0.3, TXD1 P0.15 (function 01 each) */
    WR(PINSEL0, (RD(PINSEL0) & ~((3u << 4) | (3u << 6) | (3u << 30))) | (1u << 4) | (1u << 6) |
                    (1u << 30));
    /* RXD1 P0.16, RTS1 P0.22 */
    WR(PINSEL1, (RD(PINSEL1) & ~((3u << 0) | (3u << 12))) | (1u << 0) | (1u << 12));
    uart_init(UART1, 5u, (4u << 4) | 1u);        /* 1 Mbps: MULVAL 4, DIVADDVAL 1 */
    /* automatic direction control on RTS1 (DCTRL) with OINV: RTS1 high while sending, for
     * a MAX485-type transceiver with DE and /RE tied together (an external pull-down on
     * DE keeps the bus undriven while the part is in reset) */
    WR(U1_RS485CTRL, (1u << 4) | (1u << 5));
    WR(U1_RS485DLY, 0u);
    uart_init(UART0, 12u, (15u << 4) | 2u);      /* 114.9 kbps from 25 MHz (0.3 % off) */
    /* WDT from the 4 MHz IRC (/4: 1 us a count), resetting the part on a timeout */
    WR(WDCLKSEL, 0u);
    WR(WDTC, WDT_TIMEOUT_US);
    WR(WDMOD, 3u);                               /* WDEN | WDRESET: armed by the first feed */
    wdt_feed();
    WR(SYST_RVR, CCLK / 50u - 1u);                  /* 20 ms */
    WR(SYST_CVR, 0);
    WR(SYST_CSR, 7u);
}

int board_watchdog_reset(void) { return reset_by_wdt; }

int board_tick_wait(void)
{
    while (ticks == seen)
        IDLE();
    seen = ticks;
    return 1;
}

void board_bus_write(const uint8_t *p, size_t n)
{
    while (n--) {
        while (!(RD(U_LSR(UART1)) & (1u << 5))) /* THR empty */
            ;
        WR(U_RBR_THR_DLL(UART1), *p++);
    }
}

int board_bus_getc(uint8_t *c, uint32_t timeout_us)
{
    uint32_t start = RD(SYST_CVR), waited = 0, per_us = CCLK / 1000000u;
    while (!(RD(U_LSR(UART1)) & 1u)) {
        uint32_t now = RD(SYST_CVR); /* counts down, reloads every 20 ms */
        waited += now <= start ? start - now : start + (CCLK / 50u) - now;
        start = now;
        if (waited > timeout_us * per_us)
            return 0;
    }
    *c = (uint8_t)RD(U_RBR_THR_DLL(UART1));
    return 1;
}

int board_forces(double force[6])
{
    (void)force;
    return 0; /* on the bus: the foot-sensor node */
}

int board_cmd_getc(uint8_t *c)
{
    if (!(RD(U_LSR(UART0)) & 1u))
        return 0;
    *c = (uint8_t)RD(U_RBR_THR_DLL(UART0));
    return 1;
}

void board_cmd_write(const char *s, size_t n)
{
    while (n--) {
        while (!(RD(U_LSR(UART0)) & (1u << 5)))
            ;
        WR(U_RBR_THR_DLL(UART0), (uint8_t)*s++);
    }
}

uint32_t board_cycles(void) { return 0; }
uint32_t board_cycles_scale(void) { return 0; }

void board_watchdog_kick(void)
{
    since_kick = 0;
    wdt_feed();
}

int board_stalled(void)
{
    uint32_t s = stalled;
    stalled = 0;
    return (int)s;
}

void board_exit(int code)
{
    (void)code; /* no debugger to tell: stop here (the SysTick keeps the stall flag) */
    for (;;)
        IDLE();
}
