"""The independent reference dynamics (tests/reference) checked against Pinocchio,
against the Lagrangian closed form of the two-link arm, against published PUMA 560
numbers, and for the structural properties of the Christoffel C."""

from __future__ import annotations

import dataclasses
from functools import cache
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest
import sympy as sp
from reference.pinocchio_model import PinocchioRobot, build_pinocchio
from reference.rnea import ReferenceRobot, parameter_transform

import modelgen
from modelgen.spec import RobotSpec
from modelgen.spec import transforms as tf

ROBOTS_DIR = Path(__file__).resolve().parents[1] / "examples" / "robots"
ROBOTS = ["planar2", "arm3", "rrp3", "puma560", "puma560_motors", "arm7"]
N_STATES = 20


@cache
def load(name: str) -> RobotSpec:
    """A robot of examples/robots (cached)."""
    return modelgen.load_robot(ROBOTS_DIR / f"{name}.yaml")


@cache
def reference(name: str) -> ReferenceRobot:
    """The numpy reference of a robot (cached)."""
    return ReferenceRobot(load(name))


@cache
def pinocchio_robot(name: str) -> PinocchioRobot:
    """The Pinocchio model of a robot (cached)."""
    return PinocchioRobot(load(name))


def states(n: int, count: int = N_STATES, seed: int = 0) -> list[tuple[np.ndarray, ...]]:
    """Seeded random (q, qd, qdd, v, vd) tuples."""
    rng = np.random.default_rng(seed)
    return [
        (
            rng.uniform(-np.pi, np.pi, n),
            rng.normal(0.0, 1.5, n),
            rng.normal(0.0, 2.0, n),
            rng.normal(0.0, 1.5, n),
            rng.normal(0.0, 2.0, n),
        )
        for _ in range(count)
    ]


def assert_rel(actual: np.ndarray, expected: np.ndarray, rel: float, what: str = "") -> None:
    """max |actual − expected| ≤ rel · max(|expected|), i.e. relative to the array's scale."""
    actual, expected = np.asarray(actual, dtype=float), np.asarray(expected, dtype=float)
    assert actual.shape == expected.shape, f"{what}: shape {actual.shape} != {expected.shape}"
    scale = max(float(np.abs(expected).max(initial=0.0)), 1e-12)
    err = float(np.abs(actual - expected).max(initial=0.0))
    assert err <= rel * scale, f"{what}: max error {err:.3e} > {rel:.1e} x scale {scale:.3e}"


# -- (a) reference vs Pinocchio --------------------------------------------------------------------
@pytest.mark.parametrize("name", ROBOTS)
def test_reference_matches_pinocchio(name: str) -> None:
    ref, pin_robot = reference(name), pinocchio_robot(name)
    for q, qd, qdd, _, _ in states(ref.n):
        assert_rel(ref.mass_matrix(q), pin_robot.mass_matrix(q), 1e-10, "D")
        nle = ref.coriolis_times_qd(q, qd) + ref.gravity_torque(q)
        assert_rel(nle, pin_robot.nonlinear_effects(q, qd), 1e-10, "C qd + phi")
        assert_rel(ref.gravity_torque(q), pin_robot.gravity(q), 1e-10, "phi")
        assert_rel(ref.rnea(q, qd, qdd), pin_robot.rnea(q, qd, qdd), 1e-10, "tau")
        tau = ref.rnea(q, qd, qdd)
        assert_rel(ref.forward_dynamics(q, qd, tau), qdd, 1e-9, "forward dynamics round trip")
        assert_rel(pin_robot.aba(q, qd, tau), qdd, 1e-9, "aba")


@pytest.mark.parametrize("name", ROBOTS)
def test_mass_matrix_crba_equals_rnea_columns(name: str) -> None:
    ref = reference(name)
    zero = np.zeros(ref.n)
    for q, *_ in states(ref.n, 5):
        columns = np.column_stack([ref.rnea(q, zero, e, gravity=False) for e in np.eye(ref.n)])
        assert_rel(ref.mass_matrix(q), columns, 1e-12, "CRBA vs RNEA columns")
        assert np.linalg.eigvalsh(ref.mass_matrix(q)).min() > 0.0


