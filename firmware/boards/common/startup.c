/* Cortex-M3 start-up shared by the ARM boards: vector table, .data/.bss set-up, the
 * stack painted for the high-water mark, the SysTick tick. */
#include <stdint.h>

extern uint32_t _sidata[], _sdata[], _edata[], _sbss[], _ebss[], _estack[], _sstack[];
extern int main(void);
void board_systick(void);

#define STACK_PAINT 0xA5A5A5A5u

void Reset_Handler(void)
{
    uint32_t *src = _sidata, *dst;
    /* paint the stack below this frame (256 bytes spared), for stack_high_water() */
    uint32_t *paint_end = (uint32_t *)((uintptr_t)_estack - 256u);
    for (dst = _sdata; dst < _edata;)
        *dst++ = *src++;
    for (dst = _sbss; dst < _ebss;)
        *dst++ = 0;
    for (dst = _sstack; dst < paint_end;)
        *dst++ = STACK_PAINT;
    main();
    for (;;)
        ;
}

/* bytes of stack ever used: the first painted word from the bottom that was overwritten */
uint32_t stack_high_water(void)
{
    uint32_t *p = _sstack;
    while ((uintptr_t)p < (uintptr_t)_estack && *p == STACK_PAINT)
        p++;
    return (uint32_t)((uintptr_t)_estack - (uintptr_t)p);
}

static void Default_Handler(void)
{
    for (;;)
        ;
}

void SysTick_Handler(void) { board_systick(); }

void NMI_Handler(void) __attribute__((weak, alias("Default_Handler")));
void HardFault_Handler(void) __attribute__((weak, alias("Default_Handler")));
void MemManage_Handler(void) __attribute__((weak, alias("Default_Handler")));
void BusFault_Handler(void) __attribute__((weak, alias("Default_Handler")));
void UsageFault_Handler(void) __attribute__((weak, alias("Default_Handler")));
void SVC_Handler(void) __attribute__((weak, alias("Default_Handler")));
void PendSV_Handler(void) __attribute__((weak, alias("Default_Handler")));

/* the 16 core vectors; word 7 is the LPC17xx boot checksum, patched after linking */
__attribute__((section(".vectors"), used)) void (*const vectors[16])(void) = {
    (void (*)(void))_estack, Reset_Handler, NMI_Handler, HardFault_Handler,
    MemManage_Handler, BusFault_Handler, UsageFault_Handler, 0, 0, 0, 0, SVC_Handler, 0, 0,
    PendSV_Handler, SysTick_Handler,
};

/* newlib's sqrt wrapper may set errno; answering __errno here keeps newlib's 1 KB
 * reentrancy structure (_impure_ptr) out of RAM. The core never reads errno. */
int *__errno(void)
{
    static int err;
    return &err;
}
