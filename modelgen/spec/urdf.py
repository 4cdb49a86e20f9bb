"""Import a URDF as a :class:`~modelgen.spec.RobotSpec`: a serial chain or a kinematic tree.

The file is not trusted: its size is capped, ``<!DOCTYPE``/``<!ENTITY`` are refused before parsing,
and every number is parsed strictly as a finite decimal and made an exact SymPy number.

Its moving joints, less those locked (``lock``, or every moving joint off the path to ``tip``), become
:class:`~modelgen.spec.Joint` s in the URDF's depth-first order; each one's parent is the nearest moving
joint above it (``pre`` = the rigid joints between the two · origin), so several moving branches (fingers,
two arms on a torso) make a tree.  Every other link hangs rigidly on the nearest moving link above it,
through fixed joints and locked joints (at their locked value), and its mass is merged into that link; links
before the first moving joints are the fixed base.  A mimic joint q_j = m q_i + b whose leader i is locked is
locked at m q_i + b.  Names that are not C identifiers are mapped to identifiers (``RobotSpec.renamed``).
The mapping, the rounding of quarter turns and the inertial origins are in docs/urdf.md.
"""

from __future__ import annotations

import math
import re
import xml.etree.ElementTree as ET
from collections.abc import Mapping, Sequence
from dataclasses import replace
from pathlib import Path
from typing import NoReturn

import sympy as sp

from ..errors import RobotSpecError
from . import transforms as tf
from .expressions import is_identifier, to_sympy_number
from .robot import Inertial, Joint, Mimic, RobotSpec
from .validation import validate_robot
from .yaml_robot import MAX_FILE_BYTES, MAX_JOINTS, read_limited

__all__ = ["DEFAULT_GRAVITY", "load_urdf", "merge_bodies", "parse_urdf", "safe_identifier"]

DEFAULT_GRAVITY: tuple[sp.Expr, sp.Expr, sp.Expr] = (sp.Integer(0), sp.Integer(0), sp.Rational("-9.81"))

_MOVING = {"revolute": "revolute", "continuous": "revolute", "prismatic": "prismatic"}
_UNSUPPORTED = {
    "floating": "a floating joint (6-DOF free body) is not a serial-chain joint",
    "planar": "a planar joint (3-DOF) is not a serial-chain joint",
}
_INERTIA_KEYS = ("ixx", "iyy", "izz", "ixy", "ixz", "iyz")
_LIMIT_KEYS = ("lower", "upper", "velocity", "effort")
_DECIMAL = re.compile(r"^[+-]?(?:\d+\.?\d*|\.\d+)(?:[eE][+-]?\d+)?$")
MAX_URDF_JOINTS = 512  # all joints, fixed ones included
_FORBIDDEN = re.compile(r"<!\s*(DOCTYPE|ENTITY)", re.IGNORECASE)
_ANGLE_SNAP = 1e-14
_ANGLE_STEPS = 2  # multiples of pi/2 (quarter turns) are recognised
_TRIG_DIGITS = 30  # precision of the sines and cosines of other angles


def load_urdf(
    path: str | Path,
    gravity: Sequence[float | sp.Expr] | None = None,
    lock: Mapping[str, float] | None = None,
    tip: str | None = None,
) -> RobotSpec:
    """Load a URDF file and return a validated serial-chain :class:`RobotSpec`.

    ``gravity`` overrides the gravity vector in the world (= root link) frame;
    the default is (0, 0, −9.81) m/s².  ``lock`` freezes moving joints at the given
    values (rad or m); ``tip`` selects the chain from the root to that link and
    freezes every moving joint off it (at its ``lock`` value, else 0).  Errors raise
    :class:`~modelgen.errors.RobotSpecError` naming the file and the field.
    """
    path = Path(path)
    source = str(path)
    return parse_urdf(read_limited(path, source), source, gravity=gravity, lock=lock, tip=tip)


