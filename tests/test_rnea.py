"""The recursive forms the derivation uses agree with the textbook Lagrangian construction.

C by link Jacobians (:mod:`modelgen.derivation.coriolis`), φ from the gravity wrenches, h by recursive
Newton–Euler and Y by its polarised recursion, against the Christoffel symbols of ∂D/∂q, φ = ∂P/∂q and
the column-by-column Lagrangian Y (:mod:`modelgen.derivation.christoffel`), and ∂D/∂q against CasADi's
algorithmic differentiation of D: on chains, a kinematic tree and a mimic joint."""

from __future__ import annotations

import numpy as np
import pytest
from conftest import EXAMPLES

import modelgen
from modelgen.evaluation.casadi_bridge import casadi_function

ROBOTS = ["planar2.yaml", "rrp3.yaml", "arm3_dh.urdf", "puma560.yaml", "arm7.yaml"]

_BODY = (
    '<inertial><origin xyz="0.05 -0.02 0.1" rpy="0 0 0"/><mass value="{m}"/>'
    '<inertia ixx="0.03" ixy="0.001" ixz="-0.002" iyy="0.025" iyz="0.0015" izz="0.02"/></inertial>'
)


def _tree_urdf() -> str:
    """A torso with two 2-link arms, the right one with a prismatic finger and its mimic (q = −q_finger + 0.01)."""
    links, joints = ["torso", "l1", "l2", "r1", "r2", "f1", "f2"], []
    spec = [
        ("torso_joint", "base", "torso", "revolute", "0 0 1", "0 0 0.2", ""),
        ("l_shoulder", "torso", "l1", "revolute", "0 1 0", "0 0.3 0.5", ""),
        ("l_elbow", "l1", "l2", "revolute", "1 0 0", "0.1 0 0.4", ""),
        ("r_shoulder", "torso", "r1", "revolute", "0 1 0", "0 -0.3 0.5", ""),
        ("r_elbow", "r1", "r2", "revolute", "0 0 1", "0.1 0.05 0.4", ""),
        ("finger", "r2", "f1", "prismatic", "0 1 0", "0 0 0.2", ""),
        (
            "finger_mimic",
            "r2",
            "f2",
            "prismatic",
            "0 1 0",
            "0 0 0.2",
            '<mimic joint="finger" multiplier="-1" offset="0.01"/>',
        ),
    ]
    for name, parent, child, kind, axis, xyz, extra in spec:
        joints.append(
            f'<joint name="{name}" type="{kind}"><parent link="{parent}"/><child link="{child}"/>'
            f'<origin xyz="{xyz}" rpy="0.1 -0.2 0.3"/><axis xyz="{axis}"/>{extra}</joint>'
        )
    body = "".join(f'<link name="{k}">{_BODY.format(m=1 + 0.25 * i)}</link>' for i, k in enumerate(links))
    return f'<robot name="twoarms"><link name="base"/>{body}{"".join(joints)}</robot>'


def _models() -> list[tuple[str, object]]:
    from modelgen.spec.urdf import parse_urdf

    return [("tree_with_mimic", parse_urdf(_tree_urdf()))] + [
        (name, modelgen.load_robot(EXAMPLES / name)) for name in ("rrp3.yaml", "puma560.yaml", "arm7.yaml")
    ]


@pytest.mark.parametrize("case", range(4))
def test_jacobian_coriolis_and_gravity_equal_christoffel_symbols(case):
    name, robot = _models()[case]
    model = modelgen.derive(robot)
    assert name != "tree_with_mimic" or (robot.is_tree and model.n == 6 and len(robot.joints) == 7)
    num = modelgen.numeric(model)
    lagrange = model.christoffel
    ins = [("q", model.q), ("qd", model.qd), ("theta", model.theta_std), ("geo", model.geometry_symbols)]
    f_C = casadi_function("C", model.tape, ins, [("C", lagrange.C)])
    f_dD = [casadi_function(f"dD{k}", model.tape, ins, [("dD", M)]) for k, M in enumerate(lagrange.dD)]
    args = [("q", model.q), ("qd", model.qd), ("v", model.v), ("vd", model.vd), ("geo", model.geometry_symbols)]
    f_Y = casadi_function("Y", model.tape, args, [("Y", lagrange.Y_std)])
    rng = np.random.default_rng(3)
    geo, theta = num.geometry(), num.theta_std()
    for _ in range(5):
        q, qd, v, vd = (rng.uniform(-2, 2, model.n) for _ in range(4))
        C_ref = np.array(f_C(q, qd, theta, geo))
        np.testing.assert_allclose(num.C(q, qd), C_ref, rtol=1e-12, atol=1e-12 * np.abs(C_ref).max())
        Ddot = sum(np.array(f(q, qd, theta, geo)) * qd[k] for k, f in enumerate(f_dD))
        np.testing.assert_allclose(Ddot, num.Ddot(q, qd), rtol=1e-12, atol=1e-12 * np.abs(Ddot).max())
        Y = np.array(f_Y(q, qd, v, vd, geo))
        np.testing.assert_allclose(num.Y(q, qd, v, vd) @ theta, Y @ theta, rtol=1e-11, atol=1e-11)
        # φ = ∂P/∂q: the standard-parameter columns at v = v̇ = 0 are the gravity terms alone
        Y0 = np.array(f_Y(q, qd, 0 * v, 0 * vd, geo))
        np.testing.assert_allclose(num.phi(q), Y0 @ theta, rtol=1e-12, atol=1e-12)


@pytest.mark.parametrize("robot_file", ROBOTS)
def test_rnea_bias_and_polarised_regressor_equal_christoffel_forms(robot_file):
    model = modelgen.derive(modelgen.load_robot(EXAMPLES / robot_file))
    num = modelgen.numeric(model)
    args = [("q", model.q), ("qd", model.qd), ("v", model.v), ("vd", model.vd), ("geo", model.geometry_symbols)]
    f_h = casadi_function(
        "h",
        model.tape,
        [("q", model.q), ("qd", model.qd), ("theta", model.theta_std), ("geo", model.geometry_symbols)],
        [("h", model.bias_compact)],
    )
    f_y = casadi_function("Y", model.tape, args, [("Y", model.Y_recursive_compact)])
    rng = np.random.default_rng(21)
    geo = num.geometry()
    for _ in range(10):
        q, qd, v, vd = (rng.uniform(-2, 2, model.n) for _ in range(4))
        h_ref = num.C(q, qd) @ qd + num.phi(q)  # Christoffel C from the Lagrangian derivation
        np.testing.assert_allclose(np.array(f_h(q, qd, num.theta_std(), geo)).ravel(), h_ref, rtol=1e-12, atol=1e-12)
        Y = np.array(f_y(q, qd, v, vd, geo))
        lhs = num.D(q) @ vd + num.C(q, qd) @ v + num.phi(q)  # Slotine–Li form, v ≠ q̇
        np.testing.assert_allclose(Y @ num.theta_std(), lhs, rtol=1e-11, atol=1e-11)
