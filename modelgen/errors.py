"""Errors raised for bad robot descriptions.

Every error names the file, the field and what was expected, on one line, so
that the CLI can print it as is and exit with status 2.
"""

from __future__ import annotations


class RobotSpecError(ValueError):
    """A robot description (YAML or URDF) is invalid.

    Parameters
    ----------
    source:
        The file (or ``<string>``) the description came from.
    field:
        Dotted path of the offending field, e.g. ``joints[1].link.mass``.
    expected:
        What the field should have held.
    got:
        Optional short rendering of what it held.
    """

    def __init__(self, source: str, field: str, expected: str, got: str | None = None):
        self.source = str(source)
        self.field = field
        self.expected = expected
        self.got = got
        msg = f"{self.source}: {field}: expected {expected}"
        if got is not None:
            msg += f", got {_short(got)}"
        super().__init__(msg)


def _short(text: str, limit: int = 60) -> str:
    text = " ".join(str(text).split())
    return text if len(text) <= limit else text[: limit - 3] + "..."
