"""Sweeps: a grid of configs (docs/cli.md, "Sweeps") run on the engine, each result saved
as it arrives (DIR/runs.jsonl, one JSON line per finished run), so that a rerun with the
same DIR skips what is done and an interrupted sweep loses nothing. DIR/runs.csv is the
same table flattened, rewritten at the end; DIR/failed.jsonl lists the last failures."""

import csv
import itertools
import json
import os

from .config import coerce_value, config_key, normalized_config


def parse_grid(items):
    """["KEY=V1,V2", "seed=1..20", ...] -> {key: [values]} in the key's type; ValueError
    naming the bad item. Ranges are of integers, both ends included."""
    grid = {}
    for item in items:
        name, sep, values = item.partition("=")
        name = name.strip()
        if not sep or not name or not values.strip():
            raise ValueError(f"--grid {item!r}: want KEY=V1,V2,... or KEY=A..B")
        out = []
        for v in values.split(","):
            if ".." in v:
                a, _, b = v.partition("..")
                lo, hi = coerce_value("seed", a), coerce_value("seed", b)  # integers
                if hi < lo:
                    raise ValueError(f"--grid {item!r}: range {v} runs backwards")
                out += [coerce_value(name, x) for x in range(lo, hi + 1)]
            else:
                out.append(coerce_value(name, v))
        if name in grid:
            raise ValueError(f"--grid {name} given twice")
        grid[name] = out
    return grid


def expand(grid, base=None):
    """Every combination of the grid's values (the last key varying fastest), over base."""
    names = list(grid)
    return [
        normalized_config({**(base or {}), **dict(zip(names, values))})
        for values in itertools.product(*(grid[n] for n in names))
    ]


def run_row(line):
    """A line of runs.jsonl as {"key", "config", "metrics"}, or None for one that is not
    a finished run (cut by a crash or a full disk, not UTF-8, not JSON, or JSON of
    another shape)."""
    try:
        row = json.loads(line.decode("utf-8"))
    except ValueError:  # UnicodeDecodeError and JSONDecodeError alike
        return None
    ok = (
        isinstance(row, dict)
        and isinstance(row.get("key"), str)
        and isinstance(row.get("config"), dict)
        and isinstance(row.get("metrics"), dict)
    )
    return row if ok else None


class Store:
    """A sweep's directory: runs.jsonl (done), failed.jsonl, runs.csv. A line of
    runs.jsonl that is not a finished run is skipped (its run is run again) and counted
    in `unreadable`, never fatal; and a torn last line is ended before the next run is
    appended, so that it cannot swallow it."""

    def __init__(self, path):
        self.path = path
        os.makedirs(path, exist_ok=True)
        self.runs_file = os.path.join(path, "runs.jsonl")
        self.done = {}
        self.unreadable = 0
        self._torn = False
        if os.path.exists(self.runs_file):
            with open(self.runs_file, "rb") as f:
                data = f.read()
            self._torn = bool(data) and not data.endswith(b"\n")
            for line in data.splitlines():
                if not line.strip():
                    continue
                row = run_row(line)
                if row is None:
                    self.unreadable += 1
                else:
                    self.done[row["key"]] = row

    def add(self, config, metrics):
        row = {"key": config_key(config), "config": config, "metrics": metrics}
        self.done[row["key"]] = row
        with open(self.runs_file, "a") as f:
            f.write(("\n" if self._torn else "") + json.dumps(row) + "\n")
            f.flush()
            os.fsync(f.fileno())
        self._torn = False

    def finish(self, rows, failed):
        """runs.csv of these rows, failed.jsonl of these failures."""
        with open(os.path.join(self.path, "failed.jsonl"), "w") as f:
            for r in failed:
                f.write(json.dumps(r) + "\n")
        write_csv(os.path.join(self.path, "runs.csv"), rows)


def flat(row):
    """A run as one flat dict: config keys, then metrics (lists as name_0, name_1...)."""
    out = dict(row["config"])
    for k, v in row["metrics"].items():
        if isinstance(v, list):
            out.update({f"{k}_{i}": x for i, x in enumerate(v)})
        else:
            out[k] = v
    return out


def write_csv(path, rows):
    table = [flat(r) for r in rows]
    names = list(dict.fromkeys(k for r in table for k in r))
    with open(path, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=names)
        w.writeheader()
        w.writerows(table)


def run_sweep(configs, engine, out=None, label="sweep"):
    """Run the configs not yet in `out` (a directory, or None); returns
    {"runs": [{"config", "metrics"}...] in config order, "failed": [{"config", "error"}...],
    "skipped": runs found done, "unreadable": lines of runs.jsonl that were no run}."""
    store = Store(out) if out else None
    metrics = {k: r["metrics"] for k, r in store.done.items()} if store else {}
    todo = [c for c in configs if config_key(c) not in metrics]

    def done(config, m, error):
        if error is None:
            metrics[config_key(config)] = m
            if store is not None:
                store.add(config, m)

    ran = engine.run(todo, label=label, on_done=done)
    failed = [{"config": c, "error": e} for c, _, e in ran if e is not None]
    rows = [
        {"config": c, "metrics": metrics[config_key(c)]}
        for c in configs
        if config_key(c) in metrics
    ]
    if store is not None:
        store.finish(rows, failed)
    return {
        "runs": rows,
        "failed": failed,
        "skipped": len(configs) - len(todo),
        "unreadable": store.unreadable if store is not None else 0,
    }
