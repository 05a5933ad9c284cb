"""Mutation testing: does the suite catch realistic mistakes? `make mutate`.

Each mutation in tools/mutations.py is one small edit (in the C core and its Python
mirror together, in C alone, or in a Python-only part): applied to the tree, the
extension rebuilt when C changed, the mutation's own fast tests run first, then (if
they pass) the whole default suite; reverted whatever happens. A mutation is killed
when any test fails (or the run exceeds its time), survives when all pass.

Why our own ~150 lines and not mutmut or cosmic-ray: those mutate Python only, and
the mutations that matter most here change C and its bit-identical Python mirror
together (a same-side mistake the identity tests cannot see), or C alone; a list of
hand-written, realistic one-line mistakes also says more than thousands of operator
swaps. The list and the survivors' explanations are in docs/testing.md.

    python tools/mutate.py [--only ID ...] [--list] [--json]
"""

import argparse
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "tools"))
from mutations import MUTATIONS  # noqa: E402

PY = sys.executable  # the Python that has the package and pytest (make mutate: .venv)
SUITE_TIMEOUT = 600


def needs_build(paths):
    return any(p.startswith("csrc/") or p.endswith((".pyx", ".pxi")) for p in paths)


def build():
    r = subprocess.run(
        [PY, "setup.py", "-q", "build_ext", "--inplace"], cwd=ROOT, capture_output=True, text=True
    )
    return r.returncode == 0, r.stdout + r.stderr


def pytest(args, timeout):
    """(passed?, first failing test or reason). In a session of its own, so that a hung
    run's workers (pytest-xdist's, Dask's, QEMU) end with it."""
    p = subprocess.Popen(
        [PY, "-m", "pytest", "-x", "-q", "-p", "no:cacheprovider", *args],
        cwd=ROOT,
        stdout=subprocess.PIPE,
        stderr=subprocess.STDOUT,
        text=True,
        start_new_session=True,
    )
    try:
        out, _ = p.communicate(timeout=timeout)
    except subprocess.TimeoutExpired:
        os.killpg(p.pid, signal.SIGKILL)
        p.communicate()
        return False, f"timed out after {timeout} s"
    if p.returncode == 0:
        return True, ""
    failed = [
        line.split(" ", 1)[1] for line in out.splitlines() if line.startswith(("FAILED ", "ERROR "))
    ]
    return False, (failed[0] if failed else out.strip().splitlines()[-1])


def apply(m):
    """Apply m's edits; {path: original text}. Each `old` must occur exactly once."""
    originals = {}
    for path, old, new in m["edits"]:
        f = ROOT / path
        current = f.read_text()
        originals.setdefault(path, current)
        if current.count(old) != 1:
            raise SystemExit(
                f"mutation {m['id']}: {path} holds {current.count(old)} copies "
                f"of {old!r} (need exactly one): the list is out of date"
            )
        f.write_text(current.replace(old, new))
    return originals


def revert(originals):
    for path, text in originals.items():
        (ROOT / path).write_text(text)


def run(m):
    paths = [p for p, _, _ in m["edits"]]
    originals = apply(m)
    try:
        if needs_build(paths):
            ok, out = build()
            if not ok:
                return "killed", "does not compile"
        ok, why = pytest(m["tests"], timeout=SUITE_TIMEOUT)
        if not ok:
            return "killed", why
        # the suite as make test runs it: in parallel, then the serial tests alone
        ok, why = pytest(["-n", "auto", "-m", "not slow and not serial"], timeout=SUITE_TIMEOUT)
        if ok:
            ok, why = pytest(["-m", "serial"], timeout=SUITE_TIMEOUT)
        return ("killed", why) if not ok else ("survived", "")
    finally:
        revert(originals)
        if needs_build(paths):
            build()


def main():
    ap = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    ap.add_argument("--only", nargs="+", metavar="ID", help="run these mutations only")
    ap.add_argument("--list", action="store_true", help="list the mutations and stop")
    ap.add_argument("--json", action="store_true", help="print the results as JSON")
    args = ap.parse_args()
    todo = [m for m in MUTATIONS if not args.only or m["id"] in args.only]
    if args.list:
        for m in todo:
            print(f"{m['id']:<28} {m['area']:<10} {m['what']}")
        return 0
    missing = {t for m in todo for t in m["tests"] if not (ROOT / t).exists()}
    if missing:
        raise SystemExit(f"tests named in the list do not exist: {sorted(missing)}")
    if args.only and len(todo) != len(args.only):
        raise SystemExit(f"unknown mutation(s): {set(args.only) - {m['id'] for m in todo}}")
    results = []
    t0 = time.monotonic()
    for k, m in enumerate(todo, 1):
        t = time.monotonic()
        status, why = run(m)
        results.append({"id": m["id"], "area": m["area"], "status": status, "by": why})
        print(
            f"[{k:2d}/{len(todo)}] {m['id']:<28} {status:<8} {time.monotonic() - t:5.1f} s  {why}",
            flush=True,
        )
    killed = sum(r["status"] == "killed" for r in results)
    score = killed / len(results)
    if args.json:
        print(json.dumps({"score": score, "results": results}, indent=1))
    print(
        f"\nscore: {killed} of {len(results)} killed ({100 * score:.0f} %) in "
        f"{time.monotonic() - t0:.0f} s"
    )
    for r in results:
        if r["status"] == "survived":
            print(f"  survived: {r['id']}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
