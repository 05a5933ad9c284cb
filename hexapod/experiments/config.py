"""A run of a sweep as plain data: a config is a dict of grid keys (docs/cli.md, "Sweeps")
to numbers and strings, which `run_config` turns into a walk and its metrics in whatever
process runs it (a Dask worker: ODE is loaded there, nothing ctypes crosses a process).

Keys: the walk's `period`, `seconds`, `terrain` (flat, rough, smooth), `seed` (the
terrain's), `controller` (host, bus, firmware), `cell`, `max_height`, `start_patch` (the
terrain's shape), a velocity command `vx`, `vy` (m/s), `yaw_rate_deg_s`; a `route`
("X:Y;X:Y", m: the navigator's, docs/spec.md section 14), `pose_fix_s`,
`known_obstacles` (the terrain's obstacles given as a map) and
`pose_stride` ("X:Y": Params.pose_stride_x and _y together); `power_guard`
(docs/power.md); `body` (paper,
heading, level, both: the body-level feedback's switches, ours); any `Params` field by
name (`feedback`, `r_fast`...);
any `SimConfig` field by name, its ODE seed as `sim_seed`; and `inject` (`none` or
`ode-abort`: ODE's own abort at the start of the run, to check that a sweep survives one).
"""

import hashlib
import json
import math
from dataclasses import fields

from ..params import Model, Params, SwingProfile
from ..sim.terrain import KINDS
from ..sim.world import SimConfig
from ..walks import CONTROLLERS

INJECT = ("none", "ode-abort")
# the gait by the true ground under the body (an oracle): the paper's hand schedule
GROUND_GAITS = ("paper",)
# body-level feedback (docs/spec.md section 11): heading_hold, level
BODY = {
    "paper": (False, False),
    "heading": (True, False),
    "level": (False, True),
    "both": (True, True),
}
WALK = {
    "period": int,
    "seconds": float,
    "terrain": str,
    "seed": int,
    "vx": float,
    "vy": float,
    "yaw_rate_deg_s": float,
    "controller": str,
    "inject": str,
    "body": str,
    "route": str,
    "pose_fix_s": float,
    "pose_stride": str,
    "power_guard": bool,
    "ground_gaits": str,
    "end_with_route": bool,
    "known_obstacles": bool,
}
TERRAIN = {
    "cell": float,
    "max_height": float,
    "start_patch": float,
    "wall_y": float,
    "obstacles": int,
    "slope_deg": float,
}
_TYPES = {"int": int, "float": float, "str": str, "bool": bool}
PARAMS = {f.name: f.type for f in fields(Params)}
SIM = {
    ("sim_seed" if f.name == "seed" else f.name): _TYPES.get(str(f.type), f.type)
    for f in fields(SimConfig)
}
KEYS = {**WALK, **TERRAIN, **PARAMS, **SIM}
DEFAULTS = {"period": 4, "seconds": 20.0, "terrain": "flat", "seed": 0}
TRUE, FALSE = ("1", "true", "on", "yes"), ("0", "false", "off", "no")


def coerce_value(key, value):
    """value (a string from the command line, or a number) as the key's type; ValueError
    naming the key."""
    if key not in KEYS:
        raise ValueError(
            f"unknown key {key!r}: a walk key ({', '.join(WALK)}), a terrain "
            f"key ({', '.join(TERRAIN)}), a Params or a SimConfig field"
        )
    kind = KEYS[key]
    text = str(value).strip().lower()
    try:
        if kind is bool:
            if text not in TRUE + FALSE:
                raise ValueError
            return text in TRUE
        if kind in (Model, SwingProfile):
            return int(kind[text.upper()] if text.isalpha() else kind(int(text)))
        if kind is int:
            f = float(value)
            if f != int(f):
                raise ValueError
            return int(f)
        if kind is float:
            f = float(value)
            if not math.isfinite(f):
                raise ValueError
            return f
        return text
    except (ValueError, KeyError, TypeError):
        raise ValueError(
            f"{key}={value!r}: not a valid {getattr(kind, '__name__', kind)}"
        ) from None


