/* NXP LPC1752 (Cortex-M3, 100 MHz, no FPU): UART1 in RS-485 mode with automatic
 * direction control at 1 Mbps is the servo bus, UART0 (115200) the command channel,
 * ADC channels 0-5 the six foot sensors, SysTick the 20 ms control tick.
 * Register values: docs/firmware.md, cross-read from public LPC17xx headers; check
 * against NXP UM10360 before trusting them on hardware.
 *
 * Foot-sensor calibration: each load cell's amplifier gives 0.33 V at no load and
 * 3.0 V at 50 N, read by the 12-bit ADC (3.3 V reference): counts 410 .. 3723, so
 *   force = (counts - ADC_ZERO) * ADC_N_PER_COUNT,  ADC_N_PER_COUNT = 50 N / 3313.
 * A reading below zero load stays negative (the controller rejects it); a saturated
 * channel (4095) is no reading. Adjust ADC_ZERO / ADC_N_PER_COUNT per sensor. */
#include "board.h"

#define REG(a) (*(volatile uint32_t *)(a))
#define SC 0x400FC000u
#define FLASHCFG REG(SC + 0x000u)
#define PLL0CON REG(SC + 0x080u)
#define PLL0CFG REG(SC + 0x084u)
#define PLL0STAT REG(SC + 0x088u)
#define PLL0FEED REG(SC + 0x08Cu)
#define PCONP REG(SC + 0x0C4u)
#define CCLKCFG REG(SC + 0x104u)
#define CLKSRCSEL REG(SC + 0x10Cu)
#define SCS REG(SC + 0x1A0u)
#define PCLKSEL0 REG(SC + 0x1A8u)
#define PINSEL0 REG(0x4002C000u)
#define PINSEL1 REG(0x4002C004u)
#define PINSEL3 REG(0x4002C00Cu)
#define UART0 0x4000C000u
#define UART1 0x40010000u
#define U_RBR_THR_DLL(u) REG((u) + 0x00u)
#define U_DLM(u) REG((u) + 0x04u)
#define U_FCR(u) REG((u) + 0x08u)
#define U_LCR(u) REG((u) + 0x0Cu)
#define U_LSR(u) REG((u) + 0x14u)
#define U_FDR(u) REG((u) + 0x28u)
#define U1_RS485CTRL REG(UART1 + 0x4Cu)
#define U1_RS485DLY REG(UART1 + 0x54u)
#define ADC_CR REG(0x40034000u)
#define ADC_DR(i) REG(0x40034010u + 4u * (i))
#define SYST_CSR REG(0xE000E010u)
#define SYST_RVR REG(0xE000E014u)
#define SYST_CVR REG(0xE000E018u)

#define CCLK 100000000u
#define ADC_ZERO 410
#define ADC_N_PER_COUNT (50.0 / 3313.0)
#define STALL_TICKS 5u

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
    PLL0FEED = 0xAA;
    PLL0FEED = 0x55;
}

static void clock_100mhz(void)
{
    FLASHCFG = (FLASHCFG & 0xFFFu) | (4u << 12); /* 5 CPU clocks: before raising the clock */
    SCS |= 1u << 5;                               /* main oscillator (12 MHz) on */
    while (!(SCS & (1u << 6)))
        ;
    PLL0CON = 1u; /* disconnect, then disable */
    pll_feed();
    PLL0CON = 0u;
    pll_feed();
    CLKSRCSEL = 1u;                  /* PLL0 from the main oscillator */
    PLL0CFG = (25u - 1u) | (2u - 1u) << 16; /* M = 25, N = 2: FCCO = 300 MHz */
    pll_feed();
    PLL0CON = 1u;
    pll_feed();
    CCLKCFG = 3u - 1u;               /* CCLK = FCCO / 3 = 100 MHz */
    while (!(PLL0STAT & (1u << 26))) /* lock */
        ;
    PLL0CON = 3u; /* enable and connect */
    pll_feed();
}

static void uart_init(uint32_t u, uint32_t dl, uint32_t fdr)
{
    U_LCR(u) = 0x83u; /* 8N1, divisor latch */
    U_RBR_THR_DLL(u) = dl & 0xFFu;
    U_DLM(u) = dl >> 8;
    U_FDR(u) = fdr;
    U_LCR(u) = 0x03u;
    U_FCR(u) = 0x07u; /* FIFOs on and cleared */
}

