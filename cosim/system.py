"""A co-simulation system: components (FMUs), parameters, connections, step — and its compact YAML form.

``parse_system`` validates a document (the same for YAML and SSP, :mod:`cosim.ssp`); errors name the
file, the field and the expectation.  The format and its limits: docs/systems.md.
"""

from __future__ import annotations

import math
import os
import re
import stat
from collections import Counter
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from functools import lru_cache
from pathlib import Path
from typing import Any

import yaml

ALGORITHMS = ("gauss-seidel", "jacobi")
LOOP_SOLVERS = ("newton", "fixed-point")
_NAME = re.compile(r"[A-Za-z][A-Za-z0-9_]{0,63}")  # component and system names (fullmatch: no trailing newline)
# FMU variable names: 1–256 characters, no control characters (C0, DEL, C1, line/paragraph separators)
_VARIABLE = re.compile(r"[^\x00-\x1f\x7f-\x9f\u2028\u2029]{1,256}")
_TEXT_CONTROL = re.compile(r"[\x00-\x08\x0b\x0c\x0e-\x1f\x7f-\x9f\u2028\u2029]")  # not allowed in free text

MAX_SYSTEM_BYTES = 1 << 20  # size limit of a YAML/SSD system file (and of a --set-file)
MAX_YAML_DEPTH = 32  # nesting levels of a YAML document
MAX_YAML_NODES = 200_000  # YAML nodes visited (aliases counted at every use)
MAX_STEPS = 10**8  # macro steps of one run
MAX_LOOP_ITERATIONS = 10_000  # loop_iterations


class SystemError_(ValueError):
    """A system description is invalid (one line: file, field, expectation)."""

    def __init__(self, source: str, field_: str, expected: str, got: str | None = None):
        msg = f"{source}: {field_}: expected {expected}"
        if got is not None:
            msg += f", got {got}"
        super().__init__(_one_line(msg))


def _one_line(text: str) -> str:
    """``text`` with control characters escaped (a message is one line whatever a name holds)."""
    return re.sub(r"[\x00-\x1f\x7f-\x9f\u2028\u2029]", lambda m: repr(m.group())[1:-1], text)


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


def _show(value: object, limit: int = 80) -> str:
    """A short ``repr`` of a value for a message."""
    try:
        text = repr(value)
    except ValueError:  # an int over Python's 4300-digit conversion limit
        text = f"an integer of {value.bit_length()} bits" if isinstance(value, int) else type(value).__name__
    return text if len(text) <= limit else text[: limit - 3] + "..."


def _real(value: object) -> float | None:
    """``value`` as a finite float, or None (a bool, a non-number, NaN, ±inf, an int beyond the float range)."""
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        return None
    try:
        number = float(value)
    except OverflowError:
        return None
    return number if math.isfinite(number) else None


def _positive(value: object, source: str, where: str) -> float:
    number = _real(value)
    if number is None:
        raise SystemError_(source, where, "a finite positive number", _show(value))
    if not number > 0:
        raise SystemError_(source, where, "a positive number", _show(value))
    return number


def _count(value: object, source: str, where: str, low: int, high: int) -> int:
    if isinstance(value, bool) or not isinstance(value, int) or not low <= value <= high:
        raise SystemError_(source, where, f"an integer from {low} to {high}", _show(value))
    return value


def check_name(name: object, source: str, where: str, what: str = "an identifier") -> str:
    """A component or system name: a letter, then letters, digits or ``_`` (at most 64 characters)."""
    if not isinstance(name, str) or not _NAME.fullmatch(name):
        raise SystemError_(source, where, f"{what} ([A-Za-z][A-Za-z0-9_]*, at most 64 characters)", _show(name))
    return name


def check_variable(name: object, source: str, where: str) -> str:
    """An FMU variable name: 1–256 characters, no control characters, no surrounding white space."""
    if not isinstance(name, str) or not _VARIABLE.fullmatch(name) or name != name.strip():
        raise SystemError_(
            source,
            where,
            "a variable name (1-256 characters, no control characters or surrounding spaces)",
            _show(name),
        )
    return name


def split_endpoint(endpoint: object, components: object, source: str, where: str) -> tuple[str, str]:
    """``'component.variable'`` split and checked: a declared component, a valid variable name."""
    if not isinstance(endpoint, str) or "." not in endpoint:
        raise SystemError_(source, where, "'component.variable'", _show(endpoint))
    comp, var = endpoint.split(".", 1)
    if comp not in components:  # type: ignore[operator]
        names = ", ".join(components)  # type: ignore[call-overload]
        raise SystemError_(source, where, f"a declared component (one of {names})", _show(comp))
    check_variable(var, source, where)
    return comp, var


