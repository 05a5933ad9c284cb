"""Terrain sensing and the gait chosen by it (ours; docs/spec.md section 15): mirror of
csrc/hx_terrain.c."""
import math

from ..params import (
    NAV_BACKING,
    NAV_WAVE,
    NLEGS,
    TERRAIN_FIRM,
    TERRAIN_GRASS,
    TERRAIN_GRAVEL,
    TERRAIN_NONE,
    TERRAIN_SLOPE,
)
from .hx_math import angle_ok, is_finite, wrap


def hx_terrain_set_period(st):
    st.tr_k = 0
    st.tr_cycles = 0
    st.tr_n = 0
    st.tr_sp = st.tr_sp2 = 0.0
    st.tr_peak = [0.0] * NLEGS


def hx_terrain_init(st):
    hx_terrain_set_period(st)
    st.tr_last = [0.0] * NLEGS
    st.tr_class = TERRAIN_NONE
    st.tr_seen = TERRAIN_NONE
    st.tr_run = 0
    st.tr_feat = [0.0, 0.0, 0.0]
    st.tr_cmd = [0.0, 0.0, 0.0]
    st.tr_steady = False


def _calm(par, p):
    return {4: par.terrain_calm4, 5: par.terrain_calm5, 6: par.terrain_calm6,
            8: par.terrain_calm8, 9: par.terrain_calm9}.get(p, 0.0)


def classify(par, p, tilt, rock, irr):
    """The class (TERRAIN_*) of a cycle's features walked at period p (C: classify)."""
    calm = _calm(par, p)
    if tilt > par.terrain_tilt or tilt < -par.terrain_tilt:
        return TERRAIN_SLOPE
    if irr > par.terrain_rough:
        return TERRAIN_GRAVEL
    if irr > par.terrain_bumpy:
        return TERRAIN_FIRM
    if calm > 0.0 and rock > par.terrain_soft * calm:
        return TERRAIN_GRASS
    return TERRAIN_FIRM


def _gait_of(par, terrain):
    return {TERRAIN_GRAVEL: par.gait_gravel, TERRAIN_GRASS: par.gait_grass,
            TERRAIN_SLOPE: par.gait_slope}.get(terrain, par.gait_firm)


def _calm_command(st):
    lim = st.par.terrain_turn * st.yaw_lim
    c, c0 = st.cmd_vel, st.tr_cmd
    calm = (abs(c[2]) <= lim and abs(c0[2]) <= lim
            and abs(c[0] - c0[0]) + abs(c[1] - c0[1]) <= lim * st.foot_r)
    st.tr_cmd = list(c)
    return calm


def _cycle_end(st):
    par = st.par
    tilt = rock = irr = 0.0
    n = st.tr_n
    for leg in range(NLEGS):
        peak = st.tr_peak[leg] * st.inv_leg_load
        irr += peak - st.tr_last[leg] if peak > st.tr_last[leg] else st.tr_last[leg] - peak
        st.tr_last[leg] = peak
        st.tr_peak[leg] = 0.0
    irr = irr / float(NLEGS)
    if n > 0:
        tilt = st.tr_sp / float(n)
        v = st.tr_sp2 / float(n) - tilt * tilt
        rock = math.sqrt(v) if v > 0.0 else 0.0
    st.tr_n = 0
    st.tr_sp = st.tr_sp2 = 0.0
    steady = st.tr_steady
    st.tr_steady = _calm_command(st)
    st.tr_cycles += 1
    # the transition, no IMU, or an unsteady command: no class
    if st.tr_cycles <= par.terrain_settle or n == 0 or not steady or not st.tr_steady:
        return 0
    st.tr_feat = [tilt, rock, irr]
    c = classify(par, st.p, tilt, rock, irr)
    st.tr_class = c
    st.tr_run = st.tr_run + 1 if c == st.tr_seen else 1
    st.tr_seen = c
    g = _gait_of(par, c)
    if st.tr_run >= par.terrain_hold and st.nav_state not in (NAV_BACKING, NAV_WAVE) and g != st.p:
        return g
    return 0


def hx_terrain_step(st, force, pitch, swing):
    """At a gait cycle's end the period the sensed ground asks for, else 0."""
    for leg in range(NLEGS):
        f = force[leg]
        if not swing[leg] and is_finite(f) and f > st.tr_peak[leg]:
            st.tr_peak[leg] = f
    if angle_ok(pitch):
        a = wrap(pitch)
        st.tr_sp += a
        st.tr_sp2 += a * a
        st.tr_n += 1
    st.tr_k += 1
    if st.tr_k < st.p * (2 * st.p + 1):
        return 0
    st.tr_k = 0
    return _cycle_end(st)