void board_init(void)
{
    clock_100mhz();
    PCONP |= (1u << 3) | (1u << 4) | (1u << 12); /* UART0, UART1, ADC */
    /* PCLK: UART1 = CCLK (100 MHz / 16 / 5 / 1.25 = 1 Mbps exactly), UART0 and ADC = CCLK/4 */
    PCLKSEL0 = (PCLKSEL0 & ~((3u << 6) | (3u << 8) | (3u << 24))) | (1u << 8);
    PINSEL0 = (PINSEL0 & ~((3u << 4) | (3u << 6) | (3u << 30))) | (1u << 4) | (1u << 6) | (1u << 30);
    PINSEL1 = (PINSEL1 & ~((3u << 0) | (3u << 12) | (0xFFu << 14))) | (1u << 0) | (1u << 12) |
              (0x55u << 14); /* RXD1, RTS1, AD0.0-AD0.3 */
    PINSEL3 |= (3u << 28) | (3u << 30);          /* AD0.4, AD0.5 */
    uart_init(UART1, 5u, (4u << 4) | 1u);        /* 1 Mbps: MULVAL 4, DIVADDVAL 1 */
    U1_RS485CTRL = (1u << 4) | (1u << 5);        /* automatic direction on RTS, active high */
    U1_RS485DLY = 0u;
    uart_init(UART0, 12u, (15u << 4) | 2u);      /* 114.9 kbps from 25 MHz (0.3 % off) */
    ADC_CR = 0x3Fu | (1u << 8) | (1u << 16) | (1u << 21); /* ch 0-5, 12.5 MHz, burst, on */
    SYST_RVR = CCLK / 50u - 1u;                  /* 20 ms */
    SYST_CVR = 0;
    SYST_CSR = 7u;
}

int board_tick_wait(void)
{
    while (ticks == seen)
        __asm__ volatile("wfi");
    seen = ticks;
    return 1;
}

void board_bus_write(const uint8_t *p, size_t n)
{
    while (n--) {
        while (!(U_LSR(UART1) & (1u << 5))) /* THR empty */
            ;
        U_RBR_THR_DLL(UART1) = *p++;
    }
}

int board_bus_getc(uint8_t *c, uint32_t timeout_us)
{
    uint32_t start = SYST_CVR, waited = 0, per_us = CCLK / 1000000u;
    while (!(U_LSR(UART1) & 1u)) {
        uint32_t now = SYST_CVR; /* counts down, reloads every 20 ms */
        waited += now <= start ? start - now : start + (CCLK / 50u) - now;
        start = now;
        if (waited > timeout_us * per_us)
            return 0;
    }
    *c = (uint8_t)U_RBR_THR_DLL(UART1);
    return 1;
}

int board_forces(double force[6])
{
    int i;
    for (i = 0; i < 6; i++) {
        uint32_t v = ADC_DR(i), counts = (v >> 4) & 0xFFFu;
        if (!(v & (1u << 31)) || counts >= 4095u) {
            union { uint64_t u; double d; } nan = {0x7FF8000000000000ull};
            force[i] = nan.d; /* no conversion yet, or saturated: no reading */
        } else {
            force[i] = ((int32_t)counts - ADC_ZERO) * ADC_N_PER_COUNT;
        }
    }
    return 1;
}

int board_cmd_getc(uint8_t *c)
{
    if (!(U_LSR(UART0) & 1u))
        return 0;
    *c = (uint8_t)U_RBR_THR_DLL(UART0);
    return 1;
}

void board_cmd_write(const char *s, size_t n)
{
    while (n--) {
        while (!(U_LSR(UART0) & (1u << 5)))
            ;
        U_RBR_THR_DLL(UART0) = (uint8_t)*s++;
    }
}

uint32_t board_cycles(void) { return 0; }
uint32_t board_cycles_scale(void) { return 0; }

void board_watchdog_kick(void) { since_kick = 0; }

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
        __asm__ volatile("wfi");
}