def whole_steps(step: float, stop_time: float, source: str, where: str) -> int:
    """The number of macro steps stop_time / step, which must be a finite whole number (to 1e-9) ≤ MAX_STEPS.

    A stop time between two communication points is refused rather than rounded (0.01 s at 0.7 ms would
    otherwise stop at 0.0098 s)."""
    if not (math.isfinite(step) and math.isfinite(stop_time) and step > 0 and stop_time > 0):
        raise SystemError_(
            source, where, "a finite positive step and stop time", f"step {step!r}, stop_time {stop_time!r}"
        )
    ratio = stop_time / step
    if not ratio <= MAX_STEPS:
        raise SystemError_(source, where, f"at most {MAX_STEPS} macro steps (stop_time / step)", f"{ratio:.3g}")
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
        raise SystemError_(source, "<root>", "a mapping", type(doc).__name__)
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
            raise SystemError_(source, _one_line(str(key)), "one of " + ", ".join(sorted(allowed)), "unknown key")
    name = check_name(doc.get("name", Path(source).stem), source, "name")
    step = _positive(doc.get("step"), source, "step")
    stop = _positive(doc.get("stop_time"), source, "stop_time")
    whole_steps(step, stop, source, "stop_time")
    algorithm = doc.get("algorithm", "gauss-seidel")
    if not isinstance(algorithm, str) or algorithm not in ALGORITHMS:
        raise SystemError_(source, "algorithm", " or ".join(ALGORITHMS), _show(algorithm))
    raw = doc.get("components")
    if not isinstance(raw, dict) or not raw:
        raise SystemError_(
            source, "components", "a non-empty mapping name -> {fmu, parameters, every}", type(raw).__name__
        )
    comps: dict[str, ComponentSpec] = {}
    for cname, spec in raw.items():
        where = f"components.{_one_line(str(cname))}"
        check_name(cname, source, where, "a component name that is an identifier")
        if not isinstance(spec, dict) or "fmu" not in spec:
            raise SystemError_(source, where, "a mapping with 'fmu'", _show(spec))
        for key in spec:
            if key not in ("fmu", "parameters", "every"):
                raise SystemError_(source, f"{where}.{_one_line(str(key))}", "fmu, parameters or every", "unknown key")
        fmu = spec["fmu"]
        if not isinstance(fmu, str) or not fmu or _TEXT_CONTROL.search(fmu) or "\n" in fmu or "\r" in fmu:
            raise SystemError_(source, f"{where}.fmu", "a file path (text without control characters)", _show(fmu))
        try:
            path = (base / fmu).resolve()
            exists = path.is_file()
        except (OSError, ValueError, RuntimeError) as exc:  # a name too long, a symlink loop
            raise SystemError_(source, f"{where}.fmu", "an existing .fmu file", f"{fmu!r} ({exc})") from None
        if not exists:
            raise SystemError_(source, f"{where}.fmu", "an existing .fmu file", str(path))
        params = spec.get("parameters", {})
        if params is None:
            params = {}
        if not isinstance(params, dict):
            raise SystemError_(source, f"{where}.parameters", "a mapping variable -> number", _show(params))
        clean: dict[str, float] = {}
        for pname, value in params.items():
            check_variable(pname, source, f"{where}.parameters")
            number = _real(value)
            if number is None:
                raise SystemError_(source, f"{where}.parameters.{pname}", "a finite number", _show(value))
            clean[pname] = number
        every = _count(spec.get("every", 1), source, f"{where}.every", 1, MAX_STEPS)
        comps[cname] = ComponentSpec(cname, path, clean, every)
    raw_conns = doc.get("connections", [])
    if raw_conns is None:
        raw_conns = []
    if not isinstance(raw_conns, list):
        raise SystemError_(source, "connections", "a list of [from 'comp.output', to 'comp.input']", _show(raw_conns))
    conns = []
    for k, entry in enumerate(raw_conns):
        where = f"connections[{k}]"
        if not isinstance(entry, (list, tuple)) or len(entry) != 2:
            raise SystemError_(source, where, "[from 'comp.output', to 'comp.input']", _show(entry))
        s, sv = split_endpoint(entry[0], comps, source, where)
        d, dv = split_endpoint(entry[1], comps, source, where)
        conns.append(Connection(s, sv, d, dv))
    twice = [t for t, n in Counter((c.dst, c.dst_var) for c in conns).items() if n > 1]
    if twice:
        t = sorted(twice)[0]
        raise SystemError_(source, "connections", "each input fed by one output only", f"{t[0]}.{t[1]} twice")
    tol = _positive(doc.get("loop_tolerance", 1e-10), source, "loop_tolerance")
    iters = _count(doc.get("loop_iterations", 0), source, "loop_iterations", 0, MAX_LOOP_ITERATIONS)
    record = doc.get("record", [])
    if record is None:
        record = []
    if not isinstance(record, list):
        raise SystemError_(source, "record", "a list of 'component.variable'", _show(record))
    for k, r in enumerate(record):
        split_endpoint(r, comps, source, f"record[{k}]")
    description = doc.get("description", "")
    if description is None:
        description = ""
    if not isinstance(description, str):
        raise SystemError_(source, "description", "a text", _show(description))
    bad = _TEXT_CONTROL.search(description)
    if bad:
        raise SystemError_(source, "description", "a text without control characters", _show(bad.group()))
    solver = doc.get("loop_solver", "newton")
    if not isinstance(solver, str) or solver not in LOOP_SOLVERS:
        raise SystemError_(source, "loop_solver", " or ".join(LOOP_SOLVERS), _show(solver))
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


