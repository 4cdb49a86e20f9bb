"""Plant FMUs (FMI 2.0 and 3.0): standard conformance, accuracy, error handling, reproducibility."""

from __future__ import annotations

import functools
import shutil
from pathlib import Path

import numpy as np
import pytest
from conftest import EXAMPLES
from fmpy.fmi1 import FMICallException
from fmpy.validation import validate_fmu
from fmu_driver import FmuDriver as Plant
from scipy.integrate import solve_ivp

import modelgen
from modelgen.fmu.build import build_fmu
from modelgen.fmu.plant import plant_component
from modelgen.fmu.robot_models import RobotModels
from modelgen.generate import generate

pytestmark = pytest.mark.skipif(shutil.which("gcc") is None, reason="needs gcc")


@pytest.fixture(scope="module")
def fmus(tmp_path_factory):
    """planar2 and puma560 plant FMUs in both versions, built once."""
    out = tmp_path_factory.mktemp("fmus")
    built = {}
    for name in ("planar2", "puma560"):
        robot = modelgen.load_robot(EXAMPLES / f"{name}.yaml")
        models = RobotModels.derive(robot)
        comp = plant_component(models)
        for version in (2, 3):
            built[name, version] = build_fmu(comp, version, out / f"fmi{version}" / f"{name}_plant.fmu")
    return built


def torque_profile(n: int, t: float) -> np.ndarray:
    """Piecewise-constant torques, switching at 0.5 s, 1.0 s, 1.5 s."""
    k = min(int(t / 0.5 + 1e-9), 3)
    base = np.array([3.0, -1.0, 2.0, 0.02, -0.01, 0.005, 0.01][:n])  # wrist torques sized to wrist inertias
    return base * (1.0, -0.5, 1.5, -1.0)[k]


def reference(robot_file: str, q0: np.ndarray, T: float = 2.0) -> tuple[np.ndarray, np.ndarray]:
    """q(T) and q̇(T) by solve_ivp (rtol 1e-12) on num.forward_dynamics, segment by segment."""
    return _reference(robot_file, tuple(q0), T)


@functools.cache
def _reference(robot_file: str, q0: tuple[float, ...], T: float) -> tuple[np.ndarray, np.ndarray]:
    model = modelgen.derive(modelgen.load_robot(EXAMPLES / robot_file))
    num = modelgen.numeric(model)
    n = model.n
    x = np.concatenate([np.array(q0), np.zeros(n)])
    for a in (0.0, 0.5, 1.0, 1.5):
        tau = torque_profile(n, a + 1e-6)
        sol = solve_ivp(
            lambda t, y, tau=tau: np.concatenate([y[n:], num.forward_dynamics(y[:n], y[n:], tau)]),
            (a, min(a + 0.5, T)),
            x,
            method="DOP853",
            rtol=1e-12,
            atol=1e-12,
        )
        x = sol.y[:, -1]
    return x[:n], x[n:]


def simulate(path: Path, n: int, q0: np.ndarray, h: float, solver_step: float | None = None, T: float = 2.0):
    start = {f"q0[{i + 1}]": q0[i] for i in range(n)}
    if solver_step is not None:
        start["solver_step"] = solver_step
    plant = Plant(path, start)
    names_tau = [f"tau[{i + 1}]" for i in range(n)]
    for k in range(round(T / h)):
        plant.set(dict(zip(names_tau, torque_profile(n, k * h + 1e-9))))
        plant.step(h)
    q = plant.get([f"q[{i + 1}]" for i in range(n)])
    qd = plant.get([f"qd[{i + 1}]" for i in range(n)])
    plant.close()
    return q, qd


@pytest.mark.parametrize("version", [2, 3])
@pytest.mark.parametrize("name", ["planar2", "puma560"])
def test_fmpy_validate(fmus, name, version):
    assert validate_fmu(str(fmus[name, version])) == []


