"""Results: CSV (header with units) and NumPy ``.npz`` (binary), written atomically and read back."""

from __future__ import annotations

import json
import warnings
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .files import atomic_write
from .master import Result
from .system import SystemError_


def units_path(csv: str | Path) -> Path:
    """The sidecar of a CSV result that holds its units: ``<stem>.units.json`` beside it."""
    csv = Path(csv)
    return csv.with_name(csv.stem + ".units.json")


def write_csv(result: Result, path: str | Path) -> Path:
    """``time,comp.var,…`` (plain names, as ``fmpy.util.read_csv``, pandas and ``fmpy simulate --input-file``
    read them) then one row per communication point; the units go to :func:`units_path` ({"time": "s", …})."""
    path = Path(path)
    header = ",".join(["time", *result.names])
    data = np.column_stack([result.time, result.values])

    def write(tmp: str) -> None:
        np.savetxt(tmp, data, delimiter=",", header=header, comments="", fmt="%.17g")

    def write_units(tmp: str) -> None:
        units = {"time": "s", **{n: u for n, u in zip(result.names, result.units)}}
        Path(tmp).write_text(json.dumps(units, indent=1) + "\n", encoding="utf-8")

    atomic_write(units_path(path), write_units)
    atomic_write(path, write)
    return path


def write_npz(result: Result, path: str | Path) -> Path:
    """Binary results: arrays ``time``, ``values`` and the ``names``/``units`` of the columns."""
    path = Path(path)

    def write(tmp: str) -> None:
        with open(tmp, "wb") as fh:
            np.savez(
                fh, time=result.time, values=result.values, names=np.array(result.names), units=np.array(result.units)
            )

    atomic_write(path, write)
    return path


class ResultFileError(SystemError_):
    """A result file cannot be read (one line: file, field, expectation)."""


def variable(name: str) -> str:
    """The variable part of ``component.variable`` (the whole name if it has no dot)."""
    return name.split(".", 1)[1] if "." in name else name


def column_of(names: list[str], var: str) -> int | None:
    """Index of the first column whose variable part is ``var`` (None if there is none)."""
    for k, name in enumerate(names):
        if variable(name) == var:
            return k
    return None


@dataclass(frozen=True)
class ResultTable:
    """Time series read back from a result file (the recorded part of a :class:`~.master.Result`)."""

    time: np.ndarray
    names: list[str]
    units: list[str]
    values: np.ndarray  # (len(time), len(names))
    source: str = "<memory>"

    def __getitem__(self, name: str) -> np.ndarray:
        return self.values[:, self.names.index(name)]


def _split_header(cell: str) -> tuple[str, str]:
    """``'comp.var [unit]'`` → ``('comp.var', 'unit')``; variable names hold no spaces, units are bracketed."""
    cell = cell.strip()
    if " " in cell:
        name, rest = cell.split(" ", 1)
        rest = rest.strip()
        if rest.startswith("[") and rest.endswith("]"):
            return name, rest[1:-1]
        return cell, ""
    return cell, ""


def _check_table(source: str, time: np.ndarray, values: np.ndarray, names: list[str]) -> None:
    if time.size < 1:
        raise ResultFileError(source, "<data>", "at least one row")
    if not np.all(np.isfinite(time)) or np.any(np.diff(time) <= 0):
        raise ResultFileError(source, "time", "strictly increasing finite times")
    bad = [n for n in names if not n or "." not in n]
    if bad:
        raise ResultFileError(source, "<header>", "column names 'component.variable'", repr(bad[0]))


def _load_csv(path: Path) -> ResultTable:
    source = str(path)
    try:
        with open(path, encoding="utf-8") as fh:
            header = fh.readline().rstrip("\r\n")
    except UnicodeDecodeError:
        raise ResultFileError(source, "<header>", "a text CSV written by `cosim run`", "binary data") from None
    cells = header.split(",")
    first, _ = _split_header(cells[0])
    if first != "time" or len(cells) < 2:
        raise ResultFileError(source, "<header>", "'time,component.variable,…'", repr(header[:60]))
    names, units = zip(*[_split_header(c) for c in cells[1:]])
    sidecar = units_path(path)
    if sidecar.is_file():  # plain header (cosim run): the units are beside it
        try:
            known = json.loads(sidecar.read_text(encoding="utf-8"))
        except (OSError, UnicodeDecodeError, ValueError) as exc:
            raise ResultFileError(str(sidecar), "<file>", "a JSON mapping column -> unit", str(exc)) from None
        if not isinstance(known, dict):
            raise ResultFileError(str(sidecar), "<file>", "a JSON mapping column -> unit", type(known).__name__)
        units = tuple(str(known.get(n, u)) for n, u in zip(names, units))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # an empty data section is reported below, not warned about
        try:
            data = np.loadtxt(path, delimiter=",", skiprows=1, ndmin=2, dtype=float)
        except ValueError as exc:
            raise ResultFileError(source, "<data>", f"{len(cells)} numbers per row", str(exc).splitlines()[0]) from None
    if data.shape[0] == 0:
        raise ResultFileError(source, "<data>", "at least one row")
    if data.shape[1] != len(cells):
        raise ResultFileError(source, "<data>", f"{len(cells)} numbers per row", str(data.shape[1]))
    time, values = data[:, 0], data[:, 1:]
    _check_table(source, time, values, list(names))
    return ResultTable(time, list(names), list(units), values, source)


def _load_npz(path: Path) -> ResultTable:
    source = str(path)
    try:
        with np.load(path, allow_pickle=False) as z:
            missing = [k for k in ("time", "values", "names", "units") if k not in z.files]
            if missing:
                raise ResultFileError(source, missing[0], "arrays time, values, names, units (as `cosim run` writes)")
            time = np.asarray(z["time"], dtype=float)
            values = np.asarray(z["values"], dtype=float)
            names = [str(n) for n in z["names"]]
            units = [str(u) for u in z["units"]]
    except ResultFileError:
        raise
    except (OSError, ValueError, EOFError) as exc:
        raise ResultFileError(source, "<file>", "a NumPy .npz written by `cosim run`", type(exc).__name__) from None
    if time.ndim != 1 or values.ndim != 2 or values.shape != (time.size, len(names)) or len(units) != len(names):
        raise ResultFileError(
            source, "values", f"a ({time.size}, {len(names)}) array matching time and names", str(values.shape)
        )
    _check_table(source, time, values, names)
    return ResultTable(time, names, units, values, source)


def load_result(path: str | Path) -> ResultTable:
    """Read a result written by :func:`write_csv` (``.csv``) or :func:`write_npz` (``.npz``).

    Raises :class:`ResultFileError` with one line naming the file, the field and the expectation.
    """
    path = Path(path)
    if not path.is_file():
        raise ResultFileError(path, "<file>", "an existing result file (.csv or .npz from `cosim run`)")
    suffix = path.suffix.lower()
    if suffix == ".npz":
        return _load_npz(path)
    if suffix == ".csv":
        return _load_csv(path)
    raise ResultFileError(path, "<file>", "a .csv or .npz result file", repr(path.suffix))