def parse_urdf(
    text: str,
    source: str = "<string>",
    gravity: Sequence[float | sp.Expr] | None = None,
    lock: Mapping[str, float] | None = None,
    tip: str | None = None,
) -> RobotSpec:
    """Parse URDF text (see :func:`load_urdf`); ``source`` names it in error messages."""
    if len(text) > MAX_FILE_BYTES:
        raise RobotSpecError(source, "<file>", f"at most {MAX_FILE_BYTES} bytes", f"{len(text)} characters")
    match = _FORBIDDEN.search(text)
    if match:
        line = text.count("\n", 0, match.start()) + 1
        raise RobotSpecError(
            source, f"line {line}", "no <!DOCTYPE> or <!ENTITY> declarations in a URDF", match.group(0)
        )
    try:
        root = ET.fromstring(text)
    except ET.ParseError as exc:
        line = exc.position[0] if getattr(exc, "position", None) else "?"
        raise RobotSpecError(source, f"line {line}", "well-formed XML", str(exc)) from None
    return _Importer(source).build(root, gravity, dict(lock or {}), tip)


_KIND_PREFIX = {"robot": "robot", "joint": "joint", "link": "link"}


def safe_identifier(name: str, kind: str) -> str:
    """A C identifier for a URDF name, deterministically: every character other than a letter, digit or ``_``
    becomes ``_``; a name that does not start with a letter gets the prefix ``<kind>_``; a C keyword or
    standard-library name gets a trailing ``_``."""
    safe = re.sub(r"[^A-Za-z0-9_]", "_", name)
    if not re.match(r"[A-Za-z]", safe):
        safe = f"{_KIND_PREFIX[kind]}_{safe}"
    if not is_identifier(safe) and is_identifier(safe + "_"):
        safe += "_"
    return safe


class _Link:
    def __init__(self, name: str, element: ET.Element):
        self.name = name
        self.element = element
        self.parent: ET.Element | None = None
        self.children: list[ET.Element] = []


