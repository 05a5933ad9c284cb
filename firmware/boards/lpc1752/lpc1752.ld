/* NXP LPC1752: 64 KB flash at 0, 16 KB SRAM at 0x10000000 of which the top 32 bytes
 * belong to the boot ROM's flash/IAP commands. Word 7 of the vector table is the boot
 * checksum (patched into the .bin by tools/lpc_checksum.py); the word at 0x2FC is the
 * code read protection word, kept at 0xFFFFFFFF (no protection) by board.c. */
MEMORY
{
    FLASH (rx)  : ORIGIN = 0x00000000, LENGTH = 64K
    RAM   (rwx) : ORIGIN = 0x10000000, LENGTH = 16K - 32
}
ENTRY(Reset_Handler)
CRP_OFFSET = 0x2FC;
INCLUDE sections.ld
ASSERT(crp_word == 0x2FC, "the CRP word is not at 0x2FC")
