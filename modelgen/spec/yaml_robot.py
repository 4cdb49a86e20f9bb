"""Load and validate a YAML robot description (schema in README.md).

The loader never trusts the file: YAML is read with ``safe_load`` after the
event stream has been checked for aliases (no "billion laughs"), the file size
is capped, every field is checked for type and range, and every numeric field
goes through :func:`modelgen.expressions.parse_quantity`.  The first problem
found raises :class:`~modelgen.errors.RobotSpecError` naming file, field and
expectation.
"""

from __future__ import annotations

import itertools
import math
import re
import stat
from pathlib import Path
from typing import Any

import sympy as sp
import yaml

from ..errors import RobotSpecError
from . import transforms as tf
from .expressions import is_identifier, parse_quantity
from .profiles import KINDS, TimeProfile
from .robot import JOINT_TYPES, REGRESSOR_KINDS, Actuator, Inertial, Joint, Parameter, RobotSpec
from .validation import validate_robot

MAX_FILE_BYTES = 1_000_000
MAX_JOINTS = 64
#: variables the plant, controller and motor-PD FMUs declare themselves (their names without an index): a robot
#: parameter, which those FMUs declare too, must not be named like one (tests/test_bad_input.py checks the list
#: against the components built for the example robots)
FMU_VARIABLE_NAMES = frozenset(
    "time q qd q0 qd0 tau tau_applied theta_m thetad_m i_a theta_d V_a solver_step h1_gain h1_time_constant "
    "h3_gain h3_time_constant q_d qd_d qdd_d qdd e s V m sigma sigma0 M_bound k0 k10 k20 Gamma theta_hat "
    "theta_hat0 theta_star Lambda KD Kp Kd chi0 chi1 lambda1 lambda2 lambda3 delta1 delta2 delta3".split()
)
RESERVED = re.compile(r"^(t|pi|sin|cos|sqrt|(q|qd|qdd|v|vd|u|tau)\d+|(m|mx|my|mz|Ixx|Ixy|Iyy|Ixz|Iyz|Izz)_\d+)$")

_TOP_KEYS = {"name", "description", "gravity", "regressor", "theta", "parameters", "joints", "base"}
_JOINT_KEYS = {"name", "type", "dh", "planar", "link", "actuator", "limits"}
_LINK_KEYS = {"name", "mass", "com", "inertia"}
_INERTIA_KEYS = ("ixx", "iyy", "izz", "ixy", "ixz", "iyz")
_ACTUATOR_KEYS = ("Jm", "Bm", "Kb", "Km", "R", "r")
_LIMIT_KEYS = ("lower", "upper", "velocity", "effort")


def read_limited(path: Path, source: str) -> str:
    """Read a text file of at most :data:`MAX_FILE_BYTES`."""
    try:
        info = path.stat()
    except OSError as exc:
        raise RobotSpecError(source, "<file>", "a readable file", exc.strerror) from None
    if not stat.S_ISREG(info.st_mode):  # a FIFO would block, /dev/zero never ends
        raise RobotSpecError(source, "<file>", "a regular file", "a device, FIFO, socket or directory")
    if info.st_size > MAX_FILE_BYTES:
        raise RobotSpecError(source, "<file>", f"at most {MAX_FILE_BYTES} bytes", f"{info.st_size} bytes")
    try:
        with path.open("rb") as f:
            data = f.read(MAX_FILE_BYTES + 1)  # the size may have changed since stat
        if len(data) > MAX_FILE_BYTES:
            raise RobotSpecError(source, "<file>", f"at most {MAX_FILE_BYTES} bytes", "more")
        return data.decode("utf-8")
    except UnicodeDecodeError:
        raise RobotSpecError(source, "<file>", "UTF-8 text", "undecodable bytes") from None
    except OSError as exc:
        raise RobotSpecError(source, "<file>", "a readable file", exc.strerror) from None


def load_yaml_robot(path: str | Path) -> RobotSpec:
    """Load a YAML robot file and return a validated :class:`RobotSpec`."""
    path = Path(path)
    source = str(path)
    return parse_yaml_robot(read_limited(path, source), source)


class _StrictLoader(yaml.SafeLoader):
    """Safe loader that refuses duplicate mapping keys (YAML silently keeps the last)."""

    def construct_mapping(self, node: yaml.MappingNode, deep: bool = False) -> dict:
        seen: set[object] = set()
        for key_node, _ in node.value:
            key = self.construct_object(key_node, deep=True)
            try:
                duplicate = key in seen
            except TypeError:
                raise yaml.constructor.ConstructorError(
                    None, None, "mapping keys must be scalars", key_node.start_mark
                ) from None
            if duplicate:
                raise yaml.constructor.ConstructorError(None, None, f"duplicate key {key!r}", key_node.start_mark)
            seen.add(key)
        return super().construct_mapping(node, deep=deep)


