"""python -m hexapod.cli: the `hexapod` command."""

import sys

from . import run

sys.exit(run())
