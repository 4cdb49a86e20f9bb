"""The paper's two-link arm against the closed forms of ERRATA.md (Eqs. 10–12, 50)."""

from __future__ import annotations

import numpy as np
import pytest
import sympy as sp

import modelgen
from modelgen.spec.yaml_robot import parse_yaml_robot

M1, M2, l1, lc1, lc2, I1, I2, g = sp.symbols("M1 M2 l1 lc1 lc2 I1 I2 g", real=True)
q1, q2, qd1, qd2, v1, v2, vd1, vd2 = sp.symbols("q1 q2 qd1 qd2 v1 v2 vd1 vd2", real=True)


def closed_forms():
    """D, C, phi, theta*, Y as printed (corrected) in ERRATA.md."""
    c2, s2 = sp.cos(q2), sp.sin(q2)
    d11 = M1 * lc1**2 + M2 * (l1**2 + lc2**2 + 2 * l1 * lc2 * c2) + I1 + I2
    d12 = M2 * (lc2**2 + l1 * lc2 * c2) + I2
    d22 = M2 * lc2**2 + I2
    D = sp.Matrix([[d11, d12], [d12, d22]])
    h = -M2 * l1 * lc2 * s2
    C = sp.Matrix([[h * qd2, h * (qd1 + qd2)], [-h * qd1, 0]])
    P = (M1 * lc1 + M2 * l1) * g * sp.sin(q1) + M2 * lc2 * g * sp.sin(q1 + q2)
    phi = sp.Matrix([sp.diff(P, q1), sp.diff(P, q2)])
    theta = sp.Matrix(
        [M1 * lc1**2, M2 * l1**2, M2 * lc2**2, M2 * l1 * lc2, I1, I2, M1 * lc1 * g, M2 * l1 * g, M2 * lc2 * g]
    )
    Y = sp.Matrix(
        [
            [
                vd1,
                vd1,
                vd1 + vd2,
                sp.cos(q2) * (2 * vd1 + vd2) - s2 * (qd2 * v1 + (qd1 + qd2) * v2),
                vd1,
                vd1 + vd2,
                sp.cos(q1),
                sp.cos(q1),
                sp.cos(q1 + q2),
            ],
            [0, 0, vd1 + vd2, sp.cos(q2) * vd1 + s2 * qd1 * v1, 0, vd1 + vd2, 0, 0, sp.cos(q1 + q2)],
        ]
    )
    return D, C, phi, theta, Y


def assert_same(A: sp.Matrix, B: sp.Matrix) -> None:
    assert A.shape == B.shape
    diff = (A - B).applyfunc(lambda e: sp.simplify(sp.expand_trig(e)))
    assert diff == sp.zeros(*A.shape), diff


def test_inertia_coriolis_gravity_match_errata(planar2):
    D, C, phi, _, _ = closed_forms()
    assert_same(planar2.D, D)
    assert_same(planar2.C, C)
    assert_same(planar2.phi, phi)


def test_theta_is_eq10_and_regressor_matches(planar2):
    _, _, _, theta, Y = closed_forms()
    assert planar2.theta == theta
    assert_same(planar2.Y, Y)
    # Y has only states and numbers in it: every parameter went into theta.
    params = {M1, M2, l1, lc1, lc2, I1, I2, g}
    assert not (planar2.Y.free_symbols & params)


def test_regressor_identity_with_v_not_qd(planar2):
    D, C, phi, theta, Y = closed_forms()
    v = sp.Matrix([v1, v2])
    vd = sp.Matrix([vd1, vd2])
    assert_same(D * vd + C * v + phi, Y * theta)


def test_base_parameters_are_the_five_of_errata(planar2):
    _, _, _, theta, _ = closed_forms()
    t = list(theta)
    expected = sp.Matrix([t[0] + t[1] + t[4], t[2] + t[5], t[3], t[6] + t[7], t[8]])
    base = modelgen.base_parameters(planar2)
    assert base.count == 5
    assert base.independent == (0, 2, 3, 6, 8)
    assert (base.theta_b - expected).applyfunc(sp.expand) == sp.zeros(5, 1)
    lhs = (base.Y_b(planar2) * base.theta_b - planar2.Y * theta).applyfunc(sp.expand)
    assert lhs == sp.zeros(2, 1)


