/* Sections shared by the ARM boards. The board's script defines the FLASH and RAM
 * regions and may place .crp before including this file. */
STACK_RESERVE = 2K;

SECTIONS
{
    .text :
    {
        KEEP(*(.vectors))
        . = DEFINED(CRP_OFFSET) ? CRP_OFFSET : .;  /* LPC17xx: the CRP word at 0x2FC */
        KEEP(*(.crp))
        *(.text*)
        *(.rodata*)
        . = ALIGN(4);
    } > FLASH

    .ARM.exidx : { *(.ARM.exidx*) } > FLASH

    _sidata = LOADADDR(.data);
    .data : ALIGN(4)
    {
        _sdata = .;
        *(.data*)
        . = ALIGN(4);
        _edata = .;
    } > RAM AT > FLASH

    .bss (NOLOAD) : ALIGN(4)
    {
        _sbss = .;
        *(.bss*)
        *(COMMON)
        . = ALIGN(4);
        _ebss = .;
    } > RAM

    _sstack = _ebss;
    _estack = ORIGIN(RAM) + LENGTH(RAM);
    ASSERT(_estack - _sstack >= STACK_RESERVE,
           "RAM: less than STACK_RESERVE left for the stack")
    /DISCARD/ : { *(.ARM.attributes) *(.comment) }
}
