"""Write tests/golden/controller.json: digests of the controller's outputs on fixed
inputs, which tests/test_golden.py holds both builds to; with --walks,
tests/golden/walks.json: the metrics and log digests of the fixed walks of
tests/golden_walks.py (tests/test_golden_walks.py). Rerun this only for a change of
behaviour that is meant (and say why in the commit): the files are the paper's
controller and its walks as this project implements them, pinned bit for bit."""

import json
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from hexapod import reference  # noqa: E402
from tests.golden_cases import CASES, digests  # noqa: E402


def walks():
    from hexapod.walks import run_walk
    from tests import golden_walks

    return {
        name: golden_walks.record(*run_walk(golden_walks.walk_of(case)))
        for name, case in golden_walks.CASES.items()
    }


if __name__ == "__main__":
    if sys.argv[1:] == ["--walks"]:
        out, path = walks(), ROOT / "tests" / "golden" / "walks.json"
    else:
        out = {name: digests(reference, *case) for name, case in CASES.items()}
        path = ROOT / "tests" / "golden" / "controller.json"
    path.write_text(json.dumps(out, indent=1, sort_keys=True) + "\n")
    print(f"{path}: {len(out)} cases")
