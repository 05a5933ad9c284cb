@ The soft-float add, subtract, multiply and compares the compiler calls for doubles on
@ the ARM boards (__aeabi_dadd, _dsub, _dmul, _dcmpeq/lt/le/ge/gt), for the operands the
@ controller almost always has: finite, mostly normal, of moderate exponent. IEEE 754
@ defines one correctly rounded result (to nearest, ties to even) and one answer to a
@ comparison, so these give libgcc's for every pair; what they leave (subnormals, an
@ exponent near either end of the range, an infinity or a NaN) goes to libgcc's own
@ routine with the arguments as they came. Linked in with -Wl,--wrap (firmware/Makefile):
@ the core's calls reach __wrap_*, and __real_* is libgcc's. Why by hand: these are
@ three quarters of a step's instructions (docs/firmware.md, "The boards' own soft
@ float"); libgcc's cover every case on every ARM, and in C the compiler's 64-bit
@ shifts cost more than libgcc's whole add. tests/test_darith.py runs
@ firmware/check/darith_check.c in QEMU: these against libgcc's on every pair of edge
@ values and millions of drawn pairs.
@
@ A double's high word: sign (bit 31), exponent field (30-20), the mantissa's top 20
@ bits; the low word its other 32. Mantissas here are 53-bit integers, the hidden bit at
@ bit 20 of the high word.

    .syntax unified
    .cpu cortex-m3
    .thumb
    .text

#include "dmul53.inc"

@ ---- add, subtract: a + b in r1:r0 + r3:r2 -> r1:r0 ----
@ x the operand of the larger exponent (ex; a if they are equal), y the other; y's
@ mantissa shifted right by the exponents' difference d, what falls off kept in g (a
@ third word below the low word; its top bit the rounding bit). Past g's 32 bits,
@ anything left is one sticky bit at g's bottom: it rounds as the exact sum would, since
@ it makes the difference odd there and every rounding point is even. The body is a
@ macro, written out for each order of the operands, so that none are moved.

.macro SUM xl, xh, yl, yh, sfx
    sub ip, r6, #64
    cmp ip, #0x7B0
    bhs .Ladd_libgcc                @ ex outside [64, 0x7F0): no under- or overflow below
    cmp r7, #54
    bhi .Lx\sfx                     @ |y| under a quarter of x's last place (y = 0 too): x
    eor ip, \xh, \yh                @ bit 31: the signs differ
    ubfx r4, \xh, #0, #20
    orr r4, r4, #0x100000           @ x's mantissa, r4:xl
    sub \xh, \xh, r4                @ sign | (ex - 1) << 20: the mantissa adds the hidden 1
    ubfx \yh, \yh, #0, #20
    orr \yh, \yh, #0x100000         @ y's mantissa, yh:yl
    cmp r7, #32
    bhs 2f
    rsb r6, r7, #32                 @ d < 32 (a register shift by 32 gives 0: d = 0 too)
    lsl r5, \yl, r6                 @ g
    lsr \yl, \yl, r7
    lsl lr, \yh, r6
    orr \yl, \yl, lr
    lsr \yh, \yh, r7
    b 3f
2:  sub r6, r7, #32                 @ d >= 32: y's high word becomes its low
    rsb lr, r7, #64
    lsl r5, \yh, lr                 @ g
    lsr r7, \yl, r6
    orr r5, r5, r7
    lsl r7, \yl, lr                 @ below g: sticky
    cbz r7, 9f
    orr r5, r5, #1
9:  lsr \yl, \yh, r6
    movs \yh, #0
3:  cmp ip, #0
    blt .Lsub\sfx
    adds \xl, \xl, \yl              @ the sum, < 2^54
    adc r4, r4, \yh
    cmp r4, #0x200000
    blo .Lround\sfx
    add \xh, \xh, #0x100000         @ 2^53 or more: one place down, ex + 1
    lsrs r4, r4, #1
    rrxs \xl, \xl                   @ C: the rounding bit; g all sticky
    bcc .Lpack\sfx
    cbnz r5, .Lup\sfx
    tst \xl, #1                     @ a tie: to even
    beq .Lpack\sfx
    b .Lup\sfx
.Lsub\sfx:
    negs r5, r5                     @ x - y
    sbcs \xl, \xl, \yl
    sbcs r4, r4, \yh
    bmi .Lneg\sfx                   @ below 0 (d = 0, |y| > |x|)
