"""The parameter set: controller constants and robot model (docs/spec.md, sections 2-7).

Mirrors `hx_params` in csrc/hx.h field for field and in the same order;
tests/test_params.py proves the C defaults equal these.
"""

import math
import operator
from dataclasses import asdict, dataclass, field, fields, replace
from enum import IntEnum

LEGS = ("RF", "RM", "RH", "LF", "LM", "LH")
NLEGS = len(LEGS)
JOINTS = ("TC", "CTr", "FTi")
NJOINTS = 19  # 18 leg joints + backbone
PMAX = 12
DELAY_LEN = 127
MAX_LENGTH = 10.0  # m (hx_params_check)
MAX_DT = 1.0  # s (hx_params_check)
MAX_SPEED = 10.0  # m/s and rad/s: a command component beyond it is clamped (hx_set_command)
MAX_GAIN = 1000.0  # the largest body-feedback gain or limit (hx_params_check)
MAX_POSITION = 1.0e6  # m: the largest pose fix or waypoint coordinate
ROUTE_MAX = 16  # waypoints in a route (hx_set_route)
MAP_MAX = 32  # points of the avoidance's map (hx_set_obstacles)
# the body-feedback and navigator fields bounded to [0, MAX_GAIN]
BODY_GAINS = (
    "heading_gain",
    "heading_max",
    "level_kp",
    "level_ki",
    "level_deadband",
    "level_i_max",
    "level_tau",
    "level_max",
    "level_rate",
    "incline_tau",
    "incline_max",
    "terrain_tilt",
    "terrain_rough",
    "terrain_bumpy",
    "terrain_soft",
    "terrain_calm4",
    "terrain_calm5",
    "terrain_calm6",
    "terrain_calm8",
    "terrain_calm9",
    "terrain_turn",
    "nav_lookahead",
    "nav_arrive",
    "nav_slow",
    "nav_speed",
    "nav_turn",
    "nav_turn_max",
    "nav_heading_full",
    "stall_window",
    "stall_progress",
    "stall_turn_s",
    "stall_back",
    "avoid_near",
    "avoid_clear",
    "avoid_stop",
    "avoid_turn",
    "avoid_radius",
    "avoid_look",
)

FLAG_IK_CLAMPED, FLAG_SENSOR_REJECTED, FLAG_CPG_RESTART, FLAG_CMD_SATURATED = 1, 2, 4, 8
FLAG_IMU_REJECTED, FLAG_WAYPOINT, FLAG_STALL, FLAG_AVOID = 16, 32, 64, 128
# the navigator's states (docs/spec.md section 14)
NAV_OFF, NAV_GOING, NAV_ARRIVED, NAV_BACKING, NAV_WAVE, NAV_GAVE_UP = range(6)
# the ground the auto gait senses (csrc/hx_terrain.c), and names for each
TERRAIN_NONE, TERRAIN_FIRM, TERRAIN_GRAVEL, TERRAIN_GRASS, TERRAIN_SLOPE = range(5)
TERRAIN_NAMES = ("none", "firm", "gravel", "grass", "slope")
FB_NONE, FB_S1, FB_S2, FB_S3, FB_S4 = range(5)

GAITS = {"tripod": 4, "tetrapod": 5, "transition": 6, "wave-fast": 8, "wave-slow": 9}
GAIT_NAMES = {p: name for name, p in GAITS.items()}


class Model(IntEnum):
    """How joint targets are made: inverse kinematics, or the paper's forward model."""

    IK = 0
    FORWARD = 1


class SwingProfile(IntEnum):
    """The swing's height profile: the paper's tent (eq. 8) or a semicircle."""

    TENT = 0
    SEMICIRCLE = 1


MODEL_IK, MODEL_FORWARD = Model.IK, Model.FORWARD
SWING_TENT, SWING_SEMICIRCLE = SwingProfile.TENT, SwingProfile.SEMICIRCLE


def _p(default, unit, doc):
    """A parameter: its default, unit ("" for none) and meaning (Params.describe())."""
    return field(default=default, metadata={"unit": unit, "doc": doc})


