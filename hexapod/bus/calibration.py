"""The joint map: for each of the 19 joints, its servo ID, the servo position at joint
angle 0, the sign, and limits. Stored as a small JSON file; see default()."""
import json
import math
from dataclasses import asdict, dataclass

from ..params import JOINTS, LEGS, NJOINTS, Params
from . import tables as T


@dataclass(frozen=True)
class Joint:
    name: str
    servo_id: int
    zero: int        # servo position units at joint angle 0
    sign: int        # +1: servo and joint turn the same way, -1: opposite
    lo: float        # rad, joint limits enforced before anything is sent
    hi: float


@dataclass(frozen=True)
class Calibration:
    protocol: int
    joints: tuple

    def __post_init__(self):
        if len(self.joints) != NJOINTS:
            raise ValueError(f"calibration needs {NJOINTS} joints, has {len(self.joints)}")
        ids = [j.servo_id for j in self.joints]
        if len(set(ids)) != len(ids):
            raise ValueError(f"servo IDs repeat in the calibration: {ids}")
        for j in self.joints:
            if j.sign not in (1, -1) or not j.lo <= j.hi or not 0 <= j.servo_id <= 252:
                raise ValueError(f"bad calibration entry {j}")

    @property
    def table(self):
        return T.TABLES[self.protocol]

    def to_ticks(self, joints):
        """Servo goal positions for joint angles (rad), clamped to the joint limits and to
        the servo's range. Returns (ticks, number of joints clamped)."""
        tab, out, clamped = self.table, [], 0
        k = tab.ticks_per_rad()
        for j, q in zip(self.joints, joints):
            if not math.isfinite(q):
                raise ValueError(f"joint {j.name}: target {q!r} is not finite")
            if q < j.lo or q > j.hi:
                clamped += 1
                q = min(max(q, j.lo), j.hi)
            t = int(round(j.zero + j.sign * q * k))
            out.append(min(max(t, 0), tab.ticks if tab.protocol == 1 else tab.ticks - 1))
        return out, clamped

    def to_rad(self, ident, ticks):
        j = self.by_id(ident)
        return j.sign * (ticks - j.zero) / self.table.ticks_per_rad()

    def by_id(self, ident):
        for j in self.joints:
            if j.servo_id == ident:
                return j
        raise KeyError(ident)

    def save(self, path):
        with open(path, "w") as f:
            json.dump({"protocol": self.protocol, "joints": [asdict(j) for j in self.joints]},
                      f, indent=1)

    @classmethod
    def load(cls, path):
        with open(path) as f:
            d = json.load(f)
        try:
            return cls(d["protocol"], tuple(Joint(**j) for j in d["joints"]))
        except (KeyError, TypeError) as e:
            raise ValueError(f"{path}: not a calibration file ({e})") from None


def default(protocol, params=None):
    """IDs 3 i + j + 1 and 19, zero at the servo's centre, all signs +1, the parameter
    set's joint limits: a starting point to edit for a real robot."""
    p = params if params is not None else Params()
    lims = [(p.tc_min, p.tc_max), (p.ctr_min, p.ctr_max), (p.fti_min, p.fti_max)]
    centre = T.TABLES[protocol].centre
    joints = [Joint(f"{leg}.{JOINTS[j]}", 3 * i + j + 1, centre, 1, *lims[j])
              for i, leg in enumerate(LEGS) for j in range(3)]
    joints.append(Joint("backbone", 19, centre, 1, -0.5, 0.5))
    return Calibration(protocol, tuple(joints))
