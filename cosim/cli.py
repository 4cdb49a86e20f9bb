"""`cosim` command line (not implemented yet; see README "Status")."""

from __future__ import annotations

import sys


def main(argv: list[str] | None = None) -> int:
    """Report that the co-simulation engine is not built yet."""
    print("cosim: the co-simulation engine is not implemented yet (see README, Status)", file=sys.stderr)
    return 2