class _Importer:
    def __init__(self, source: str):
        self.source = source

    def fail(self, field: str, expected: str, got: object | None = None) -> NoReturn:
        raise RobotSpecError(self.source, field, expected, None if got is None else str(got))

    # -- numbers -----------------------------------------------------------------
    def floats(self, text: str | None, field: str, count: int) -> list[float]:
        """Parse ``count`` whitespace-separated finite decimals."""
        expected = f"{count} finite number{'s' if count > 1 else ''}"
        if text is None:
            self.fail(field, expected, "nothing")
        parts = text.split()
        if len(parts) != count:
            self.fail(field, expected, repr(text))
        values = []
        for part in parts:
            if not _DECIMAL.fullmatch(part):
                self.fail(field, expected, repr(text))
            value = float(part)
            if not math.isfinite(value):
                self.fail(field, expected, repr(text))
            values.append(value)
        return values

    def numbers(self, text: str | None, field: str, count: int) -> list[sp.Expr]:
        return [to_sympy_number(v) for v in self.floats(text, field, count)]

    def angles(self, text: str | None, field: str) -> list[sp.Expr]:
        return [_angle(v) for v in self.floats(text, field, 3)]

    def origin(self, parent: ET.Element, field: str) -> sp.Matrix:
        """``<origin xyz rpy>`` of ``parent`` (identity if absent)."""
        element = parent.find("origin")
        if element is None:
            return sp.eye(4)
        xyz = self.numbers(element.get("xyz", "0 0 0"), f"{field}.origin.xyz", 3)
        rpy = self.angles(element.get("rpy", "0 0 0"), f"{field}.origin.rpy")
        return tf.origin(xyz, rpy)

    # -- structure ---------------------------------------------------------------
    def build(
        self, root: ET.Element, gravity: Sequence[float | sp.Expr] | None, lock: dict[str, float], tip: str | None
    ) -> RobotSpec:
        if root.tag != "robot":
            self.fail("<root>", "a <robot> element", f"<{root.tag}>")
        for element in root.iter():
            if isinstance(element.tag, str) and element.tag.startswith("{") and "xacro" in element.tag:
                self.fail(f"<{element.tag.split('}')[-1]}>", "a plain URDF (expand xacro macros first)", "xacro")
        name = root.get("name")
        if not name:
            self.fail("robot.name", "a robot name", "nothing")
        self.renamed: dict[str, str] = {}
        links = self.links(root)
        joints = self.joints(root, links)
        moving, locked = self.select(links, joints, lock, tip)
        spec_joints = self.check_names(name, self.convert(moving, links, locked))
        robot = RobotSpec(
            name=self.renamed.get(f"robot:{name}", name),  # type: ignore[arg-type]
            joints=spec_joints,
            gravity=self.gravity(gravity),
            parameters={},
            source=self.source,
            regressor="standard",
            description=f"imported from URDF {self.source}",
            renamed=tuple(sorted((k, v) for k, v in self.renamed.items())),
        )
        validate_robot(robot, allow_massless=True)
        self.check_inertia(robot)
        return robot

    def check_names(self, robot: str, spec_joints: tuple[Joint, ...]) -> tuple[Joint, ...]:
        """Map the robot's, the moving joints' and their links' names to identifiers; two that map alike fail."""
        owners: dict[str, str] = {}
        for kind, original in [("robot", robot)] + [
            item for j in spec_joints for item in (("joint", j.name), ("link", j.link_name))
        ]:
            safe = original if is_identifier(original) else safe_identifier(original, kind)
            if safe != original:
                self.renamed[f"{kind}:{original}"] = safe
            if kind != "robot":  # joints and links are separate name spaces (a joint may share its link's name)
                clash = owners.get(f"{kind}:{safe}")
                if clash is not None and clash != f"{kind}:{original}":
                    self.fail(
                        f"{kind}[{original}].name",
                        "names that map to distinct C identifiers",
                        f"{safe!r}, as {clash.replace(':', ' ')} does",
                    )
                owners[f"{kind}:{safe}"] = f"{kind}:{original}"

        def mapped(kind: str, original: str) -> str:
            return self.renamed.get(f"{kind}:{original}", original)

        return tuple(
            replace(j, name=mapped("joint", j.name), link_name=mapped("link", j.link_name)) for j in spec_joints
        )

    def check_inertia(self, robot: RobotSpec) -> None:
        """Every moving joint must move some mass or inertia (on its link or a link after it), else D is singular."""
        carried = [abs(j.inertial.mass) + sum(abs(x) for x in j.inertial.inertia) for j in robot.joints]
        parents = robot.parents
        for i in reversed(range(robot.dof)):  # children come after their parents
            joint = robot.joints[i]
            if carried[i] == 0:
                original = next((k for k, v in self.renamed.items() if v == joint.link_name), joint.link_name)
                self.fail(
                    f"link[{original.split(':')[-1]}].inertial",
                    f"mass or inertia on this link or a link after it (joint {joint.name} moves nothing: "
                    "D(q) would be singular)",
                    "none",
                )
            if parents[i] >= 0:
                carried[parents[i]] += carried[i]

    def links(self, root: ET.Element) -> dict[str, _Link]:
        links: dict[str, _Link] = {}
        for k, element in enumerate(root.findall("link")):
            name = element.get("name")
            if not name:
                self.fail(f"link #{k + 1}", "a name attribute", "nothing")
            if name in links:
                self.fail(f"link[{name}]", "a link name declared once", "a duplicate")
            links[name] = _Link(name, element)  # type: ignore[arg-type]
        if not links:
            self.fail("robot", "at least one <link>", "none")
        return links

    def joints(self, root: ET.Element, links: dict[str, _Link]) -> dict[str, ET.Element]:
        joints: dict[str, ET.Element] = {}
        elements = root.findall("joint")
        if len(elements) > MAX_URDF_JOINTS:
            self.fail("robot", f"at most {MAX_URDF_JOINTS} <joint> elements", f"{len(elements)}")
        for k, element in enumerate(elements):
            name = element.get("name")
            if not name:
                self.fail(f"joint #{k + 1}", "a name attribute", "nothing")
            field = f"joint[{name}]"
            if name in joints:
                self.fail(field, "a joint name declared once", "a duplicate")
            jtype = element.get("type")
            if jtype in _UNSUPPORTED:
                self.fail(f"{field}.type", "revolute, continuous, prismatic or fixed", _UNSUPPORTED[jtype])
            if jtype not in _MOVING and jtype != "fixed":
                self.fail(f"{field}.type", "revolute, continuous, prismatic or fixed", repr(jtype))
            ends = []
            for role in ("parent", "child"):
                sub = element.find(role)
                link = sub.get("link") if sub is not None else None
                if not link:
                    self.fail(f"{field}.{role}", f"a <{role} link=...> element", "nothing")
                if link not in links:
                    self.fail(f"{field}.{role}", "the name of a declared <link>", repr(link))
                ends.append(link)
            parent, child = ends
            if parent == child:
                self.fail(field, "a chain without cycles", f"link {parent} is its own parent")
            previous = links[child].parent
            if previous is not None:
                self.fail(
                    f"link[{child}]",
                    "exactly one parent joint (a serial chain, no closed loops)",
                    f"child of joints {previous.get('name')} and {name}",
                )
            links[child].parent = element
            links[parent].children.append(element)
            joints[name] = element  # type: ignore[index]
        for name, element in joints.items():
            mimic = element.find("mimic")
            if mimic is not None:
                leader = mimic.get("joint")
                if leader not in joints or joints[leader].get("type") not in _MOVING:
                    self.fail(f"joint[{name}].mimic.joint", "the name of a moving joint", repr(leader))
        return joints

    def mimic(self, element: ET.Element) -> tuple[str, float, float] | None:
        """(leader, multiplier, offset) of a mimic joint: q = multiplier q_leader + offset."""
        mimic = element.find("mimic")
        if mimic is None:
            return None
        field = f"joint[{element.get('name')}].mimic"
        m = self.floats(mimic.get("multiplier", "1"), f"{field}.multiplier", 1)[0]
        b = self.floats(mimic.get("offset", "0"), f"{field}.offset", 1)[0]
        return str(mimic.get("joint")), m, b

    def select(
        self, links: dict[str, _Link], joints: dict[str, ET.Element], lock: dict[str, float], tip: str | None
    ) -> tuple[list[ET.Element], dict[str, float]]:
        """The moving joints (depth-first order) and the value of every locked moving joint.

        Without ``tip`` every moving joint that is not locked moves (a chain or a tree); with ``tip`` only those on
        the path from the root to that link, every moving joint off it being locked (at its ``lock`` value, else 0).
        """
        roots = [link.name for link in links.values() if link.parent is None]
        if not roots:
            self.fail("robot", "exactly one root link", "none (the joints form a cycle)")
        if len(roots) > 1:
            self.fail("robot", "exactly one root link (all links connected)", "roots " + ", ".join(roots))
        # depth-first order from the root (children in file order); a cycle leaves joints unvisited
        order: list[ET.Element] = []  # pre-order: a joint, then the whole subtree of its child, then its siblings
        stack = list(reversed(links[roots[0]].children))
        while stack:
            joint = stack.pop()
            order.append(joint)
            stack.extend(reversed(links[str(joint.find("child").get("link"))].children))  # type: ignore[union-attr]
        if len(order) != len(joints):
            rest = sorted(set(joints) - {str(j.get("name")) for j in order})
            self.fail("robot", "a tree without cycles", "joints in a cycle: " + ", ".join(rest))
        for name, value in lock.items():
            if name not in joints or joints[name].get("type") not in _MOVING:
                self.fail(f"--lock {name}", "the name of a moving joint of the URDF", repr(name))
            if not math.isfinite(value):
                self.fail(f"--lock {name}", "a finite value (rad or m)", repr(value))

        def path_to(link_name: str) -> list[ET.Element]:
            path = []
            link = links[link_name]
            while link.parent is not None:
                path.append(link.parent)
                link = links[str(link.parent.find("parent").get("link"))]  # type: ignore[union-attr]
            return path[::-1]

        if tip is not None:
            if tip not in links:
                self.fail("--tip", "the name of a link of the URDF", repr(tip))
            on_path = {str(j.get("name")) for j in path_to(tip)}
        else:
            on_path = {str(j.get("name")) for j in order}
        locked: dict[str, float] = {}
        for joint in order:
            name = str(joint.get("name"))
            if joint.get("type") not in _MOVING or (name in on_path and name not in lock):
                continue
            locked[name] = float(lock.get(name, 0.0))
        # a mimic joint follows its leader: locked with it at m q + b (it moves with it otherwise, see convert)
        for joint in order:
            name, mimic = str(joint.get("name")), self.mimic(joint)
            if mimic is None or joint.get("type") not in _MOVING:  # a mimic on a fixed joint has no effect
                continue
            leader, m, b = mimic
            if leader in locked and name not in lock:
                locked[name] = m * locked[leader] + b
        moving = [j for j in order if j.get("type") in _MOVING and str(j.get("name")) not in locked]
        return moving, locked

    # -- conversion --------------------------------------------------------------
    def rigid(self, element: ET.Element, locked: dict[str, float]) -> sp.Matrix:
        """The transform of a fixed joint, or of a moving joint locked at its value (origin · motion)."""
        field = f"joint[{element.get('name')}]"
        T = self.origin(element, field)
        if element.get("type") == "fixed":
            return T
        value = locked[str(element.get("name"))]
        if value == 0:
            return T
        prismatic = element.get("type") == "prismatic"
        q = to_sympy_number(value) if prismatic else _angle(value)
        return T * tf.joint_motion(self.axis(element, field), prismatic, q)

    def hanging(
        self, link: _Link, T: sp.Matrix, links: dict[str, _Link], locked: dict[str, float], moving: set[str]
    ) -> list[tuple[sp.Expr, sp.Matrix, sp.Matrix]]:
        """The bodies of ``link`` and of everything rigidly hung on it (its subtree up to the ``moving`` joints),
        each in the frame that ``T`` maps ``link``'s frame to."""
        bodies = []
        body = self.inertial(link)
        if body is not None:
            bodies.append(_transform_body(body, T) if T != sp.eye(4) else body)
        for joint in link.children:
            if str(joint.get("name")) in moving:
                continue
            child = links[str(joint.find("child").get("link"))]  # type: ignore[union-attr]
            bodies += self.hanging(child, T * self.rigid(joint, locked), links, locked, moving)
        return bodies

    def convert(self, moving: list[ET.Element], links: dict[str, _Link], locked: dict[str, float]) -> tuple[Joint, ...]:
        """One :class:`Joint` per moving joint: its parent is the nearest moving joint above it, its ``pre`` the
        rigid joints between the two · its origin, its body the merged bodies of its rigid subtree."""
        if not moving:
            self.fail("robot", "at least one revolute, continuous or prismatic joint that is not locked", "none")
        if len(moving) > MAX_JOINTS:
            self.fail("robot", f"at most {MAX_JOINTS} moving joints", f"{len(moving)}")
        index = {str(j.get("name")): i for i, j in enumerate(moving)}
        result: list[Joint] = []
        for element in moving:
            name = str(element.get("name"))
            field = f"joint[{name}]"
            follows = self.follows(element, moving)
            # up from the parent link through fixed and locked joints to the link of a moving joint (or the root)
            up = sp.eye(4)
            link = links[str(element.find("parent").get("link"))]  # type: ignore[union-attr]
            while link.parent is not None and str(link.parent.get("name")) not in index:
                up = self.rigid(link.parent, locked) * up
                link = links[str(link.parent.find("parent").get("link"))]  # type: ignore[union-attr]
            parent = index[str(link.parent.get("name"))] if link.parent is not None else -1
            child = links[str(element.find("child").get("link"))]  # type: ignore[union-attr]
            jtype = str(element.get("type"))
            result.append(
                Joint(
                    name=name,
                    type=_MOVING[jtype],
                    pre=(up * self.origin(element, field)).applyfunc(sp.expand),
                    axis=self.axis(element, field),
                    post=sp.eye(4),
                    link_name=child.name,
                    inertial=merge_bodies(self.hanging(child, sp.eye(4), links, locked, set(index))),
                    limits=self.limits(element, field, jtype),
                    parent=None if parent == len(result) - 1 else parent,
                    mimic=None if follows is None else Mimic(index[follows[0]], *map(to_sympy_number, follows[1:])),
                )
            )
        return tuple(result)

    def follows(self, element: ET.Element, moving: list[ET.Element]) -> tuple[str, float, float] | None:
        """(leader, m, b) with q = m q_leader + b for a mimic joint whose leader moves, through chains of mimics."""
        mimic = self.mimic(element)
        if mimic is None:
            return None
        names = {str(j.get("name")): j for j in moving}
        leader, m, b = mimic
        seen = {str(element.get("name"))}
        while leader in names and (up := self.mimic(names[leader])) is not None:
            if leader in seen:
                self.fail(f"joint[{element.get('name')}].mimic", "a leader that is no mimic of itself", "a cycle")
            seen.add(leader)
            leader, m, b = up[0], m * up[1], m * up[2] + b
        if leader not in names:  # the leader is locked: select() locked this joint too, unless told otherwise
            self.fail(
                f"joint[{element.get('name')}].mimic",
                f"its leader {leader} moving, or this joint locked with it (--lock {element.get('name')}=VALUE)",
                f"{leader} locked",
            )
        return leader, m, b

    def axis(self, element: ET.Element, field: str) -> tuple[sp.Expr, sp.Expr, sp.Expr]:
        sub = element.find("axis")
        text = sub.get("xyz", "1 0 0") if sub is not None else "1 0 0"
        values = self.numbers(text, f"{field}.axis.xyz", 3)
        norm2 = sum(v * v for v in values)
        if norm2 == 0:
            self.fail(f"{field}.axis.xyz", "a non-zero axis vector", repr(text))
        if norm2 == 1:
            return tuple(values)  # type: ignore[return-value]
        norm = sp.sqrt(norm2)
        return tuple(v / norm for v in values)  # type: ignore[return-value]

    def limits(self, element: ET.Element, field: str, jtype: str) -> dict[str, float]:
        sub = element.find("limit")
        if sub is None:
            return {}
        keys = _LIMIT_KEYS[2:] if jtype == "continuous" else _LIMIT_KEYS  # URDF ignores them
        limits = {k: self.floats(sub.get(k), f"{field}.limit.{k}", 1)[0] for k in keys if sub.get(k) is not None}
        if "lower" in limits and "upper" in limits and limits["lower"] > limits["upper"]:
            self.fail(f"{field}.limit", "lower <= upper", f"lower {limits['lower']:g} > upper {limits['upper']:g}")
        for k in ("velocity", "effort"):
            if limits.get(k, 0.0) < 0:
                self.fail(f"{field}.limit.{k}", "a non-negative number", f"{limits[k]:g}")
        return limits

    def inertial(self, link: _Link) -> tuple[sp.Expr, sp.Matrix, sp.Matrix] | None:
        """(mass, com, inertia about com) of ``link`` in its own frame, or None."""
        element = link.element.find("inertial")
        if element is None:
            return None
        field = f"link[{link.name}].inertial"
        mass_el = element.find("mass")
        if mass_el is None:
            self.fail(f"{field}.mass", "a <mass value=...> element", "nothing")
        mass = self.numbers(mass_el.get("value"), f"{field}.mass.value", 1)[0]  # type: ignore[union-attr]
        if mass < 0:
            self.fail(f"{field}.mass.value", "a non-negative mass in kg", str(mass_el.get("value")))  # type: ignore[union-attr]
        inertia_el = element.find("inertia")
        if inertia_el is None:
            self.fail(f"{field}.inertia", "an <inertia ixx iyy izz ixy ixz iyz> element", "nothing")
        ixx, iyy, izz, ixy, ixz, iyz = (
            self.numbers(inertia_el.get(k), f"{field}.inertia.{k}", 1)[0]  # type: ignore[union-attr]
            for k in _INERTIA_KEYS
        )
        tensor = sp.Matrix([[ixx, ixy, ixz], [ixy, iyy, iyz], [ixz, iyz, izz]])
        T = self.origin(element, field)
        R = tf.rotation(T)
        if R != sp.eye(3):
            tensor = (R * tensor * R.T).applyfunc(sp.expand)
        return mass, tf.position(T), tensor

    def gravity(self, gravity: Sequence[float | sp.Expr] | None) -> tuple[sp.Expr, sp.Expr, sp.Expr]:
        if gravity is None:
            return DEFAULT_GRAVITY
        values = list(gravity)
        if len(values) != 3:
            self.fail("gravity", "3 finite numbers", repr(gravity))
        result = []
        for k, g in enumerate(values):
            try:
                if isinstance(g, sp.Basic):
                    if g.free_symbols or not math.isfinite(float(g)):
                        raise ValueError
                    result.append(g)
                else:
                    result.append(to_sympy_number(g))
            except (TypeError, ValueError, OverflowError):
                self.fail(f"gravity[{k}]", "a finite number", repr(g))
        return tuple(result)  # type: ignore[return-value]


