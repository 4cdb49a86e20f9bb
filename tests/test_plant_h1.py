"""The unmodeled terms of Eq. (5) in the plant FMU, off their defaults, against expectations written here.

The paper's manipulator with unmodeled dynamics (Eq. 5): D(q) q̈ + C(q, q̇) q̇ + φ(q) = u + H1[g1(q̇)] + H3[g3(u)]
(H2 is not modelled).  The plant FMU's documented realisation (docs/manipulator-fmus.md, plant.py):
  H1 acting on g1(q̇) = q̇:  H1(s) = h1_gain / (h1_time_constant s + 1), i.e. T1 x1' = h1_gain q̇ − x1, x1(0) =
  h1_gain q̇(0) (the steady state of the initial velocity), ADDED to the torque;
  H3 a first-order actuator lag of share h3_gain: u_applied = u + h3_gain (x3 − u), T3 x3' = u − x3, x3(0) = u(0).
The rigid-body part is written from the closed forms of ERRATA.md (planar2: D, C, φ of Eqs. 10–11) and, for
rotor1 (D = J, C = φ = 0), as a linear ODE solved by the matrix exponential.
"""

from __future__ import annotations

import itertools
import shutil

import numpy as np
import pytest
from conftest import EXAMPLES
from fmu_driver import FmuDriver as Plant
from scipy.integrate import solve_ivp
from scipy.linalg import expm

import modelgen
from modelgen.fmu.build import build_fmu
from modelgen.fmu.plant import plant_component
from modelgen.fmu.robot_models import RobotModels

pytestmark = pytest.mark.skipif(shutil.which("gcc") is None, reason="needs gcc")


@pytest.fixture(scope="module")
def fmus(tmp_path_factory):
    out = tmp_path_factory.mktemp("plant_h1")
    built = {}
    for name in ("planar2", "rotor1"):
        comp = plant_component(RobotModels.derive(modelgen.load_robot(EXAMPLES / f"{name}.yaml")))
        for version in (2, 3):
            built[name, version] = build_fmu(comp, version, out / f"fmi{version}" / f"{name}_plant.fmu")
    return built


# ---------------------------------------------------------------------------------------------------------------
# planar2: the ERRATA closed forms, augmented with the H1 and H3 states

PLANAR2 = {"M1": 1.0, "M2": 1.0, "l1": 1.0, "lc1": 0.5, "lc2": 0.5, "I1": 0.083333, "I2": 0.083333, "g": 9.81}


def planar2_rhs(p: dict, tau, h1_gain: float, T1: float, h3_gain: float, T3: float):
    """y = (q1, q2, q̇1, q̇2, x3_1, x3_2, x1_1, x1_2); tau(t) the commanded torque."""
    M1, M2, l1, lc1, lc2, I1, I2, g = (p[k] for k in ("M1", "M2", "l1", "lc1", "lc2", "I1", "I2", "g"))

    def f(t, y):
        q1, q2, qd1, qd2 = y[:4]
        x3, x1 = y[4:6], y[6:8]
        c2, s2 = np.cos(q2), np.sin(q2)
        d11 = M1 * lc1**2 + M2 * (l1**2 + lc2**2 + 2 * l1 * lc2 * c2) + I1 + I2
        d12 = M2 * (lc2**2 + l1 * lc2 * c2) + I2
        d22 = M2 * lc2**2 + I2
        h = -M2 * l1 * lc2 * s2
        Cqd = np.array([h * qd2 * qd1 + h * (qd1 + qd2) * qd2, -h * qd1 * qd1])
        phi = np.array(
            [(M1 * lc1 + M2 * l1) * g * np.cos(q1) + M2 * lc2 * g * np.cos(q1 + q2), M2 * lc2 * g * np.cos(q1 + q2)]
        )
        u = tau(t)
        applied = u + h3_gain * (x3 - u) + x1
        qdd = np.linalg.solve(np.array([[d11, d12], [d12, d22]]), applied - Cqd - phi)
        qd = np.array([qd1, qd2])
        return np.concatenate([qd, qdd, (u - x3) / T3, (h1_gain * qd - x1) / T1])

    return f


def torque(t: float) -> np.ndarray:
    """Piecewise constant, switching at 0.25 s and 0.5 s (the FMU holds its input over each 1 ms step)."""
    k = min(int(t / 0.25 + 1e-9), 2)
    return np.array([[12.0, 3.0], [4.0, -2.0], [9.0, 1.5]][k])


