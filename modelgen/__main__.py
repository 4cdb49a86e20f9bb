"""``python -m modelgen`` = the ``modelgen`` command."""

import sys

from .cli import main

sys.exit(main())
