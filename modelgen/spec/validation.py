"""Physical checks shared by all loaders (YAML, URDF).

Run on the nominal parameter values and, for time-varying parameters, on the
extremes of their profiles: masses must be positive, inertia tensors about the
centre of mass positive semi-definite with principal moments satisfying the
triangle inequality, joint axes unit vectors, actuator constants positive, and
the geometry free of time-varying parameters (the kinetic energy of Eq. 2 is a
quadratic form in q̇ only when the kinematics do not depend on t).
"""

from __future__ import annotations

import itertools
import math

import numpy as np
import sympy as sp

from ..errors import RobotSpecError
from .robot import RobotSpec

#: the largest magnitude of any numeric field (mass, length, inertia, gravity, actuator constant, θ entry) in SI
#: units: far beyond any robot, and small enough that products like θ² and D⁻¹ stay finite in double precision
MAX_MAGNITUDE = 1e12


def parameter_cases(robot: RobotSpec) -> list[dict[sp.Symbol, float]]:
    """Nominal values, plus every corner of the time-varying parameters' ranges."""
    nominal = {p.symbol: p.nominal for p in robot.parameters.values()}
    varying = [p for p in robot.parameters.values() if p.profile is not None]
    cases = [nominal]
    for p in varying:  # each parameter at each extreme, the others nominal
        for bound in p.profile.bounds():  # type: ignore[union-attr]
            cases.append({**nominal, p.symbol: bound})
    if 1 < len(varying) <= 6:  # and every corner when that is affordable
        ranges = [p.profile.bounds() for p in varying]  # type: ignore[union-attr]
        for corner in itertools.product(*ranges):
            cases.append({**nominal, **{p.symbol: v for p, v in zip(varying, corner)}})
    return cases


class _NotReal(ValueError):
    pass


def evaluate(expr: sp.Expr, values: dict[sp.Symbol, float]) -> float:
    """Float value of ``expr`` with parameters substituted.

    Raises ``ValueError`` when the value is not a finite real number (e.g.
    ``sqrt(-1)``, or a division by a parameter that is zero).
    """
    result = sp.sympify(expr).xreplace({k: sp.Float(v) for k, v in values.items()})
    try:
        value = complex(result)
    except (TypeError, ValueError, ZeroDivisionError):
        raise _NotReal(str(result)) from None
    if value.imag != 0.0 or not math.isfinite(value.real):
        raise _NotReal(str(result))
    return value.real


def _check_real(robot: RobotSpec, values: dict[sp.Symbol, float]) -> None:
    """Every numeric field must evaluate to a finite real number."""
    fields: list[tuple[str, sp.Expr]] = [(f"gravity[{k}]", g) for k, g in enumerate(robot.gravity)]
    for i, j in enumerate(robot.joints):
        f = f"joints[{i}]"
        fields += [(f"{f} geometry", e) for e in (*j.pre, *j.post, *j.axis)]
        fields += [(f"{f}.link.mass", j.inertial.mass)]
        fields += [(f"{f}.link.com[{k}]", c) for k, c in enumerate(j.inertial.com)]
        fields += [(f"{f}.link.inertia[{k}]", c) for k, c in enumerate(j.inertial.inertia)]
        if j.actuator is not None:
            fields += [(f"{f}.actuator.{k}", getattr(j.actuator, k)) for k in ("Jm", "Bm", "Kb", "Km", "R", "r")]
    fields += [(f"theta[{k}]", t) for k, t in enumerate(robot.theta or ())]
    for field, expr in fields:
        try:
            value = evaluate(expr, values)
        except _NotReal as exc:
            raise RobotSpecError(
                robot.source, field, "a finite real number at the nominal parameter values", str(exc)
            ) from None
        if abs(value) > MAX_MAGNITUDE:
            raise RobotSpecError(
                robot.source, field, f"a magnitude of at most {MAX_MAGNITUDE:g} (SI units)", f"{value:.6g}"
            )