def simulate_planar2(path, start: dict, T: float, h: float = 1e-3):
    """Run with tau = 0 in initialization (x3(0) = 0), then torque(t); q, q̇, tau_applied at every point."""
    plant = Plant(path, start)
    rows = []
    for k in range(round(T / h)):
        plant.set(dict(zip(["tau[1]", "tau[2]"], torque(k * h + 1e-9))))
        plant.step(h)
        rows.append(plant.get(["q[1]", "q[2]", "qd[1]", "qd[2]", "tau_applied[1]", "tau_applied[2]"]))
    plant.close()
    return np.array(rows)


def reference_planar2(p: dict, q0, qd0, h1_gain, T1, h3_gain, T3, T: float, h: float = 1e-3):
    """solve_ivp (DOP853, rtol 1e-12) segment by segment between the torque switches, sampled on the grid."""
    y = np.concatenate([q0, qd0, np.zeros(2), h1_gain * np.asarray(qd0)])
    grid = h * np.arange(1, round(T / h) + 1)
    out = []
    edges = [0.0, 0.25, 0.5, T]
    for a, b in itertools.pairwise(edges):
        u = torque(a + 1e-9)
        f = planar2_rhs(p, lambda t, u=u: u, h1_gain, T1, h3_gain, T3)
        pts = grid[(grid > a + 1e-12) & (grid <= b + 1e-12)]
        sol = solve_ivp(f, (a, b), y, method="DOP853", rtol=1e-12, atol=1e-12, t_eval=pts)
        x3, x1 = sol.y[4:6], sol.y[6:8]
        applied = u[:, None] + h3_gain * (x3 - u[:, None]) + x1
        out.append(np.vstack([sol.y[:4], applied]).T)
        assert abs(pts[-1] - b) < 1e-12  # the switches are on the grid: the segment ends on its last point
        y = sol.y[:, -1]
    return np.concatenate(out)


CASES = {
    # name: (h1_gain, h1_time_constant, h3_gain, h3_time_constant, parameter overrides,
    #        tolerances on q, q̇, tau_applied: 10× the largest error measured over the run, RK4 at 1 ms)
    "h1_damping": (-2.0, 0.05, 0.0, 0.05, {}, (1e-9, 3e-8, 4e-8)),  # measured 8.2e-11, 2.1e-9, 3.9e-9
    "h1_positive": (0.4, 0.2, 0.0, 0.05, {}, (2e-8, 4e-7, 3e-8)),  # measured 1.7e-9, 3.9e-8, 2.9e-9 (|q̇| to 19)
    "h1_h3_and_parameters": (
        0.5,
        0.1,
        0.6,
        0.08,
        {"g": 6.0, "I2": 0.2, "lc1": 0.4, "l1": 1.2},
        (6e-11, 5e-10, 6e-9),  # measured 5.2e-12, 5.0e-11, 5.7e-10
    ),
}


@pytest.mark.parametrize("version", [2, 3])
@pytest.mark.parametrize("case", CASES)
def test_h1_feedback_matches_solve_ivp_of_the_augmented_ode(fmus, case, version):
    """H1 = h1_gain/(T1 s + 1) on q̇ added to the torque (Eq. 5), with an initial velocity (x1(0) = h1_gain q̇0),
    negative (damping) and positive feedback, and together with H3 and robot parameters off their defaults: q, q̇
    and tau_applied at every point of 1 s against solve_ivp.  The errors shrink 16-19× when the solver step is
    halved (RK4's fourth order).  The opposite sign of H1 moves q by more than 1 rad."""
    h1, T1, h3, T3, overrides, (tol_q, tol_qd, tol_tau) = CASES[case]
    q0, qd0 = np.array([0.3, -0.5]), np.array([0.8, -1.2])
    start = {"q0[1]": q0[0], "q0[2]": q0[1], "qd0[1]": qd0[0], "qd0[2]": qd0[1]}
    start.update({"h1_gain": h1, "h1_time_constant": T1, "h3_gain": h3, "h3_time_constant": T3, **overrides})
    got = simulate_planar2(fmus["planar2", version], start, T=1.0)
    want = reference_planar2({**PLANAR2, **overrides}, q0, qd0, h1, T1, h3, T3, T=1.0)
    assert got.shape == want.shape
    err = np.abs(got - want).max(axis=0)
    assert err[:2].max() < tol_q and err[2:4].max() < tol_qd and err[4:].max() < tol_tau, err
    flipped = reference_planar2({**PLANAR2, **overrides}, q0, qd0, -h1, T1, h3, T3, T=1.0)
    assert np.abs(flipped[:, :2] - want[:, :2]).max() > 1.0  # the test tells the sign of H1 apart