@pytest.mark.parametrize("name", ROBOTS)
def test_pinocchio_regressor_times_parameters(name: str) -> None:
    """Pinocchio's regressor, re-expressed in the link frames, times the reference θ is the torque."""
    ref, pin_robot = reference(name), pinocchio_robot(name)
    theta = ref.standard_parameters()
    joint_theta = np.concatenate(
        [parameter_transform(post) @ theta[10 * i : 10 * i + 10] for i, post in enumerate(pin_robot.posts)]
    )
    assert_rel(joint_theta, pin_robot.joint_parameters(), 1e-12, "joint-frame parameters")
    for q, qd, qdd, _, _ in states(ref.n, 8):
        tau = pin_robot.rnea(q, qd, qdd)
        assert_rel(pin_robot.joint_torque_regressor(q, qd, qdd) @ theta, tau, 1e-10, "Y_link theta")
        Yj = pin_robot.joint_torque_regressor_joint_frames(q, qd, qdd)
        assert_rel(Yj @ pin_robot.joint_parameters(), tau, 1e-10, "Y_joint theta_joint")


def _evaluate(m: sp.Matrix, robot: RobotSpec) -> np.ndarray:
    values = {k: sp.Float(v, 30) for k, v in robot.nominal_values().items()}
    return np.array(m.xreplace(values).evalf(30).tolist(), dtype=float)


@pytest.mark.parametrize("name", ROBOTS)
def test_reference_kinematics_follow_the_spec_convention(name: str) -> None:
    """T_{i-1,i} = pre · Motion(axis, q) · post, evaluated here with SymPy; Pinocchio's frames agree."""
    robot, ref, pin_robot = load(name), reference(name), pinocchio_robot(name)
    for q, *_ in states(ref.n, 3):
        T = robot.base
        for i, joint in enumerate(robot.joints):
            axis = sp.Matrix(joint.axis)
            if joint.type == "revolute":
                ux, uy, uz = axis
                K = sp.Matrix([[0, -uz, uy], [uz, 0, -ux], [-uy, ux, 0]])
                Rm = sp.eye(3) + sp.sin(q[i]) * K + (1 - sp.cos(q[i])) * K * K
                motion = sp.eye(4)
                motion[:3, :3] = Rm
            else:
                motion = tf.translation(*(axis * q[i]))
            T = T * joint.pre * motion * joint.post
            expected = _evaluate(T, robot)
            assert_rel(ref.forward_kinematics(q)[i], expected, 1e-12, f"pose of link {i + 1}")
        data = pin_robot.data
        pin.forwardKinematics(pin_robot.model, data, np.asarray(q, dtype=float))
        for i, post in enumerate(pin_robot.posts):
            assert_rel(data.oMi[i + 1].homogeneous @ post, ref.forward_kinematics(q)[i], 1e-12, "pin pose")


@pytest.mark.parametrize("name", ROBOTS)
def test_gravity_is_the_gradient_of_the_potential_energy(name: str) -> None:
    from reference.rnea import richardson_derivative

    ref = reference(name)
    for q, *_ in states(ref.n, 4):
        grad = np.array(
            [
                richardson_derivative(lambda s, e=e, q=q: np.array(ref.potential_energy(q + s * e)))
                for e in np.eye(ref.n)
            ]
        )
        assert_rel(grad, ref.gravity_torque(q), 1e-9, "dP/dq")


def _with_base(robot: RobotSpec, xyz: list[float], rpy: list[float], gravity: np.ndarray) -> RobotSpec:
    base = tf.origin([sp.nsimplify(x) for x in xyz], [sp.nsimplify(a) for a in rpy])
    return dataclasses.replace(robot, base=base, gravity=tuple(sp.nsimplify(g) for g in gravity))


