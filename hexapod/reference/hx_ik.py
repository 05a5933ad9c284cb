"""Inverse and forward kinematics of one leg (docs/spec.md section 5): mirror of csrc/hx_ik.c."""
import math

from .hx_math import hx_atan2, hx_sincos, is_finite

LMIN_EPS = 1e-6  # m: keeps L > 0 when femur and tibia are equal


def _clamp(v, lo, hi, hit):
    if v < lo:
        return lo, True
    if v > hi:
        return hi, True
    return v, hit


class Geom:
    """hx_ik_geom: leg geometry derived from the parameters."""
    __slots__ = ("lmax", "lmin", "lmax_sq", "lmin_sq", "d_sq", "cb0", "ca0")


def hx_ik_geom_init(par):
    l2, l3 = par.l2, par.l3
    d = l2 - l3 if l2 > l3 else l3 - l2
    g = Geom()
    g.lmax = l2 + l3
    g.lmin = LMIN_EPS if d < LMIN_EPS else d
    g.lmax_sq = g.lmax * g.lmax
    g.lmin_sq = g.lmin * g.lmin
    g.d_sq = d * d
    g.cb0 = l2 * l2 - l3 * l3
    g.ca0 = l2 * l2 + l3 * l3
    return g


def hx_ik_solve(par, g, foot):
    """Joint angles (TC, CTr, FTi) for a foot point in the leg frame, and whether clamped."""
    x, y, z = foot
    hit = False
    if not (is_finite(x) and is_finite(y) and is_finite(z)):  # no target: neutral
        x, y, z = par.neutral_x, par.neutral_y, par.neutral_z
        hit = True
    rr = math.sqrt(x * x + y * y) - par.l1  # horizontal distance from the CTr joint
    l_sq = rr * rr + z * z
    if l_sq > g.lmax_sq:
        f = g.lmax / math.sqrt(l_sq)
        rr *= f
        z *= f
        l_sq = g.lmax_sq
        hit = True
    elif l_sq < g.lmin_sq:
        if l_sq > 0.0:
            f = g.lmin / math.sqrt(l_sq)
            rr *= f
            z *= f
        else:
            z = -g.lmin
        l_sq = g.lmin_sq
        hit = True
    # the femur-tibia-reach triangle of area K: s = 4K (Heron) = 2 l2 L sin(beta)
    # = 2 l2 l3 sin(alpha); cb, ca: the cosines on the same scales
    k16 = (g.lmax_sq - l_sq) * (l_sq - g.d_sq)
    s = math.sqrt(k16 if k16 > 0.0 else 0.0)
    cb = l_sq + g.cb0
    ca = g.ca0 - l_sq
    q0, hit = _clamp(hx_atan2(y, x), par.tc_min, par.tc_max, hit)
    q1, hit = _clamp(hx_atan2(z * cb + rr * s, rr * cb - z * s), par.ctr_min, par.ctr_max, hit)
    q2, hit = _clamp(hx_atan2(-s, -ca), par.fti_min, par.fti_max, hit)  # alpha - pi
    return (q0, q1, q2), hit


def hx_ik(par, foot):
    return hx_ik_solve(par, hx_ik_geom_init(par), foot)


def hx_fk(par, q):
    s0, c0 = hx_sincos(q[0])
    s1, c1 = hx_sincos(q[1])
    s12, c12 = hx_sincos(q[1] + q[2])
    r = par.l1 + par.l2 * c1 + par.l3 * c12
    return (r * c0, r * s0, par.l2 * s1 + par.l3 * s12)
