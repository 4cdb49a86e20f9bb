"""Force tables F_h*(t) of the human operator (Eq. 60) as CSV files: read, validate, normalise.

Format (the same rules as the reader in the FMU, ``templates/fmu/teleop_bodies.c.j2``, profile ``csv``):

- lines end with LF or CR LF; a UTF-8 byte order mark at the start is skipped; a line holds at most
  :data:`LINE_MAX` characters and no NUL byte;
- blank lines (spaces and tabs only) are ignored;
- every other line has exactly two comma-separated columns, time in s and force in N, each a decimal number
  ``[+-]digits[.digits][e[+-]digits]`` (also ``.5``, ``5.``) with optional spaces or tabs around it;
- the first non-blank line may be a header: it is one if its first column is not a number (``nan``, ``inf``
  and ``infinity`` count as numbers there, so that they are reported, not skipped);
- times strictly increasing, times and forces finite, 2 ≤ points ≤ ``max_points``;
- at most :data:`MAX_FILE_BYTES` bytes in all (checked before anything else).

Every violation raises :class:`~modelgen.errors.TableError`, one line naming the file, the line and what was
expected.  :meth:`ForceTable.csv` gives the canonical text shipped in the FMU (header ``time,force``, then
``repr`` of each value, which reads back to the same doubles): the FMU does not depend on the input's layout
or line endings.
"""

from __future__ import annotations

import math
import numbers
import re
from collections.abc import Iterable
from dataclasses import dataclass
from pathlib import Path

from ..errors import TableError

LINE_MAX = 512  # characters per line, without the line ending
MAX_POINTS_LIMIT = 100_000  # largest capacity of a table (ModelData holds 2 doubles per point)
MAX_FILE_BYTES = 16_000_000
_NUMBER = re.compile(r"[+-]?(?:[0-9]+(?:\.[0-9]*)?|\.[0-9]+)(?:[eE][+-]?[0-9]+)?")
_NONFINITE = re.compile(r"[+-]?(?:nan|inf|infinity)", re.IGNORECASE)
_COLUMNS = ("time", "force")
_UNITS = ("s", "N")


@dataclass(frozen=True)
class ForceTable:
    """A validated table: strictly increasing finite ``times`` (s), finite ``forces`` (N), at least 2 points."""

    times: tuple[float, ...]
    forces: tuple[float, ...]
    source: str  # where it came from (file name or "<rows>"), for messages

    def csv(self) -> bytes:
        """The canonical CSV text: ``time,force`` and one ``repr(t),repr(F)`` line per point."""
        lines = ["time,force", *(f"{t!r},{f!r}" for t, f in zip(self.times, self.forces, strict=True))]
        return ("\n".join(lines) + "\n").encode("ascii")


def check_max_points(max_points: object) -> int:
    """``max_points`` as an int in 2 .. :data:`MAX_POINTS_LIMIT` (ValueError otherwise)."""
    if isinstance(max_points, bool) or not isinstance(max_points, int) or not 2 <= max_points <= MAX_POINTS_LIMIT:
        raise ValueError(f"max_points must be an integer from 2 to {MAX_POINTS_LIMIT}, got {max_points!r}")
    return max_points


def read_table_bytes(path: str | Path) -> bytes:
    """The content of the table file at ``path``, at most :data:`MAX_FILE_BYTES` (TableError otherwise, or if
    it cannot be read).  The limit is that of the read itself, not of a size looked up before: a file that
    grows meanwhile, or one with no size (``/dev/zero``, a pipe), is cut off all the same."""
    source = str(path)
    try:
        with Path(path).open("rb") as file:
            data = file.read(MAX_FILE_BYTES + 1)
    except OSError as exc:
        raise TableError(source, "<file>", "a readable CSV file", exc.strerror or type(exc).__name__) from None
    if len(data) > MAX_FILE_BYTES:
        raise TableError(source, "<file>", f"at most {MAX_FILE_BYTES} bytes", "more")
    return data


def read_force_table(path: str | Path, max_points: int = MAX_POINTS_LIMIT) -> ForceTable:
    """Read (:func:`read_table_bytes`) and validate the CSV file at ``path`` (see the module doc)."""
    max_points = check_max_points(max_points)
    return parse_force_table(read_table_bytes(path), str(path), max_points)


