"""Write tests/golden/controller.json: digests of the controller's outputs on fixed
inputs, which tests/test_golden.py holds both builds to. Rerun this only for a change
of behaviour that is meant (and say why in the commit): the file is the paper's
controller as this project implements it, pinned bit for bit."""
import json
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from tests.golden_cases import CASES, digests  # noqa: E402

from hexapod import reference  # noqa: E402

if __name__ == "__main__":
    out = {name: digests(reference, *case) for name, case in CASES.items()}
    path = ROOT / "tests" / "golden" / "controller.json"
    path.write_text(json.dumps(out, indent=1, sort_keys=True) + "\n")
    print(f"{path}: {len(out)} cases")
