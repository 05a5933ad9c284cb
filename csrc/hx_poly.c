/* Polynomials by Horner's rule, each step's product and sum rounded (the kernels of
 * hx_math.c). In a file of its own so that the ARM boards can put their own in its place
 * (firmware/boards/common/dpoly.S, the same bits in fewer instructions) with
 * -Wl,--wrap=hx_horner, which reaches calls from other files only. */
#include "hx_math.h"

double hx_horner(const double *c, int n, double v)
{
    double acc = c[n - 1];
    int i;
    for (i = n - 2; i >= 0; i--)
        acc = acc * v + c[i];
    return acc;
}
