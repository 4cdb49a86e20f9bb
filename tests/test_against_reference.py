"""The project's derived model (modelgen.derive → modelgen.numeric) against the two
independent references: the numpy RNEA/CRBA of tests/reference/rnea.py and
Pinocchio (tests/reference/pinocchio_model.py)."""

from __future__ import annotations

from functools import cache
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from reference.pinocchio_model import PinocchioRobot
from reference.rnea import ReferenceRobot

import modelgen
from modelgen.spec import RobotSpec

ROBOTS_DIR = Path(__file__).resolve().parents[1] / "examples" / "robots"
ROBOTS = ["planar2", "arm3", "rrp3", "puma560", "puma560_motors", "arm7"]
N_STATES = 20


@cache
def load(name: str) -> RobotSpec:
    """A robot of examples/robots (cached)."""
    return modelgen.load_robot(ROBOTS_DIR / f"{name}.yaml")


@cache
def numeric(name: str) -> Any:
    """``modelgen.numeric(modelgen.derive(robot))`` (cached: derived once per robot)."""
    return modelgen.numeric(modelgen.derive(load(name)))


@cache
def reference(name: str) -> ReferenceRobot:
    """The numpy reference (rigid body only)."""
    return ReferenceRobot(load(name))


@cache
def pinocchio_robot(name: str, with_actuators: bool = False) -> PinocchioRobot:
    """Pinocchio, rigid body only or with reflected rotor inertia and damping."""
    return PinocchioRobot(load(name), with_actuators=with_actuators)


STANDARD = [name for name in ROBOTS if load(name).regressor == "standard"]


def states(n: int, count: int = N_STATES, seed: int = 0) -> list[tuple[np.ndarray, ...]]:
    """Seeded random (q, qd, qdd, v, vd) tuples, v independent of qd."""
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


def actuator_constants(robot: RobotSpec) -> tuple[np.ndarray, np.ndarray]:
    """(J, B̄) diagonals of Eq. (50), evaluated here from the raw actuator fields."""
    J, B = np.zeros(robot.dof), np.zeros(robot.dof)
    if robot.has_actuators:
        pin_robot = pinocchio_robot(robot.name, True)
        J, B = pin_robot.armature, pin_robot.damping
    return J, B


@pytest.mark.parametrize("name", ROBOTS)
def test_mass_matrix(name: str) -> None:
    num, ref = numeric(name), reference(name)
    for q, *_ in states(ref.n):
        assert_rel(num.D(q), ref.mass_matrix(q), 1e-9, "D")


@pytest.mark.parametrize("name", ROBOTS)
def test_coriolis_times_qd(name: str) -> None:
    num, ref = numeric(name), reference(name)
    for q, qd, *_ in states(ref.n):
        assert_rel(num.C(q, qd) @ qd, ref.coriolis_times_qd(q, qd), 1e-9, "C qd")


@pytest.mark.parametrize("name", ROBOTS)
def test_coriolis_matrix_is_christoffel(name: str) -> None:
    num, ref, pin_robot = numeric(name), reference(name), pinocchio_robot(name)
    for q, qd, *_ in states(ref.n):
        C = num.C(q, qd)
        assert_rel(C, ref.christoffel_coriolis(q, qd), 1e-7, "C vs finite-difference Christoffel")
        assert_rel(C, pin_robot.coriolis_matrix(q, qd), 1e-9, "C vs pinocchio computeCoriolisMatrix")


@pytest.mark.parametrize("name", ROBOTS)
def test_gravity(name: str) -> None:
    num, ref, pin_robot = numeric(name), reference(name), pinocchio_robot(name)
    for q, *_ in states(ref.n):
        assert_rel(num.phi(q), ref.gravity_torque(q), 1e-9, "phi vs reference")
        assert_rel(num.phi(q), pin_robot.gravity(q), 1e-9, "phi vs pinocchio")


@pytest.mark.parametrize("name", ROBOTS)
def test_regressor_times_theta(name: str) -> None:
    """Y(q, q̇, v, v̇) θ = D v̇ + C(q, q̇) v + φ with v ≠ q̇ (Slotine–Li form)."""
    num, ref, pin_robot = numeric(name), reference(name), pinocchio_robot(name)
    theta = np.asarray(num.theta, dtype=float)
    for q, qd, _, v, vd in states(ref.n):
        Ytheta = num.Y(q, qd, v, vd) @ theta
        assert_rel(Ytheta, ref.regressor_times(q, qd, v, vd), 1e-7, "Y theta vs reference")
        exact = pin_robot.mass_matrix(q) @ vd + pin_robot.coriolis_matrix(q, qd) @ v + pin_robot.gravity(q)
        assert_rel(Ytheta, exact, 1e-9, "Y theta vs pinocchio D, C, g")


@pytest.mark.parametrize("name", STANDARD)
def test_standard_parameters(name: str) -> None:
    """θ is the 10 standard parameters per link about the link-frame origin, Pinocchio's order."""
    num, ref = numeric(name), reference(name)
    assert_rel(np.asarray(num.theta, dtype=float), ref.standard_parameters(), 1e-12, "theta")


@pytest.mark.parametrize("name", STANDARD)
def test_regressor_against_pinocchio(name: str) -> None:
    """Y(q, q̇, q̇, q̈) equals Pinocchio's joint torque regressor (link frames), column by column."""
    num, pin_robot = numeric(name), pinocchio_robot(name)
    for q, qd, qdd, _, _ in states(pin_robot.n):
        Y = num.Y(q, qd, qd, qdd)
        Yp = pin_robot.joint_torque_regressor(q, qd, qdd)
        assert Y.shape == Yp.shape
        floor = 1e-9 * float(np.abs(Yp).max())
        for k in range(Yp.shape[1]):
            err = float(np.abs(Y[:, k] - Yp[:, k]).max())
            tol = max(1e-9 * float(np.abs(Yp[:, k]).max()), floor)
            assert err <= tol, f"column {k} (link {k // 10 + 1}, parameter {k % 10}): error {err:.3e}"


@pytest.mark.parametrize("name", ROBOTS)
def test_actuator_constants(name: str) -> None:
    num = numeric(name)
    J, B = actuator_constants(load(name))
    assert_rel(num.J, J, 1e-12, "J")
    assert_rel(num.B_bar, B, 1e-12, "B_bar")


@pytest.mark.parametrize("name", ROBOTS)
def test_inverse_dynamics(name: str) -> None:
    num = numeric(name)
    pin_robot = pinocchio_robot(name, True)  # armature and damping only where the robot has motors
    for q, qd, qdd, _, _ in states(pin_robot.n):
        assert_rel(num.inverse_dynamics(q, qd, qdd), pin_robot.rnea(q, qd, qdd), 1e-9, "inverse dynamics")


@pytest.mark.parametrize("name", ROBOTS)
def test_forward_dynamics(name: str) -> None:
    num = numeric(name)
    pin_robot = pinocchio_robot(name, True)
    for q, qd, _, tau, _ in states(pin_robot.n):
        tau = 5.0 * tau
        assert_rel(num.forward_dynamics(q, qd, tau), pin_robot.aba(q, qd, tau), 1e-8, "forward dynamics")