@pytest.mark.parametrize("name", ["arm3", "rrp3", "puma560"])
def test_base_transform_and_gravity_direction(name: str) -> None:
    """A base pose R, p with world gravity R g0 is the same robot as no base with gravity g0."""
    robot = load(name)
    g0 = np.array([0.3, -0.4, -9.7])
    rpy = [0.4, -0.3, 1.1]
    R = _evaluate(tf.rpy(*(sp.nsimplify(a) for a in rpy)), robot)[:3, :3]
    moved = _with_base(robot, [0.2, -0.1, 0.5], rpy, R @ g0)
    plain = _with_base(robot, [0, 0, 0], [0, 0, 0], g0)
    ref_m, ref_p = ReferenceRobot(moved), ReferenceRobot(plain)
    pin_m = PinocchioRobot(moved)
    for q, qd, qdd, _, _ in states(robot.dof, 5):
        assert_rel(ref_m.rnea(q, qd, qdd), ref_p.rnea(q, qd, qdd), 1e-6, "reference, moved base")
        assert_rel(pin_m.rnea(q, qd, qdd), ref_p.rnea(q, qd, qdd), 1e-6, "pinocchio, moved base")
        assert_rel(pin_m.rnea(q, qd, qdd), ref_m.rnea(q, qd, qdd), 1e-10, "pinocchio vs reference")


def test_build_pinocchio_returns_model_and_data() -> None:
    model, data = build_pinocchio(load("puma560"))
    assert model.nq == model.nv == 6
    assert np.allclose(model.gravity.linear, [0.0, 0.0, -9.81])
    q = np.zeros(6)
    assert pin.rnea(model, data, q, q, q).shape == (6,)


# -- (b) the Christoffel C ---------------------------------------------------------------------------
@pytest.mark.parametrize("name", ROBOTS)
def test_christoffel_coriolis(name: str) -> None:
    ref, pin_robot = reference(name), pinocchio_robot(name)
    for q, qd, *_ in states(ref.n, 6, seed=1):
        C = ref.christoffel_coriolis(q, qd)
        assert_rel(C @ qd, ref.coriolis_times_qd(q, qd), 1e-8, "C qd")
        N = ref.mass_matrix_dot(q, qd) - 2.0 * C
        skew_error = float(np.abs(N + N.T).max())
        assert skew_error <= 1e-8 * float(np.abs(C).max()), f"Ddot - 2C not skew: {skew_error:.3e}"
        # Pinocchio's computeCoriolisMatrix is the Christoffel-consistent factorization
        assert_rel(C, pin_robot.coriolis_matrix(q, qd), 1e-9, "C vs pinocchio")


@pytest.mark.parametrize("name", ROBOTS)
def test_mass_matrix_partials_are_accurate(name: str) -> None:
    """The Richardson-extrapolated ∂D/∂q_i against Pinocchio's analytic RNEA derivatives."""
    robot, ref = load(name), reference(name)
    model, data = build_pinocchio(robot)
    model.gravity.linear = np.zeros(3)
    zero = np.zeros(ref.n)
    for q, *_ in states(ref.n, 2, seed=2):
        dD = ref.mass_matrix_partials(q)  # dD[i] = ∂D/∂q_i
        for j, e in enumerate(np.eye(ref.n)):
            dtau_dq, _, _ = pin.computeRNEADerivatives(model, data, np.asarray(q), zero, e)
            # column j of D is τ(q, 0, e_j): d/dq_i of it is column i of ∂τ/∂q
            assert_rel(dD[:, :, j].T, np.array(dtau_dq), 1e-10, f"dD[:, :, {j}]")


@pytest.mark.parametrize("name", ROBOTS)
def test_regressor_times_is_slotine_li(name: str) -> None:
    ref = reference(name)
    for q, qd, _, v, vd in states(ref.n, 4, seed=3):
        expected = ref.mass_matrix(q) @ vd + ref.christoffel_coriolis(q, qd) @ v + ref.gravity_torque(q)
        assert_rel(ref.regressor_times(q, qd, v, vd), expected, 1e-14, "Y theta")
        # with v = qd the Slotine-Li form is the inverse dynamics
        assert_rel(ref.regressor_times(q, qd, qd, vd), ref.rnea(q, qd, vd), 1e-9, "Y(q, qd, qd, qdd) theta")


