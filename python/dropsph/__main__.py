"""``python -m dropsph``: the command line (see :mod:`dropsph.cli`)."""

import sys

from .cli import main

if __name__ == "__main__":
    sys.exit(main())