def read_text(path: str | Path, source: str | None = None, what: str = "system file") -> str:
    """The UTF-8 text of a regular file of at most :data:`MAX_SYSTEM_BYTES` (at most that + 1 bytes are read;
    a FIFO, a device or a directory is refused without blocking; a UTF-8 byte order mark is dropped)."""
    source = source or str(path)
    try:
        fd = os.open(path, os.O_RDONLY | getattr(os, "O_NONBLOCK", 0) | getattr(os, "O_NOCTTY", 0))
    except FileNotFoundError:
        raise SystemError_(source, "<file>", f"an existing {what}") from None
    except (OSError, ValueError) as exc:
        raise SystemError_(source, "<file>", f"a readable {what}", getattr(exc, "strerror", None) or str(exc)) from None
    mode = os.fstat(fd).st_mode
    if not stat.S_ISREG(mode):
        os.close(fd)
        kind = "a directory" if stat.S_ISDIR(mode) else "a FIFO" if stat.S_ISFIFO(mode) else "a special file"
        raise SystemError_(source, "<file>", f"a regular {what}", kind)
    with os.fdopen(fd, "rb") as fh:
        try:
            data = fh.read(MAX_SYSTEM_BYTES + 1)
        except OSError as exc:
            raise SystemError_(source, "<file>", f"a readable {what}", exc.strerror or str(exc)) from None
    if len(data) > MAX_SYSTEM_BYTES:
        raise SystemError_(source, "<file>", f"at most {MAX_SYSTEM_BYTES} bytes", "a larger file")
    return decode_utf8(data, source)


def decode_utf8(data: bytes, source: str) -> str:
    """``data`` as UTF-8 text (a leading byte order mark dropped); UTF-16/32, NUL bytes, bad bytes refused."""
    if data.startswith((b"\xff\xfe", b"\xfe\xff", b"\x00\x00\xfe\xff")):
        raise SystemError_(source, "<file>", "UTF-8 text", "a UTF-16/UTF-32 byte order mark")
    if data.startswith(b"\xef\xbb\xbf"):
        data = data[3:]
    nul = data.find(b"\x00")
    if nul >= 0:
        raise SystemError_(source, "<file>", "UTF-8 text", f"a NUL byte at offset {nul} (UTF-16?)")
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise SystemError_(
            source, "<file>", "UTF-8 text", f"byte 0x{data[exc.start]:02x} at offset {exc.start}"
        ) from None


class _Loader(yaml.SafeLoader):
    """PyYAML's safe loader, with YAML 1.2 floats (``1e-3`` is a number, not a string)."""


_Loader.add_implicit_resolver(
    "tag:yaml.org,2002:float",
    re.compile(r"^[-+]?(?:[0-9][0-9_]*)(?:\.[0-9_]*)?[eE][-+]?[0-9]+$"),
    list("-+0123456789"),
)


def load_yaml(text: str, source: str) -> object:
    """Parse one YAML document safely: at most :data:`MAX_YAML_DEPTH` levels and :data:`MAX_YAML_NODES` nodes,
    unique keys in every mapping (a repeated key is refused, not silently replaced)."""
    loader = _Loader(text)
    try:
        node = loader.get_single_node()
        if node is None:
            return None
        _check_nodes(node, source)
        return loader.construct_document(node)
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        where = f" (line {mark.line + 1}, column {mark.column + 1})" if mark is not None else ""
        problem = getattr(exc, "problem", None) or str(exc).splitlines()[0]
        raise SystemError_(source, "<yaml>", "valid YAML", f"{problem}{where}") from None
    except SystemError_:
        raise
    except RecursionError:
        raise SystemError_(source, "<yaml>", f"at most {MAX_YAML_DEPTH} levels of nesting", "deeper") from None
    except ValueError as exc:  # an integer literal over Python's 4300-digit limit, a bad date
        raise SystemError_(source, "<yaml>", "valid YAML values", str(exc).splitlines()[0][:100]) from None
    finally:
        loader.dispose()