# -- (c) closed forms ------------------------------------------------------------------------------
def test_planar2_closed_form() -> None:
    robot, ref = load("planar2"), reference("planar2")
    p = {name: par.nominal for name, par in robot.parameters.items()}
    M1, M2, l1, lc1, lc2, I1, I2, g = (p[k] for k in ("M1", "M2", "l1", "lc1", "lc2", "I1", "I2", "g"))
    for q, qd, *_ in states(2):
        q1, q2 = q
        d11 = M1 * lc1**2 + M2 * (l1**2 + lc2**2 + 2 * l1 * lc2 * np.cos(q2)) + I1 + I2
        d12 = M2 * (lc2**2 + l1 * lc2 * np.cos(q2)) + I2
        d22 = M2 * lc2**2 + I2
        assert_rel(ref.mass_matrix(q), np.array([[d11, d12], [d12, d22]]), 1e-12, "D planar2")
        P = (M1 * lc1 + M2 * l1) * g * np.sin(q1) + M2 * lc2 * g * np.sin(q1 + q2)
        assert ref.potential_energy(q) == pytest.approx(P, rel=1e-12, abs=1e-12)
        phi1 = (M1 * lc1 + M2 * l1) * g * np.cos(q1) + M2 * lc2 * g * np.cos(q1 + q2)
        phi2 = M2 * lc2 * g * np.cos(q1 + q2)
        assert_rel(ref.gravity_torque(q), np.array([phi1, phi2]), 1e-12, "phi planar2")
        h = -M2 * l1 * lc2 * np.sin(q2)  # Spong: c121 = c211 = c221 = h, c112 = -h
        C = np.array([[h * qd[1], h * (qd[0] + qd[1])], [-h * qd[0], 0.0]])
        assert_rel(ref.christoffel_coriolis(q, qd), C, 1e-10, "C planar2")


def test_puma560_published_values() -> None:
    """Corke, *Robotics, Vision and Control*: gravload and inertia of mdl_puma560 at qn and qs.

    The inertia check uses Corke's link-3 Izz = 0.0125 (puma560.yaml raises it to
    0.020 for the triangle inequality) and adds the armature inertia G² Jm that
    Corke's ``inertia`` includes on the diagonal.
    """
    ref = reference("puma560")
    qn = np.array([0.0, np.pi / 4, np.pi, 0.0, np.pi / 4, 0.0])
    qs = np.array([0.0, 0.0, -np.pi / 2, 0.0, 0.0, 0.0])
    np.testing.assert_allclose(ref.gravity_torque(qn), [0, 31.6399, 6.0351, 0, 0.0283, 0], atol=1e-4)
    np.testing.assert_allclose(ref.gravity_torque(qs), [0, 46.0069, 8.7722, 0, 0.0283, 0], atol=1e-4)

    robot = load("puma560")
    j3 = robot.joints[2]
    ixx, iyy, _, ixy, ixz, iyz = j3.inertial.inertia
    corke_inertia = (ixx, iyy, sp.Rational(125, 10000), ixy, ixz, iyz)
    corke3 = dataclasses.replace(j3, inertial=dataclasses.replace(j3.inertial, inertia=corke_inertia))
    corke = ReferenceRobot(dataclasses.replace(robot, joints=(*robot.joints[:2], corke3, *robot.joints[3:])))
    motors = load("puma560_motors")
    armature = np.array([float(j.actuator.Jm / j.actuator.r**2) for j in motors.joints if j.actuator is not None])
    M = corke.mass_matrix(qn) + np.diag(armature)
    expected_upper = np.array([[3.6594, -0.4044, 0.1006], [-0.4044, 4.4137, 0.3509], [0.1006, 0.3509, 0.9378]])
    np.testing.assert_allclose(M[:3, :3], expected_upper, atol=1e-4)
