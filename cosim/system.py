"""A co-simulation system: components (FMUs), parameters, connections, step — and its compact YAML form.

``parse_system`` validates a document (the same for YAML and SSP, :mod:`cosim.ssp`); errors name the
file, the field and the expectation.  The format: docs/systems.md.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass, field
from pathlib import Path

import yaml

ALGORITHMS = ("gauss-seidel", "jacobi")
LOOP_SOLVERS = ("newton", "fixed-point")
_NAME = re.compile(r"^[A-Za-z][A-Za-z0-9_]{0,63}$")


class SystemError_(ValueError):
    """A system description is invalid (one line: file, field, expectation)."""

    def __init__(self, source: str, field_: str, expected: str, got: str | None = None):
        msg = f"{source}: {field_}: expected {expected}"
        if got is not None:
            msg += f", got {got}"
        super().__init__(msg)


@dataclass(frozen=True)
class ComponentSpec:
    """One FMU instance of the system."""

    name: str
    fmu: Path
    parameters: dict[str, float] = field(default_factory=dict)
    every: int = 1


@dataclass(frozen=True)
class Connection:
    """Output ``src.var`` feeds input ``dst.var``."""

    src: str
    src_var: str
    dst: str
    dst_var: str

    def __str__(self) -> str:
        return f"{self.src}.{self.src_var} -> {self.dst}.{self.dst_var}"


@dataclass(frozen=True)
class System:
    """A validated system description."""

    name: str
    components: dict[str, ComponentSpec]
    connections: tuple[Connection, ...]
    step: float
    stop_time: float
    algorithm: str = "gauss-seidel"
    loop_tolerance: float = 1e-10
    loop_iterations: int = 0  # 0: refuse algebraic loops
    source: str = "<memory>"
    record: tuple[str, ...] = ()  # extra outputs to record, besides the connected ones
    description: str = ""  # free text (a scenario's claim), optional
    loop_solver: str = "newton"  # or "fixed-point" (see cosim.master.LoopSolver)


def _split(endpoint: object, source: str, where: str) -> tuple[str, str]:
    if not isinstance(endpoint, str) or "." not in endpoint:
        raise SystemError_(source, where, "'component.variable'", repr(endpoint))
    comp, var = endpoint.split(".", 1)
    return comp, var


def _positive(value: object, source: str, where: str) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not value > 0:
        raise SystemError_(source, where, "a positive number", repr(value))
    return float(value)


MAX_STEPS = 10**9  # macro steps of one run: beyond, the result table alone would not fit in memory


def whole_steps(step: float, stop_time: float, source: str, where: str) -> int:
    """The number of macro steps stop_time / step, which must be a finite whole number (to 1e-9) ≤ MAX_STEPS.

    A stop time between two communication points is refused rather than rounded (0.01 s at 0.7 ms would
    otherwise stop at 0.0098 s)."""
    if not (math.isfinite(step) and math.isfinite(stop_time)):
        raise SystemError_(source, where, "a finite step and stop time", f"step {step!r}, stop_time {stop_time!r}")
    ratio = stop_time / step
    if not ratio <= MAX_STEPS:
        raise SystemError_(source, where, f"at most {MAX_STEPS} macro steps", f"{ratio:.3g}")
    steps = round(ratio)
    if steps < 1 or abs(ratio - steps) > 1e-9 * max(steps, 1):
        raise SystemError_(
            source,
            where,
            "a stop time that is a whole number of macro steps",
            f"stop_time {stop_time:g} s / step {step:g} s = {ratio:.6g}",
        )
    return steps


def parse_system(doc: object, source: str, base: Path) -> System:
    """Build a :class:`System` from the parsed YAML mapping."""
    if not isinstance(doc, dict):
        raise SystemError_(source, "<root>", "a mapping")
    allowed = {
        "name",
        "step",
        "stop_time",
        "algorithm",
        "components",
        "connections",
        "loop_tolerance",
        "loop_iterations",
        "loop_solver",
        "description",
        "record",
    }
    for key in doc:
        if key not in allowed:
            raise SystemError_(source, str(key), "one of " + ", ".join(sorted(allowed)), "unknown key")
    name = doc.get("name", Path(source).stem)
    if not isinstance(name, str) or not _NAME.match(name):
        raise SystemError_(source, "name", "an identifier", repr(name))
    step = _positive(doc.get("step"), source, "step")
    stop = _positive(doc.get("stop_time"), source, "stop_time")
    whole_steps(step, stop, source, "stop_time")
    algorithm = doc.get("algorithm", "gauss-seidel")
    if algorithm not in ALGORITHMS:
        raise SystemError_(source, "algorithm", " or ".join(ALGORITHMS), repr(algorithm))
    raw = doc.get("components")
    if not isinstance(raw, dict) or not raw:
        raise SystemError_(source, "components", "a non-empty mapping name -> {fmu, parameters, every}")
    comps: dict[str, ComponentSpec] = {}
    for cname, spec in raw.items():
        where = f"components.{cname}"
        if not isinstance(cname, str) or not _NAME.match(cname):
            raise SystemError_(source, where, "a component name that is an identifier")
        if not isinstance(spec, dict) or "fmu" not in spec:
            raise SystemError_(source, where, "a mapping with 'fmu'")
        for key in spec:
            if key not in ("fmu", "parameters", "every"):
                raise SystemError_(source, f"{where}.{key}", "fmu, parameters or every", "unknown key")
        path = (base / str(spec["fmu"])).resolve()
        if not path.is_file():
            raise SystemError_(source, f"{where}.fmu", "an existing .fmu file", str(path))
        params = spec.get("parameters", {}) or {}
        if not isinstance(params, dict):
            raise SystemError_(source, f"{where}.parameters", "a mapping variable -> number")
        clean: dict[str, float] = {}
        for pname, value in params.items():
            if isinstance(value, bool) or not isinstance(value, (int, float)):
                raise SystemError_(source, f"{where}.parameters.{pname}", "a number", repr(value))
            clean[str(pname)] = float(value)
        every = spec.get("every", 1)
        if isinstance(every, bool) or not isinstance(every, int) or every < 1:
            raise SystemError_(source, f"{where}.every", "a positive integer", repr(every))
        comps[cname] = ComponentSpec(cname, path, clean, every)
    conns = []
    for k, entry in enumerate(doc.get("connections", []) or []):
        where = f"connections[{k}]"
        if not isinstance(entry, (list, tuple)) or len(entry) != 2:
            raise SystemError_(source, where, "[from 'comp.output', to 'comp.input']", repr(entry))
        s, sv = _split(entry[0], source, where)
        d, dv = _split(entry[1], source, where)
        for c in (s, d):
            if c not in comps:
                raise SystemError_(source, where, f"a declared component (one of {', '.join(comps)})", c)
        conns.append(Connection(s, sv, d, dv))
    targets = [(c.dst, c.dst_var) for c in conns]
    dup = {t for t in targets if targets.count(t) > 1}
    if dup:
        t = sorted(dup)[0]
        raise SystemError_(source, "connections", "each input fed by one output only", f"{t[0]}.{t[1]} twice")
    tol = _positive(doc.get("loop_tolerance", 1e-10), source, "loop_tolerance")
    iters = doc.get("loop_iterations", 0)
    if isinstance(iters, bool) or not isinstance(iters, int) or iters < 0:
        raise SystemError_(source, "loop_iterations", "a non-negative integer", repr(iters))
    record = doc.get("record", []) or []
    if not isinstance(record, list) or not all(isinstance(r, str) and "." in r for r in record):
        raise SystemError_(source, "record", "a list of 'component.variable'", repr(record))
    for r in record:
        if r.split(".", 1)[0] not in comps:
            raise SystemError_(source, "record", f"a declared component (one of {', '.join(comps)})", r)
    description = doc.get("description", "")
    if description is None:
        description = ""
    if not isinstance(description, str):
        raise SystemError_(source, "description", "a text", repr(description))
    solver = doc.get("loop_solver", "newton")
    if solver not in LOOP_SOLVERS:
        raise SystemError_(source, "loop_solver", " or ".join(LOOP_SOLVERS), repr(solver))
    return System(
        name,
        comps,
        tuple(conns),
        step,
        stop,
        algorithm,
        tol,
        iters,
        source,
        tuple(record),
        description.strip(),
        loop_solver=solver,
    )


def load_yaml_system(path: Path) -> System:
    """Load a compact YAML system (``.yaml``/``.yml``); see :func:`cosim.load.load_system` for every format."""
    source = str(path)
    if not path.is_file():
        raise SystemError_(source, "<file>", "an existing system file")
    try:
        doc = yaml.safe_load(path.read_text(encoding="utf-8"))
    except yaml.YAMLError as exc:
        raise SystemError_(source, "<yaml>", "valid YAML", str(getattr(exc, "problem", exc))) from None
    return parse_system(doc, source, path.parent)
