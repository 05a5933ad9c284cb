"""The house rules of docs/architecture.md, read from the source: every import of every
module of hexapod/ (at the top or inside a function: a lazy import is still a
dependency), no circle among them, and each layer importing only those below it."""

import ast
import re
import subprocess
import sys
from pathlib import Path

import pytest

PKG = Path(__file__).resolve().parent.parent / "hexapod"

# bottom to top (docs/architecture.md); a module belongs to the layer of its longest
# matching prefix, and may import from its own layer and the ones below
LAYERS = [
    ("core", ["hexapod.params", "hexapod.controller_io", "hexapod.reference", "hexapod._core"]),
    (
        "api",
        [
            "hexapod._select",
            "hexapod.gaits",
            "hexapod.velocity_limits",
            "hexapod.robot",
            "hexapod.loop",
            "hexapod.power",
            "hexapod.mcap_log",
            "hexapod.dxl",
        ],
    ),
    ("sim", ["hexapod.sim"]),
    ("bus", ["hexapod.bus"]),
    ("firmware", ["hexapod.firmware"]),
    ("walks", ["hexapod.walks"]),
    ("package", ["hexapod"]),
    ("presentation", ["hexapod.report", "hexapod.plots", "hexapod.video", "hexapod.console"]),
    ("experiments", ["hexapod.experiments"]),
    ("cli", ["hexapod.cli", "hexapod.__main__"]),
]


def module_name(path):
    parts = list(path.relative_to(PKG.parent).with_suffix("").parts)
    if parts[-1] == "__init__":
        parts.pop()
    return ".".join(parts)


def modules():
    """{dotted name: (path, is a package)} of every .py and the binding's .pyx."""
    return {
        module_name(p): (p, p.name == "__init__.py")
        for p in sorted(PKG.rglob("*.py")) + sorted(PKG.glob("*.pyx"))
    }


def imports_of(name, path, is_pkg, known):
    """The hexapod modules `name` imports."""
    if path.suffix == ".pyx":  # Cython: only its `from .x import` lines are Python's
        text = "\n".join(
            f"from {m[1]} import _"
            for m in re.finditer(r"^\s*from\s+([.\w]+)\s+import\b", path.read_text(), re.M)
        )
    else:
        text = path.read_text()
    base = name.split(".") if is_pkg else name.split(".")[:-1]
    out = set()
    for node in ast.walk(ast.parse(text)):
        if isinstance(node, ast.Import):
            out.update(a.name for a in node.names)
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                pkg = base[: len(base) - node.level + 1]
                mod = ".".join(pkg + ([node.module] if node.module else []))
            else:
                mod = node.module
            for a in node.names:  # `from pkg import submodule` depends on the submodule
                sub = f"{mod}.{a.name}"
                out.add(sub if sub in known else mod)
    return {m for m in out if m == "hexapod" or m.startswith("hexapod.")}


def graph():
    known = modules()
    return {n: imports_of(n, p, pkg, known) - {n} for n, (p, pkg) in known.items()}


def layer_of(name):
    best = max(
        (
            prefix
            for _, prefixes in LAYERS
            for prefix in prefixes
            if name == prefix or name.startswith(prefix + ".")
        ),
        key=len,
        default=None,
    )
    return next(i for i, (_, prefixes) in enumerate(LAYERS) if best in prefixes)


def test_the_graph_is_read_from_the_source():
    g = graph()
    assert {"hexapod.walks.walk", "hexapod.cli.walk", "hexapod._core"} <= g.keys()
    assert "hexapod.sim.world" in g["hexapod.walks.walk"]  # a top-level import
    assert "hexapod.walks" in g["hexapod"]  # a lazy one, inside a function
    assert "hexapod.controller_io" in g["hexapod._core"]  # the binding's


def test_no_import_circle():
    g = graph()
    state, stack = {}, []

    def visit(n):
        state[n] = "open"
        stack.append(n)
        for m in sorted(g.get(n, ())):
            if state.get(m) == "open":
                cycle = stack[stack.index(m) :] + [m]
                pytest.fail("import circle: " + " -> ".join(cycle))
            if m not in state:
                visit(m)
        stack.pop()
        state[n] = "done"

    for n in sorted(g):
        if n not in state:
            visit(n)


def test_every_module_has_a_layer_and_imports_only_downwards():
    bad = []
    for n, deps in sorted(graph().items()):
        for m in sorted(deps):
            if layer_of(m) > layer_of(n):
                bad.append(f"{n} ({LAYERS[layer_of(n)][0]}) imports {m} ({LAYERS[layer_of(m)][0]})")
    assert bad == []


def test_the_simulation_is_physics_only():
    above = (
        "hexapod.bus",
        "hexapod.firmware",
        "hexapod.walks",
        "hexapod.experiments",
        "hexapod.cli",
    )
    found = [
        (n, m)
        for n, deps in graph().items()
        if n.startswith("hexapod.sim")
        for m in deps
        if m.startswith(above)
    ]
    assert found == []


def test_help_loads_neither_ode_nor_dask():
    code = (
        "import sys\nfrom hexapod.cli import main\ntry:\n    main(['--help'])\n"
        "except SystemExit:\n    pass\n"
        "print(sorted(m for m in sys.modules if m in ('hexapod.sim.ode', 'distributed', "
        "'dask', 'matplotlib', 'serial')), file=sys.stderr)"
    )
    r = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, timeout=60, check=True
    )
    assert "usage: hexapod" in r.stdout
    assert r.stderr.strip().splitlines()[-1] == "[]"


def test_the_registries_name_functions_of_their_own_package():
    """The CLI's and the experiments' tables import by name (lazily), out of the graph's
    sight: each entry must be a module of the same package, with the function named."""
    import importlib

    from hexapod.cli import COMMANDS
    from hexapod.experiments import EXPERIMENTS

    for module in COMMANDS.values():
        assert callable(importlib.import_module(f"hexapod.cli.{module}").add_parser)
    for module, function, _ in EXPERIMENTS.values():
        assert callable(getattr(importlib.import_module(f"hexapod.experiments.{module}"), function))


def test_each_command_has_its_module_and_none_is_long():
    from hexapod.cli import COMMANDS

    cli = PKG / "cli"
    for module in COMMANDS.values():
        assert (cli / f"{module}.py").is_file()
    lengths = {p.name: len(p.read_text().splitlines()) for p in cli.glob("*.py")}
    assert max(lengths.values()) <= 250, lengths
