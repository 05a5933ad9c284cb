"""The joint map: for each of the 19 joints, its servo ID, the servo position at joint
angle 0, the sign, and limits. Stored as a small JSON file; see default()."""

import json
import math
from dataclasses import asdict, dataclass

from ..params import JOINTS, LEGS, NJOINTS, Params
from . import tables


@dataclass(frozen=True)
class Joint:
    """One joint's entry in the joint map."""

    name: str
    servo_id: int
    zero: int  # servo position units at joint angle 0
    sign: int  # +1: servo and joint turn the same way, -1: opposite
    lo: float  # rad, joint limits enforced before anything is sent
    hi: float


@dataclass(frozen=True)
class Calibration:
    """The joint map of all 19 joints, checked on construction (ValueError names the entry)."""

    protocol: int
    joints: tuple

    def __post_init__(self):
        if self.protocol not in tables.TABLES:
            raise ValueError(f"protocol must be 1 or 2, not {self.protocol!r}")
        names = joint_names()
        if len(self.joints) != NJOINTS:
            raise ValueError(f"calibration needs {NJOINTS} joints, has {len(self.joints)}")
        for k, (j, name) in enumerate(zip(self.joints, names)):
            if j.name != name:
                raise ValueError(
                    f"joint {k} is {j.name!r}, expected {name!r} "
                    f"(the joints in the order {', '.join(names)})"
                )
            _check_joint(j, self.table)
        ids = [j.servo_id for j in self.joints]
        if len(set(ids)) != len(ids):
            raise ValueError(f"servo IDs repeat in the calibration: {ids}")

    @property
    def table(self):
        """The servos' control table (RX-28 for protocol 1, XM430 for 2)."""
        return tables.TABLES[self.protocol]

    def to_ticks(self, joints):
        """Servo goal positions for joint angles (rad), clamped to the joint limits and to
        the servo's range. Returns (ticks, number of joints clamped)."""
        out, clamped = [], 0
        for j, q in zip(self.joints, joints):
            if not math.isfinite(q):
                raise ValueError(f"joint {j.name}: target {q!r} is not finite")
            if q < j.lo or q > j.hi:
                clamped += 1
                q = min(max(q, j.lo), j.hi)
            out.append(self.ticks_of(j, q))
        return out, clamped

    def ticks_of(self, joint, q):
        """The position of `joint`'s servo at angle q (rad), within the servo's range only:
        rounded half up, as the firmware does."""
        tab = self.table
        t = math.floor(joint.zero + joint.sign * q * tab.ticks_per_rad() + 0.5)
        return min(max(t, 0), tab.ticks if tab.protocol == 1 else tab.ticks - 1)

    def to_rad(self, ident, ticks):
        """Joint angle (rad) of servo `ident` at position `ticks`."""
        return self.rad_of(self.by_id(ident), ticks)

    def rad_of(self, joint, ticks):
        """The angle (rad) of `joint` when its servo is at position `ticks`."""
        return joint.sign * (ticks - joint.zero) / self.table.ticks_per_rad()

    def by_id(self, ident):
        """The Joint driven by servo `ident` (KeyError if none)."""
        for j in self.joints:
            if j.servo_id == ident:
                return j
        raise KeyError(ident)

    def save(self, path):
        """Write the map as JSON (load() reads it back)."""
        with open(path, "w") as f:
            json.dump(
                {"protocol": self.protocol, "joints": [asdict(j) for j in self.joints]}, f, indent=1
            )

    @classmethod
    def load(cls, path):
        """The calibration in a JSON file; ValueError naming the file and what is wrong."""
        try:
            with open(path) as f:
                d = json.load(f)
        except OSError as e:
            raise ValueError(f"{path}: cannot read it ({e.strerror})") from None
        except (json.JSONDecodeError, UnicodeDecodeError) as e:
            raise ValueError(f"{path}: not JSON ({e})") from None
        try:
            return cls(d["protocol"], tuple(Joint(**j) for j in d["joints"]))
        except (KeyError, TypeError, AttributeError) as e:
            raise ValueError(f"{path}: not a calibration file ({type(e).__name__}: {e})") from None
        except ValueError as e:
            raise ValueError(f"{path}: {e}") from None


def _check_joint(j, tab):
    for field in ("servo_id", "zero", "sign"):
        if type(getattr(j, field)) is not int:
            raise ValueError(
                f"joint {j.name}: {field} must be an integer, not {getattr(j, field)!r}"
            )
    for field in ("lo", "hi"):
        v = getattr(j, field)
        if type(v) not in (int, float) or not math.isfinite(v):
            raise ValueError(f"joint {j.name}: {field} must be a finite number (rad), not {v!r}")
    if j.sign not in (1, -1):
        raise ValueError(f"joint {j.name}: sign must be 1 or -1, not {j.sign}")
    if not j.lo <= j.hi:
        raise ValueError(f"joint {j.name}: limits inverted (lo {j.lo} > hi {j.hi})")
    if not 0 <= j.servo_id <= 252 or j.servo_id == tables.NODE_ID:
        raise ValueError(
            f"joint {j.name}: servo ID {j.servo_id} must be in 0..252 and not "
            f"{tables.NODE_ID} (the foot-sensor node)"
        )
    if not 0 <= j.zero <= tab.ticks:
        raise ValueError(f"joint {j.name}: zero {j.zero} outside the servo's 0..{tab.ticks}")


def joint_names():
    """The 19 joint names in output order: RF.TC, RF.CTr, RF.FTi, ..., backbone."""
    return [f"{leg}.{JOINTS[j]}" for leg in LEGS for j in range(3)] + ["backbone"]


def default(protocol, params=None):
    """IDs 3 i + j + 1 and 19, zero at the servo's centre, all signs +1, the parameter
    set's joint limits: a starting point to edit for a real robot."""
    p = params if params is not None else Params()
    lims = [(p.tc_min, p.tc_max), (p.ctr_min, p.ctr_max), (p.fti_min, p.fti_max)]
    centre = tables.TABLES[protocol].centre
    names = joint_names()
    joints = [
        Joint(names[3 * i + j], 3 * i + j + 1, centre, 1, *lims[j])
        for i in range(len(LEGS))
        for j in range(3)
    ]
    joints.append(Joint(names[-1], 19, centre, 1, -0.5, 0.5))
    return Calibration(protocol, tuple(joints))
