/* The boards' own add, subtract, multiply and compares (boards/common/darith.S) against
 * libgcc's, and their polynomials (boards/common/dpoly.S) against the C's loop
 * (csrc/hx_poly.c, on the former), on the Cortex-M3 in QEMU: every pair of edge values,
 * then N pairs from each of eleven draws (any bit pattern; a number and its neighbours;
 * a number and its negative; exponents near 1 and near each other; near-cancelling
 * differences; short mantissas, whose sums and products are often exact or ties; the
 * edges of the fast paths' exponent ranges; and three built to reach the roundings' rare
 * corners, below), then N / 4 polynomials from each of eight draws (below). Bit patterns
 * compared, NaNs included. The routines are called by name (the image's one float
 * expression, the timing's terms, is libgcc's division). Prints "darith pairs=P
 * polynomials=Q mismatches=M" (and the first mismatches) on the command channel, exits
 * with 1 if any; before it, each routine's cost beside libgcc's (the polynomial's beside
 * the C loop's), timed by SysTick on 10,000 operands of the controller's range
 * (bench/firmware.py prints them).
 * Built with `make BOARD=mps2_an385 MAIN=check/darith_check.c` (tests/test_darith.py). */
#include <stdint.h>

#include "board.h"
#include "cmd_text.h"

#ifndef N
#define N 200000
#endif

double __wrap___aeabi_dadd(double, double), __real___aeabi_dadd(double, double);
double __wrap___aeabi_dsub(double, double), __real___aeabi_dsub(double, double);
double __wrap___aeabi_dmul(double, double), __real___aeabi_dmul(double, double);

#define CMP(op) int __wrap___aeabi_dcmp##op(double, double), __real___aeabi_dcmp##op(double, double)
CMP(eq);
CMP(lt);
CMP(le);
CMP(ge);
CMP(gt);

double __wrap_hx_horner(const double *, int, double), __real_hx_horner(const double *, int, double);

typedef double (*op)(double, double);
static const struct {
    char name;
    op ours, libgcc;
} OPS[3] = {
    {'+', __wrap___aeabi_dadd, __real___aeabi_dadd},
    {'-', __wrap___aeabi_dsub, __real___aeabi_dsub},
    {'*', __wrap___aeabi_dmul, __real___aeabi_dmul},
};
typedef int (*cmp)(double, double);
static const struct {
    char name;
    cmp ours, libgcc;
} CMPS[5] = {
    {'=', __wrap___aeabi_dcmpeq, __real___aeabi_dcmpeq},
    {'<', __wrap___aeabi_dcmplt, __real___aeabi_dcmplt},
    {'l', __wrap___aeabi_dcmple, __real___aeabi_dcmple},
    {'g', __wrap___aeabi_dcmpge, __real___aeabi_dcmpge},
    {'>', __wrap___aeabi_dcmpgt, __real___aeabi_dcmpgt},
};

static const uint64_t EDGES[] = {
    0x0000000000000000ull, /* 0 */
    0x0000000000000001ull, /* the least subnormal */
    0x000FFFFFFFFFFFFFull, /* the greatest subnormal */
    0x0010000000000000ull, /* the least normal */
    0x03F0000000000000ull, /* the add's fast range starts at field 64 */
    0x03FFFFFFFFFFFFFFull,
    0x3000000000000000ull, /* the multiply's at 0x300 */
    0x2FFFFFFFFFFFFFFFull,
    0x3FF0000000000000ull, /* 1 */
    0x3FF0000000000001ull,
    0x3FEFFFFFFFFFFFFFull,
    0x3FF8000000000000ull, /* 1.5 */
    0x4000000000000000ull, /* 2 */
    0x4FFFFFFFFFFFFFFFull, /* the multiply's ends below 0x500 */
    0x5000000000000000ull,
    0x7EFFFFFFFFFFFFFFull, /* the add's below 0x7F0 */
    0x7F00000000000000ull,
    0x7FEFFFFFFFFFFFFFull, /* the greatest finite */
    0x7FF0000000000000ull, /* inf */
    0x7FF0000000000001ull, /* a signalling NaN */
    0x7FF8000000000000ull, /* a quiet NaN */
    0x7FFFFFFFFFFFFFFFull,
    0x00000000FFFFFFFFull, /* a low word only */
    0x0000000100000000ull, /* a high word only */
    0x400921FB54442D18ull, /* pi */
    0x3CA0000000000000ull, /* 2^-53 */
};
#define N_EDGES (sizeof EDGES / sizeof EDGES[0])

