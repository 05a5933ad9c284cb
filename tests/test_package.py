"""The package as a user gets it: `python -m build` in a clean clone (the wheel is built
from the sdist), the wheel in a fresh venv, used from outside the tree: `--version`,
a walk, and `import hexapod` with the extension removed. Slow (a clone, two builds, a
venv with numpy and matplotlib): `pytest -m slow`, run by `make test` and CI."""

import os
import subprocess
import sys
import tarfile
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
pytestmark = pytest.mark.slow


def sh(*cmd, cwd=None, env=None, timeout=600):
    r = subprocess.run(
        [str(c) for c in cmd], cwd=cwd, env=env, capture_output=True, text=True, timeout=timeout
    )
    assert r.returncode == 0, f"{' '.join(map(str, cmd))}:\n{r.stdout[-3000:]}{r.stderr[-3000:]}"
    return r


@pytest.fixture(scope="module")
def installed(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("package")
    sh("git", "clone", "-q", ROOT, tmp / "src")
    sh(sys.executable, "-m", "build", "--outdir", tmp / "dist", cwd=tmp / "src")
    sdist = next((tmp / "dist").glob("hexapod-*.tar.gz"))
    wheel = next((tmp / "dist").glob("hexapod-*.whl"))
    sh(sys.executable, "-m", "venv", tmp / "venv")
    py = tmp / "venv" / "bin" / "python"
    sh(py, "-m", "pip", "install", "-q", wheel)
    return tmp, py, sdist


def test_sdist_has_the_sources_and_nothing_generated(installed):
    _, _, sdist = installed
    with tarfile.open(sdist) as t:
        names = {n.split("/", 1)[1] for n in t.getnames() if "/" in n}
    for need in (
        "LICENSE",
        "setup.py",
        "pyproject.toml",
        "hexapod/_core.pyx",
        "hexapod/_dxl.pxi",
        "hexapod/sim/_contacts.pyx",
        "hexapod/py.typed",
        "csrc/hx.h",
        "csrc/hx_ctrl.c",
        "csrc/dxl.c",
        "firmware/main.c",
        "firmware/Makefile",
    ):
        assert need in names, need
    assert "hexapod/_core.c" not in names and "hexapod/sim/_contacts.c" not in names
    assert not any(n.endswith((".so", ".o")) for n in names)


def test_installed_wheel_runs_outside_the_tree(installed):
    tmp, py, _ = installed
    hexapod = py.parent / "hexapod"
    away = tmp / "elsewhere"
    away.mkdir()
    from hexapod import __version__

    assert sh(hexapod, "--version", cwd=away).stdout.strip() == f"hexapod {__version__}"
    assert sh(py, "-m", "hexapod", "--version", cwd=away).stdout.strip().startswith("hexapod")
    r = sh(hexapod, "walk", "--seconds", "2", "--out", away / "walk", cwd=away)
    assert "forward distance" in r.stdout and (away / "walk" / "metrics.json").is_file()
    code = "import hexapod, hexapod.reference as r; print(hexapod.IMPLEMENTATION, hexapod.__file__)"
    impl, where = sh(py, "-c", code, cwd=away).stdout.split()
    assert impl == "c" and str(tmp / "venv") in where
    # the firmware tooling needs a checkout, and says so in one line
    r = subprocess.run(
        [hexapod, "firmware", "size"],
        cwd=away,
        capture_output=True,
        text=True,
        env={**os.environ, "HEXAPOD_SOURCE": ""},
    )
    assert r.returncode == 1 and "source checkout" in r.stderr
    assert len(r.stderr.strip().splitlines()) == 1


def test_without_the_extension_the_reference_serves_with_one_warning(installed):
    tmp, py, _ = installed
    site = Path(
        sh(
            py, "-c", "import hexapod, os; print(os.path.dirname(hexapod.__file__))", cwd=tmp
        ).stdout.strip()
    )
    assert str(tmp / "venv") in str(site)  # never the checkout's own extension
    for so in site.glob("_core*.so"):
        so.unlink()
    code = (
        "import warnings, numpy as np\n"
        "with warnings.catch_warnings(record=True) as w:\n"
        "    warnings.simplefilter('always')\n"
        "    import hexapod, hexapod.dxl\n"
        "print(hexapod.IMPLEMENTATION, hexapod.dxl.IMPLEMENTATION, len(w))\n"
        "print(hexapod.Controller(hexapod.Params(), 4).step([4.3] * 6).joints[0])\n"
    )
    out = sh(py, "-c", code, cwd=tmp).stdout.split()
    assert out[:3] == ["reference", "reference", "1"]
    from hexapod import Params, reference

    want = reference.Controller(Params(), 4).step([4.3] * 6).joints[0]
    assert float(out[3]) == want
    r = sh(py.parent / "hexapod", "gaits", "--period", "4", "--pure", "--out", "", cwd=tmp)
    assert "tripod" in r.stdout
