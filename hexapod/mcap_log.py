"""A run's log as MCAP (mcap.dev; docs/logs.md), the container Foxglove, Lichtblick, Rerun
and PlotJuggler open: JSON messages, each channel with a JSON schema, zstd chunks.

The log's arrays (hexapod.loop.control_loop) go on topics by subject, one message per
control step whose fields are the log's keys (so `/joints.joints_target[3]` plots a
joint). JSON has no NaN or infinity: those are the strings "NaN", "Infinity",
"-Infinity", as protobuf's JSON mapping writes them, and each channel's metadata records
its fields' dtypes and shapes, so that read_log gives back the arrays bit for bit.
Callers add Foxglove's well-known messages (transforms, the scene) with `write`.
"""

from __future__ import annotations

import json
from typing import Any

import numpy as np
from mcap.reader import make_reader
from mcap.writer import CompressionType, Writer

from .loop import jsonable

# the log's keys by topic; a key not named here goes to OTHER
TOPICS = {
    "/step": ("t", "period", "flags"),
    "/joints": ("joints_target", "joints_measured"),
    "/feet": ("forces", "swing", "fb_state", "dz", "dz_level", "foot_target"),
    "/imu": ("rpy",),
    "/cpg": ("cpg", "signal"),
    "/body_feedback": ("yaw_correction",),
    "/command": ("command",),
    "/navigation": ("pose", "waypoint", "nav_state"),
    "/ir": ("ir",),
    "/truth": ("body", "feet", "skeleton", "halves", "ir_true", "collision"),
    "/power": (
        "battery",
        "servo_v",
        "servo_reset",
        "power_state",
        "servo_restored",
        "servo_lost",
    ),
}
OTHER = "/other"
LOG_SCHEMA = "hexapod.LogStep"


def _time():
    return {
        "type": "object",
        "properties": {"sec": {"type": "integer"}, "nsec": {"type": "integer"}},
    }


def _xyz(*names):
    return {"type": "object", "properties": {n: {"type": "number"} for n in names}}


_POSE = {
    "type": "object",
    "properties": {"position": _xyz("x", "y", "z"), "orientation": _xyz("x", "y", "z", "w")},
}
_COLOR = _xyz("r", "g", "b", "a")


def _primitive(**fields):
    return {"type": "object", "properties": {"pose": _POSE, "color": _COLOR, **fields}}


def _array(items):
    return {"type": "array", "items": items}


# Foxglove's well-known schemas (the fields of its documentation), those the logs use
FOXGLOVE = {
    "foxglove.FrameTransforms": {
        "type": "object",
        "properties": {
            "transforms": _array(
                {
                    "type": "object",
                    "properties": {
                        "timestamp": _time(),
                        "parent_frame_id": {"type": "string"},
                        "child_frame_id": {"type": "string"},
                        "translation": _xyz("x", "y", "z"),
                        "rotation": _xyz("x", "y", "z", "w"),
                    },
                }
            )
        },
    },
    "foxglove.PoseInFrame": {
        "type": "object",
        "properties": {"timestamp": _time(), "frame_id": {"type": "string"}, "pose": _POSE},
    },
    "foxglove.SceneUpdate": {
        "type": "object",
        "properties": {
            "deletions": _array({"type": "object"}),
            "entities": _array(
                {
                    "type": "object",
                    "properties": {
                        "timestamp": _time(),
                        "frame_id": {"type": "string"},
                        "id": {"type": "string"},
                        "lifetime": _time(),
                        "frame_locked": {"type": "boolean"},
                        "metadata": _array({"type": "object"}),
                        "cubes": _array(_primitive(size=_xyz("x", "y", "z"))),
                        "spheres": _array(_primitive(size=_xyz("x", "y", "z"))),
                        "cylinders": _array(
                            _primitive(
                                size=_xyz("x", "y", "z"),
                                bottom_scale={"type": "number"},
                                top_scale={"type": "number"},
                            )
                        ),
                        "lines": _array(
                            _primitive(
                                type={"type": "integer"},
                                thickness={"type": "number"},
                                scale_invariant={"type": "boolean"},
                                points=_array(_xyz("x", "y", "z")),
                            )
                        ),
                        "triangles": _array(
                            _primitive(
                                points=_array(_xyz("x", "y", "z")),
                                indices=_array({"type": "integer"}),
                            )
                        ),
                    },
                }
            ),
        },
    },
    "hexapod.Record": {"type": "object", "description": "one JSON object (metrics, counts)"},
}


def nanoseconds(t) -> list[int]:
    """Times in s (the log's t) as MCAP's integer nanoseconds."""
    return np.round(np.asarray(t, float) * 1e9).astype(np.int64).tolist()


