"""A course: body velocity commands over time, rows (t, vx, vy, yaw_rate) in s, m/s, m/s
and rad/s, each command in effect from its time on (docs/spec.md section 10)."""

import csv
import math

MAX_SPEED_M_S = 10.0  # a command's |vx| and |vy|: far beyond any gait (the core scales down)
MAX_YAW_RATE = 10.0  # rad/s (573 deg/s), likewise


def check_course(rows):
    """Rows (t, vx, vy, yaw_rate), finite, times ascending from >= 0, speeds within
    MAX_SPEED_M_S and yaw rates within MAX_YAW_RATE, as a tuple of tuples; ValueError
    naming the first bad row."""
    out: list[tuple[float, ...]] = []
    for i, row in enumerate(rows):
        row = tuple(float(v) for v in row)
        if len(row) != 4 or not all(math.isfinite(v) for v in row):
            raise ValueError(
                f"command row {i + 1}: want 4 finite numbers t, vx, vy, yaw_rate, got {row}"
            )
        if max(abs(row[1]), abs(row[2])) > MAX_SPEED_M_S or abs(row[3]) > MAX_YAW_RATE:
            raise ValueError(
                f"command row {i + 1}: speeds within {MAX_SPEED_M_S:g} m/s and yaw rates "
                f"within {math.degrees(MAX_YAW_RATE):.0f} deg/s, got {row}"
            )
        if row[0] < 0 or (out and row[0] <= out[-1][0]):
            raise ValueError(f"command row {i + 1}: times must rise from 0, got t={row[0]}")
        out.append(row)
    if not out:
        raise ValueError("no commands in the course")
    return tuple(out)


def _number_rows(path, names, what):
    """The rows of a CSV file of numbers, `names` per row (a header row starting with the
    first name and lines starting with # skipped), as float tuples; ValueError naming the
    bad line."""
    rows = []
    n = 0
    with open(path, newline="") as f:
        try:
            for n, row in enumerate(csv.reader(f), 1):
                if (
                    not row
                    or row[0].lstrip().startswith("#")
                    or (n == 1 and row[0].strip() == names[0])
                ):
                    continue
                values = tuple(_float_or_none(v) for v in row)
                if len(values) != len(names) or None in values:
                    got = ",".join(row)
                    got = got if len(got) <= 60 else got[:57] + "..."
                    raise ValueError(
                        f"{path} line {n}: want {', '.join(names)} (numbers), got {got!r}"
                    )
                rows.append(values)
        except (csv.Error, UnicodeDecodeError) as e:  # a field over csv's limit, binary
            raise ValueError(f"{path} line {n + 1}: not a CSV {what} ({e})") from None
    return rows


def _float_or_none(text):
    try:
        return float(text)
    except ValueError:
        return None


def load_course(path: str):
    """A course from a CSV file: rows `t, vx, vy, yaw_rate` in s, m/s, m/s and deg/s (as
    on the command line); a header row and lines starting with # are skipped. Returns the
    rows in the API's units (yaw rate in rad/s); ValueError naming the bad line."""
    rows = _number_rows(path, ("t", "vx", "vy", "yaw_rate"), "course")
    try:
        return check_course([(t, vx, vy, math.radians(yaw)) for t, vx, vy, yaw in rows])
    except ValueError as e:
        raise ValueError(f"{path}: {e}") from None


def parse_route(text: str):
    """A route from "X,Y;X,Y;..." (metres, world frame; "X:Y" too, as a sweep's grid
    spells it, its commas separating values): ((x, y), ...); ValueError naming the bad
    waypoint."""
    points = []
    for k, item in enumerate(text.split(";"), 1):
        try:
            x, y = (float(v) for v in item.replace(":", ",").split(","))
        except ValueError:
            raise ValueError(f"waypoint {k} {item.strip()!r}: want X,Y in metres") from None
        points.append((x, y))
    return tuple(points)


def load_route(path: str):
    """A route from a CSV file of `x, y` rows (m; a header row and lines starting with #
    are skipped); ValueError naming the bad line."""
    points = _number_rows(path, ("x", "y"), "route")
    if not points:
        raise ValueError(f"{path}: no waypoints")
    return tuple(points)
