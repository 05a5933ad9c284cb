"""Simulated walks, above the simulation, the bus and the firmware: a walk's settings
(`Walk`), its run by one of three drivers (the host controller directly, over the servo
bus, or the firmware in QEMU over the bus: host.py, bus.py, firmware.py), and its result
(`Result`, `simulate`)."""

from .course import check_course, load_course, load_route, parse_route
from .walk import (
    BLEND,
    CONTROLLERS,
    MAX_SECONDS,
    MIN_MEASURED_S,
    SETTLE,
    WARMUP,
    Result,
    Walk,
    run_walk,
    settled_controller,
    simulate,
)

__all__ = [
    "Walk",
    "Result",
    "simulate",
    "run_walk",
    "settled_controller",
    "check_course",
    "load_course",
    "load_route",
    "parse_route",
    "WARMUP",
    "BLEND",
    "SETTLE",
    "CONTROLLERS",
    "MAX_SECONDS",
    "MIN_MEASURED_S",
]
