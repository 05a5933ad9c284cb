/* The soft-float comparisons the compiler calls for doubles on the ARM boards
 * (__aeabi_dcmpeq/lt/le/ge/gt, the run-time ABI's), on the bit patterns. A comparison's
 * result is exact, so these give what libgcc's give for every pair; they cost about 24
 * instructions a call where libgcc's, through its three-way compare and flags, cost 37
 * (bench/firmware.py's profile: some 350 comparisons a step with every feature on).
 * Defined here, the linker takes them before libgcc's. tests/test_dcmp.py holds them to
 * the host's comparisons. */
#include <stdint.h>

#define MAG 0x7FFFFFFFFFFFFFFFull
#define INF_BITS 0x7FF0000000000000ull

static uint64_t bits(double x)
{
    union { double d; uint64_t u; } v;
    v.d = x;
    return v.u;
}

/* doubles in order as signed integers: -0 and +0 both 0 */
static int64_t key(uint64_t u) { return u >> 63 ? -(int64_t)(u & MAG) : (int64_t)u; }

/* either is a NaN: every comparison but != is false */
static int unordered(uint64_t a, uint64_t b)
{
    return (a & MAG) > INF_BITS || (b & MAG) > INF_BITS;
}

int __aeabi_dcmpeq(double a, double b);
int __aeabi_dcmplt(double a, double b);
int __aeabi_dcmple(double a, double b);
int __aeabi_dcmpge(double a, double b);
int __aeabi_dcmpgt(double a, double b);

int __aeabi_dcmpeq(double a, double b)
{
    uint64_t x = bits(a), y = bits(b);
    return !unordered(x, y) && key(x) == key(y);
}

int __aeabi_dcmplt(double a, double b)
{
    uint64_t x = bits(a), y = bits(b);
    return !unordered(x, y) && key(x) < key(y);
}

int __aeabi_dcmple(double a, double b)
{
    uint64_t x = bits(a), y = bits(b);
    return !unordered(x, y) && key(x) <= key(y);
}

int __aeabi_dcmpge(double a, double b) { return __aeabi_dcmple(b, a); }

int __aeabi_dcmpgt(double a, double b) { return __aeabi_dcmplt(b, a); }