@pytest.mark.parametrize("version", [2, 3])
@pytest.mark.parametrize(
    "name,n,tol_q,tol_qd",
    [
        ("planar2", 2, 5e-9, 3e-8),  # measured 4.6e-10 rad, 2.3e-9 rad/s
        ("puma560", 6, 2e-7, 3e-6),  # measured 1.9e-8 rad, 2.8e-7 rad/s
    ],
)
def test_default_solver_step_reproduces_true_motion(fmus, name, n, tol_q, tol_qd, version):
    """1 ms communication step, default solver step (RK4 at 1 ms) against solve_ivp (DOP853, rtol 1e-12) over
    2 s: asserted about 10× the errors measured (the same in FMI 2 and 3, the same C model)."""
    q0 = np.linspace(0.2, -0.4, n)
    q_ref, qd_ref = reference(f"{name}.yaml", q0)
    q, qd = simulate(fmus[name, version], n, q0, 1e-3)
    assert np.abs(q - q_ref).max() < tol_q
    assert np.abs(qd - qd_ref).max() < tol_qd


def test_rk4_error_is_fourth_order(fmus):
    q0 = np.array([0.2, -0.4])
    q_ref, _ = reference("planar2.yaml", q0)
    errors = [
        np.abs(simulate(fmus["planar2", 2], 2, q0, 0.01, solver_step=s)[0] - q_ref).max()
        for s in (0.005, 0.0025, 0.00125)
    ]
    orders = np.log2([errors[0] / errors[1], errors[1] / errors[2]])
    # measured here: 4.4 then 4.2, approaching 4 from above as the step shrinks
    assert 3.7 < orders[-1] < 4.5 and orders[0] > orders[-1] - 0.1, (errors, orders)


@pytest.mark.parametrize("version", [2, 3])
def test_nan_input_and_wrong_calls_are_errors_not_crashes(fmus, version):
    plant = Plant(fmus["planar2", version])
    with pytest.raises(FMICallException) as err:
        plant.set({"tau[1]": float("nan")})
    assert err.value.status == 3  # fmi2Error / fmi3Error
    plant.close()
    plant = Plant(fmus["planar2", version])
    with pytest.raises(FMICallException):
        plant.set({"q[1]": 1.0})  # outputs are not settable
    plant.close()
    plant = Plant(fmus["planar2", version])
    with pytest.raises(FMICallException):
        plant.fmu.doStep(currentCommunicationPoint=5.0, communicationStepSize=1e-3)  # wrong time
    plant.close()


@pytest.mark.parametrize("version", [2, 3])
def test_a_rejected_set_changes_nothing_and_a_nan_time_is_refused(fmus, version):
    """SetReal/SetFloat64 of (tau[1] = 5, tau[2] = NaN) is an error and leaves tau[1] as it was (1.5); doStep at a
    NaN communication point is an error (|NaN − t| > tol is false: it was accepted and the time became NaN).  After
    either the instance is in the error state (FMI: the simulation cannot be continued): a step is refused, the
    values may be read, and Reset leads back to a fresh instance."""
    plant = Plant(fmus["planar2", version])
    plant.set({"tau[1]": 1.5})
    with pytest.raises(FMICallException) as err:
        plant.set({"tau[1]": 5.0, "tau[2]": float("nan")})
    assert err.value.status == 3
    assert plant.get(["tau[1]", "tau[2]"]).tolist() == [1.5, 0.0]
    with pytest.raises(FMICallException) as err:
        plant.step(1e-3)  # the error state
    assert err.value.status == 3
    plant.fmu.reset()
    if version == 2:
        plant.fmu.setupExperiment(startTime=0.0)
    plant.fmu.enterInitializationMode()
    plant.fmu.exitInitializationMode()
    plant.t = 0.0
    assert plant.get(["tau[1]", "tau[2]"]).tolist() == [0.0, 0.0]  # the start values again
    with pytest.raises(FMICallException) as err:
        plant.fmu.doStep(currentCommunicationPoint=float("nan"), communicationStepSize=1e-3)
    assert err.value.status == 3
    assert plant.get(["time"]).tolist() == [0.0]  # the clock unchanged by the refused step
    with pytest.raises(FMICallException):
        plant.step(1e-3)
    plant.close()


