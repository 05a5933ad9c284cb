@ hx_horner (csrc/hx_poly.c) for the ARM boards: c[0] + c[1] v + ... + c[n-1] v^(n-1)
@ from the highest power down, each step acc = acc * v + c[i] with the product rounded
@ and then the sum, as the C does it, so the same bits (IEEE 754 defines one correctly
@ rounded result). Linked in with -Wl,--wrap=hx_horner (firmware/Makefile). Why by hand:
@ the polynomials are the kernels of atan2, sincos, exp and tanh, a third of a step's
@ float operations (docs/firmware.md), and a step through the two soft-float calls
@ unpacks v, checks its range, packs the product and unpacks it again each time. Here v
@ is unpacked once and the product stays unpacked into the sum. The fast step takes what
@ the kernels have: acc and v of exponent fields in [0x300, 0x500) (no under- or
@ overflow in the product), c[i] in [64, 0x7F0) and at least two places above the
@ product (so the sum moves the leading bit by one place at most); anything else is
@ that step by the boards' own routines (darith.S), whose own edges go on to libgcc's.
@ firmware/check/darith_check.c holds it to the C's loop on 400,000 drawn polynomials.
@
@ Registers through the loop: r0:r1 acc (lo:hi), r7 v's high word, r8 v's low word,
@ r9 v's mantissa high (the hidden bit at 20), r10 the next c[i] (down to c[0]), r11 c.

    .syntax unified
    .cpu cortex-m3
    .thumb
    .text

#include "dmul53.inc"

    .global __wrap_hx_horner
    .type __wrap_hx_horner, %function
    .thumb_func
__wrap_hx_horner:                   @ r0 = c, r1 = n, r3:r2 = v
    push {r3-r11, lr}                @ ten words: the stack stays 8-byte aligned
    mov r11, r0
    add r10, r0, r1, lsl #3
    ldrd r0, r1, [r10, #-8]         @ acc = c[n - 1]
    sub r10, r10, #16               @ c[n - 2], the first added
    mov r8, r2
    mov r7, r3
    ubfx r9, r3, #0, #20
    orr r9, r9, #0x100000
    ubfx ip, r3, #20, #11
    sub ip, ip, #0x300
    cmp ip, #0x200
    bhs .Lgeneric                   @ v out of the fast range: every step the generic way
    b .Lnext

.Lstep:
    @ ---- p = acc * v, rounded, kept unpacked: mantissa lr:ip, exponent field r4, sign r6
    ubfx r4, r1, #20, #11           @ ea
    sub r5, r4, #0x300
    cmp r5, #0x200
    bhs .Lslow_mul
    ubfx r5, r7, #20, #11
    add r4, r4, r5
    sub r4, r4, #1023               @ ea + ev - 1023: p's, for P < 2^105
    eor r6, r1, r7
    and r6, r6, #0x80000000
    ubfx r2, r1, #0, #20
    orr r2, r2, #0x100000           @ acc's mantissa r2:r0
    MUL53 r0, r2, r8, r9, r4
    @ ---- acc = c[i] + p: x = c[i] (r2:r3), y = p shifted right by d = ex - ep >= 2
    ldrd r2, r3, [r10], #-8
    ubfx r5, r3, #20, #11           @ ex
    sub r1, r5, #64
    cmp r1, #0x7B0
    bhs .Lslow_add                  @ ex outside [64, 0x7F0)
    subs r1, r5, r4                 @ d
    cmp r1, #2
    blt .Lslow_add
    cmp r1, #55
    bhi .Lx                         @ p under a quarter of c[i]'s last place: c[i]
    eor r6, r6, r3                  @ bit 31: the signs differ
    ubfx r0, r3, #0, #20
    orr r0, r0, #0x100000           @ x's mantissa r0:r2
    sub r3, r3, r0                  @ sign | (ex - 1) << 20: the mantissa adds the hidden 1
    cmp r1, #32
    bhs 5f
    rsb r5, r1, #32                 @ d < 32
    lsl r4, ip, r5                  @ g: the bits shifted out, the rounding bit on top
    lsr ip, ip, r1
    lsl r5, lr, r5
    orr ip, ip, r5
    lsr lr, lr, r1
    b 7f
5:  rsb r5, r1, #64                 @ 32 <= d <= 55: y's high word becomes its low
    sub r1, r1, #32
    lsl r4, lr, r5                  @ g
    lsl r5, ip, r5                  @ below g: sticky
    lsr ip, ip, r1
    orr r4, r4, ip
    cbz r5, 6f
    orr r4, r4, #1
6:  lsr ip, lr, r1
    movs lr, #0
7:  cmp r6, #0
    blt .Lminus
    adds r2, r2, ip                 @ the sum, < 2^54
    adc r0, r0, lr
    cmp r0, #0x200000
    blo .Lround
    add r3, r3, #0x100000           @ 2^53 or more: one place down, ex + 1
    lsrs r0, r0, #1
    rrxs r2, r2                     @ C: the rounding bit; g all sticky
    bcc .Lpack
    cbnz r4, .Lup
    tst r2, #1                      @ a tie: to even
    beq .Lpack
    b .Lup
.Lminus:
    negs r4, r4                     @ x - y, above 2^51 (d >= 2)
    sbcs r2, r2, ip
    sbc r0, r0, lr
    tst r0, #0x100000
    bne .Lround
    adds r4, r4, r4                 @ under 2^52: one place up, ex - 1
    adcs r2, r2, r2
    adc r0, r0, r0
    sub r3, r3, #0x100000
.Lround:
    lsls r4, r4, #1                 @ C: the rounding bit, Z: nothing below it
    bcc .Lpack
    bne .Lup
    tst r2, #1                      @ a tie: to even
    beq .Lpack
.Lup:
    adds r2, r2, #1
    adc r0, r0, #0                  @ 2^53 carries on into the exponent
.Lpack:
    add r1, r3, r0
    mov r0, r2
.Lnext:
    cmp r10, r11
    bhs .Lstep
    pop {r3-r11, pc}

.Lx:
    mov r0, r2
    mov r1, r3
    b .Lnext
.Lslow_mul:                         @ acc * v + c[i] by the generic routines
    mov r2, r8
    mov r3, r7
    bl __aeabi_dmul
    ldrd r2, r3, [r10], #-8
    bl __aeabi_dadd
    b .Lnext
.Lslow_add:                         @ p packed (a normal number), + c[i] the generic way
    sub r4, r4, #1
    orr r1, r6, r4, lsl #20
    add r1, r1, lr
    mov r0, ip
    bl __aeabi_dadd
    b .Lnext
.Lgeneric:
    cmp r10, r11
    blo 8f
    mov r2, r8
    mov r3, r7
    bl __aeabi_dmul
    ldrd r2, r3, [r10], #-8
    bl __aeabi_dadd
    b .Lgeneric
8:  pop {r3-r11, pc}
    .size __wrap_hx_horner, . - __wrap_hx_horner