.Lnorm\sfx:
    clz r6, r4
    subs r6, r6, #11                @ n: places up to bring the leading bit to bit 20
    beq .Lround\sfx
    cmp r6, #21
    beq .Lcancel\sfx
    rsb r7, r6, #32                 @ 1 <= n <= 20 (n > 1 only for d <= 1: g exact)
    lsls r4, r4, r6
    lsr lr, \xl, r7
    orr r4, r4, lr
    lsls \xl, \xl, r6
    lsr lr, r5, r7
    orr \xl, \xl, lr
    lsls r5, r5, r6
    sub \xh, \xh, r6, lsl #20       @ ex - n, still >= 44
.Lround\sfx:
    lsls r5, r5, #1                 @ C: the rounding bit, Z: nothing below it
    bcc .Lpack\sfx
    bne .Lup\sfx
    tst \xl, #1                     @ a tie: to even
    beq .Lpack\sfx
.Lup\sfx:
    adds \xl, \xl, #1
    adc r4, r4, #0                  @ 2^53 carries on into the exponent
.Lpack\sfx:
    add \xh, \xh, r4
.Lx\sfx:
    strd \xl, \xh, [sp]
    pop {r0-r7, pc}
.Lneg\sfx:                          @ exact (g = 0): negate, the sign y's
    rsbs \xl, \xl, #0
    sbc r4, r4, r4, lsl #1
    eor \xh, \xh, #0x80000000
    b .Lnorm\sfx
.Lcancel\sfx:                       @ the high word cancelled (d <= 1): 0, or libgcc's
    orrs r6, \xl, r5
    bne .Ladd_libgcc
    movs r0, #0                     @ x - x = +0
    movs r1, #0
    strd r0, r1, [sp]
    pop {r0-r7, pc}
.endm

    .global __wrap___aeabi_dsub
    .type __wrap___aeabi_dsub, %function
    .thumb_func
__wrap___aeabi_dsub:
    eor r3, r3, #0x80000000         @ a - b = a + (-b), as libgcc's does it
    @ fall through

    .global __wrap___aeabi_dadd
    .type __wrap___aeabi_dadd, %function
    .thumb_func
__wrap___aeabi_dadd:
    push {r0-r7, lr}                @ the arguments kept for libgcc's
    ubfx r6, r1, #20, #11
    ubfx r7, r3, #20, #11
    subs r7, r6, r7                 @ d = ea - eb
    bmi.w .Ladd_b
    SUM r0, r1, r2, r3, _a          @ x = a, ex = ea
.Ladd_b:
    rsb r7, r7, #0                  @ x = b: d = eb - ea, ex = eb
    add r6, r6, r7
    SUM r2, r3, r0, r1, _b
.Ladd_libgcc:
    pop {r0-r7, lr}
    orr ip, r0, r1, lsl #1
    orr ip, ip, r2
    orrs ip, ip, r3, lsl #1
    bne.w __real___aeabi_dadd
    and r1, r1, r3                  @ 0 + 0: -0 only if both are (the low word is 0)
    bx lr
    .size __wrap___aeabi_dadd, . - __wrap___aeabi_dadd

@ ---- multiply: a * b in r1:r0 * r3:r2 -> r1:r0 ----
@ Exponent fields in [0x300, 0x500) (magnitudes 2^-255 to 2^257), so the product can
@ neither under- nor overflow; the mantissas' product P in [2^104, 2^106) from four
@ 32 x 32 -> 64 multiplies, its top 53 bits rounded on the rest.

    .global __wrap___aeabi_dmul
    .type __wrap___aeabi_dmul, %function
    .thumb_func
__wrap___aeabi_dmul:
    push {r0-r7, lr}
    ubfx r6, r1, #20, #11           @ ex
    ubfx r7, r3, #20, #11           @ ey
    sub r4, r6, #0x300
    sub r5, r7, #0x300
    orr r4, r4, r5
    cmp r4, #0x200
    bhs .Lmul_other
    add r6, r6, r7
    eor r7, r1, r3
    and r7, r7, #0x80000000         @ the sign
    sub r6, r6, #1024               @ ex + ey - 1023 - 1: the mantissa adds the hidden 1
    ubfx r4, r1, #0, #20
    orr r4, r4, #0x100000           @ a's mantissa r4:r0
    ubfx r5, r3, #0, #20
    orr r5, r5, #0x100000           @ b's mantissa r5:r2
    MUL53 r0, r4, r2, r5, r6
    orr r7, r7, r6, lsl #20
    mov r0, ip
    add r1, r7, lr
    add sp, #16
    pop {r4-r7, pc}
