@ The rounded product of two 53-bit mantissas, shared by darith.S's multiply and
@ dpoly.S's Horner steps (included by the preprocessor, so a change here rebuilds both).

@ \ahi:\alo times \bhi:\blo (the hidden bits at bit 20 of the high words): the product P
@ in [2^104, 2^106) from four 32 x 32 -> 64 multiplies (the M3 has no umaal) into
@ lr:ip:r3:r1, its top 53 bits rounded on the rest (to nearest, ties to even) into
@ lr:ip; 2^53 after a carry, the same number a place up. \e gets 1 more when P >= 2^105.
.macro MUL53 alo, ahi, blo, bhi, e
    umull r1, r3, \alo, \blo        @ P = lr:ip:r3:r1
    mov ip, #0
    umlal r3, ip, \alo, \bhi
    umlal r3, ip, \ahi, \blo        @ < 2^55: no carry lost
    mov lr, #0
    umlal ip, lr, \ahi, \bhi
    tst lr, #0x200
    beq 1f
    add \e, \e, #1                  @ P >= 2^105: its top 53 bits are P >> 53
    lsl lr, lr, #11
    orr lr, lr, ip, lsr #21
    lsl ip, ip, #11
    orr ip, ip, r3, lsr #21
    lsls r3, r3, #12                @ C: the rounding bit (P's bit 52), Z: none below in r3
    b 2f
1:  lsl lr, lr, #12                 @ P >> 52
    orr lr, lr, ip, lsr #20
    lsl ip, ip, #12
    orr ip, ip, r3, lsr #20
    lsls r3, r3, #13                @ C: P's bit 51
2:  bcc 4f
    bne 3f
    cbnz r1, 3f                     @ or in the low word
    tst ip, #1                      @ a tie: to even
    beq 4f
3:  adds ip, ip, #1
    adc lr, lr, #0                  @ 2^53 carries on into the exponent
4:
.endm
