/* mps2-an385 in QEMU, held to the LPC1752's memory (64 KB flash, 16 KB RAM) so that an
 * image too big for the robot fails here too. */
MEMORY
{
    FLASH (rx)  : ORIGIN = 0x00000000, LENGTH = 64K
    RAM   (rwx) : ORIGIN = 0x20000000, LENGTH = 16K
}
ENTRY(Reset_Handler)
INCLUDE sections.ld
