"""What an FMU is made of, independent of the FMI version.

A :class:`Component` lists its Float64 variables (value reference = position
in the list), the fields of its C ``ModelData`` struct, its model source
(``model.c``: ``model_defaults``, ``model_initialize``, ``model_step``) and
optional resource files (shipped under ``resources/`` in the FMU).  The
generic FMI 2 / FMI 3 layer in ``templates/fmu`` is the same for every
component.
"""

from __future__ import annotations

import math
import re
from collections.abc import Iterable
from dataclasses import dataclass, field

_NAME = re.compile(r"^[A-Za-z_][A-Za-z0-9_.]*(\[[0-9]+\])?$")
CAUSALITIES = {
    "parameter": "CAUS_PARAMETER",
    "input": "CAUS_INPUT",
    "output": "CAUS_OUTPUT",
    "local": "CAUS_LOCAL",
    "independent": "CAUS_INDEPENDENT",
}
VARIABILITIES = {
    "constant": "VAR_CONSTANT",
    "fixed": "VAR_FIXED",
    "tunable": "VAR_TUNABLE",
    "discrete": "VAR_DISCRETE",
    "continuous": "VAR_CONTINUOUS",
}

#: SI base-unit exponents of the units our variables use (FMI <BaseUnit>).
UNITS: dict[str, tuple[tuple[str, int], ...]] = {
    "s": (("s", 1),),
    "rad": (("rad", 1),),
    "rad/s": (("rad", 1), ("s", -1)),
    "rad/s2": (("rad", 1), ("s", -2)),
    "m": (("m", 1),),
    "m/s": (("m", 1), ("s", -1)),
    "m/s2": (("m", 1), ("s", -2)),
    "kg": (("kg", 1),),
    "kg.m2": (("kg", 1), ("m", 2)),
    "kg.m": (("kg", 1), ("m", 1)),
    "N": (("kg", 1), ("m", 1), ("s", -2)),
    "N.m": (("kg", 1), ("m", 2), ("s", -2)),
    "N.m.s": (("kg", 1), ("m", 2), ("s", -1)),
    "N.m/A": (("kg", 1), ("m", 2), ("s", -2), ("A", -1)),
    "V.s/rad": (("kg", 1), ("m", 2), ("s", -2), ("A", -1), ("rad", -1)),
    "Ohm": (("kg", 1), ("m", 2), ("s", -3), ("A", -2)),
    "V": (("kg", 1), ("m", 2), ("s", -3), ("A", -1)),
    "N.s/m": (("kg", 1), ("s", -1)),
    "N/m": (("kg", 1), ("s", -2)),
    "N/s": (("kg", 1), ("m", 1), ("s", -3)),
    "kg/s": (("kg", 1), ("s", -1)),
    "Hz": (("s", -1),),
    "1": (),
}


@dataclass(frozen=True)
class Variable:
    """One Float64 FMU variable stored in ``ModelData.<field>``."""

    name: str
    field: str
    causality: str
    variability: str
    start: float | None = None
    initial: str | None = None
    unit: str = ""
    description: str = ""
    depends_on: tuple[str, ...] = ()  # inputs an output depends on directly (ModelStructure)

    def __post_init__(self) -> None:
        if not _NAME.match(self.name):
            raise ValueError(f"FMU variable name {self.name!r} is not a valid structured name")
        if self.causality not in CAUSALITIES or self.variability not in VARIABILITIES:
            raise ValueError(f"{self.name}: bad causality/variability {self.causality}/{self.variability}")
        if self.start is not None and not math.isfinite(self.start):
            raise ValueError(f"{self.name}: start value must be finite")
        if self.unit and self.unit not in UNITS:
            raise ValueError(f"{self.name}: unit {self.unit!r} has no base-unit definition")


@dataclass(frozen=True)
class Field:
    """A ``double`` member of ``ModelData``, or ``double[size]`` when ``size`` is given (even 1)."""

    name: str
    size: int | None = None
    comment: str = ""


_INDEXED = re.compile(r"^([A-Za-z_][A-Za-z0-9_]*)\[([0-9]+)\]$")


def fields_from(designators: Iterable[str]) -> list[Field]:
    """``ModelData`` fields for C lvalues such as ``"M"`` or ``"t_k[0]"``.

    ``time`` first, then one field per name in first-use order; an indexed name
    becomes an array sized by its largest index + 1.
    """
    sizes: dict[str, int | None] = {"time": None}
    for designator in designators:
        m = _INDEXED.match(designator)
        if m:
            base, k = m.group(1), int(m.group(2))
            sizes[base] = max(sizes.get(base) or 0, k + 1)
        else:
            sizes.setdefault(designator, None)
    return [Field(name, size) for name, size in sizes.items()]


@dataclass
class Component:
    """An FMU before rendering: identifier, variables, data fields, C sources."""

    model_identifier: str
    description: str
    variables: list[Variable]
    fields: list[Field]
    model_source: str
    extra_sources: dict[str, str] = field(default_factory=dict)
    resources: dict[str, bytes] = field(default_factory=dict)  # name (under resources/) -> file content
    source: str = ""
    stop_time: float = 2.0
    step_size: float = 1e-3