def _angle(value: float) -> sp.Expr:
    """k·π/2 if ``value`` is that to within 1e-14 rad, else a 30-digit Float of the decimal.

    A Float angle makes SymPy evaluate its sine and cosine to 30 digits: exact
    ``cos(1/10)``-style entries would grow exponentially when fixed joints are
    composed and inertia tensors rotated (two fixed joints with generic rpy:
    ~10⁵ operations per tensor element; multiples of π/4 or π/12 are slow too).
    """
    k = round(value * _ANGLE_STEPS / math.pi)
    if abs(value - k * math.pi / _ANGLE_STEPS) <= _ANGLE_SNAP:
        return sp.Rational(k, _ANGLE_STEPS) * sp.pi
    return sp.Float(to_sympy_number(value), _TRIG_DIGITS)


def _transform_body(body: tuple[sp.Expr, sp.Matrix, sp.Matrix], T: sp.Matrix) -> tuple[sp.Expr, sp.Matrix, sp.Matrix]:
    """Express a body's com and inertia tensor in the frame where ``T`` maps its frame."""
    mass, com, tensor = body
    R, p = tf.rotation(T), tf.position(T)
    if R != sp.eye(3):
        tensor = (R * tensor * R.T).applyfunc(sp.expand)
    return mass, (R * com + p).applyfunc(sp.expand), tensor


