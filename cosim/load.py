"""Read a system in any of its formats: compact YAML, SSP 1.0 ``.ssd`` or an SSP package ``.ssp``."""

from __future__ import annotations

from pathlib import Path

from .ssp import read_ssd, read_ssp
from .system import System, load_yaml_system


def load_system(path: str | Path) -> System:
    """Load a compact YAML system (``.yaml``/``.yml``), an SSP 1.0 ``.ssd`` or an SSP package ``.ssp``."""
    path = Path(path)
    suffix = path.suffix.lower()
    if suffix == ".ssd":
        return read_ssd(path)
    if suffix == ".ssp":
        return read_ssp(path)
    return load_yaml_system(path)
