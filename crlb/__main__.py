import sys

from crlb.cli import main

sys.exit(main())