# ---------------------------------------------------------------------------------------------------------------
# rotor1: J q̈ = u + x1 (no gravity, no Coriolis), a linear ODE in closed form


@pytest.mark.parametrize("version", [2, 3])
@pytest.mark.parametrize("h1_gain", [-1.2, 0.9])
def test_h1_on_a_rotor_is_the_linear_closed_form(fmus, version, h1_gain):
    """J = mass lc² + I (mass set to 3 kg: J = 0.85); constant torque 2 N·m from t = 0 with q̇(0) = 0.4 rad/s:
    y = (q, q̇, x1), y' = A y + b u, y(t) = expm(A t) y0 + ∫ expm(A s) ds b u (the augmented-matrix exponential).
    Measured over 2 s: |Δq| <= 2.1e-13 rad, |Δq̇| <= 4.1e-13 rad/s, |Δtau_applied| <= 2.6e-12 N·m; asserted 10×
    that.  The opposite sign of h1_gain is off by more than 7 rad."""
    J, T1, u, qd0, T = 3.0 * 0.5**2 + 0.1, 0.15, 2.0, 0.4, 2.0
    A = np.array([[0.0, 1.0, 0.0], [0.0, 0.0, 1.0 / J], [0.0, h1_gain / T1, -1.0 / T1]])
    b = np.array([0.0, 1.0 / J, 0.0])
    aug = np.zeros((4, 4))
    aug[:3, :3], aug[:3, 3] = A, b * u
    y0 = np.array([0.1, qd0, h1_gain * qd0, 1.0])
    plant = Plant(
        fmus["rotor1", version],
        {"mass": 3.0, "q0[1]": 0.1, "qd0[1]": qd0, "h1_gain": h1_gain, "h1_time_constant": T1},
    )
    plant.set({"tau[1]": u})
    got, want = [], []
    for k in range(1, round(T / 1e-3) + 1):
        plant.step(1e-3)
        got.append(plant.get(["q[1]", "qd[1]", "tau_applied[1]"]))
        y = expm(aug * k * 1e-3) @ y0
        want.append([y[0], y[1], u + y[2]])
    plant.close()
    err = np.abs(np.array(got) - np.array(want)).max(axis=0)
    assert err[0] < 3e-12 and err[1] < 5e-12 and err[2] < 3e-11, err


@pytest.mark.parametrize("version", [2, 3])
def test_zero_time_constants_are_the_static_gains(fmus, version):
    """h1_time_constant = 0 makes H1 the static gain h1_gain (u_applied = u + h1_gain q̇: a rotor with damping
    −h1_gain, q̇(t) = u/c + (q̇0 − u/c) e^{−c t/J} with c = −h1_gain), and h3_time_constant = 0 makes H3 no lag
    (u_applied = u whatever h3_gain).  Both were frozen at their initial values before."""
    J, u, qd0, T, c = 3.0 * 0.5**2 + 0.1, 2.0, 0.4, 1.0, 1.5
    plant = Plant(
        fmus["rotor1", version],
        {"mass": 3.0, "qd0[1]": qd0, "h1_gain": -c, "h1_time_constant": 0.0, "h3_gain": 0.7, "h3_time_constant": 0.0},
    )
    plant.set({"tau[1]": u})
    worst = np.zeros(3)
    for k in range(1, round(T / 1e-3) + 1):
        plant.step(1e-3)
        t = k * 1e-3
        qd = u / c + (qd0 - u / c) * np.exp(-c * t / J)
        q = u / c * t + (qd0 - u / c) * J / c * (1.0 - np.exp(-c * t / J))
        got = plant.get(["q[1]", "qd[1]", "tau_applied[1]"])
        worst = np.maximum(worst, np.abs(got - [q, qd, u - c * qd]))
    plant.close()
    assert worst[0] < 1e-11 and worst[1] < 1e-11 and worst[2] < 1e-10, worst