def _number(text: str, source: str, line: int, column: int) -> float:
    where = f"line {line}, {_COLUMNS[column]}"
    what = f"{'a time in s' if column == 0 else 'a force in N'}"
    if _NONFINITE.fullmatch(text):
        raise TableError(source, where, f"a finite number ({what})", repr(text))
    if not _NUMBER.fullmatch(text):
        raise TableError(source, where, f"a decimal number ({what})", repr(text))
    value = float(text)
    if not math.isfinite(value):
        raise TableError(source, where, f"a finite number ({what})", repr(text))
    return value


def parse_force_table(data: bytes, source: str = "<string>", max_points: int = MAX_POINTS_LIMIT) -> ForceTable:
    """Validate the CSV text ``data`` (bytes) from ``source`` (see the module doc)."""
    max_points = check_max_points(max_points)
    if data.startswith(b"\xef\xbb\xbf"):
        data = data[3:]
    times: list[float] = []
    forces: list[float] = []
    header_allowed = True
    for number, raw in enumerate(data.split(b"\n"), start=1):
        if raw.endswith(b"\r"):
            raw = raw[:-1]
        if b"\0" in raw:
            raise TableError(source, f"line {number}", "text without NUL bytes", "a NUL byte")
        if len(raw) > LINE_MAX:
            raise TableError(source, f"line {number}", f"at most {LINE_MAX} characters", f"{len(raw)}")
        text = raw.decode("utf-8", "replace")
        if not text.strip(" \t"):
            continue
        columns = text.split(",")
        if len(columns) != 2:
            raise TableError(
                source, f"line {number}", "2 comma-separated columns (time in s, force in N)", f"{len(columns)}"
            )
        t_text, f_text = (c.strip(" \t") for c in columns)
        if header_allowed:
            header_allowed = False
            if not (_NUMBER.fullmatch(t_text) or _NONFINITE.fullmatch(t_text)):
                continue  # the header line
        t = _number(t_text, source, number, 0)
        f = _number(f_text, source, number, 1)
        if times and not t > times[-1]:
            raise TableError(
                source,
                f"line {number}, time",
                f"a time greater than the previous one, {times[-1]!r} s (times strictly increasing)",
                repr(t_text),
            )
        if len(times) == max_points:
            raise TableError(source, f"line {number}", f"at most {max_points} points (max_points)", "more")
        times.append(t)
        forces.append(f)
    if len(times) < 2:
        raise TableError(source, "<table>", "at least 2 points (time, force)", f"{len(times)}")
    return ForceTable(tuple(times), tuple(forces), source)


def force_table_from_rows(rows: Iterable[object], max_points: int = MAX_POINTS_LIMIT) -> ForceTable:
    """Validate in-memory rows ``[(t, F), ...]`` by the same rules (source ``<rows>``, fields ``rows[k]``)."""
    max_points = check_max_points(max_points)
    source = "<rows>"
    times: list[float] = []
    forces: list[float] = []
    try:
        items = list(rows)  # type: ignore[arg-type]
    except TypeError:
        raise TableError(source, "rows", "a sequence of (time, force) pairs", type(rows).__name__) from None
    for k, row in enumerate(items):
        where = f"rows[{k}]"
        pair = list(row) if hasattr(row, "__iter__") and not isinstance(row, str | bytes) else None
        if pair is None or len(pair) != 2:
            raise TableError(source, where, "a pair (time in s, force in N)", repr(row))
        for j, value in enumerate(pair):
            ok = isinstance(value, numbers.Real) and not isinstance(value, bool) and math.isfinite(float(value))
            if not ok:
                raise TableError(source, f"{where}, {_COLUMNS[j]}", f"a finite number in {_UNITS[j]}", repr(value))
        t, f = float(pair[0]), float(pair[1])
        if times and not t > times[-1]:
            raise TableError(
                source,
                f"{where}, time",
                f"a time greater than the previous one, {times[-1]!r} s (times strictly increasing)",
                repr(t),
            )
        if len(times) == max_points:
            raise TableError(source, where, f"at most {max_points} points (max_points)", "more")
        times.append(t)
        forces.append(f)
    if len(times) < 2:
        raise TableError(source, "rows", "at least 2 points (time, force)", f"{len(times)}")
    return ForceTable(tuple(times), tuple(forces), source)
