"""The DC-motor constants of the voltage-driven plant FMU (planar2_motors_plant_voltage), off their defaults,
against SciPy's solve_ivp of the motor + arm ODE written here from the paper's equations.

Independent model (Eqs. 45, 50 with Spong and Vidyasagar's motor model; the inductance neglected), written in
MOTOR coordinates θ_m (the FMU integrates the joint angles q):
  motor k:  J_mk θ̈_mk + B_mk θ̇_mk = K_mk i_ak − r_k τ_lk,    i_ak = (V_ak − K_bk θ̇_mk)/R_k,   q_k = r_k θ_mk,
  arm:      τ_l = D(q) q̈ + C(q, q̇) q̇ + φ(q)     (the two-link closed forms of ERRATA.md, Eqs. 10–11),
so that (diag(J_m) + diag(r) D diag(r)) θ̈_m = K_m/R (V − K_b θ̇_m) − B_m θ̇_m − diag(r) (C q̇ + φ).
(Dividing by r_k gives the joint-side Eq. (50) with J = J_m/r², B̄ = (B_m + K_b K_m/R)/r², u = K_m/(r R) V_a;
the paper prints B̄_k = B_mk + K_bk L_mk/R_k, garbled: the model above is what Eq. (45) and q = r θ_m imply.)

All twelve motor parameters (J_m, B_m, K_b, K_m, R, r of both joints) get distinct values off their defaults, the
armature voltages are a held (ZOH) sinusoid about the holding voltage, and the FMU's q, q̇, θ_m, θ̇_m and i_a are
compared with the reference at every communication point of 0.4 s.  Each parameter is then put back to its default
alone: the reference changes by far more than the tolerance, and the FMU follows the reference again.
"""

from __future__ import annotations

import shutil

import numpy as np
import pytest
from conftest import EXAMPLES
from fmpy.model_description import read_model_description
from fmu_driver import FmuDriver
from scipy.integrate import solve_ivp

import modelgen
from modelgen.fmu.build import build_fmu
from modelgen.fmu.plant import plant_component
from modelgen.fmu.robot_models import RobotModels

pytestmark = pytest.mark.skipif(shutil.which("gcc") is None, reason="needs gcc")

# The arm of planar2_motors.yaml (the paper's two-link arm, Fig. 2), link parameters left at their defaults.
ARM = {"M1": 1.0, "M2": 1.0, "l1": 1.0, "lc1": 0.5, "lc2": 0.5, "I1": 0.083333, "I2": 0.083333, "g": 9.81}
# The robot file's motors: Jm = Bm = 1e-4, Kb = Km = 0.05, R = 1, r = 1/50 on both joints.
DEFAULT_MOTOR = {"Jm": 1.0e-4, "Bm": 1.0e-4, "Kb": 0.05, "Km": 0.05, "R": 1.0, "r": 1 / 50}
# Off the defaults, every value distinct (and not a simple multiple of its default).
MOTORS = {
    "shoulder": {"Jm": 2.3e-4, "Bm": 4.1e-4, "Kb": 0.071, "Km": 0.062, "R": 1.37, "r": 1 / 37},
    "elbow": {"Jm": 1.6e-4, "Bm": 6.7e-4, "Kb": 0.036, "Km": 0.083, "R": 0.74, "r": 1 / 63},
}
JOINTS = ("shoulder", "elbow")
Q0, QD0 = np.array([0.35, -0.6]), np.array([0.4, -0.3])
H = 0.01  # communication step; the FMU's RK4 runs 10 sub-steps of solver_step = 1 ms inside
T_END = 0.4
# RK4 (h = 1 ms) against DOP853 at rtol = atol = 1e-12. Measured max |FMU − reference| over the run at the values
# of MOTORS: q 2.5e-11 rad, q̇ 6.2e-10 rad/s, θ_m 1.6e-9 rad, θ̇_m 3.9e-8 rad/s, i_a 1.9e-9 A (signal ranges
# 0.09/0.13 rad, 0.34/0.80 rad/s, 3.3/8.1 rad, 13/51 rad/s, 3.9/2.5 A); the worst over the twelve one-at-default
# variants (elbow J_m back at 1e-4): 8.3e-11, 2.9e-9, 5.2e-9, 1.8e-7, 9.0e-9.  They are RK4's: 16x smaller per
# halving of solver_step (test_the_error_is_fourth_order_in_the_solver_step).  Tolerances ~10x the worst.
ATOL = {"q": 1e-9, "qd": 3e-8, "theta_m": 5e-8, "thetad_m": 2e-6, "i_a": 1e-7}


