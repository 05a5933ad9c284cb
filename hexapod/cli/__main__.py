"""python -m hexapod.cli: the `hexapod` command."""

import sys

from . import main

sys.exit(main())