def test_parameters_change_the_dynamics(fmus):
    """A heavier forearm (M2 = 2 kg) falls differently; solve_ivp with the same override agrees."""
    n = 2
    q0 = np.array([0.2, -0.4])
    plant = Plant(fmus["planar2", 2], {"M2": 2.0, "q0[1]": q0[0], "q0[2]": q0[1]})
    for _ in range(500):
        plant.step(1e-3)
    q = plant.get(["q[1]", "q[2]"])
    plant.close()
    num = modelgen.numeric(modelgen.derive(modelgen.load_robot(EXAMPLES / "planar2.yaml")), M2=2.0)
    sol = solve_ivp(
        lambda t, y: np.concatenate([y[n:], num.forward_dynamics(y[:n], y[n:], np.zeros(n))]),
        (0, 0.5),
        np.concatenate([q0, np.zeros(n)]),
        method="DOP853",
        rtol=1e-12,
        atol=1e-12,
    )
    np.testing.assert_allclose(q, sol.y[:n, -1], atol=1e-8)


def test_generate_is_byte_identical_and_writes_a_manifest(tmp_path):
    a = generate(EXAMPLES / "planar2.yaml", tmp_path / "a", "both")
    b = generate(EXAMPLES / "planar2.yaml", tmp_path / "b", "both")
    assert a == b
    for rel in a["outputs"]:
        assert (tmp_path / "a" / rel).read_bytes() == (tmp_path / "b" / rel).read_bytes()
    assert set(a["outputs"]) >= {"fmi2/planar2_plant.fmu", "fmi3/planar2_plant.fmu", "c/planar2_dynamics.c"}
    assert not [p for p in tmp_path.iterdir() if p.name.startswith(".")]  # no temporary folders left
    fmus = [rel for rel in a["outputs"] if rel.endswith(".fmu")]
    assert len(fmus) == 2 * 14  # plant, 8 controllers, 5 trajectory generators, in FMI 2 and 3
    for rel in fmus:
        assert validate_fmu(str(tmp_path / "a" / rel)) == [], rel


@pytest.mark.parametrize("robot_file", ["planar2_sine.yaml", "puma560_motors.yaml"])
def test_time_varying_and_motor_plants_match_solve_ivp(robot_file, tmp_path):
    """Eq. (3) with ∂D/∂t q̇ (smoothly varying payload) and Eq. (50) with DC motors, against solve_ivp."""
    robot = modelgen.load_robot(EXAMPLES / robot_file)
    models = RobotModels.derive(robot)
    path = build_fmu(plant_component(models), 2, tmp_path / "plant.fmu")
    num = modelgen.numeric(models.model)
    n = robot.dof
    q0 = np.linspace(0.3, -0.2, n)
    tau = np.linspace(1.0, -0.5, n) * (1.0 if n == 2 else 5.0)
    sol = solve_ivp(
        lambda t, y: np.concatenate([y[n:], num.forward_dynamics(y[:n], y[n:], tau, t)]),
        (0.0, 1.0),
        np.concatenate([q0, np.zeros(n)]),
        method="DOP853",
        rtol=1e-12,
        atol=1e-12,
    )
    plant = Plant(path, {f"q0[{i + 1}]": q0[i] for i in range(n)})
    plant.set({f"tau[{i + 1}]": tau[i] for i in range(n)})
    for _ in range(1000):
        plant.step(1e-3)
    q = plant.get([f"q[{i + 1}]" for i in range(n)])
    plant.close()
    assert np.abs(q - sol.y[:n, -1]).max() < 1e-7


def test_unmodeled_actuator_lag_h3(tmp_path):
    """h3_gain = 1: the applied torque is the first-order lag of tau (time constant T3), Eq. (5)."""
    robot = modelgen.load_robot(EXAMPLES / "planar2.yaml")
    models = RobotModels.derive(robot)
    path = build_fmu(plant_component(models), 2, tmp_path / "plant.fmu")
    plant = Plant(path, {"h3_gain": 1.0, "h3_time_constant": 0.1})
    plant.set({"tau[1]": 2.0, "tau[2]": 0.0})  # the lag state starts at the initial input, 0
    for _ in range(300):
        plant.step(1e-3)
    applied = plant.get(["tau_applied[1]"])[0]
    plant.close()
    assert applied == pytest.approx(2.0 * (1.0 - np.exp(-0.3 / 0.1)), rel=1e-8)