def _check_nodes(root: yaml.Node, source: str) -> None:
    """Depth, node count and unique keys of a composed YAML document (iteratively: no recursion)."""
    todo: list[tuple[yaml.Node, str, int]] = [(root, "", 0)]
    visited = 0
    while todo:
        node, where, depth = todo.pop()
        visited += 1
        if visited > MAX_YAML_NODES:
            raise SystemError_(source, "<yaml>", f"at most {MAX_YAML_NODES} nodes (aliases counted at each use)")
        if depth > MAX_YAML_DEPTH:
            raise SystemError_(source, where or "<root>", f"at most {MAX_YAML_DEPTH} levels of nesting", "deeper")
        if isinstance(node, yaml.MappingNode):
            seen: dict[object, int] = {}
            for key, value in node.value:
                label = key.value if isinstance(key, yaml.ScalarNode) else None
                if label is not None and key.tag != "tag:yaml.org,2002:merge":
                    if label in seen:
                        raise SystemError_(
                            source,
                            _one_line(f"{where}.{label}" if where else str(label)),
                            "unique keys in a mapping",
                            f"{label!r} twice (lines {seen[label]} and {key.start_mark.line + 1})",
                        )
                    seen[label] = key.start_mark.line + 1
                todo.append((key, where, depth + 1))
                todo.append((value, f"{where}.{label}" if where else str(label), depth + 1))
        elif isinstance(node, yaml.SequenceNode):
            for k, item in enumerate(node.value):
                todo.append((item, f"{where}[{k}]", depth + 1))


def load_yaml_system(path: Path) -> System:
    """Load a compact YAML system (``.yaml``/``.yml``); see :func:`cosim.load.load_system` for every format."""
    source = str(path)
    doc = load_yaml(read_text(path, source), source)
    return parse_system(doc, source, path.parent)


def targets(key: str) -> list[str]:
    """The ``COMP.NAME`` variables a design parameter sets (``A.x+B.y``: both)."""
    return [part.strip() for part in key.split("+")]


def set_parameters(system: System, values: Mapping[tuple[str, str], float]) -> System:
    """``system`` with each (component, variable) of ``values`` set (a new System; the names taken as given)."""
    from dataclasses import replace

    components = dict(system.components)
    for (comp, var), value in values.items():
        spec = components[comp]
        components[comp] = replace(spec, parameters={**spec.parameters, var: float(value)})
    return replace(system, components=components)


def with_parameters(system: System, names: Sequence[str], values: Sequence[float]) -> System:
    """``system`` with the design parameters ``names`` set to ``values`` (a new System; ``A.x+B.y`` sets both)."""
    pairs: dict[tuple[str, str], float] = {}
    for key, value in zip(names, values, strict=True):
        for target in targets(key):
            comp, _, var = target.partition(".")
            pairs[comp, var] = value
    return set_parameters(system, pairs)


def settable(variable: Any) -> bool:
    """Whether a system may set this FMU variable (fmpy's ScalarVariable): a parameter or an input, not a
    constant."""
    return variable.causality in ("parameter", "input") and variable.variability != "constant"


def start_values(fmu: str | Path) -> dict[str, float]:
    """The start value of every variable of ``fmu`` that has a numeric one (its model description; read once
    per file version, so a rebuilt FMU is read again)."""
    info = os.stat(fmu)
    return dict(_start_values(str(fmu), info.st_mtime_ns, info.st_size))


@lru_cache(maxsize=128)
def _start_values(fmu: str, mtime_ns: int, size: int) -> dict[str, float]:
    from fmpy import read_model_description

    out = {}
    for v in read_model_description(fmu).modelVariables:
        if v.start is not None:
            try:
                out[v.name] = float(v.start)
            except (TypeError, ValueError):
                pass
    return out


def parameter_value(system: System, component: str, name: str) -> float:
    """A parameter of ``component``: as ``system`` sets it, else the FMU's start value (KeyError if neither)."""
    spec = system.components[component]
    if name in spec.parameters:
        return float(spec.parameters[name])
    values = start_values(spec.fmu)
    if name not in values:
        raise KeyError(f"{component}.{name}")
    return values[name]