static uint64_t state = 0x9E3779B97F4A7C15ull;

static uint64_t next(void) /* xorshift64* */
{
    state ^= state >> 12;
    state ^= state << 25;
    state ^= state >> 27;
    return state * 0x2545F4914F6CDD1Dull;
}

static uint64_t bits(double x)
{
    union { double d; uint64_t u; } v;
    v.d = x;
    return v.u;
}

static double value(uint64_t u)
{
    union { double d; uint64_t u; } v;
    v.u = u;
    return v.d;
}

static uint32_t pairs, mismatches;

static void put_hex(uint64_t u)
{
    char s[18];
    s[0] = ' ';
    for (int i = 0; i < 16; i++)
        s[1 + i] = "0123456789abcdef"[(u >> (60 - 4 * i)) & 15u];
    s[17] = 0;
    put(s);
}

static void mismatch(char name, uint64_t a, uint64_t b, uint64_t ours, uint64_t ref)
{
    if (mismatches++ >= 20)
        return;
    char s[3] = {'X', name, 0};
    put(s);
    put_hex(a);
    put_hex(b);
    put_hex(ours);
    put_hex(ref);
    put("\n");
}

static void check(uint64_t a, uint64_t b)
{
    for (int k = 0; k < 3; k++) {
        uint64_t ours = bits(OPS[k].ours(value(a), value(b)));
        uint64_t ref = bits(OPS[k].libgcc(value(a), value(b)));
        if (ours != ref)
            mismatch(OPS[k].name, a, b, ours, ref);
    }
    for (int k = 0; k < 5; k++) {
        int ours = CMPS[k].ours(value(a), value(b)), ref = CMPS[k].libgcc(value(a), value(b));
        if (ours != ref)
            mismatch(CMPS[k].name, a, b, (uint64_t)ours, (uint64_t)ref);
    }
    pairs++;
}

static uint64_t sign(void) { return next() & 0x8000000000000000ull; }

#define MAX_TERMS 14
static uint32_t polys;

/* the boards' polynomial against the C loop's: c[0..n-1], v */
static void check_poly(const double *c, int n, double v)
{
    uint64_t ours = bits(__wrap_hx_horner(c, n, v)), ref = bits(__real_hx_horner(c, n, v));
    if (ours != ref)
        mismatch('h', bits(v), bits(c[n - 1]) ^ (uint64_t)n, ours, ref);
    polys++;
}

/* a normal number of exponent field e and a random mantissa of `keep` top bits */
static uint64_t with(uint32_t e, int keep)
{
    uint64_t m = next() & 0x000FFFFFFFFFFFFFull;
    if (keep < 52)
        m &= ~((1ull << (52 - keep)) - 1);
    return (uint64_t)e << 52 | m;
}

/* a call that does nothing: what the timing loop costs without the routine */
__attribute__((noinline)) static double first(double a, double b)
{
    (void)b;
    return a;
}

__attribute__((noinline)) static int neither(double a, double b)
{
    (void)a;
    (void)b;
    return 0;
}

/* the kernels' shape: c[0] the largest, each next 0-7 binades smaller, random signs and
 * mantissas of `keep` bits; n terms */
static void kernel_like(double *c, int n, int keep)
{
    uint32_t e = 0x3F0u + (uint32_t)(next() % 16u);
    for (int k = 0; k < n; k++, e -= (uint32_t)(next() % 8u))
        c[k] = value(with(e, keep) | sign());
}

/* eight draws of polynomials: the kernels' shape with v under 1 (the fast path's own
 * ground), any exponents near the fast ranges' edges, each step's sum near cancelling
 * (c[i] built from the product, 0-3 binades above it: the minus path and the generic
 * sum), an edge value for v or among the terms, products that round up to 2^53; and
 * three of two terms for the rare roundings: v = +-1 (the product exact) with the pairs'
 * two sums (a power of two and a term 50-56 places below; g's top bit alone and one bit
 * below g), and the pairs' product with the rounding bit set, the next 19 clear and t
 * below, a term 2-4 binades above it */