def test_property_4_symbolically(planar2):
    """x^T (Ddot - 2C) x = 0: Ddot - 2C is skew (Eq. 4), exactly."""
    Ddot = sum((sp.diff(planar2.D, qk) * qdk for qk, qdk in zip(planar2.q, planar2.qd)), sp.zeros(2, 2))
    N = (Ddot - 2 * planar2.C).applyfunc(sp.expand)
    assert (N + N.T).applyfunc(sp.simplify) == sp.zeros(2, 2)


def test_numeric_matches_symbolic(planar2):
    num = modelgen.numeric(planar2)
    rng = np.random.default_rng(3)
    D, C, _phi, theta, Y = closed_forms()
    values = {s: num.parameter_values()[k] for k, s in enumerate(sp.symbols("M1 M2 l1 l2 lc1 lc2 I1 I2 g", real=True))}
    for _ in range(5):
        q, qd, v, vd = (rng.normal(size=2) for _ in range(4))
        state = dict(zip((q1, q2, qd1, qd2, v1, v2, vd1, vd2), [*q, *qd, *v, *vd]))
        subs = {**values, **state}
        np.testing.assert_allclose(num.D(q), np.array(D.xreplace(subs).evalf(), dtype=float), rtol=1e-13)
        np.testing.assert_allclose(
            num.C(q, qd), np.array(C.xreplace(subs).evalf(), dtype=float), rtol=1e-13, atol=1e-15
        )
        np.testing.assert_allclose(num.Y(q, qd, v, vd), np.array(Y.xreplace(subs).evalf(), dtype=float), atol=1e-13)
        np.testing.assert_allclose(num.theta, np.array(theta.xreplace(values).evalf(), dtype=float).ravel(), rtol=1e-14)


PLANAR2_VARYING = """
name: planar2_tv
regressor: lumped
gravity: [0, -g, 0]
parameters:
  M1: 1.0
  M2: {value: 1.0, varies: {kind: sine, offset: 1.5, amplitude: 0.5, omega: 2.0, phase: 0.3}}
  l1: 1.0
  lc1: 0.5
  lc2: 0.5
  I1: 0.1
  I2: 0.1
  g: 9.81
theta: [M1*lc1**2, M2*l1**2, M2*lc2**2, M2*l1*lc2, I1, I2, M1*lc1*g, M2*l1*g, M2*lc2*g]
joints:
  - {name: j1, type: revolute, planar: {length: l1}, link: {mass: M1, com: [lc1, 0, 0], inertia: [0, I1, I1, 0, 0, 0]}}
  - {name: j2, type: revolute, planar: {length: 1.0}, link: {mass: M2, com: [lc2, 0, 0], inertia: [0, I2, I2, 0, 0, 0]}}
"""


def test_time_varying_dDdt_is_eq12():
    """∂D/∂t of the two-link arm with a varying payload mass M2(t) is Eq. (12)."""
    robot = parse_yaml_robot(PLANAR2_VARYING, "<planar2_tv>")
    model = modelgen.derive(robot)
    M2dot = model.parameter_rates[M2]
    theta = list(model.theta)
    thd = [sp.diff(t, M2) * M2dot for t in theta]  # θ̇* = ∂θ*/∂M2 · Ṁ2
    c2 = sp.cos(q2)
    eq12 = sp.Matrix(
        [
            [2 * thd[3] * c2 + sum(thd[i] for i in range(6) if i != 3), thd[2] + thd[3] * c2 + thd[5]],
            [thd[2] + thd[3] * c2 + thd[5], thd[2] + thd[5]],
        ]
    )
    assert_same(model.dDdt, eq12)
    # and numerically, against the profile M2(t) = 1.5 + 0.5 sin(2t + 0.3)
    num = modelgen.numeric(model)
    t = 0.7
    rate = 0.5 * 2.0 * np.cos(2.0 * t + 0.3)
    q = np.array([0.2, 0.9])
    expected = np.array(eq12.xreplace({M2dot: rate, l1: 1.0, lc2: 0.5, q2: 0.9}).evalf(), dtype=float)
    np.testing.assert_allclose(num.dDdt(q, t), expected, rtol=1e-12)
    assert num.theta_at(t)[1] == pytest.approx(1.5 + 0.5 * np.sin(2 * t + 0.3))


