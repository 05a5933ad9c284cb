"""Polynomials by Horner's rule: mirror of csrc/hx_poly.c."""


def hx_horner(c, v):
    """c[0] + c[1] v + ... evaluated from the highest power down."""
    acc = c[-1]
    for i in range(len(c) - 2, -1, -1):
        acc = acc * v + c[i]
    return acc