def voltages(t: float) -> np.ndarray:
    """The armature voltages sampled at t, the same whatever the motors: multiples of the voltage that holds the
    arm at Q0 with the motors of MOTORS (u_k = φ_k(Q0), V = r R u/K_m) with a sinusoid (different per joint);
    the elbow's is 2.5x the holding one on average, or its heavy damping (B̄ ≈ 19 N.m.s) would keep it at Q0."""
    phi = gravity(Q0)
    hold = np.array([MOTORS[j]["r"] * MOTORS[j]["R"] / MOTORS[j]["Km"] * phi[k] for k, j in enumerate(JOINTS)])
    return hold * np.array([1.0 + 0.25 * np.sin(2 * np.pi * 3.0 * t), 2.5 - 0.8 * np.sin(2 * np.pi * 5.0 * t + 0.3)])


def inertia(q: np.ndarray) -> np.ndarray:
    """D(q) of the two-link arm (ERRATA, Eq. 10)."""
    M1, M2, l1, lc1, lc2, I1, I2 = (ARM[k] for k in ("M1", "M2", "l1", "lc1", "lc2", "I1", "I2"))
    c2 = np.cos(q[1])
    d11 = M1 * lc1**2 + M2 * (l1**2 + lc2**2 + 2 * l1 * lc2 * c2) + I1 + I2
    d12 = M2 * (lc2**2 + l1 * lc2 * c2) + I2
    d22 = M2 * lc2**2 + I2
    return np.array([[d11, d12], [d12, d22]])


def coriolis(q: np.ndarray, qd: np.ndarray) -> np.ndarray:
    """C(q, q̇) q̇ with h = −M2 l1 lc2 sin q2: c11 = h q̇2, c12 = h (q̇1 + q̇2), c21 = −h q̇1, c22 = 0 (ERRATA)."""
    h = -ARM["M2"] * ARM["l1"] * ARM["lc2"] * np.sin(q[1])
    return np.array([h * qd[1] * qd[0] + h * (qd[0] + qd[1]) * qd[1], -h * qd[0] ** 2])


def gravity(q: np.ndarray) -> np.ndarray:
    """φ = ∂P/∂q, P = (M1 lc1 + M2 l1) g sin q1 + M2 lc2 g sin(q1 + q2) (ERRATA)."""
    M1, M2, l1, lc1, lc2, g = (ARM[k] for k in ("M1", "M2", "l1", "lc1", "lc2", "g"))
    c1, c12 = np.cos(q[0]), np.cos(q[0] + q[1])
    return np.array([(M1 * lc1 + M2 * l1) * g * c1 + M2 * lc2 * g * c12, M2 * lc2 * g * c12])


def reference(motors: dict) -> dict[str, np.ndarray]:
    """solve_ivp of the motor-side ODE over [0, T_END], the voltages held over each communication step;
    the signals at every communication point (rows: times)."""
    Jm, Bm, Kb, Km, R, r = (np.array([motors[j][k] for j in JOINTS]) for k in ("Jm", "Bm", "Kb", "Km", "R", "r"))

    def f(t, y, V):
        th, thd = y[:2], y[2:]
        q, qd = r * th, r * thd
        i_a = (V - Kb * thd) / R
        M = np.diag(Jm) + np.diag(r) @ inertia(q) @ np.diag(r)
        rhs = Km * i_a - Bm * thd - r * (coriolis(q, qd) + gravity(q))
        return np.concatenate([thd, np.linalg.solve(M, rhs)])

    n = round(T_END / H)
    y = np.concatenate([Q0 / r, QD0 / r])
    states, held = [y], [voltages(0.0)]  # held[k]: the voltage over the step ending at t_k (at t_0 the start)
    for k in range(n):
        V = voltages(k * H)
        sol = solve_ivp(f, (k * H, (k + 1) * H), y, method="DOP853", rtol=1e-12, atol=1e-12, args=(V,))
        y = sol.y[:, -1]
        states.append(y)
        held.append(V)
    X, V = np.array(states), np.array(held)
    th, thd = X[:, :2], X[:, 2:]
    return {"q": th * r, "qd": thd * r, "theta_m": th, "thetad_m": thd, "i_a": (V - Kb * thd) / R}