@dataclass(frozen=True)
class Params:
    """One parameter set: controller constants and robot model, field for field the C
    struct `hx_params` (docs/spec.md; `Params.describe()` lists units and meanings)."""

    dt: float = _p(0.02, "s", "control step")
    # chaos-control CPG (docs/spec.md section 2)
    w11: float = _p(-22.0, "", "CPG weight, neuron 1 to itself")
    w12: float = _p(5.9, "", "CPG weight, neuron 2 to 1")
    w21: float = _p(-6.6, "", "CPG weight, neuron 1 to 2")
    w22: float = _p(0.0, "", "CPG weight, neuron 2 to itself")
    theta1: float = _p(-3.4, "", "CPG bias, neuron 1")
    theta2: float = _p(3.8, "", "CPG bias, neuron 2")
    cpg_rate: float = _p(0.05, "", "adaption rate lambda of the control gain mu")
    mu_init: float = _p(-1.0, "", "control gain mu after a (re)start; must be < 0")
    # post-processing and delay line (section 3)
    hyst_gain: float = _p(8.0, "", "hysteresis input gain: u = gain (x1 - offset)")
    hyst_offset: float = _p(0.5, "", "hysteresis input offset")
    hyst_self: float = _p(1.1, "", "hysteresis self-connection")
    hyst_steep: float = _p(5.0, "", "steepness of the latch's tanh")
    latch_reset: bool = _p(
        False,
        "",
        "jump the integrator to -1/+1 when the latch flips "
        "(the published variant; off: docs/controller.md)",
    )
    tau: int = _p(18, "steps", "delay between neighbouring legs on one side")
    tau_l: int = _p(90, "steps", "delay between the two sides")
    # trajectory (section 4)
    stride: float = _p(0.10, "m", "step length: the foot swings stride/2 each side of neutral")
    lift: float = _p(0.05, "m", "swing height")
    swing_profile: SwingProfile = _p(SwingProfile.TENT, "", "swing height profile")
    # kinematics (section 5)
    model: Model = _p(Model.IK, "", "inverse kinematics, or the forward-model baseline")
    l1: float = _p(0.05, "m", "coxa length (TC to CTr)")
    l2: float = _p(0.08, "m", "femur length (CTr to FTi)")
    l3: float = _p(0.12, "m", "tibia length (FTi to the foot's contact point)")
    neutral_x: float = _p(0.13, "m", "neutral foot, leg frame x (away from the body)")
    neutral_y: float = _p(0.0, "m", "neutral foot, leg frame y (forward)")
    neutral_z: float = _p(-0.10, "m", "neutral foot, leg frame z (up)")
    tc_min: float = _p(-1.2, "rad", "TC joint lower limit")
    tc_max: float = _p(1.2, "rad", "TC joint upper limit")
    ctr_min: float = _p(-1.5, "rad", "CTr joint lower limit")
    ctr_max: float = _p(1.5, "rad", "CTr joint upper limit")
    fti_min: float = _p(-2.8, "rad", "FTi joint lower limit")
    fti_max: float = _p(0.0, "rad", "FTi joint upper limit")
    fwd_k1: float = _p(0.37, "rad", "forward model: TC = k1 s")
    fwd_k2: float = _p(0.6, "rad", "forward model: CTr = CTr0 + k2 (tz + dz)")
    # contact-force feedback (section 6)
    feedback: bool = _p(True, "", "contact-force feedback on")
    f_low: float = _p(0.3, "leg loads", "F_L: at or below it a foot has no ground (S1)")
    f_high: float = _p(0.6, "leg loads", "F_H: at or above it a foot is overloaded (S3)")
    # the paper says 0.3 / 0.1; tuned in the simulation, see docs/simulation.md
    r_fast: float = _p(0.06, "lifts/step", "R_FAST: fast depression rate")
    r_slow: float = _p(0.02, "lifts/step", "R_SLOW: slow elevation/depression rate")
    d_pre: float = _p(0.0, "lifts", "D_PRE: the predefined depression")
    dz_min: float = _p(-0.5, "lifts", "lowest feedback offset")
    dz_max: float = _p(0.5, "lifts", "highest feedback offset")
    gravity: float = _p(9.81, "m/s^2", "gravity (for the static leg load)")
    # robot model (section 7)
    body_length: float = _p(0.36, "m", "body length (both halves)")
    body_width: float = _p(0.14, "m", "body width")
    body_height: float = _p(0.05, "m", "body height")
    body_mass: float = _p(1.6, "kg", "body mass (both halves)")
    hip_x: float = _p(0.07, "m", "TC joints at x = +-hip_x")
    hip_y: float = _p(0.15, "m", "TC joints at y = +hip_y (front), 0, -hip_y (hind)")
    coxa_mass: float = _p(0.04, "kg", "coxa mass")
    femur_mass: float = _p(0.07, "kg", "femur mass")
    tibia_mass: float = _p(0.05, "kg", "tibia mass")
    foot_mass: float = _p(0.01, "kg", "foot mass")
    servo_torque: float = _p(2.5, "N m", "servo torque limit")
    servo_speed: float = _p(6.0, "rad/s", "servo speed limit")
    servo_range: float = _p(math.radians(300.0), "rad", "servo range over servo_steps")
    servo_steps: int = _p(1024, "", "servo position steps over servo_range")
    foot_k: float = _p(1500.0, "N/m", "foot sensor spring stiffness")
    foot_c: float = _p(20.0, "N s/m", "foot sensor spring damping")
    foot_travel: float = _p(0.01, "m", "foot sensor travel (not modelled as a stop)")
    # body-level feedback: ours, beyond the paper, off by default (section 11)
    heading_hold: bool = _p(False, "", "hold the IMU heading through the yaw-rate command")
    heading_gain: float = _p(
        16.0,
        "1/rad",
        "heading hold: yaw-rate correction per rad of error, in units of the gait's yaw-rate limit",
    )
    heading_max: float = _p(
        0.4,
        "",
        "heading hold: the largest correction, in units of the gait's yaw-rate limit; "
        "also the share of the legs' reach kept for it (the stride gets the rest)",
    )
    level: bool = _p(False, "", "level the body from the IMU roll and pitch")
    level_kp: float = _p(3.0, "", "levelling P: body tilt corrected per rad of roll/pitch")
    level_ki: float = _p(8.0, "1/s", "levelling I: tilt corrected per rad s")
    level_deadband: float = _p(0.0025, "rad", "levelling: roll and pitch within it are 0")
    level_i_max: float = _p(0.1, "rad", "levelling: integral clamp")
    level_tau: float = _p(0.0, "s", "levelling: low-pass time constant on roll and pitch")
    level_max: float = _p(0.25, "lifts", "levelling: the largest offset of one leg")
    level_rate: float = _p(
        1.0,
        "lifts/step",
        "levelling: the largest change of a stance leg's offset per step (at most 2/W)",
    )
    # inclination posture: ours, beyond the paper, off by default (section 15)
    incline: bool = _p(False, "", "on a slope, shift the body uphill over the feet (posture)")
    incline_tau: float = _p(1.0, "s", "inclination posture: low-pass time constant on the tilt")
    incline_max: float = _p(0.05, "m", "inclination posture: the largest shift each way")
    # the gait by the sensed ground: ours, off by default (section 15, csrc/hx_terrain.c);
    # the thresholds and calm levels fitted by tools/fit_terrain.py on the course in every
    # fixed gait, seeds 101-102 (docs/simulation.md, "Sensing the ground")
    auto_gait: bool = _p(False, "", "choose the gait by the ground sensed each gait cycle")
    terrain_tilt: float = _p(0.12, "rad", "auto gait: a slope beyond this mean pitch")
    terrain_rough: float = _p(0.28, "loads", "auto gait: gravel beyond this irregularity")
    terrain_bumpy: float = _p(0.08, "loads", "auto gait: bumpy firm ground beyond it")
    terrain_soft: float = _p(
        1.1, "", "auto gait: grass where the rocking exceeds this many times calm ground's"
    )
    terrain_calm4: float = _p(0.0031, "rad", "auto gait: pitch rms on calm ground, p = 4")
    terrain_calm5: float = _p(0.0082, "rad", "auto gait: pitch rms on calm ground, p = 5")
    terrain_calm6: float = _p(0.0104, "rad", "auto gait: pitch rms on calm ground, p = 6")
    terrain_calm8: float = _p(0.0062, "rad", "auto gait: pitch rms on calm ground, p = 8")
    terrain_calm9: float = _p(0.0068, "rad", "auto gait: pitch rms on calm ground, p = 9")
    terrain_hold: int = _p(2, "cycles", "auto gait: a class seen so often in a row sets its gait")
    terrain_settle: int = _p(
        2, "cycles", "auto gait: a new period's first cycles, not classified (its transition)"
    )
    terrain_turn: float = _p(
        0.1,
        "",
        "auto gait: only cycles turning, and changing the command, within this "
        "share of the gait's limits are classified",
    )
    gait_firm: int = _p(4, "", "auto gait: the period on firm ground (the paper: tripod)")
    gait_gravel: int = _p(6, "", "auto gait: the period on gravel (the paper: transition)")
    gait_grass: int = _p(5, "", "auto gait: the period on grass (the paper: tetrapod)")
    gait_slope: int = _p(9, "", "auto gait: the period on a slope (the paper: wave)")
    # pose estimate: ours, beyond the paper, off by default (section 14)
    pose: bool = _p(False, "", "estimate the pose: dead reckoning from the feet and the IMU yaw")
    pose_stride_x: float = _p(
        1.0, "", "pose estimate: the share of the commanded stride the ground takes, body x"
    )
    pose_stride_y: float = _p(1.0, "", "pose estimate: the same along body y (forward)")
    # navigator: ours, off by default, needs pose (section 14)
    nav: bool = _p(False, "", "walk the route given to set_route (needs pose)")
    nav_lookahead: float = _p(0.3, "m", "navigator: pure pursuit's look-ahead")
    nav_arrive: float = _p(0.15, "m", "navigator: a waypoint is reached within it")
    nav_slow: float = _p(0.3, "m", "navigator: slower within it of a waypoint (to a quarter)")
    nav_speed: float = _p(0.6, "", "navigator: forward speed, share of the gait's")
    nav_turn: float = _p(
        2.0, "1/rad", "navigator: yaw rate per rad of heading error, in the gait's yaw limits"
    )
    nav_turn_max: float = _p(0.4, "", "navigator: the largest yaw rate, in the gait's yaw limits")
    nav_heading_full: float = _p(
        math.radians(20.0), "rad", "navigator: full speed within it, none beyond 3 times it"
    )
    nav_crab: bool = _p(
        False, "", "navigator: keep the route's first heading, walk any way to the point"
    )
    stall_window: float = _p(
        3.0, "s", "stall: progress judged each time this much full speed has been asked"
    )
    stall_progress: float = _p(0.1, "", "stall: less progress than this share of the way asked")
    stall_turn_s: float = _p(
        6.0, "s", "stall: or the turn at its limit this long, turning less than that share"
    )
    stall_back: float = _p(0.1, "m", "stall recovery: back off this far, backwards and aside")
    stall_tries: int = _p(3, "", "stall recoveries before the navigator gives up and stands")
    # obstacle avoidance by the IR sensors: ours, off by default, needs nav (section 14)
    avoid: bool = _p(False, "", "navigator: turn away from what the IR sensors see (needs nav)")
    avoid_near: float = _p(0.20, "m", "avoidance: a side is near below it")
    avoid_clear: float = _p(0.26, "m", "avoidance: and clear again beyond it")
    avoid_stop: float = _p(0.08, "m", "avoidance: no forward speed at or below it")
    avoid_turn: float = _p(0.4, "", "avoidance: the yaw rate away, in the gait's yaw limits")
    avoid_memory: bool = _p(
        False, "", "avoidance: remember what the IR saw and walk round it (needs avoid)"
    )
    avoid_radius: float = _p(0.32, "m", "avoidance memory: a hit kept this far off the way")
    avoid_look: float = _p(0.5, "m", "avoidance memory: a way is free this far ahead")
    avoid_plan: bool = _p(
        False, "", "avoidance memory: weigh the ways by a plan round what it saw (needs memory)"
    )

    @classmethod
    def describe(cls):
        """One line per field: name, default, unit, meaning."""
        return "\n".join(
            f"{f.name:<14} {f.default!s:>10} {f.metadata['unit']:<11} {f.metadata['doc']}"
            for f in fields(cls)
        )

    @property
    def total_mass(self):
        return self.body_mass + NLEGS * (
            self.coxa_mass + self.femur_mass + self.tibia_mass + self.foot_mass
        )

    @property
    def leg_load(self):
        """Static load of one leg standing on all six, N: the unit of the feedback's F."""
        return self.total_mass * self.gravity / NLEGS

    def replace(self, **changes) -> "Params":
        return replace(self, **changes)

    def as_dict(self) -> dict:
        return asdict(self)

    def validate(self) -> "Params":
        """Raise ValueError naming the first bad field (the C core only says 'invalid')."""
        for f in fields(self):
            v = getattr(self, f.name)
            if f.type in (int, bool, Model, SwingProfile):
                if isinstance(v, float) or not isinstance(v, int):
                    raise ValueError(f"{f.name} must be an int, got {v!r}")
            elif not isinstance(v, (int, float)) or not math.isfinite(v):
                raise ValueError(f"{f.name} must be a finite number, got {v!r}")
        for name in ("dt", "l2", "l3", "gravity", "body_mass"):
            if not getattr(self, name) > 0:
                raise ValueError(f"{name} must be > 0")
        for name in (
            "cpg_rate",
            "hyst_gain",
            "hyst_steep",
            "stride",
            "lift",
            "l1",
            "r_fast",
            "r_slow",
            "coxa_mass",
            "femur_mass",
            "tibia_mass",
            "foot_mass",
            "tau",
            "tau_l",
        ):
            if getattr(self, name) < 0:
                raise ValueError(f"{name} must be >= 0")
        if not self.dt <= MAX_DT:
            raise ValueError(f"dt must be <= {MAX_DT} s")
        if not self.mu_init < 0:
            raise ValueError("mu_init must be < 0 (mu > 0 means the CPG control failed)")
        if self.tau_l + 2 * self.tau > DELAY_LEN - 1:
            raise ValueError(f"tau_l + 2 tau must be <= {DELAY_LEN - 1} (delay line length)")
        for lo, hi in (
            ("tc_min", "tc_max"),
            ("ctr_min", "ctr_max"),
            ("fti_min", "fti_max"),
            ("f_low", "f_high"),
        ):
            if getattr(self, lo) > getattr(self, hi):
                raise ValueError(f"{lo} must be <= {hi}")
        if not self.dz_min <= 0.0 <= self.dz_max:
            raise ValueError("dz_min <= 0 <= dz_max required")
        for name in BODY_GAINS:
            if not 0.0 <= getattr(self, name) <= MAX_GAIN:
                raise ValueError(f"{name} must be in [0, {MAX_GAIN:g}]")
        if self.heading_hold and self.model != MODEL_IK:
            raise ValueError("heading_hold steers: it needs model=Model.IK")
        if self.level and not self.lift > 0:
            raise ValueError("level counts in lifts: it needs lift > 0")
        if self.incline and self.model != MODEL_IK:
            raise ValueError("incline moves the feet's targets: it needs model=Model.IK")
        for name in ("pose_stride_x", "pose_stride_y"):
            if not 0 < getattr(self, name) <= 2:
                raise ValueError(f"{name} must be in (0, 2]")
        if not 0 <= self.stall_tries <= 1000:
            raise ValueError("stall_tries must be in 0..1000")
        for name in ("terrain_hold", "terrain_settle"):
            if not 1 <= getattr(self, name) <= 1000:
                raise ValueError(f"{name} must be in 1..1000")
        for name in ("gait_firm", "gait_gravel", "gait_grass", "gait_slope"):
            if not 1 <= getattr(self, name) <= PMAX:
                raise ValueError(f"{name} must be a period in 1..{PMAX}")
        if self.nav and not (self.pose and self.model == MODEL_IK):
            raise ValueError("nav steers by the pose estimate: it needs pose and model=Model.IK")
        if self.avoid and not self.nav:
            raise ValueError("avoid steers the navigator's command: it needs nav")
        if self.avoid_memory and not self.avoid:
            raise ValueError("avoid_memory is the avoidance's: it needs avoid")
        if self.avoid_plan and not self.avoid_memory:
            raise ValueError("avoid_plan plans round the memory's points: it needs avoid_memory")
        if not self.avoid_stop < self.avoid_near <= self.avoid_clear:
            raise ValueError("avoid_stop < avoid_near <= avoid_clear required")
        for name, allowed in (
            ("latch_reset", (0, 1)),
            ("feedback", (0, 1)),
            ("heading_hold", (0, 1)),
            ("level", (0, 1)),
            ("incline", (0, 1)),
            ("auto_gait", (0, 1)),
            ("pose", (0, 1)),
            ("nav", (0, 1)),
            ("nav_crab", (0, 1)),
            ("avoid", (0, 1)),
            ("avoid_memory", (0, 1)),
            ("avoid_plan", (0, 1)),
            ("model", (MODEL_IK, MODEL_FORWARD)),
            ("swing_profile", (SWING_TENT, SWING_SEMICIRCLE)),
        ):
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
