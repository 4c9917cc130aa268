"""``python -m prismatic_arm``: the same command line as ``prismatic-arm``."""

import sys

from prismatic_arm.cli import main

sys.exit(main())