def stamp(t_ns: int) -> dict:
    """Foxglove's time for t_ns nanoseconds."""
    return {"sec": t_ns // 1_000_000_000, "nsec": t_ns % 1_000_000_000}


def _strict(o):
    """o with its non-finite floats as strings (and numpy values as Python's)."""
    if isinstance(o, dict):
        return {k: _strict(v) for k, v in o.items()}
    if isinstance(o, list | tuple):
        return [_strict(v) for v in o]
    if isinstance(o, np.ndarray | np.generic):
        a = np.asarray(o)
        if a.dtype.kind != "f" or np.isfinite(a).all():
            return a.tolist()
        out = a.astype(object)  # JSON has no NaN: protobuf's JSON mapping's strings
        f = a.astype(np.float64)  # a float kind already: the type numpy's stubs ask for
        out[np.isnan(f)], out[np.isposinf(f)], out[np.isneginf(f)] = "NaN", "Infinity", "-Infinity"
        return out.tolist()
    if isinstance(o, float) and not np.isfinite(o):
        return "NaN" if o != o else ("Infinity" if o > 0 else "-Infinity")
    return o


class McapLog:
    """An MCAP file being written: `write(topic, schema, t_ns, message)` for any message,
    `write_log(log)` for a control loop's log. Use as a context manager."""

    def __init__(self, path: str, meta: dict | None = None):
        self.file = open(path, "wb")  # closed by close()
        self.writer = Writer(self.file, compression=CompressionType.ZSTD)
        self.writer.start(profile="", library="hexapod")
        self.schemas: dict[str, int] = {}
        self.channels: dict[str, int] = {}
        if meta:  # the run's settings and results, as log.npz keeps them
            self.writer.add_metadata(
                "hexapod", {k: json.dumps(v, default=jsonable) for k, v in meta.items()}
            )

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()

    def _channel(self, topic: str, schema: str, metadata: dict | None = None) -> int:
        if topic not in self.channels:
            if schema not in self.schemas:
                body = FOXGLOVE.get(schema, {"type": "object"})
                self.schemas[schema] = self.writer.register_schema(
                    schema, "jsonschema", json.dumps(body).encode()
                )
            self.channels[topic] = self.writer.register_channel(
                topic, "json", self.schemas[schema], metadata or {}
            )
        return self.channels[topic]

    def write(self, topic: str, schema: str, t_ns: int, message: dict) -> None:
        """One message on `topic` (its schema: a FOXGLOVE name or a name of ours)."""
        try:  # most messages are finite: looking at each value first would double the time
            text = json.dumps(message, separators=(",", ":"), allow_nan=False, default=jsonable)
        except ValueError:
            text = json.dumps(_strict(message), separators=(",", ":"), allow_nan=False)
        self.writer.add_message(self._channel(topic, schema), t_ns, text.encode(), t_ns)

    def write_log(self, log: dict) -> None:
        """Every array of a control loop's log, one message per step and topic, at the
        step's time."""
        topic_of = {key: topic for topic, keys in TOPICS.items() for key in keys}
        groups: dict[str, list] = {}
        for key in log:
            groups.setdefault(topic_of.get(key, OTHER), []).append(key)
        arrays = {k: np.asarray(v) for k, v in log.items()}
        times = nanoseconds(arrays["t"])
        for topic, keys in groups.items():
            kinds = {k: [arrays[k].dtype.str, list(arrays[k].shape[1:])] for k in keys}
            channel = self._channel(topic, LOG_SCHEMA, {"fields": json.dumps(kinds)})
            for k, t_ns in enumerate(times):
                row = {key: _strict(arrays[key][k]) for key in keys}
                data = json.dumps(row, separators=(",", ":"), allow_nan=False).encode()
                self.writer.add_message(channel, t_ns, data, t_ns)

    def attach(self, name: str, media_type: str, data: bytes) -> None:
        self.writer.add_attachment(0, 0, name, media_type, data)

    def close(self) -> None:
        if not self.file.closed:
            try:
                self.writer.finish()
            finally:
                self.file.close()


def read_log(path: str) -> tuple[dict, dict]:
    """(log arrays, metadata) of a file McapLog wrote: the arrays as they were given."""
    with open(path, "rb") as f:
        reader = make_reader(f)
        meta: dict[str, Any] = {}
        for record in reader.iter_metadata():
            if record.name == "hexapod":
                meta.update({k: json.loads(v) for k, v in record.metadata.items()})
        rows: dict[str, list] = {}
        kinds: dict[str, dict] = {}
        for schema, channel, message in reader.iter_messages():
            if schema is None or schema.name != LOG_SCHEMA:
                continue
            if channel.topic not in kinds:
                kinds[channel.topic] = json.loads(channel.metadata["fields"])
            for key, value in json.loads(message.data).items():
                rows.setdefault(key, []).append(value)
    log = {}
    for fields in kinds.values():
        for key, (dtype, shape) in fields.items():
            values = rows.get(key, [])  # object first: "NaN" strings parse as floats
            a = np.array(values, dtype=object).reshape(len(values), *shape)
            log[key] = a.astype(np.dtype(dtype))
    return log, meta
