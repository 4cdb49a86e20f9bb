"""Errors raised for bad input files (robot descriptions, force tables).

Every error names the file, the field and what was expected, on one line, so
that the CLI can print it as is and exit with status 2.
"""

from __future__ import annotations


class InputError(ValueError):
    """An input file (or in-memory input) is invalid: one line naming source, field and expectation.

    Parameters
    ----------
    source:
        The file (or ``<string>``, ``<rows>``) the input came from.
    field:
        Dotted path of the offending field, e.g. ``joints[1].link.mass`` or ``line 4: time``.
    expected:
        What the field should have held.
    got:
        Optional short rendering of what it held.
    """

    def __init__(self, source: str, field: str, expected: str, got: str | None = None):
        self.source = one_line(str(source))
        self.field = one_line(field)
        self.expected = expected
        self.got = got
        msg = f"{self.source}: {self.field}: expected {one_line(expected)}"
        if got is not None:
            msg += f", got {_short(got)}"
        super().__init__(msg)


class RobotSpecError(InputError):
    """A robot description (YAML or URDF) is invalid (see :class:`InputError`)."""


class TableError(InputError):
    """A force table (CSV file or rows) is invalid (see :class:`InputError`)."""


def one_line(text: str) -> str:
    """``text`` with control characters escaped, so a message stays on one line."""
    return "".join(c if c.isprintable() else repr(c)[1:-1] for c in text)


def _short(text: str, limit: int = 60) -> str:
    text = one_line(" ".join(str(text).split()))
    return text if len(text) <= limit else text[: limit - 3] + "..."