def merge_bodies(bodies: Sequence[tuple[sp.Expr, sp.Matrix, sp.Matrix]]) -> Inertial:
    """Combine rigidly attached bodies (mass, com, inertia about com; one frame) into one.

    Total mass, mass-weighted centre of mass, and the tensors shifted to the
    combined centre of mass by the parallel-axis theorem
    I = Σ [I_k + m_k (|d_k|² E − d_k d_kᵀ)], d_k = c_k − c.  No bodies give a
    massless link.
    """
    zero = sp.Integer(0)
    if not bodies:
        return Inertial(zero, (zero, zero, zero), (zero,) * 6)  # type: ignore[arg-type]
    if len(bodies) == 1:
        mass, com, tensor = bodies[0]
    else:
        mass = sum((b[0] for b in bodies), zero)
        if mass == 0:
            com = sp.zeros(3, 1)
        else:
            com = (sum((b[0] * b[1] for b in bodies), sp.zeros(3, 1)) / mass).applyfunc(sp.expand)
        tensor = sp.zeros(3, 3)
        for m, c, inertia in bodies:
            d = c - com
            tensor += inertia + m * ((d.T * d)[0] * sp.eye(3) - d * d.T)
        tensor = tensor.applyfunc(sp.expand)
    return Inertial(
        mass,
        (com[0], com[1], com[2]),
        (tensor[0, 0], tensor[1, 1], tensor[2, 2], tensor[0, 1], tensor[0, 2], tensor[1, 2]),
    )