def test_eq8_form_with_time_varying_parameters():
    """D ṡ + C s = u − Y θ*(t) − (∂D/∂t) q̇ (Eq. 8) for u from Eq. (3)."""
    model = modelgen.derive(parse_yaml_robot(PLANAR2_VARYING, "<planar2_tv>"))
    num = modelgen.numeric(model)
    rng = np.random.default_rng(7)
    for t in (0.0, 0.4, 1.9):
        q, qd, qdd, v, vd = (rng.normal(size=2) for _ in range(5))
        u = num.inverse_dynamics(q, qd, qdd, t)
        s, sdot = qd - v, qdd - vd
        lhs = num.D(q, t) @ sdot + num.C(q, qd, t) @ s
        rhs = u - num.Y(q, qd, v, vd) @ num.theta_at(t) - num.dDdt(q, t) @ qd
        np.testing.assert_allclose(lhs, rhs, atol=1e-12)


ACTUATED = (
    PLANAR2_VARYING.replace("planar2_tv", "planar2_motor")
    .replace("M2: {value: 1.0, varies: {kind: sine, offset: 1.5, amplitude: 0.5, omega: 2.0, phase: 0.3}}", "M2: 1.0")
    .replace(
        "link: {mass: M1,", "actuator: {Jm: 2.0e-4, Bm: 1.0e-3, Kb: 0.05, Km: 0.05, R: 1.2, r: 0.01}, link: {mass: M1,"
    )
    .replace(
        "link: {mass: M2,", "actuator: {Jm: 1.0e-4, Bm: 5.0e-4, Kb: 0.03, Km: 0.03, R: 2.0, r: 0.02}, link: {mass: M2,"
    )
)


def test_actuated_model_eq50():
    """[D + J] q̈ + C q̇ + B̄ q̇ + φ = u with J = J_m/r², B̄ = (B_m + K_b K_m/R)/r²."""
    model = modelgen.derive(parse_yaml_robot(ACTUATED, "<planar2_motor>"))
    J = [2.0e-4 / 0.01**2, 1.0e-4 / 0.02**2]
    B = [(1.0e-3 + 0.05 * 0.05 / 1.2) / 0.01**2, (5.0e-4 + 0.03 * 0.03 / 2.0) / 0.02**2]
    num = modelgen.numeric(model)
    np.testing.assert_allclose(num.J, J, rtol=1e-14)
    np.testing.assert_allclose(num.B_bar, B, rtol=1e-14)
    q, qd, qdd = np.array([0.3, -0.2]), np.array([0.4, 0.1]), np.array([1.0, -2.0])
    u = num.inverse_dynamics(q, qd, qdd)
    expected = (num.D(q) + np.diag(J)) @ qdd + num.C(q, qd) @ qd + np.array(B) * qd + num.phi(q)
    np.testing.assert_allclose(u, expected, rtol=1e-13)
    np.testing.assert_allclose(num.forward_dynamics(q, qd, u), qdd, rtol=1e-11)
    # Slotine–Li form of Eq. (50): (D+J) v̇ + C v + B̄ v + φ = [Y, diag v̇, diag v] [θ; J; B̄]
    v, vd = np.array([0.3, 0.7]), np.array([-0.5, 0.2])
    lhs = (num.D(q) + np.diag(J)) @ vd + num.C(q, qd) @ v + np.array(B) * v + num.phi(q)
    np.testing.assert_allclose(num.Y_actuated(q, qd, v, vd) @ num.theta_actuated, lhs, rtol=1e-13)
    # Eq. (45): J_eff / r² = J_m / r² + d_kk
    assert (model.J[0, 0] * 0.01**2 - 2.0e-4) == 0 or abs(float(model.J[0, 0]) * 0.01**2 - 2.0e-4) < 1e-18