static void polynomials(void)
{
    double c[MAX_TERMS], acc, p;
    int n = 2 + (int)(next() % (MAX_TERMS - 1u)), k;
    uint64_t v = with(0x3E8u + (uint32_t)(next() % 24u), 52) | sign(), u;
    uint32_t e = 0x3F0u + (uint32_t)(next() % 32u), d = 50u + (uint32_t)(next() % 7u);
    double one = value(0x3FF0000000000000ull | sign());
    kernel_like(c, n, 1 + (int)(next() % 52u));
    check_poly(c, n, value(v));
    for (k = 0; k < n; k++)
        c[k] = value(with(0x2F0u + (uint32_t)(next() % 0x220u), 52) | sign());
    check_poly(c, n, value(with(0x2F0u + (uint32_t)(next() % 0x220u), 52) | sign()));
    kernel_like(c, n, 52);
    acc = c[n - 1];
    for (k = n - 2; k >= 0; k--) {
        p = __real___aeabi_dmul(acc, value(v));
        u = (bits(p) ^ (next() % 2u ? 0x8000000000000000ull : 0)) + (next() % 5u) - 2u;
        c[k] = value(u + ((uint64_t)(next() % 4u) << 52));
        acc = __real___aeabi_dadd(p, c[k]);
    }
    check_poly(c, n, value(v));
    kernel_like(c, n, 52);
    u = EDGES[next() % N_EDGES] | sign();
    if (next() % 2u)
        c[next() % (uint32_t)n] = value(u);
    else
        v = u;
    check_poly(c, n, value(v));
    kernel_like(c, n, 52);
    c[n - 1] = value(0x3FFFFFFFFFFFFFFFull | sign()); /* all ones, times 1 + a few last places */
    c[n - 2] = value(with(0x402u + (uint32_t)(next() % 8u), 52) | sign());
    check_poly(c, n, value(0x3FF0000000000000ull + (next() % 8u)));
    c[0] = value(with(e, 0) | sign());
    c[1] = value(with(e - d, 52) | sign());
    check_poly(c, 2, one);
    d = 32u + (uint32_t)(next() % 21u);
    c[0] = value(with(e, 52) | sign());
    c[1] = value(((uint64_t)(e - d) << 52 | 1ull << (d - 1) | 1ull << (next() % (d - 32u))) | sign());
    check_poly(c, 2, one);
    c[0] = value(with(e + 2u + (uint32_t)(next() % 3u), 52) | sign());
    c[1] = value((uint64_t)e << 52 | 1u | sign());
    check_poly(c, 2, value((0x3FF0000000000000ull | 1ull << 51 | (next() & 0xFFFFFFFFu)) | sign()));
}

#define TIMED 10000
static volatile uint64_t sink; /* the timed results, so that no call is left out */

/* the next pair of the timing's operands: the controller's range (magnitudes 2^-8 to 2^8,
 * either sign, any mantissa) */
static void operands(double *a, double *b)
{
    *a = value(with(0x3F7u + (uint32_t)(next() % 16u), 52) | sign());
    *b = value(with(0x3F7u + (uint32_t)(next() % 16u), 52) | sign());
}

/* instructions a call of f (or of the compare c, f = 0) costs beyond one of `first` (or
 * `neither`), on TIMED pairs, times 10: the same loop and pairs for both, the draw
 * restarted */
static uint32_t cost10(op f, cmp c)
{
    op volatile g;
    cmp volatile h;
    uint32_t t[2];
    for (int k = 0; k < 2; k++) {
        g = k ? f : first;
        h = k ? c : neither;
        state = 0x2545F4914F6CDD1Dull;
        uint32_t t0 = board_cycles();
        for (int i = 0; i < TIMED; i++) {
            double a, b;
            operands(&a, &b);
            sink = f ? bits(g(a, b)) : (uint64_t)h(a, b);
        }
        t[k] = board_cycles() - t0;
    }
    return (t[1] - t[0]) * board_cycles_scale() * 10u / TIMED;
}

/* the timing's polynomial: 8 terms of the atan kernel's shape (+-1/(2k + 3)), v the
 * operand's mantissa and sign in [1/32, 1/4) (integer work, the same for both) */
static double timed_terms[8];