def normalized_config(config):
    """The config with every value of its key's type and the walk defaults filled in:
    one spelling per run, so that its config_key() is stable."""
    out = dict(DEFAULTS)
    out.update({k: coerce_value(k, v) for k, v in config.items()})
    if out["terrain"] not in KINDS:
        raise ValueError(f"terrain={out['terrain']!r}: one of {', '.join(KINDS)}")
    if out.get("controller", "host") not in CONTROLLERS:
        raise ValueError(f"controller={out['controller']!r}: one of {', '.join(CONTROLLERS)}")
    if out.get("ground_gaits", "paper") not in GROUND_GAITS:
        raise ValueError(f"ground_gaits={out['ground_gaits']!r}: one of {', '.join(GROUND_GAITS)}")
    if out.get("inject", "none") not in INJECT:
        raise ValueError(f"inject={out['inject']!r}: one of {', '.join(INJECT)}")
    if "route" in out:  # one spelling: the parsed numbers
        from ..walks import parse_route

        try:
            points = parse_route(str(out["route"]))
        except ValueError as e:
            raise ValueError(f"route={out['route']!r}: {e}") from None
        out["route"] = ";".join(f"{x!r}:{y!r}" for x, y in points)
    if "pose_stride" in out:  # one spelling: the two numbers
        if "pose_stride_x" in out or "pose_stride_y" in out:
            raise ValueError("pose_stride sets pose_stride_x and _y: give one or the other")
        out["pose_stride"] = ":".join(f"{v!r}" for v in pose_stride(out["pose_stride"]))
    if "body" in out:
        if out["body"] not in BODY:
            raise ValueError(f"body={out['body']!r}: one of {', '.join(BODY)}")
        if "heading_hold" in out or "level" in out:
            raise ValueError("body sets heading_hold and level: give one or the other")
    return out


def pose_stride(text):
    """pose_stride's "X:Y" as two floats; ValueError naming the key."""
    try:
        x, y = (float(v) for v in str(text).split(":"))
    except ValueError:
        raise ValueError(f"pose_stride={text!r}: X:Y expected") from None
    return x, y


def config_key(config):
    """A run's identity: a hash of its normalized config (the sweep's resume key)."""
    text = json.dumps(normalized_config(config), sort_keys=True)
    return hashlib.sha256(text.encode()).hexdigest()[:16]


def walk_from_config(config):
    """The Walk a config describes."""
    from ..sim.regions import PAPER_GAITS
    from ..sim.terrain import Terrain
    from ..walks import MIN_MEASURED_S, Walk, parse_route

    c = normalized_config(config)
    if c["seconds"] < MIN_MEASURED_S:
        raise ValueError(
            f"seconds {c['seconds']:g}: a sweep's walks last at least {MIN_MEASURED_S:g} s "
            "(their metrics leave out the first 1.5 s)"
        )
    terrain = Terrain(c["terrain"], c["seed"], **{k: c[k] for k in TERRAIN if k in c})
    params = Params(**{k: c[k] for k in PARAMS if k in c})
    if "body" in c:
        hold, level = BODY[c["body"]]
        params = params.replace(heading_hold=hold, level=level)
    if "pose_stride" in c:
        x, y = pose_stride(c["pose_stride"])
        params = params.replace(pose_stride_x=x, pose_stride_y=y)
    sim = SimConfig(**{("seed" if k == "sim_seed" else k): c[k] for k in SIM if k in c})
    command = None
    if any(k in c for k in ("vx", "vy", "yaw_rate_deg_s")):
        command = (c.get("vx", 0.0), c.get("vy", 0.0), math.radians(c.get("yaw_rate_deg_s", 0.0)))
    return Walk(
        period=c["period"],
        seconds=c["seconds"],
        terrain=terrain,
        params=params,
        config=sim,
        command=command,
        controller=c.get("controller", "host"),
        route=parse_route(c["route"]) if "route" in c else None,
        pose_fix_s=c.get("pose_fix_s"),
        power_guard=c.get("power_guard", False),
        ground_gaits=tuple(PAPER_GAITS.items()) if "ground_gaits" in c else None,
        end_with_route=c.get("end_with_route", False),
        known_obstacles=c.get("known_obstacles", False),
    )


def run_config(config, message_log=None):
    """The metrics of one run (a Dask task): the walk is built and simulated here.
    message_log: a file that gets ODE's messages, read by the sweep if the run dies."""
    from ..sim import ode
    from ..walks import run_walk

    w = walk_from_config(config)
    ode.message_log = message_log
    if config.get("inject") == "ode-abort":
        ode.lib().dDebug(0, b"injected abort (inject=ode-abort)")  # ODE aborts the process
    return run_walk(w)[1]