_MAX_DEPTH = 50


def parse_yaml_robot(text: str, source: str = "<string>") -> RobotSpec:
    """Parse YAML text (see :func:`load_yaml_robot`)."""
    try:
        depth = 0
        for event in yaml.parse(text, Loader=yaml.SafeLoader):
            if isinstance(event, yaml.AliasEvent):
                raise RobotSpecError(source, "<yaml>", "no YAML aliases (*name)", "an alias")
            if isinstance(event, (yaml.MappingStartEvent, yaml.SequenceStartEvent)):
                depth += 1
                if depth > _MAX_DEPTH:
                    line = event.start_mark.line + 1 if event.start_mark else "?"
                    raise RobotSpecError(source, f"line {line}", f"at most {_MAX_DEPTH} levels of nesting", "deeper")
            elif isinstance(event, (yaml.MappingEndEvent, yaml.SequenceEndEvent)):
                depth -= 1
        doc = yaml.load(text, Loader=_StrictLoader)
    except RecursionError:
        raise RobotSpecError(source, "<yaml>", f"at most {_MAX_DEPTH} levels of nesting", "deeper") from None
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        where = f"line {mark.line + 1}" if mark is not None else "<yaml>"
        problem = getattr(exc, "problem", None) or "syntax error"
        raise RobotSpecError(source, where, "valid YAML", problem) from None
    return _Builder(source).build(doc)


