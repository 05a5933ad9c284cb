"""The robot's six infrared distance sensors (ours, beyond the paper; docs/spec.md
section 14): one at each leg's TC joint, horizontal in the body frame, pointing outwards
(the front pair turned 45 degrees forwards, the hind pair 45 degrees backwards, so that
something ahead is seen before the body reaches it), each a Sharp GP2Y0A41SK0F read by the
foot-sensor node's 10-bit ADC. The simulation casts ODE rays (hexapod.sim.world); this
module turns a true distance into what the node reports.

The part's output, fitted to its datasheet's curve (2.3 V at 5 cm, 0.4 V at 30 cm):
V = 12.1 / (d_cm + 0.26) from 4 cm on; below 4 cm the output falls again, to 0 at
contact (modelled as a straight line): a very near obstacle reads as a far one, the
part's own trap. The node inverts the fitted curve; a voltage below the 30 cm one is
"nothing in range"."""

import math

import numpy as np

NOTHING = 0xFFFF  # the node's reading with nothing in range
RANGE = (0.04, 0.30)  # m, the part's rated range
RAY_LENGTH = 0.40  # m: beyond the range, so that the curve's tail is modelled
FIT_A, FIT_B = 12.1, 0.26  # V cm, cm: V = FIT_A / (d_cm + FIT_B)
ADC_REF, ADC_MAX = 3.3, 1023  # the node's 10-bit ADC
NOISE_V = 0.010  # V, 1 sigma: about 1 mm at 10 cm, 8 mm at 30 cm
TURN = (math.pi / 4, 0.0, -math.pi / 4)  # front, middle, hind: from outwards to forwards


def volts(d):
    """The part's output (V) for an obstacle at d m (inf: none)."""
    cm = 100.0 * d
    if cm >= 100.0 * RANGE[0]:
        return FIT_A / (cm + FIT_B)
    return max(cm, 0.0) / (100.0 * RANGE[0]) * FIT_A / (100.0 * RANGE[0] + FIT_B)


def reading_mm(d, noise=0.0):
    """What the node reports (uint16 mm; NOTHING) for an obstacle at d m (inf: none),
    with `noise` V added before the ADC."""
    code = min(max(round((volts(d) + noise) / ADC_REF * ADC_MAX), 0), ADC_MAX)
    v = code * ADC_REF / ADC_MAX
    if v < volts(RANGE[1]):
        return NOTHING
    return min(round(10.0 * (FIT_A / v - FIT_B)), NOTHING - 1)


def directions(legs):
    """Each sensor's direction in the body frame (x right, y forward), unit vectors;
    legs: 1 for a right leg, -1 for a left, in leg order (right front first)."""
    return np.array(
        [[s * math.cos(TURN[i % 3]), math.sin(TURN[i % 3]), 0.0] for i, s in enumerate(legs)]
    )


def metres(mm):
    """Readings (mm, NOTHING) as the controller takes them: m, NaN for nothing."""
    a = np.asarray(mm, dtype=float)
    return np.where(a == NOTHING, np.nan, a / 1000.0)
