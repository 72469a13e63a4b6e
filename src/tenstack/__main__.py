"""python -m tenstack: the command line."""

import sys

from tenstack.cli import main

sys.exit(main())