.Lmul_other:                        @ 0 times a finite number, or the other way: a signed 0
    orrs ip, r0, r1, lsl #1
    beq 5f
    orrs ip, r2, r3, lsl #1
    bne .Lmul_libgcc
    lsls ip, r1, #1                 @ b = 0: is a finite?
    b 6f
5:  lsls ip, r3, #1                 @ a = 0: is b finite?
6:  cmn ip, #0x200000
    bcs .Lmul_libgcc                @ 0 times inf or NaN
    eor r1, r1, r3
    and r1, r1, #0x80000000
    movs r0, #0
    add sp, #16
    pop {r4-r7, pc}
.Lmul_libgcc:
    pop {r0-r7, lr}
    b.w __real___aeabi_dmul
    .size __wrap___aeabi_dmul, . - __wrap___aeabi_dmul

@ ---- compare: a ? b -> r0 = 1 or 0 ----
@ An infinity or a NaN among them goes to libgcc's (an exponent field of all ones).
@ Otherwise: the bit patterns of two numbers of one sign order as the numbers do
@ (reversed if negative), and of different signs the negative is the smaller unless
@ both are zeros (-0 = +0).

.macro FINITE real
    lsls ip, r1, #1
    cmn ip, #0x200000               @ C: a's exponent field all ones
    bcs.w \real
    lsls ip, r3, #1
    cmn ip, #0x200000
    bcs.w \real
.endm

@ x < y (strict: below lo, else ls; zeros: what 0 ? 0 gives)
.macro ORDER xl, xh, yl, yh, below, above, zeros
    eors ip, \xh, \yh
    bmi 3f                          @ the signs differ
    cmp \xh, #0
    blt 2f
    cmp \xh, \yh                    @ both positive: as the patterns
    it eq
    cmpeq \xl, \yl
    b 4f
2:  cmp \yh, \xh                    @ both negative: reversed
    it eq
    cmpeq \yl, \xl
4:  ite \below
    mov\below r0, #1
    mov\above r0, #0
    bx lr
3:  orr ip, \xl, \yl                 @ the negative is below, unless both are zeros
    orr ip, ip, \xh, lsl #1
    orrs ip, ip, \yh, lsl #1
    ite ne
    lsrne r0, \xh, #31
    moveq r0, #\zeros
    bx lr
.endm

    .global __wrap___aeabi_dcmpeq
    .type __wrap___aeabi_dcmpeq, %function
    .thumb_func
__wrap___aeabi_dcmpeq:
    FINITE __real___aeabi_dcmpeq
    cmp r0, r2
    it eq
    cmpeq r1, r3
    beq 1f                          @ the same pattern
    orr ip, r0, r2
    orr ip, ip, r1, lsl #1
    orrs ip, ip, r3, lsl #1         @ or both zeros
1:  ite eq
    moveq r0, #1
    movne r0, #0
    bx lr
    .size __wrap___aeabi_dcmpeq, . - __wrap___aeabi_dcmpeq

    .global __wrap___aeabi_dcmplt
    .type __wrap___aeabi_dcmplt, %function
    .thumb_func
__wrap___aeabi_dcmplt:
    FINITE __real___aeabi_dcmplt
    ORDER r0, r1, r2, r3, lo, hs, 0
    .size __wrap___aeabi_dcmplt, . - __wrap___aeabi_dcmplt

    .global __wrap___aeabi_dcmple
    .type __wrap___aeabi_dcmple, %function
    .thumb_func
__wrap___aeabi_dcmple:
    FINITE __real___aeabi_dcmple
    ORDER r0, r1, r2, r3, ls, hi, 1
    .size __wrap___aeabi_dcmple, . - __wrap___aeabi_dcmple

    .global __wrap___aeabi_dcmpgt
    .type __wrap___aeabi_dcmpgt, %function
    .thumb_func
__wrap___aeabi_dcmpgt:
    FINITE __real___aeabi_dcmpgt
    ORDER r2, r3, r0, r1, lo, hs, 0
    .size __wrap___aeabi_dcmpgt, . - __wrap___aeabi_dcmpgt

    .global __wrap___aeabi_dcmpge
    .type __wrap___aeabi_dcmpge, %function
    .thumb_func
__wrap___aeabi_dcmpge:
    FINITE __real___aeabi_dcmpge
    ORDER r2, r3, r0, r1, ls, hi, 1
    .size __wrap___aeabi_dcmpge, . - __wrap___aeabi_dcmpge