class _Builder:
    def __init__(self, source: str):
        self.source = source
        self.symbols: dict[str, sp.Symbol] = {}

    def fail(self, field: str, expected: str, got: object | None = None) -> None:
        raise RobotSpecError(self.source, field, expected, None if got is None else str(got))

    def mapping(self, value: object, field: str, keys: set[str] | tuple[str, ...]) -> dict:
        if not isinstance(value, dict):
            self.fail(field, "a mapping", type(value).__name__)
        for key in value:
            if not isinstance(key, str) or key not in keys:
                self.fail(f"{field}.{key}", "one of " + ", ".join(sorted(keys)), "unknown key")
        return value

    def quantity(self, value: object, field: str) -> sp.Expr:
        return parse_quantity(value, self.symbols, self.source, field)

    def vector(self, value: object, field: str, length: int = 3) -> tuple[sp.Expr, ...]:
        if not isinstance(value, list) or len(value) != length:
            self.fail(field, f"a list of {length} numbers", _render(value))
        return tuple(self.quantity(v, f"{field}[{i}]") for i, v in enumerate(value))

    def real(self, value: object, field: str) -> float:
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            self.fail(field, "a number", _render(value))
        try:
            number = float(value)
        except OverflowError:
            number = math.inf
        if not math.isfinite(number) or abs(number) > 1e300:
            self.fail(field, "a finite number", _render(value))
        return number

    # -- top level -------------------------------------------------------------
    def build(self, doc: Any) -> RobotSpec:
        doc = self.mapping(doc, "<root>", _TOP_KEYS)
        for key in ("name", "joints"):
            if key not in doc:
                self.fail(key, "a value (required field)", "nothing")
        name = doc["name"]
        if not is_identifier(name):
            self.fail("name", "a C identifier (letter, then letters/digits/_)", _render(name))
        description = doc.get("description", "")
        if not isinstance(description, str):
            self.fail("description", "a string", _render(description))
        parameters = self.parameters(doc.get("parameters", {}))
        regressor = doc.get("regressor", "standard")
        if regressor not in REGRESSOR_KINDS:
            self.fail("regressor", "one of " + ", ".join(REGRESSOR_KINDS), _render(regressor))
        gravity = self.vector(doc.get("gravity", [0, 0, -9.81]), "gravity")
        base = self.base(doc.get("base"))
        joints = self.joints(doc["joints"])
        theta = None
        if "theta" in doc:
            if regressor != "lumped":
                self.fail("theta", "no 'theta' unless regressor is 'lumped'", "a theta list")
            raw = doc["theta"]
            if not isinstance(raw, list) or not raw:
                self.fail("theta", "a non-empty list of parameter expressions", _render(raw))
            theta = tuple(self.quantity(v, f"theta[{i}]") for i, v in enumerate(raw))
        robot = RobotSpec(
            name=name,
            joints=joints,
            gravity=gravity,
            parameters=parameters,
            source=self.source,
            regressor=regressor,
            theta=theta,
            description=description,
            base=base,
        )
        validate_robot(robot)
        return robot

    def parameters(self, raw: object) -> dict[str, Parameter]:
        if raw is None:
            return {}
        if not isinstance(raw, dict):
            self.fail("parameters", "a mapping name -> value", type(raw).__name__)
        result: dict[str, Parameter] = {}
        for name, spec in raw.items():
            field = f"parameters.{name}"
            if not is_identifier(name):
                self.fail(field, "a parameter name that is an identifier", _render(name))
            if RESERVED.fullmatch(name):
                self.fail(field, "a name that is not reserved (states, t, pi, m_1 ...)", name)
            if name in FMU_VARIABLE_NAMES:
                self.fail(field, "a name the generated FMUs do not declare themselves (solver_step, V, KD, ...)", name)
            profile = None
            unit = description = ""
            if isinstance(spec, dict):
                self.mapping(spec, field, {"value", "unit", "description", "varies"})
                if "value" not in spec:
                    self.fail(f"{field}.value", "a number (required field)", "nothing")
                nominal = self.real(spec["value"], f"{field}.value")
                unit = spec.get("unit", "")
                description = spec.get("description", "")
                for key, text in (("unit", unit), ("description", description)):
                    if not isinstance(text, str) or len(text) > 200:
                        self.fail(f"{field}.{key}", "a string of at most 200 characters", _render(text))
                if "varies" in spec:
                    profile = self.profile(spec["varies"], f"{field}.varies", nominal)
            else:
                nominal = self.real(spec, field)
            result[name] = Parameter(name, nominal, profile, unit, description)
            self.symbols[name] = result[name].symbol
        return result

    def profile(self, raw: object, field: str, nominal: float) -> TimeProfile:
        if not isinstance(raw, dict) or "kind" not in raw:
            self.fail(field, "a mapping with 'kind' (" + ", ".join(KINDS) + ")", _render(raw))
        kind = raw["kind"]
        if kind not in KINDS:
            self.fail(f"{field}.kind", "one of " + ", ".join(KINDS), _render(kind))
        if kind == "sine":
            self.mapping(raw, field, {"kind", "offset", "amplitude", "omega", "phase"})
            vals = {k: self.real(raw.get(k, 0.0), f"{field}.{k}") for k in ("amplitude", "omega", "phase")}
            offset = self.real(raw.get("offset", nominal), f"{field}.offset")
            return TimeProfile("sine", offset=offset, **vals)
        self.mapping(raw, field, {"kind", "times", "values"})
        times = raw.get("times")
        values = raw.get("values")
        if not isinstance(times, list) or not isinstance(values, list) or not times:
            self.fail(field, "lists 'times' and 'values'", _render(raw))
        if len(times) > 10_000:
            self.fail(f"{field}.times", "at most 10000 entries", len(times))
        ts = tuple(self.real(v, f"{field}.times[{i}]") for i, v in enumerate(times))
        vs = tuple(self.real(v, f"{field}.values[{i}]") for i, v in enumerate(values))
        if any(b <= a for a, b in itertools.pairwise(ts)):
            self.fail(f"{field}.times", "strictly increasing times", _render(times))
        need = len(ts) + 1 if kind == "steps" else len(ts)
        if len(vs) != need:
            what = (
                "len(times)+1 values (before, between and after the jumps)"
                if kind == "steps"
                else "as many values as times"
            )
            self.fail(f"{field}.values", what, f"{len(vs)} values")
        if kind == "piecewise_linear" and len(ts) < 2:
            self.fail(f"{field}.times", "at least 2 points", len(ts))
        return TimeProfile(kind, times=ts, values=vs)

    def base(self, raw: object) -> sp.Matrix:
        if raw is None:
            return sp.eye(4)
        raw = self.mapping(raw, "base", {"xyz", "rpy"})
        xyz = self.vector(raw.get("xyz", [0, 0, 0]), "base.xyz")
        angles = self.vector(raw.get("rpy", [0, 0, 0]), "base.rpy")
        return tf.origin(xyz, angles)

    # -- joints ----------------------------------------------------------------
    def joints(self, raw: object) -> tuple[Joint, ...]:
        if not isinstance(raw, list) or not raw:
            self.fail("joints", "a non-empty list of joints", _render(raw))
        if len(raw) > MAX_JOINTS:
            self.fail("joints", f"at most {MAX_JOINTS} joints", f"{len(raw)} joints")
        styles = {("planar" if isinstance(j, dict) and "planar" in j else "dh") for j in raw}
        if len(styles) > 1:
            self.fail("joints", "all joints 'planar' or all 'dh', not a mix", "both")
        joints: list[Joint] = []
        names: set[str] = set()
        previous_length: sp.Expr = sp.Integer(0)
        for i, entry in enumerate(raw):
            field = f"joints[{i}]"
            entry = self.mapping(entry, field, _JOINT_KEYS)
            name = entry.get("name", f"joint{i + 1}")
            if not is_identifier(name):
                self.fail(f"{field}.name", "an identifier", _render(name))
            if name in names:
                self.fail(f"{field}.name", "a name not used by another joint", name)
            names.add(name)
            jtype = entry.get("type")
            if jtype not in JOINT_TYPES:
                self.fail(f"{field}.type", "'revolute' or 'prismatic'", _render(jtype))
            if "planar" in entry and "dh" in entry:
                self.fail(field, "either 'dh' or 'planar', not both", "both")
            if "planar" in entry:
                planar = self.mapping(entry["planar"], f"{field}.planar", {"length"})
                if "length" not in planar:
                    self.fail(f"{field}.planar.length", "a number (required field)", "nothing")
                length = self.quantity(planar["length"], f"{field}.planar.length")
                pre = tf.translation(previous_length, 0, 0)
                previous_length = length
                axis = (sp.Integer(0), sp.Integer(0), sp.Integer(1))
                if jtype == "prismatic":
                    axis = (sp.Integer(1), sp.Integer(0), sp.Integer(0))
                post = sp.eye(4)
            elif "dh" in entry:
                dh = self.mapping(entry["dh"], f"{field}.dh", {"a", "alpha", "d", "theta"})
                a, alpha, d, theta = (
                    self.quantity(dh.get(k, 0), f"{field}.dh.{k}") for k in ("a", "alpha", "d", "theta")
                )
                pre = sp.eye(4)
                axis = (sp.Integer(0), sp.Integer(0), sp.Integer(1))
                post = tf.dh_standard(a, alpha, d, theta)
            else:
                self.fail(field, "a geometry: 'dh' {a, alpha, d, theta} or 'planar' {length}", "none")
            if "link" not in entry:
                self.fail(f"{field}.link", "a mapping with mass, com, inertia (required field)", "nothing")
            link_name, inertial = self.link(entry["link"], f"{field}.link", i)
            actuator = self.actuator(entry["actuator"], f"{field}.actuator") if "actuator" in entry else None
            limits = self.limits(entry.get("limits"), f"{field}.limits")
            joints.append(Joint(name, jtype, pre, axis, post, link_name, inertial, actuator, limits))
        return tuple(joints)

    def link(self, raw: object, field: str, index: int) -> tuple[str, Inertial]:
        raw = self.mapping(raw, field, _LINK_KEYS)
        name = raw.get("name", f"link{index + 1}")
        if not is_identifier(name):
            self.fail(f"{field}.name", "an identifier", _render(name))
        for key in ("mass", "com", "inertia"):
            if key not in raw:
                self.fail(f"{field}.{key}", "a value (required field)", "nothing")
        mass = self.quantity(raw["mass"], f"{field}.mass")
        com = self.vector(raw["com"], f"{field}.com")
        inertia_raw = raw["inertia"]
        if isinstance(inertia_raw, dict):
            self.mapping(inertia_raw, f"{field}.inertia", set(_INERTIA_KEYS))
            missing = [k for k in _INERTIA_KEYS if k not in inertia_raw]
            if missing:
                self.fail(f"{field}.inertia.{missing[0]}", "a number (all of ixx iyy izz ixy ixz iyz)", "nothing")
            inertia = tuple(self.quantity(inertia_raw[k], f"{field}.inertia.{k}") for k in _INERTIA_KEYS)
        else:
            if not isinstance(inertia_raw, list) or len(inertia_raw) != 6:
                self.fail(
                    f"{field}.inertia",
                    "6 numbers [ixx, iyy, izz, ixy, ixz, iyz] about the centre of mass",
                    _render(inertia_raw),
                )
            inertia = tuple(self.quantity(v, f"{field}.inertia[{k}]") for k, v in enumerate(inertia_raw))
        return name, Inertial(mass, com, inertia)  # type: ignore[arg-type]

    def actuator(self, raw: object, field: str) -> Actuator:
        raw = self.mapping(raw, field, set(_ACTUATOR_KEYS))
        values = {}
        for key in _ACTUATOR_KEYS:
            if key not in raw:
                self.fail(f"{field}.{key}", "a number (all of Jm Bm Kb Km R r)", "nothing")
            values[key] = self.quantity(raw[key], f"{field}.{key}")
        return Actuator(**values)

    def limits(self, raw: object, field: str) -> dict[str, float]:
        if raw is None:
            return {}
        raw = self.mapping(raw, field, set(_LIMIT_KEYS))
        limits = {k: self.real(v, f"{field}.{k}") for k, v in raw.items()}
        if "lower" in limits and "upper" in limits and limits["lower"] > limits["upper"]:
            self.fail(f"{field}.lower", "lower <= upper", f"{limits['lower']} > {limits['upper']}")
        for key in ("velocity", "effort"):
            if key in limits and limits[key] < 0:
                self.fail(f"{field}.{key}", "a non-negative number", limits[key])
        return limits


def _render(value: object) -> str:
    text = repr(value)
    return text if len(text) <= 60 else text[:57] + "..."