def validate_robot(robot: RobotSpec, allow_massless: bool = False) -> None:
    """Raise :class:`RobotSpecError` on the first physically invalid field.

    ``allow_massless`` admits links of zero mass (URDF links without an
    ``<inertial>``); a negative mass is always an error.
    """
    src = robot.source
    cases = parameter_cases(robot)
    nominal = cases[0]
    for case in cases:
        _check_real(robot, case)
    varying = {p.symbol for p in robot.time_varying}
    if robot.base.free_symbols & varying:
        raise RobotSpecError(src, "base", "no time-varying parameter in the base placement")
    for k, g in enumerate(robot.gravity):
        if sp.sympify(g).free_symbols & varying:
            raise RobotSpecError(src, f"gravity[{k}]", "no time-varying parameter in gravity")
        if not math.isfinite(evaluate(g, nominal)):
            raise RobotSpecError(src, f"gravity[{k}]", "a finite number")
    for i, joint in enumerate(robot.joints):
        field = f"joints[{i}]"
        if joint.parent is not None and not -1 <= joint.parent < i:
            raise RobotSpecError(src, f"{field}.parent", f"an earlier joint (-1 to {i - 1})", str(joint.parent))
        if joint.mimic is not None:
            leader = joint.mimic.leader
            if not 0 <= leader < len(robot.joints) or leader == i or robot.joints[leader].mimic is not None:
                raise RobotSpecError(src, f"{field}.mimic", "the index of another joint that is no mimic", str(leader))
            if joint.actuator is not None:
                raise RobotSpecError(src, f"{field}.actuator", "none on a mimic joint (it is not a coordinate)")
        geometry = set().union(
            joint.pre.free_symbols, joint.post.free_symbols, *(sp.sympify(a).free_symbols for a in joint.axis)
        )
        bad = geometry & varying
        if bad:
            raise RobotSpecError(
                src,
                f"{field} geometry",
                "no time-varying parameter in the kinematics (only inertial parameters may vary, Eq. 2)",
                ", ".join(sorted(map(str, bad))),
            )
        axis = np.array([evaluate(a, nominal) for a in joint.axis])
        if not np.isfinite(axis).all() or abs(np.linalg.norm(axis) - 1.0) > 1e-9:
            raise RobotSpecError(src, f"{field}.axis", "a unit vector", str(axis.tolist()))
        for case in cases:
            _check_inertial(robot, i, case, allow_massless)
        if joint.actuator is not None:
            _check_actuator(robot, i, nominal)


INERTIA_NOISE = 1e-15  # kg m²: principal moments this far below zero count as zero


def _check_inertial(robot: RobotSpec, i: int, case: dict[sp.Symbol, float], allow_massless: bool) -> None:
    src = robot.source
    field = f"joints[{i}].link"
    inertial = robot.joints[i].inertial
    mass = evaluate(inertial.mass, case)
    if not math.isfinite(mass) or mass < 0.0 or (mass == 0.0 and not allow_massless):
        expected = "a non-negative mass in kg" if allow_massless else "a positive mass in kg"
        raise RobotSpecError(src, f"{field}.mass", expected, f"{mass:g}")
    for k, c in enumerate(inertial.com):
        if not math.isfinite(evaluate(c, case)):
            raise RobotSpecError(src, f"{field}.com[{k}]", "a finite number")
    tensor = np.array([[evaluate(x, case) for x in row] for row in inertial.tensor().tolist()], dtype=float)
    if not np.isfinite(tensor).all():
        raise RobotSpecError(src, f"{field}.inertia", "finite numbers")
    principal = np.linalg.eigvalsh(tensor)
    # relative, with a floor of 1e-15 kg m² for the rounding noise of exported files (iCub's ±5e-20 on a point mass)
    tol = max(1e-9 * float(np.abs(principal).max()), INERTIA_NOISE)
    if principal.min() < -tol:
        raise RobotSpecError(
            src,
            f"{field}.inertia",
            "a positive semi-definite tensor about the centre of mass",
            f"principal moments {np.round(principal, 6).tolist()}",
        )
    a, b, c = principal
    if a + b < c - tol:
        raise RobotSpecError(
            src,
            f"{field}.inertia",
            "principal moments obeying the triangle inequality (I1 + I2 >= I3)",
            f"{np.round(principal, 6).tolist()}",
        )


def _check_actuator(robot: RobotSpec, i: int, case: dict[sp.Symbol, float]) -> None:
    actuator = robot.joints[i].actuator
    assert actuator is not None
    for key in ("Jm", "Bm", "Kb", "Km", "R", "r"):
        value = evaluate(getattr(actuator, key), case)
        positive = key in ("Km", "R", "r")
        if not math.isfinite(value) or value < 0 or (positive and value == 0):
            expected = "a positive number" if positive else "a non-negative number"
            raise RobotSpecError(robot.source, f"joints[{i}].actuator.{key}", expected, f"{value:g}")