static double timed_v(double a)
{
    uint64_t u = bits(a);
    return value((u & 0x800FFFFFFFFFFFFFull) | (0x3FAull + (u >> 52 & 2u)) << 52);
}

__attribute__((noinline)) static double poly_ours(double a, double b)
{
    (void)b;
    return __wrap_hx_horner(timed_terms, 8, timed_v(a));
}

__attribute__((noinline)) static double poly_c(double a, double b)
{
    (void)b;
    return __real_hx_horner(timed_terms, 8, timed_v(a));
}

/* "cost <op> ours=<x10> libgcc=<x10>": instructions a call, beyond the call itself */
static void costs(void)
{
    for (int k = 0; k < 8; k++)
        timed_terms[k] = (k & 1 ? -1.0 : 1.0) / (2 * k + 3);
    put("cost horner8 ours=");
    put_u(cost10(poly_ours, 0));
    put(" c=");
    put_u(cost10(poly_c, 0));
    put("\n");
    for (int k = 0; k < 3; k++) {
        char s[8] = {'c', 'o', 's', 't', ' ', OPS[k].name, 0};
        put(s);
        put(" ours=");
        put_u(cost10(OPS[k].ours, 0));
        put(" libgcc=");
        put_u(cost10(OPS[k].libgcc, 0));
        put("\n");
    }
    put("cost < ours=");
    put_u(cost10(0, CMPS[1].ours));
    put(" libgcc=");
    put_u(cost10(0, CMPS[1].libgcc));
    put("\n");
}

int main(void)
{
    board_init();
    for (uint32_t i = 0; i < 2 * N_EDGES; i++)
        for (uint32_t j = 0; j < 2 * N_EDGES; j++)
            check(EDGES[i / 2] | (uint64_t)(i & 1) << 63, EDGES[j / 2] | (uint64_t)(j & 1) << 63);
    for (uint32_t i = 0; i < N; i++) {
        uint32_t e = 0x3F0u + (uint32_t)(next() % 32u), d = (uint32_t)(next() % 64u);
        uint64_t x = with(e, 52) | sign();
        /* near-cancelling: the same number a few last places off, the other sign */
        uint64_t c = (x ^ 0x8000000000000000ull) + (next() % 5u) - 2u;
        uint32_t k = 1u + (uint32_t)(next() % 30u);
        uint32_t lo = (uint32_t)(next() % 2u) ? 0x40u + (uint32_t)(next() % 3u)
                                              : 0x7EEu + (uint32_t)(next() % 3u);
        check(next(), next());
        check(x, x + (next() % 3u) - 1u); /* the same or a neighbour: the compares' corners */
        check(x, x ^ 0x8000000000000000ull);
        check(x, with(e > d ? e - d : 1u, 52) | sign());
        check(x, c);
        check(with(e, (int)k) | sign(), with(0x3F0u + (uint32_t)(next() % 32u), (int)k) | sign());
        check(with(lo, 52) | sign(), with(lo - (uint32_t)(next() % 3u), 52) | sign());
        check(with(0x2FEu + (uint32_t)(next() % 4u), 52) | sign(),
              with(0x4FEu + (uint32_t)(next() % 4u), 52) | sign());
        /* a power of two and one 50-56 places below: the gap under it is half its last place */
        d = 50u + (uint32_t)(next() % 7u);
        check(with(e, 0) | sign(), with(e - d, 52) | sign());
        /* y shifted 32-52 places: g's top bit alone, and one bit below g */
        d = 32u + (uint32_t)(next() % 21u);
        check(with(e, 52) | sign(),
              ((uint64_t)(e - d) << 52 | 1ull << (d - 1) | 1ull << (next() % (d - 32u))) | sign());
        /* (1 + 2^-52)(1.5 + t 2^-52): the rounding bit set, the next 19 clear, t below */
        check((uint64_t)e << 52 | 1u | sign(),
              ((uint64_t)(0x3F0u + (uint32_t)(next() % 32u)) << 52 | 1ull << 51 |
               (next() & 0xFFFFFFFFu)) | sign());
    }
    for (uint32_t i = 0; i < N / 4; i++)
        polynomials();
    costs();
    put("darith pairs=");
    put_u(pairs);
    put(" polynomials=");
    put_u(polys);
    put(" mismatches=");
    put_u(mismatches);
    put("\n");
    board_exit(mismatches != 0);
    return 0;
}
