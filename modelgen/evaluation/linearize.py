"""The robot at an operating point, and the plant linearised there (CasADi algorithmic differentiation).

With the state x = [q; q̇] and the input u (joint torques), the forward dynamics of Eq. (50),

    ẋ = f(x, u) = [q̇;  (D(q) + J)⁻¹ (u − C(q, q̇) q̇ − B̄ q̇ − φ(q))],

are differentiated symbolically by CasADi (not by finite differences) at (q, q̇, u): A = ∂f/∂x, B = ∂f/∂u.
For a robot with a DC motor on every joint, u_k = K_mk/(r_k R_k) V_ak gives the input matrix of the armature
voltages, B_V = B · diag(K_m/(r R)).  Without ``tau`` the input is the torque that holds the state, u = C q̇ + B̄ q̇
+ φ (at rest: φ(q), the gravity that Eq. 46 counts in d̄).

:func:`operating_point` returns everything as plain lists (``modelgen linearize`` prints it as JSON), so that a
tool that does not import modelgen — ``cosim check`` — can build its linear models from it.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import casadi as ca
import numpy as np
import sympy as sp

from ..derivation import SymbolicModel
from .numeric import NumericModel, numeric

MOTOR_KEYS = ("Jm", "Bm", "Kb", "Km", "R", "r")


def jacobians(num: NumericModel, q: Sequence[float], qd: Sequence[float], tau: Sequence[float]) -> tuple:
    """(A, B) of ẋ = f(x, u) at (q, q̇, u) by CasADi AD of the forward dynamics of Eq. (50)."""
    n = num.n
    cq, cqd, cu = ca.SX.sym("q", n), ca.SX.sym("qd", n), ca.SX.sym("u", n)
    theta, rates, geo = num.theta_std(0.0), np.zeros(len(num.theta_std(0.0))), num.geometry(0.0)
    M, h = num._f_dyn(cq, cqd, theta, rates, geo)  # D(q), C(q, q̇) q̇ + φ(q) (time-invariant here)
    M = M + ca.diag(num.J)
    qdd = ca.solve(M, cu - h - ca.diag(num.B_bar) @ cqd)
    f = ca.vertcat(cqd, qdd)
    x = ca.vertcat(cq, cqd)
    fun = ca.Function("forward_dynamics_jacobians", [cq, cqd, cu], [ca.jacobian(f, x), ca.jacobian(f, cu)])
    A, B = fun(np.asarray(q, float), np.asarray(qd, float), np.asarray(tau, float))
    return np.array(A), np.array(B)


def gravity_jacobian(num: NumericModel, q: Sequence[float]) -> np.ndarray:
    """∂φ/∂q at q (CasADi AD)."""
    cq = ca.SX.sym("q", num.n)
    phi = num._f_phi(cq, num.theta_std(0.0), num.geometry(0.0))
    return np.array(ca.Function("dphi", [cq], [ca.jacobian(phi, cq)])(np.asarray(q, float)))


def motors(model: SymbolicModel, num: NumericModel) -> list[dict[str, float]] | None:
    """Each joint's motor constants (Eqs. 45, 50) at the model's parameter values, or None without actuators."""
    robot = model.robot
    if not robot.has_actuators:
        return None
    values = {p.symbol: sp.Float(v) for p, v in zip(robot.parameters.values(), num.parameter_values(0.0))}
    return [
        {"joint": j.name, **{k: float(sp.sympify(getattr(j.actuator, k)).xreplace(values)) for k in MOTOR_KEYS}}
        for j in robot.coordinates
    ]


def operating_point(
    model: SymbolicModel,
    q: Sequence[float],
    qd: Sequence[float] | None = None,
    tau: Sequence[float] | None = None,
    overrides: Mapping[str, float] | None = None,
) -> dict:
    """The robot at (q, q̇, u) and its linearisation there, as plain numbers (see the module docstring).

    ``overrides``: parameter values by name (with a parametrized model: any inertial or motor number, e.g.
    ``shoulder_r``)."""
    num = numeric(model, **dict(overrides or {}))
    n = num.n
    q = np.asarray(q, dtype=float)
    qd = np.zeros(n) if qd is None else np.asarray(qd, dtype=float)
    _, h = num.mass_and_bias(q, qd)
    u = h.copy() if tau is None else np.asarray(tau, dtype=float)  # h = (C + B̄) q̇ + φ: q̈ = 0
    A, B = jacobians(num, q, qd, u)
    out = {
        "robot": model.robot.name,
        "joints": [j.name for j in model.robot.coordinates],
        "q": q.tolist(),
        "qd": qd.tolist(),
        "tau": u.tolist(),
        "qdd": num.forward_dynamics(q, qd, u).tolist(),
        "D": num.D(q).tolist(),
        "C": num.C(q, qd).tolist(),
        "phi": num.phi(q).tolist(),
        "dphi_dq": gravity_jacobian(num, q).tolist(),
        "J": num.J.tolist(),
        "B_bar": num.B_bar.tolist(),
        "A": A.tolist(),
        "B": B.tolist(),
        "motors": motors(model, num),
        "parameters": dict(zip(model.robot.parameters, num.parameter_values(0.0))),
    }
    if out["motors"] is not None:
        gain = np.array([m["Km"] / (m["r"] * m["R"]) for m in out["motors"]])
        out["B_voltage"] = (B * gain).tolist()
    return out
