"""``python -m crlb``: the ``crlb`` command line."""

import sys

from crlb.cli import main

if __name__ == "__main__":
    sys.exit(main())
