"""Foot trajectory (paper 2.3, eqs 6-8; docs/spec.md section 4): mirror of csrc/hx_traj.c."""
import math

from ..params import SWING_SEMICIRCLE


def hx_traj(par, s, swing):
    """Normalised (ty, tz): ty = s, tz lifts the foot in swing."""
    if not swing:
        tz = 0.0
    elif par.swing_profile == SWING_SEMICIRCLE:
        tz = math.sqrt(1.0 - s * s) if s * s < 1.0 else 0.0
    else:
        tz = s + 1.0 if s <= 0.0 else 1.0 - s
    return s, tz
