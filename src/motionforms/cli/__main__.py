"""``python -m motionforms.cli``."""

import sys

from . import main

sys.exit(main())
