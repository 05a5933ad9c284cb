"""`python -m hexapod`: the command line."""

import sys

from .cli import run

sys.exit(run())