def fmu_run(path, motors: dict, solver_step: float | None = None) -> dict[str, np.ndarray]:
    """The FMU's signals at every communication point: read at t_k, then V(t_k) set and held over the step (the
    plant has no direct feedthrough: i_a at t_k uses the voltage held over the step that ended there)."""
    start = {f"{j}_{k}": v for j in JOINTS for k, v in motors[j].items()}
    if solver_step is not None:
        start["solver_step"] = solver_step
    start.update({"q0[1]": Q0[0], "q0[2]": Q0[1], "qd0[1]": QD0[0], "qd0[2]": QD0[1]})
    start.update({"V_a[1]": voltages(0.0)[0], "V_a[2]": voltages(0.0)[1]})
    fmu = FmuDriver(path, start)
    names = {label: [f"{label}[1]", f"{label}[2]"] for label in ATOL}
    out: dict[str, list] = {label: [] for label in ATOL}
    n = round(T_END / H)
    for k in range(n + 1):
        for label in ATOL:
            out[label].append(fmu.get(names[label]))
        if k < n:
            V = voltages(k * H)
            fmu.set({"V_a[1]": V[0], "V_a[2]": V[1]})
            fmu.step(H)
    fmu.close()
    return {label: np.array(v) for label, v in out.items()}


def errors(got: dict, want: dict) -> dict[str, float]:
    return {label: float(np.abs(got[label] - want[label]).max()) for label in ATOL}


@pytest.fixture(scope="module")
def plant(tmp_path_factory):
    models = RobotModels.derive(modelgen.load_robot(EXAMPLES / "planar2_motors.yaml"))
    return build_fmu(plant_component(models, voltage=True), 2, tmp_path_factory.mktemp("motors") / "plant.fmu")


@pytest.fixture(scope="module")
def nominal():
    return reference(MOTORS)


def test_the_motor_parameters_are_exposed_with_the_robot_files_defaults(plant):
    md = read_model_description(str(plant))
    starts = {v.name: float(v.start) for v in md.modelVariables if v.causality == "parameter"}
    for j in JOINTS:
        for key, default in DEFAULT_MOTOR.items():
            assert starts[f"{j}_{key}"] == pytest.approx(default, rel=1e-15), (j, key)
            assert abs(MOTORS[j][key] / default - 1.0) > 0.2, (j, key)  # the test values are well off the defaults
    values = [v for m in MOTORS.values() for v in m.values()]
    assert len(set(values)) == len(values)


def test_the_voltage_plant_follows_the_motor_and_arm_ode(plant, nominal):
    got = fmu_run(plant, MOTORS)
    err = errors(got, nominal)
    assert all(err[label] < ATOL[label] for label in ATOL), err
    # the run moves: the arm leaves Q0, the motors turn and draw current
    assert np.ptp(nominal["q"], axis=0).min() > 0.05 and np.ptp(nominal["i_a"], axis=0).min() > 1.0


@pytest.mark.parametrize("key", ["Jm", "Bm", "Kb", "Km", "R", "r"])
@pytest.mark.parametrize("joint", JOINTS)
def test_each_motor_parameter_matters(plant, nominal, joint, key):
    """One parameter back at its default: the reference moves by ≫ the tolerance (it matters), and the FMU
    follows the reference to the tolerance (the FMU reads that parameter, not a copy of the default)."""
    motors = {j: dict(m) for j, m in MOTORS.items()}
    motors[joint][key] = DEFAULT_MOTOR[key]
    want = reference(motors)
    shift = errors(want, nominal)
    # measured: the smallest shifts (of all twelve, shoulder B_m): 2.8e-3 rad in q, 0.36 rad/s in θ̇_m, 1.9e-2 A in i_a
    assert all(shift[label] > 1000 * ATOL[label] for label in ATOL), shift
    err = errors(fmu_run(plant, motors), want)
    assert all(err[label] < ATOL[label] for label in ATOL), err


def test_the_error_is_fourth_order_in_the_solver_step(plant, nominal):
    """The differences to the reference are RK4's truncation error, not a modelling difference: they shrink
    16-fold per halving of solver_step (measured ratios 16.1–16.4 for 2 → 1 → 0.5 ms)."""
    err = [errors(fmu_run(plant, MOTORS, solver_step=h), nominal) for h in (2e-3, 1e-3, 5e-4)]
    for label in ATOL:
        ratios = [err[0][label] / err[1][label], err[1][label] / err[2][label]]
        assert all(13.0 < x < 19.0 for x in ratios), (label, ratios, err)
