"""The parameter set: controller constants and robot model (docs/spec.md, sections 2-7).

Mirrors `hx_params` in csrc/hx.h field for field and in the same order;
tests/test_params.py proves the C defaults equal these.
"""
from dataclasses import asdict, dataclass, fields, replace
import math
import operator

LEGS = ("RF", "RM", "RH", "LF", "LM", "LH")
NLEGS = len(LEGS)
JOINTS = ("TC", "CTr", "FTi")
NJOINTS = 19  # 18 leg joints + backbone
PMAX = 12
DELAY_LEN = 127
MAX_LENGTH = 10.0  # m (hx_params_check)

MODEL_IK, MODEL_FORWARD = 0, 1
SWING_TENT, SWING_SEMICIRCLE = 0, 1
FLAG_IK_CLAMPED, FLAG_SENSOR_REJECTED, FLAG_CPG_RESTART = 1, 2, 4
FB_NONE, FB_S1, FB_S2, FB_S3, FB_S4 = range(5)

GAITS = {"tripod": 4, "tetrapod": 5, "transition": 6, "wave-fast": 8, "wave-slow": 9}


@dataclass(frozen=True)
class Params:
    dt: float = 0.02
    # chaos-control CPG
    w11: float = -22.0
    w12: float = 5.9
    w21: float = -6.6
    w22: float = 0.0
    theta1: float = -3.4
    theta2: float = 3.8
    cpg_rate: float = 0.05
    mu_init: float = -1.0
    # post-processing and delay line
    hyst_gain: float = 8.0
    hyst_offset: float = 0.5
    hyst_self: float = 1.1
    hyst_steep: float = 5.0
    latch_reset: int = 0
    tau: int = 18
    tau_l: int = 90
    # trajectory
    stride: float = 0.10
    lift: float = 0.05
    swing_profile: int = SWING_TENT
    # kinematics
    model: int = MODEL_IK
    l1: float = 0.05
    l2: float = 0.08
    l3: float = 0.12
    neutral_x: float = 0.13
    neutral_y: float = 0.0
    neutral_z: float = -0.10
    tc_min: float = -1.2
    tc_max: float = 1.2
    ctr_min: float = -1.5
    ctr_max: float = 1.5
    fti_min: float = -2.8
    fti_max: float = 0.0
    fwd_k1: float = 0.37
    fwd_k2: float = 0.6
    # contact-force feedback
    feedback: int = 1
    f_low: float = 0.3
    f_high: float = 0.6
    r_fast: float = 0.06   # the paper says 0.3 / 0.1; tuned in the simulation,
    r_slow: float = 0.02   # see docs/simulation.md
    d_pre: float = 0.0
    dz_min: float = -0.5
    dz_max: float = 0.5
    gravity: float = 9.81
    # robot model (docs/spec.md section 7)
    body_length: float = 0.36
    body_width: float = 0.14
    body_height: float = 0.05
    body_mass: float = 1.6
    hip_x: float = 0.07
    hip_y: float = 0.15
    coxa_mass: float = 0.04
    femur_mass: float = 0.07
    tibia_mass: float = 0.05
    foot_mass: float = 0.01
    servo_torque: float = 2.5
    servo_speed: float = 6.0
    servo_range: float = math.radians(300.0)
    servo_steps: int = 1024
    foot_k: float = 1500.0
    foot_c: float = 20.0
    foot_travel: float = 0.01

    @property
    def total_mass(self):
        return self.body_mass + NLEGS * (
            self.coxa_mass + self.femur_mass + self.tibia_mass + self.foot_mass)

    @property
    def leg_load(self):
        """Static load of one leg standing on all six, N: the unit of the feedback's F."""
        return self.total_mass * self.gravity / NLEGS

    def replace(self, **changes):
        return replace(self, **changes)

    def as_dict(self):
        return asdict(self)

    def validate(self):
        """Raise ValueError naming the first bad field (the C core only says 'invalid')."""
        for f in fields(self):
            v = getattr(self, f.name)
            if f.type is int:
                if isinstance(v, float) or not isinstance(v, int):
                    raise ValueError(f"{f.name} must be an int, got {v!r}")
            elif not isinstance(v, (int, float)) or not math.isfinite(v):
                raise ValueError(f"{f.name} must be a finite number, got {v!r}")
        for name in ("dt", "l2", "l3", "gravity", "body_mass"):
            if not getattr(self, name) > 0:
                raise ValueError(f"{name} must be > 0")
        for name in ("cpg_rate", "hyst_gain", "hyst_steep", "stride", "lift", "l1", "r_fast",
                     "r_slow", "coxa_mass", "femur_mass", "tibia_mass", "foot_mass",
                     "tau", "tau_l"):
            if getattr(self, name) < 0:
                raise ValueError(f"{name} must be >= 0")
        if not self.mu_init < 0:
            raise ValueError("mu_init must be < 0 (mu > 0 means the CPG control failed)")
        if self.tau_l + 2 * self.tau > DELAY_LEN - 1:
            raise ValueError(f"tau_l + 2 tau must be <= {DELAY_LEN - 1} (delay line length)")
        for lo, hi in (("tc_min", "tc_max"), ("ctr_min", "ctr_max"), ("fti_min", "fti_max"),
                       ("f_low", "f_high")):
            if getattr(self, lo) > getattr(self, hi):
                raise ValueError(f"{lo} must be <= {hi}")
        if not self.dz_min <= 0.0 <= self.dz_max:
            raise ValueError("dz_min <= 0 <= dz_max required")
        for name, allowed in (("latch_reset", (0, 1)), ("feedback", (0, 1)),
                              ("model", (MODEL_IK, MODEL_FORWARD)),
                              ("swing_profile", (SWING_TENT, SWING_SEMICIRCLE))):
            if getattr(self, name) not in allowed:
                raise ValueError(f"{name} must be one of {allowed}")
        return self


def check_period(p):
    """The CPG period as an int in 1..PMAX, or ValueError."""
    if isinstance(p, bool):
        raise ValueError(f"period must be an integer, got {p!r}")
    try:
        p = operator.index(p)
    except TypeError:
        raise ValueError(f"period must be an integer, got {p!r}") from None
    if not 1 <= p <= PMAX:
        raise ValueError(f"period must be in 1..{PMAX}, got {p}")
    return p
