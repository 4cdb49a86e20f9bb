"""Writing results: CSV (header with units) and NumPy ``.npz`` (binary), atomically."""

from __future__ import annotations

import os
import tempfile
from pathlib import Path

import numpy as np

from .master import Result


def _atomic(path: Path, write) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=path.suffix, dir=path.parent)
    os.close(fd)
    try:
        write(tmp)
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


def write_csv(result: Result, path: str | Path) -> Path:
    """``time [s],comp.var [unit],…`` then one row per communication point."""
    path = Path(path)
    header = ",".join(["time [s]"] + [f"{n} [{u}]" if u else n for n, u in zip(result.names, result.units)])
    data = np.column_stack([result.time, result.values])

    def write(tmp: str) -> None:
        np.savetxt(tmp, data, delimiter=",", header=header, comments="", fmt="%.17g")

    _atomic(path, write)
    return path


def write_npz(result: Result, path: str | Path) -> Path:
    """Binary results: arrays ``time``, ``values`` and the ``names``/``units`` of the columns."""
    path = Path(path)

    def write(tmp: str) -> None:
        with open(tmp, "wb") as fh:
            np.savez(
                fh, time=result.time, values=result.values, names=np.array(result.names), units=np.array(result.units)
            )

    _atomic(path, write)
    return path
