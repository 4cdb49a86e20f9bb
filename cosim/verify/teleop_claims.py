"""The paper's teleoperation claims (Eqs. 56–112, Definitions 2–5, Theorems 3–7) as checks on co-simulations.

Every system is the 1-DOF teleoperator of the scenarios ``examples/systems/teleop_*.yaml``: the operator (Eq. 60,
sine force F_h* = A sin(ω t)) → the master with the force design (Eq. 72, ``teleop_master_force_design``) → a slave
law → the slave with direct feedthrough (Eq. 57, ``teleop_slave_ft``) → the environment (Eq. 61); the acceleration
loop is solved by the master algorithm (Newton).  The groups:

* ``teleop.adaptive``: unknown constant environment, the adaptive law (70) with the force design (72): F_h = F_e
  (Eq. 71), the master moving as the operator's impedance alone, the adaptation law's gain convention, the
  Lyapunov identity V̇ = −(K_D + B) s² of (70)'s proof and asymptotic weak transparency (Definition 3), with the
  counter-examples "no adaptation" and "no force design".
* ``teleop.jumping``: the jumping environment (Eqs. 73–75) and the per-interval law (76–81): Eqs. (79–81) per
  interval, V of Eq. (78) following Eq. (82) through the jumps, Theorem 3's decay in every interval.
* ``teleop.time_varying``: Design I (84) with known M(t): Eq. (85) and the condition (87) on K_D.
* ``teleop.slotine_li``: the constant-parameter law (70) against (84), (90), (97–101), (104–108) on a smooth
  time-varying environment (Eq. 83): the error (70) leaves, its estimates' drift, Theorems 4–7 with Δ = 0.
* ``teleop.design_ii``: Design II (90) with disturbed parameters (Eqs. 88–94, Definition 4).
* ``teleop.mean_square``: (104–108) against the proof of Theorem 7 (Eqs. 109–110), Definition 5 (Eq. 67) for (90)
  and (104), the scaling with K_D (Eqs. 110–112).

How the predictions are computed: from the parameters the FMUs run with (the model descriptions' start values with
the overrides of the check, :func:`fmu_parameters`) and the recorded signals — closed forms (the zero-order-hold
solution of the reduced master, Eq. 85's exponential, the proofs' bounds), python-control transfer functions of the
frozen-estimate loop, or the proofs' identities integrated along the recorded run.  The co-simulation holds the
inputs over a macro step h, so the identities hold to O(h); where a check claims an identity it extrapolates h and
h/2 (Richardson) and allows the O((h ω)²) remainder.  Signals of the slave laws (Eq. 69 ff.): e = x_s − x_m,
v = v_m − Λe, v̇ = a_m − Λ(v_s − v_m), s = v_s − v, Y = [v̇, v, x_s]; θ = [M, B, K] of slave + environment (Eq. 62).
"""

from __future__ import annotations

import itertools
from collections.abc import Sequence
from dataclasses import dataclass, replace

import control as ct
import numpy as np
from scipy.linalg import expm

from ..master import Result
from .check import Check, Context, Group, at_least, at_most, close, relative
from .figures import pyplot, save
from .scenarios import start_values
from .signals import cumulative_integral, fundamental
from .systems import simulate

STEP = 1e-3  # the scenarios' macro step (s)
LOOP_TOLERANCE = 1e-10  # the master's default: max |g(u) − u| of the loop inputs at a communication point
OPERATOR = {"amplitude": 5.0, "frequency": 0.5}  # F_h*(t) = 5 N sin(π t), the scenarios' operator

FMUS = {
    "operator": "teleop/fmi2/teleop_operator_sine.fmu",
    "master": "teleop/fmi2/teleop_master_force_design.fmu",
    "master_ft": "teleop/fmi2/teleop_master_ft.fmu",
    "four_channel": "teleop/fmi2/teleop_four_channel.fmu",
    "slave": "teleop/fmi2/teleop_slave_ft.fmu",
}

#: the force-design teleoperator of the scenarios: operator → master (72) → law → slave → environment
CONNECTIONS = [
    ["operator.F_h_star", "master.F_h_star"],
    ["environment.F_e", "master.F_e"],
    ["master.x_m", "operator.x_m"],
    ["master.v_m", "operator.v_m"],
    ["master.a_m", "operator.a_m"],
    ["master.x_m", "controller.x_m"],
    ["master.v_m", "controller.v_m"],
    ["master.a_m", "controller.a_m"],
    ["slave.x_s", "controller.x_s"],
    ["slave.v_s", "controller.v_s"],
    ["controller.tau_s", "slave.tau_s"],
    ["slave.x_s", "environment.x_s"],
    ["slave.v_s", "environment.v_s"],
    ["slave.a_s", "environment.a_s"],
    ["environment.F_e", "slave.F_e"],
]


def law_fmu(law: str) -> str:
    """The FMU of a slave law (``adaptive``, ``jumping``, ``known_tv``, ``disturbed_tv``, ``param_tv``, …)."""
    return f"teleop/fmi2/teleop_{law}_slave.fmu"


def environment_fmu(kind: str) -> str:
    """The FMU of an environment kind (``constant``, ``jumping``, ``smooth``)."""
    return f"teleop/fmi2/teleop_environment_{kind}.fmu"


def fmu_parameters(ctx: Context, fmu: str, overrides: dict[str, float] | None = None) -> dict[str, float]:
    """The parameters an FMU runs with: its model description's start values, updated by ``overrides``."""
    return {**start_values(ctx.fmu(fmu)), **(overrides or {})}


@dataclass(frozen=True)
class Run:
    """A co-simulation and the parameters of its components (defaults with the overrides)."""

    result: Result
    parameters: dict[str, dict[str, float]]
    step: float

    def __getitem__(self, name: str) -> np.ndarray:
        return self.result[name]

    def until(self, stop_time: float) -> Run:
        """The same run over [0, stop_time] only (what a run stopped there would have recorded)."""
        keep = self.result.time <= stop_time + self.step / 2
        result = replace(self.result, time=self.result.time[keep], values=self.result.values[keep])
        return replace(self, result=result)

    @property
    def time(self) -> np.ndarray:
        return self.result.time


def teleoperator(
    ctx: Context,
    name: str,
    law: str,
    law_parameters: dict[str, float] | None = None,
    environment: str = "constant",
    environment_parameters: dict[str, float] | None = None,
    *,
    step: float = STEP,
    stop_time: float = 10.0,
    operator: dict[str, float] | None = None,
    slave: dict[str, float] | None = None,
    record: Sequence[str] = (),
    loop_tolerance: float = LOOP_TOLERANCE,
) -> Run:
    """Co-simulate the force-design teleoperator with the slave law ``law`` (its FMU ``teleop_<law>_slave``)."""
    fmus = {
        "operator": FMUS["operator"],
        "master": FMUS["master"],
        "controller": law_fmu(law),
        "slave": FMUS["slave"],
        "environment": environment_fmu(environment),
    }
    overrides = {
        "operator": dict(OPERATOR if operator is None else operator),
        "master": {},
        "controller": dict(law_parameters or {}),
        "slave": dict(slave or {}),
        "environment": dict(environment_parameters or {}),
    }
    components = {c: {"fmu": fmus[c], "parameters": overrides[c]} for c in fmus}
    result = simulate(
        ctx,
        name,
        components,
        CONNECTIONS,
        step,
        stop_time,
        loop_iterations=10,
        loop_tolerance=loop_tolerance,
        record=["operator.F_h", "controller.s", *record],
    )
    parameters = {c: fmu_parameters(ctx, fmus[c], overrides[c]) for c in fmus}
    return Run(result, parameters, step)


@dataclass(frozen=True)
class Signals:
    """The slave-law signals of Eq. (69 ff.) recomputed from the recorded master and slave states."""

    e: np.ndarray
    v: np.ndarray
    vd: np.ndarray
    s: np.ndarray
    Y: np.ndarray  # shape (3, n): [v̇, v, x_s]


def slave_signals(run: Run) -> Signals:
    """e, v, v̇, s and Y of Eq. (69 ff.) from x_m, v_m, a_m, x_s, v_s and the law's Λ."""
    lam = run.parameters["controller"]["Lambda"]
    x_m, v_m, a_m, x_s, v_s = (run[n] for n in ("master.x_m", "master.v_m", "master.a_m", "slave.x_s", "slave.v_s"))
    e = x_s - x_m
    v = v_m - lam * e
    vd = a_m - lam * (v_s - v_m)
    return Signals(e, v, vd, v_s - v, np.array([vd, v, x_s]))


def velocity_error(run: Run) -> np.ndarray:
    """v_s − v_m, the velocity error of Definitions 2–5."""
    return run["slave.v_s"] - run["master.v_m"]


def operator_omega(run: Run) -> float:
    """ω of the operator's force F_h* = A sin(ω t) (rad/s)."""
    return 2.0 * np.pi * run.parameters["operator"]["frequency"]


def true_theta(run: Run, t: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """(M, B, K, Ṁ)(t) of slave + environment (Eqs. 62, 83) from the slave and environment FMUs' parameters.

    Constant environment: M0, B0, K0; smooth: M0 + M1 sin(ω_M t), …, Ṁ = M1 ω_M cos(ω_M t); jumping: B_k[i], K_k[i]
    on [t_k[i−1], t_k[i]) (Eqs. 73–75, right-continuous)."""
    sl, env = run.parameters["slave"], run.parameters["environment"]
    t = np.asarray(t, dtype=float)
    one = np.ones_like(t)
    if "omega_M" in env:
        M = sl["M_s"] + env["M0"] + env["M1"] * np.sin(env["omega_M"] * t)
        B = sl["B_s"] + env["B0"] + env["B1"] * np.sin(env["omega_B"] * t)
        K = sl["K_s"] + env["K0"] + env["K1"] * np.sin(env["omega_K"] * t)
        return M, B, K, env["M1"] * env["omega_M"] * np.cos(env["omega_M"] * t)
    if "t_k[1]" in env:
        i = active_interval(env, t)
        B = sl["B_s"] + np.array([env[f"B_k[{k}]"] for k in i])
        K = sl["K_s"] + np.array([env[f"K_k[{k}]"] for k in i])
        return (sl["M_s"] + env["M0"]) * one, B, K, 0.0 * one
    return (sl["M_s"] + env["M0"]) * one, (sl["B_s"] + env["B0"]) * one, (sl["K_s"] + env["K0"]) * one, 0.0 * one


def switching_times(parameters: dict[str, float]) -> list[float]:
    """t_k[1..jumps] of a jumping environment or controller (Eq. 75)."""
    return [parameters[f"t_k[{k}]"] for k in range(1, 100) if f"t_k[{k}]" in parameters]


def active_interval(parameters: dict[str, float], t: np.ndarray) -> np.ndarray:
    """i (1-based) with f_i(t) = 1 (Eq. 75): interval i is [t_k[i−1], t_k[i]), the new value holding at t_k."""
    return 1 + np.searchsorted(np.asarray(switching_times(parameters)), np.asarray(t, dtype=float), side="right")


def window(t: np.ndarray, start: float, end: float) -> np.ndarray:
    """Mask of the samples with start ≤ t ≤ end (to 1e-9 s)."""
    return (t >= start - 1e-9) & (t <= end + 1e-9)


def phasor(t: np.ndarray, x: np.ndarray, omega: float, start: float, end: float) -> complex:
    """The fundamental of x at ω over the whole periods of [start, end] that end at ``end``."""
    mask = window(t, start, end)
    periods = int(np.floor((end - start) * omega / (2.0 * np.pi) + 1e-9))
    return fundamental(t[mask], x[mask], omega, periods=periods)


def left_sum(t: np.ndarray, rate: np.ndarray, mask: np.ndarray) -> float:
    """Σ h_k rate(t_k) over the steps [t_k, t_{k+1}] with t_k and t_{k+1} in ``mask`` (the held rate's integral)."""
    inside = mask[:-1] & mask[1:]
    return float(np.sum(np.diff(t)[inside] * rate[:-1][inside]))


def richardson_deviation(coarse: np.ndarray, fine: np.ndarray) -> np.ndarray:
    """2 d(h/2) − d(h) on the coarse grid for a deviation d sampled at h (``coarse``) and at h/2 (``fine``), over
    the common time span: the first-order sampling error extrapolated away."""
    fine = fine[::2]
    n = min(len(coarse), len(fine))
    return 2.0 * fine[:n] - coarse[:n]


def stale_rate(run: Run) -> float:
    """√(K_max/M_min) of slave + environment (1/s): the fastest rate a held input goes stale at (the environment's
    spring); the Richardson-extrapolated checks allow the O((h ω)²) remainder with this ω."""
    M, _, K, _ = true_theta(run, run.time)
    return float(np.sqrt(K.max() / M.min()))


def _figure(ctx: Context, name: str) -> tuple[object | None, str]:
    """(pyplot module and path, or None; the report's name) for the figure ``name``."""
    path, ref = ctx.figure(name)
    if path is None:
        return None, ""
    plt = pyplot()

    return (plt, path), ref


# ---------------------------------------------------------------------------------------------------------------
# teleop.adaptive: unknown constant environment, the adaptive slave (70) and the force design (72), Definition 3


def frozen_tracking(theta_hat: Sequence[float], theta: Sequence[float], lam: float, kd: float) -> ct.TransferFunction:
    """X_s/X_m of the slave (69) under τ_s = Y θ̂ − K_D s with the estimates θ̂ = [M̂, B̂, K̂] held constant.

    (M p² + B p + K) X_s = M̂ (p² X_m − Λ p E) + B̂ (p X_m − Λ E) + K̂ X_s − K_D (p + Λ) E, E = X_s − X_m, gives
    X_s/X_m = (M̂ p² + (M̂Λ + B̂ + K_D) p + (B̂ + K_D)Λ) / (M p² + (B + M̂Λ + K_D) p + K − K̂ + (B̂ + K_D)Λ);
    it is 1 (perfect tracking) for θ̂ = θ."""
    mh, bh, kh = (float(x) for x in theta_hat)
    m, b, k = (float(x) for x in theta)
    num = [mh, mh * lam + bh + kd, (bh + kd) * lam]
    den = [m, b + mh * lam + kd, k - kh + (bh + kd) * lam]
    return ct.tf(num, den)


def frozen_velocity_error(
    theta_hat: Sequence[float], theta: Sequence[float], lam: float, kd: float, x_m: complex, omega: float
) -> complex:
    """The phasor of v_s − v_m = jω (X_s/X_m − 1) X_m at ω for frozen estimates (:func:`frozen_tracking`)."""
    g = complex(frozen_tracking(theta_hat, theta, lam, kd)(1j * omega))
    return 1j * omega * (g - 1.0) * x_m


def operator_motion(run: Run) -> np.ndarray:
    """x_m of the reduced master: the exact zero-order-hold solution of M_h ẍ + B_h ẋ + K_h x = F_h* − F_e.

    With (72), τ_m = M_m a_m + B_m v_m + K_m x_m − F_e cancels the master's own dynamics in Eq. (56), F_h = F_e
    (Eq. 71) and the operator (60) alone moves the master, under the held inputs F_h*(t_k), F_e(t_k)."""
    op = run.parameters["operator"]
    a = np.array([[0.0, 1.0], [-op["K_h"] / op["M_h"], -op["B_h"] / op["M_h"]]])
    t = run.time
    h = float(t[1] - t[0])
    block = expm(np.block([[a, np.array([[0.0], [1.0 / op["M_h"]]])], [np.zeros((1, 3))]]) * h)
    phi, gamma = block[:2, :2], block[:2, 2]
    force = run["operator.F_h_star"] - run["environment.F_e"]
    state = np.zeros(2)
    x = np.empty_like(t)
    for k in range(len(t)):
        x[k] = state[0]
        state = phi @ state + gamma * force[k]
    return x


def adaptive_lyapunov_deviation(run: Run) -> tuple[np.ndarray, float]:
    """(V(t) − [V(0) − ∫(K_D + B) s² dt], V(0) − V(T)) from the FMU's V = ½(M s² + θ̃ᵀΓ⁻¹θ̃) (Eq. 70's proof)."""
    t, s, V = run.time, run["controller.s"], run["controller.V"]
    _, B, _, _ = true_theta(run, t)
    predicted = V[0] - cumulative_integral(t, (run.parameters["controller"]["KD"] + B) * s * s)
    return V - predicted, float(V[0] - V[-1])


def adaptive_initial_v(run: Run) -> float:
    """V(0) = ½(M s(0)² + θ̃(0)ᵀ Γ⁻¹ θ̃(0)) from the law's θ̂(0), Γ and the true θ of slave + environment."""
    ctl = run.parameters["controller"]
    M, B, K, _ = true_theta(run, np.zeros(1))
    theta = np.array([M[0], B[0], K[0]])
    err = np.array([ctl[f"theta_hat0[{j}]"] for j in (1, 2, 3)]) - theta
    gamma = np.array([ctl[f"Gamma[{j}]"] for j in (1, 2, 3)])
    return float(0.5 * M[0] * run["controller.s"][0] ** 2 + 0.5 * np.sum(err * err / gamma))


def estimates(run: Run, t_index: int | slice = slice(None)) -> np.ndarray:
    """θ̂ = [M̂, B̂, K̂] recorded from the law (theta_hat[1..3]), shape (3, …)."""
    return np.array([run[f"controller.theta_hat[{j}]"][t_index] for j in (1, 2, 3)])


def closed_loop_rate(run: Run, theta_hat: Sequence[float]) -> float:
    """The fastest pole |p| of the frozen-estimate slave loop (:func:`frozen_tracking`), 1/s."""
    ctl = run.parameters["controller"]
    M, B, K, _ = true_theta(run, np.zeros(1))
    g = frozen_tracking(theta_hat, (M[0], B[0], K[0]), ctl["Lambda"], ctl["KD"])
    return float(np.abs(g.poles()).max())


def _no_force_design_run(ctx: Context, stop_time: float) -> Run:
    """The teleoperator with τ_m = −F_e only (C_2 = 1, C_m = C_4 = 0: Eq. 72's C_m = −Z_m dropped), master Eq. (56)
    with feedthrough, adaptive slave: F_h − F_e = Z_m v_m (Eqs. 56, 58)."""
    fmus = {
        "operator": FMUS["operator"],
        "master": FMUS["master_ft"],
        "force": FMUS["four_channel"],
        "controller": law_fmu("adaptive"),
        "slave": FMUS["slave"],
        "environment": environment_fmu("constant"),
    }
    zero = ("Kv_m", "Kx_m", "Kv_s", "Kx_s", "C1_a", "C1_v", "C1_x", "C3", "C4_a", "C4_v", "C4_x")
    overrides = {c: {} for c in fmus}
    overrides["operator"] = dict(OPERATOR)
    overrides["force"] = {**{n: 0.0 for n in zero}, "C2": 1.0}
    connections = [
        ["master.x_m", "operator.x_m"],
        ["master.v_m", "operator.v_m"],
        ["master.a_m", "operator.a_m"],
        ["operator.F_h", "master.F_h"],
        ["force.tau_m", "master.tau_m"],
        ["environment.F_e", "force.F_e"],
        *[c for c in CONNECTIONS if c[1].startswith(("controller.", "slave.", "environment."))],
    ]
    components = {c: {"fmu": fmus[c], "parameters": overrides[c]} for c in fmus}
    result = simulate(
        ctx,
        "no_force_design",
        components,
        connections,
        STEP,
        stop_time,
        loop_iterations=10,
        record=["operator.F_h", "force.tau_m", "controller.s"],
    )
    return Run(result, {c: fmu_parameters(ctx, fmus[c], overrides[c]) for c in fmus}, STEP)


def adaptive_checks(ctx: Context) -> list[Check]:
    """Eq. (70) with the force design (72) from wrong estimates θ̂(0) = θ/2 with unequal Γ = diag(1e3, 1e4, 1e7) (the
    FMU's defaults; θ from the slave and environment FMUs), and two counter-examples: no adaptation, no (72)."""
    T = 10.0
    g = "teleop.adaptive"
    rec = ["controller.V", "environment.F_e", *[f"controller.theta_hat[{j}]" for j in (1, 2, 3)]]
    run = teleoperator(ctx, "adaptive", "adaptive", stop_time=T, record=rec)
    half = teleoperator(ctx, "adaptive_h2", "adaptive", step=STEP / 2, stop_time=T, record=rec)
    ctl = run.parameters["controller"]
    frozen_gamma = {f"Gamma[{j}]": 1e-12 for j in (1, 2, 3)}
    frozen = teleoperator(ctx, "adaptive_frozen", "adaptive", frozen_gamma, stop_time=6.0, record=rec)
    t, h = run.time, run.step
    omega = operator_omega(run)
    checks: list[Check] = []
    fig, ref = _figure(ctx, "teleop_adaptive.png")

    # F_h = F_e (Definition 3, Eq. 71 through the design 72) and the reduced master
    dF = np.abs(run["operator.F_h"] - run["environment.F_e"]).max()
    checks.append(
        at_most(
            f"{g}.force_design.F_h-F_e",
            "F_h = F_e (Eq. 71) with the force design (72): the reduced master outputs a_m with F_h = F_e exactly",
            dF,
            0.0,
            "the master solves the acceleration loop to max|g(u) − u| ≤ loop_tolerance on its inputs, master.F_e "
            "among them, and the operator's F_h reproduces that input to rounding: 2 × loop_tolerance",
            "N",
            ref,
            tolerance=2 * LOOP_TOLERANCE,
        )
    )
    x_pred = operator_motion(run)
    op = run.parameters["operator"]
    lam_op = np.abs(np.linalg.eigvals([[0.0, 1.0], [-op["K_h"] / op["M_h"], -op["B_h"] / op["M_h"]]])).max()
    x_scale = np.abs(run["master.x_m"]).max()
    checks.append(
        close(
            f"{g}.force_design.x_m",
            "with (72) the master moves as the operator alone, M_h ẍ_m + B_h ẋ_m + K_h x_m = F_h* − F_e (Eqs. 56, 60, "
            "72: the master's M_m, B_m, K_m cancel)",
            np.abs(run["master.x_m"] - x_pred).max() / x_scale,
            0.0,
            (lam_op * h) ** 4,
            f"relative to max|x_m|; prediction: exact ZOH solution under the held F_h*, F_e; the master FMU takes RK4 "
            f"steps of h: global error O((|λ|h)⁴), |λ| = {lam_op:.3g} 1/s of the operator's impedance",
        )
    )
    # counter-example: without C_m = −Z_m the operator feels the master's own impedance, F_h − F_e = Z_m v_m
    bare = _no_force_design_run(ctx, 6.0)
    ms = bare.parameters["master"]
    zm_vm = ms["M_m"] * bare["master.a_m"] + ms["B_m"] * bare["master.v_m"] + ms["K_m"] * bare["master.x_m"]
    checks.append(
        close(
            f"{g}.no_force_design.F_h-F_e",
            "counter-example: τ_m = −F_e without C_m = −Z_m (Eq. 72 violated): F_h − F_e = Z_m v_m = M_m a_m + B_m v_m "
            "+ K_m x_m (Eqs. 56, 58): max over the run",
            np.abs(bare["operator.F_h"] - bare["environment.F_e"]).max(),
            np.abs(zm_vm).max(),
            2 * LOOP_TOLERANCE,
            "the master (with feedthrough) outputs a_m of Eq. (56) under the current inputs; the loop is solved to "
            "loop_tolerance: 2 × loop_tolerance",
            "N",
        )
    )

    # the adaptation law (70): Γ multiplies, the per-step increment is exactly −h Γ_j Y_j s
    sig = slave_signals(run)
    for j in range(3):
        est = run[f"controller.theta_hat[{j + 1}]"]
        regressor = -h * sig.Y[j][:-1] * sig.s[:-1]
        fitted = float(regressor @ np.diff(est) / (regressor @ regressor))
        checks.append(
            relative(
                f"{g}.gamma_convention[{j + 1}]",
                f"Eq. (70) θ̂̇ = −Γ Yᵀ s with Γ (not Γ⁻¹): fitted gain of Δθ̂_{j + 1} on −h Y_{j + 1} s",
                fitted,
                ctl[f"Gamma[{j + 1}]"],
                1e-9,
                "the inputs are held over a step, so the FMU's increment is exactly −h Γ_j Y_j(t_k) s(t_k); "
                "rounding of the recorded signals",
            )
        )

    # Lyapunov function of (70): V̇ = −(K_D + B) s², V(0) from the parameters bounds ∫ s²
    dev, decrease = adaptive_lyapunov_deviation(run)
    dev_half, _ = adaptive_lyapunov_deviation(half)
    ratio = np.abs(dev).max() / np.abs(dev_half).max()
    checks.append(
        close(
            f"{g}.lyapunov.first_order",
            "V = ½(M s² + θ̃ᵀΓ⁻¹θ̃) obeys V̇ = −(K_D + B) s² (proof of Eq. 70): the co-simulation's deviation from "
            "V(0) − ∫(K_D + B)s² is a sampling error, halved with h (ratio h : h/2)",
            ratio,
            2.0,
            0.3,
            f"first order (held inputs; max deviation {np.abs(dev).max() / decrease:.2g} of the decrease "
            f"V(0) − V(T) = {decrease:.3g} at h = {h:g} s); ±0.3 for the O(h²) remainder",
        )
    )
    omega_e = stale_rate(run)
    checks.append(
        close(
            f"{g}.lyapunov.limit",
            "V(t) = V(0) − ∫(K_D + B) s² dt in the limit h → 0: the largest Richardson-extrapolated deviation "
            "2 d(h/2) − d(h) over the run, relative to the decrease",
            np.abs(richardson_deviation(dev, dev_half)).max() / decrease,
            0.0,
            (h * omega_e) ** 2,
            f"O((h ω)²) remainder, ω = √(K/M) = {omega_e:.3g} 1/s",
        )
    )
    v0 = adaptive_initial_v(run)
    checks.append(
        relative(
            f"{g}.lyapunov.V0",
            "the FMU's V is the Lyapunov function of (70)'s proof with Γ multiplying the update: V(0) = ½(M s(0)² + "
            "θ̃(0)ᵀΓ⁻¹θ̃(0)) from θ̂(0), Γ and the true θ of the slave and environment FMUs (with Γ⁻¹ in the update, "
            "Eq. 14's convention, V would weight θ̃ by Γ instead)",
            run["controller.V"][0],
            v0,
            1e-9,
            "the same closed form evaluated twice: rounding",
        )
    )

    # the velocity error: frozen estimates keep it (counter-example), adaptation removes it (Definition 3)
    M, B0, K, _ = true_theta(run, np.zeros(1))
    theta = (M[0], B0[0], K[0])
    theta0 = [ctl[f"theta_hat0[{j}]"] for j in (1, 2, 3)]
    tf = frozen.time
    xm_f = phasor(tf, frozen["master.x_m"], omega, 2.0, tf[-1])
    dv_f = phasor(tf, velocity_error(frozen), omega, 2.0, tf[-1])
    pred_f = frozen_velocity_error(theta0, theta, ctl["Lambda"], ctl["KD"], xm_f, omega)
    rate = closed_loop_rate(run, theta0)
    checks.append(
        relative(
            f"{g}.frozen.|v_s-v_m|",
            "counter-example: no adaptation (Γ = 1e-12, θ̂ = θ(0)/2 stays): the velocity error does not decay, its "
            "amplitude is the linear loop's |jω (X_s/X_m − 1)| |X_m|",
            abs(dv_f),
            abs(pred_f),
            h * rate / 2,
            f"held inputs delay the loop by ~h/2: relative error ≤ h |p|/2, |p| = {rate:.3g} 1/s the fastest pole of "
            "the frozen loop; phasors over the whole periods of [2, 6] s",
            "m/s",
        )
    )
    start = T - 2.0 * np.pi / omega
    last = window(t, start, T)
    xm = phasor(t, run["master.x_m"], omega, start, T)
    dv = phasor(t, velocity_error(run), omega, start, T)
    quasi = [
        abs(frozen_velocity_error(estimates(run, k), theta, ctl["Lambda"], ctl["KD"], xm, omega))
        for k in np.flatnonzero(last)[::50]
    ]
    pred = 0.5 * (max(quasi) + min(quasi))
    checks.append(
        close(
            f"{g}.adapted.|v_s-v_m|",
            "asymptotic weak transparency (Definition 3, Eq. 65): after 10 s of adaptation the velocity error is what "
            "the remaining estimate error leaves, the frozen loop's amplitude with θ̂(t) over the last period",
            abs(dv),
            pred,
            0.5 * (max(quasi) - min(quasi)) + h * rate / 2 * pred,
            "quasi-static: the estimates move during the last period; the tolerance is half the spread of the "
            "predictions over it plus the held inputs' h|p|/2",
            "m/s",
        )
    )
    if fig:
        _plot_adaptive(fig, run, frozen, bare, abs(pred_f), pred, x_pred)
    return checks


def _plot_adaptive(fig, run: Run, frozen: Run, bare: Run, frozen_amp: float, adapted_amp: float, x_pred) -> None:
    plt, path = fig
    f, (a1, a2) = plt.subplots(2, 1, figsize=(8, 6.5))
    a1.plot(frozen.time, np.abs(velocity_error(frozen)), color="C1", lw=0.8, label="no adaptation (Γ → 0), co-sim")
    a1.axhline(frozen_amp, color="C1", ls="--", label="no adaptation, linear prediction")
    a1.plot(run.time, np.abs(velocity_error(run)), color="C0", lw=0.8, label="adaptive (70), co-sim")
    a1.axhline(adapted_amp, color="C0", ls="--", label="adaptive, quasi-static prediction with θ̂(T)")
    a1.set_yscale("log")
    a1.set_ylim(1e-6, 1e-1)
    a1.set_xlabel("t [s]")
    a1.set_ylabel("|v_s − v_m| [m/s]")
    a1.set_title("Eq. 70 + force design 72: the velocity error decays (Definition 3)")
    a1.legend(fontsize=8, loc="upper right")
    a2.plot(run.time, np.abs(run["operator.F_h"] - run["environment.F_e"]), lw=0.8, label="force design (72)")
    a2.plot(
        bare.time, np.abs(bare["operator.F_h"] - bare["environment.F_e"]), lw=0.8, label="C_m = 0 (72 violated), co-sim"
    )
    ms = bare.parameters["master"]
    zv = ms["M_m"] * bare["master.a_m"] + ms["B_m"] * bare["master.v_m"] + ms["K_m"] * bare["master.x_m"]
    a2.plot(bare.time[::100], np.abs(zv[::100]), "k.", ms=3, label="C_m = 0: predicted |Z_m v_m|")
    a2.axhline(2 * LOOP_TOLERANCE, color="C0", ls="--", label="2 × loop tolerance")
    a2.set_yscale("log")
    a2.set_xlabel("t [s]")
    a2.set_ylabel("|F_h − F_e| [N]")
    a2.legend(fontsize=8, loc="center right")
    f.tight_layout()
    save(f, path)


# ---------------------------------------------------------------------------------------------------------------
# teleop.jumping: jumping environment (73–75), per-interval estimates (76–81), Theorem 3

#: scenario (b)'s materials (B_e, K_e switch at 3 s and 6 s) with unequal adaptation gains per interval
JUMP_ENVIRONMENT = {
    "t_k[1]": 3.0,
    "t_k[2]": 6.0,
    "B_k[1]": 10.0,
    "B_k[2]": 40.0,
    "B_k[3]": 20.0,
    "K_k[1]": 500.0,
    "K_k[2]": 2000.0,
    "K_k[3]": 1000.0,
}
#: the same wrong initial guess for every interval's B̂_i, K̂_i (the true B_i, K_i are B_s + B_k[i], K_s + K_k[i]:
#: none equals it), so every interval starts from a wrong estimate
JUMP_INITIAL_B = 8.0
JUMP_INITIAL_K = 250.0
JUMP_GAINS = {
    "gamma_b[1]": 1e4,
    "gamma_b[2]": 2e4,
    "gamma_b[3]": 5e3,
    "gamma_k[1]": 1e7,
    "gamma_k[2]": 5e6,
    "gamma_k[3]": 2e7,
}


def jumping_law_parameters(ctx: Context) -> dict[str, float]:
    """The law's switching times (known, Eq. 75) and its monitoring M_ref, B_ref[i], K_ref[i] of V (Eq. 78): the
    true slave + environment of :data:`JUMP_ENVIRONMENT`, and :data:`JUMP_GAINS`."""
    sl = fmu_parameters(ctx, FMUS["slave"])
    env = fmu_parameters(ctx, environment_fmu("jumping"), JUMP_ENVIRONMENT)
    out = {f"t_k[{k}]": env[f"t_k[{k}]"] for k in (1, 2)}
    out["M_ref"] = sl["M_s"] + env["M0"]
    for i in (1, 2, 3):
        out[f"B_ref[{i}]"] = sl["B_s"] + env[f"B_k[{i}]"]
        out[f"K_ref[{i}]"] = sl["K_s"] + env[f"K_k[{i}]"]
    out |= {f"B_hat0[{i}]": JUMP_INITIAL_B for i in (1, 2, 3)} | {f"K_hat0[{i}]": JUMP_INITIAL_K for i in (1, 2, 3)}
    return {**out, **JUMP_GAINS}


def jumping_run(ctx: Context, step: float = STEP) -> Run:
    """Scenario (b) with :func:`jumping_law_parameters`: every interval starts from the same wrong estimates
    B̂_i(0) = :data:`JUMP_INITIAL_B`, K̂_i(0) = :data:`JUMP_INITIAL_K` (M̂(0) the FMU's half mass), unequal gains."""
    rec = [
        "controller.V",
        "controller.active",
        "environment.active",
        "controller.theta_hat[1]",
        *[f"controller.{n}_hat_k[{i}]" for n in "BK" for i in (1, 2, 3)],
    ]
    return teleoperator(
        ctx,
        "jumping",
        "jumping",
        jumping_law_parameters(ctx),
        "jumping",
        JUMP_ENVIRONMENT,
        step=step,
        stop_time=9.0,
        record=rec,
    )


def jumping_lyapunov_deviation(run: Run) -> tuple[np.ndarray, float]:
    """(V(t) − [V(0) − ∫(K_D + B(t)) s² dt], V(0) − V(T)), V of Eq. (78) from the FMU, B(t) of the active interval
    (Eq. 82: V̇ = −(K_D + B) s², no jump at t_k)."""
    t, s, V = run.time, run["controller.s"], run["controller.V"]
    _, B, _, _ = true_theta(run, t)
    rate = (run.parameters["controller"]["KD"] + B) * s * s
    # B jumps at t_k: the step [t_k − h, t_k] belongs to the old interval (left value)
    steps = np.diff(t) * 0.5 * (rate[:-1] + (run.parameters["controller"]["KD"] + B[:-1]) * s[1:] ** 2)
    predicted = V[0] - np.concatenate([[0.0], np.cumsum(steps)])
    return V - predicted, float(V[0] - V[-1])


def single_estimate_jump(run: Run, k: int) -> float:
    """The jump at sample k (a switching time) of ½ θ̃ᵀΓ⁻¹θ̃ with ONE estimate for all intervals (Eq. 70's V, θ̃ = θ̂ −
    θ(t)), evaluated with the active estimates and gains: what (76–81)'s per-interval estimates avoid (Eq. 78)."""
    ctl = run.parameters["controller"]
    t = run.time
    _, B, K, _ = true_theta(run, t[k - 1 : k + 1])
    i_old = active_interval(ctl, t[k - 1 : k + 1])[0]
    jump = 0.0
    for name, gain, true in (("B", "gamma_b", B), ("K", "gamma_k", K)):
        est = run[f"controller.{name}_hat_k[{i_old}]"][k]
        jump += 0.5 * ((est - true[1]) ** 2 - (est - true[0]) ** 2) / ctl[f"{gain}[{i_old}]"]
    return float(jump)


def jumping_checks(ctx: Context) -> list[Check]:
    """Theorem 3 per interval: the active estimates move by Eqs. (80–81), the others stay; V of Eq. (78) follows
    Eq. (82) across the jumps; the velocity error decays again in every interval."""
    g = "teleop.jumping"
    run = jumping_run(ctx)
    half = jumping_run(ctx, STEP / 2)
    t, h = run.time, run.step
    ctl, env = run.parameters["controller"], run.parameters["environment"]
    sig = slave_signals(run)
    omega = operator_omega(run)
    bounds = [0.0, *switching_times(env), float(t[-1])]
    checks: list[Check] = []
    fig, ref = _figure(ctx, "teleop_jumping.png")
    checks.append(
        close(
            f"{g}.active_interval",
            "the law knows the switching times (Eq. 75): its active interval is the environment's at every sample",
            np.abs(run["controller.active"] - run["environment.active"]).max(),
            0.0,
            0.0,
            "indices: exact",
        )
    )
    M, B, K, _ = true_theta(run, t)
    frozen_amps, end_amps = [], []
    for i in (1, 2, 3):
        a, b = bounds[i - 1], bounds[i]
        inside = window(t, a, b)
        others = [j for j in (1, 2, 3) if j != i]
        moved = max(np.ptp(run[f"controller.{n}_hat_k[{j}]"][inside]) for n in "BK" for j in others)
        checks.append(
            at_most(
                f"{g}.interval{i}.inactive_estimates",
                f"on [{a:g}, {b:g}] s only interval {i}'s B̂_{i}, K̂_{i} adapt: the others' rates carry f_j = 0 "
                "(Eqs. 80–81), so they stay (largest change)",
                moved,
                0.0,
                "exact: a rate times f_j = 0 adds nothing",
            )
        )
        for n, gain, reg in (("B", "gamma_b", sig.v), ("K", "gamma_k", sig.Y[2])):
            est = run[f"controller.{n}_hat_k[{i}]"]
            change = est[inside][-1] - est[inside][0]
            predicted = -ctl[f"{gain}[{i}]"] * left_sum(t, reg * sig.s, inside)
            checks.append(
                relative(
                    f"{g}.interval{i}.{n}_hat",
                    f"Eq. ({80 if n == 'B' else 81}): the change of {n}̂_{i} over [{a:g}, {b:g}] s is "
                    f"−γ_{n.lower()}{i} ∫ {'v' if n == 'B' else 'x_s'} s dt "
                    f"(γ_{n.lower()}{i} = {ctl[f'{gain}[{i}]']:g})",
                    change,
                    predicted,
                    1e-9,
                    "the inputs are held over a step: the FMU adds exactly h × the rate at t_k; rounding",
                )
            )
        # the velocity error decays again: last period of the interval against the error the estimates of the
        # interval's start would sustain (frozen, linear)
        k0 = int(np.flatnonzero(inside)[0])
        theta_start = (run["controller.theta_hat[1]"][k0], ctl[f"B_hat0[{i}]"], ctl[f"K_hat0[{i}]"])
        theta_i = (M[k0], B[k0], K[k0])
        start = b - 2.0 * np.pi / omega
        xm = phasor(t, run["master.x_m"], omega, start, b)
        frozen = abs(frozen_velocity_error(theta_start, theta_i, ctl["Lambda"], ctl["KD"], xm, omega))
        end = abs(phasor(t, velocity_error(run), omega, start, b))
        frozen_amps.append(frozen)
        end_amps.append(end)
        rate = closed_loop_rate(run, theta_start)
        checks.append(
            at_most(
                f"{g}.interval{i}.decay",
                f"Theorem 3 per interval: on [{start:g}, {b:g}] s the velocity error is below the amplitude the "
                f"estimates of t = {a:g} s (M̂(t), B̂_{i}(0), K̂_{i}(0)) would keep without adaptation (linear, frozen)",
                end,
                frozen,
                f"a bound; the frozen amplitude is the continuous linear loop's steady state, the held inputs move it "
                f"by ≤ h|p|/2 = {h * rate / 2:.2g} relative (|p| = {rate:.3g} 1/s the frozen loop's fastest pole): "
                "that margin is the tolerance",
                "m/s",
                ref,
                tolerance=h * rate / 2 * frozen,
            )
        )
    checks.append(
        relative(
            f"{g}.M_hat",
            "Eq. (79): M̂ adapts in every interval (no indicator): its change over the run is −γ_m ∫ v̇ s dt",
            run["controller.theta_hat[1]"][-1] - run["controller.theta_hat[1]"][0],
            -ctl["gamma_m"] * left_sum(t, sig.vd * sig.s, np.ones_like(t, dtype=bool)),
            1e-9,
            "held inputs: exact increments; rounding",
        )
    )
    dev, decrease = jumping_lyapunov_deviation(run)
    dev_half, _ = jumping_lyapunov_deviation(half)
    ratio = np.abs(dev).max() / np.abs(dev_half).max()
    checks.append(
        close(
            f"{g}.lyapunov.first_order",
            "V of Eq. (78) follows Eq. (82), V(t) = V(0) − ∫(K_D + B(t)) s² dt, through both jumps: the deviation "
            "is the sampling error, halved with h (ratio h : h/2)",
            ratio,
            2.0,
            0.3,
            f"first order (held inputs; max deviation {np.abs(dev).max() / decrease:.2g} of the decrease "
            f"{decrease:.3g} at h = {h:g} s); ±0.3 for the O(h²) remainder",
        )
    )
    omega_e = stale_rate(run)
    checks.append(
        close(
            f"{g}.lyapunov.limit",
            "Eq. (82) in the limit h → 0, across both jumps: the largest Richardson-extrapolated deviation "
            "2 d(h/2) − d(h) over the run, relative to the decrease",
            np.abs(richardson_deviation(dev, dev_half)).max() / decrease,
            0.0,
            (h * omega_e) ** 2,
            f"O((h ω)²) remainder, ω = √(K_max/M) = {omega_e:.3g} 1/s",
        )
    )
    for tk in switching_times(env):
        k = int(np.searchsorted(t, tk - 1e-9))
        jump = run["controller.V"][k] - run["controller.V"][k - 1]
        s2 = run["controller.s"][k - 1] ** 2 + run["controller.s"][k] ** 2
        step_decrease = -0.5 * h * (ctl["KD"] + B[k - 1]) * s2
        single = single_estimate_jump(run, k)
        allowed = max(abs(step_decrease), h * np.abs(dev).max() / max(t[-1], h))
        checks.append(
            close(
                f"{g}.V_at_t_k={tk:g}",
                f"V of Eq. (78) does not jump at t_k = {tk:g} s (each interval keeps its own estimates): its change "
                "over the step ending there is the Eq. (82) decrease −∫(K_D + B) s² over that step",
                jump,
                step_decrease,
                allowed,
                "one step's O(h) sampling deviation: at most the step's decrease itself or the run's deviation per "
                "unit time × h",
            )
        )
        checks.append(
            at_least(
                f"{g}.single_estimate_jump_at_t_k={tk:g}",
                f"counter-example (Eq. 78's reason): with one estimate for all intervals (Eq. 70's V = ½θ̃ᵀΓ⁻¹θ̃, "
                f"θ̃ = θ̂ − θ(t)) V jumps at t_k = {tk:g} s by ½((θ̂ − θ(t_k⁺))² − (θ̂ − θ(t_k⁻))²)/γ, evaluated with the "
                "recorded estimates: |jump| exceeds the deviation the previous check allows, which would detect it",
                abs(single),
                allowed + abs(step_decrease),
                "the previous check's band around its prediction: a jump larger than that fails it",
            )
        )
    if fig:
        _plot_jumping(fig, run, bounds, frozen_amps, end_amps, omega)
    return checks


def _plot_jumping(fig, run: Run, bounds: list[float], frozen_amps, end_amps, omega: float) -> None:
    plt, path = fig
    t = run.time
    f, (a1, a2) = plt.subplots(2, 1, figsize=(8, 6.5), sharex=True)
    a1.plot(t, np.abs(velocity_error(run)), lw=0.8, label="|v_s − v_m|, co-sim")
    for i, (a, b) in enumerate(itertools.pairwise(bounds)):
        lo = b - 2.0 * np.pi / omega
        a1.hlines(
            frozen_amps[i],
            a,
            b,
            colors="C1",
            linestyles="--",
            label="frozen θ̂(t_k⁺): linear amplitude" if i == 0 else None,
        )
        a1.plot([lo, b], [end_amps[i]] * 2, "C2", lw=3, label="measured amplitude, last period" if i == 0 else None)
    for tk in bounds[1:-1]:
        a1.axvline(tk, color="gray", lw=0.8)
        a2.axvline(tk, color="gray", lw=0.8)
    a1.set_yscale("log")
    a1.set_ylabel("|v_s − v_m| [m/s]")
    a1.set_title("Jumping environment (73–75), per-interval estimates (76–81)")
    a1.legend(fontsize=8)
    for i in (1, 2, 3):
        a2.plot(t, run[f"controller.K_hat_k[{i}]"], label=f"K̂_{i} [N/m]")
    env = run.parameters["environment"]
    sl = run.parameters["slave"]
    for i, (a, b) in enumerate(itertools.pairwise(bounds)):
        a2.hlines(sl["K_s"] + env[f"K_k[{i + 1}]"], a, b, colors=f"C{i}", linestyles=":", label=f"K_{i + 1} true")
    a2.set_xlabel("t [s]")
    a2.set_ylabel("stiffness [N/m]")
    a2.legend(fontsize=8, ncol=2)
    f.tight_layout()
    save(f, path)


# ---------------------------------------------------------------------------------------------------------------
# teleop.time_varying: known smooth time-varying parameters, Design I (84) and the condition (87) on K_D

#: a smooth environment whose mass changes fast and whose damping is small (B_s = 0 on the slave): the condition
#: (87) K_D > ½Ṁ(t) − B(t) then needs a K_D of the order of ½ M1 ω_M
FAST_MASS_ENVIRONMENT = {
    "M0": 0.5,
    "M1": 0.5,
    "omega_M": 10.0,
    "B0": 1.0,
    "B1": 1.0,
    "omega_B": np.pi,
    "K0": 1000.0,
    "K1": 300.0,
    "omega_K": 3.0 * np.pi,
}
FAST_MASS_SLAVE = {"B_s": 0.0, "v0": 0.05}  # s(0) = v_s(0) = 0.05 m/s: Eq. (85) then has a decay to show


def kd_threshold(run: Run, t: np.ndarray) -> float:
    """max_t (½ Ṁ(t) − B(t)) on the grid ``t``: the condition (87) reads K_D > this."""
    _, B, _, dM = true_theta(run, t)
    return float(np.max(0.5 * dM - B))


def largest_rise(y: np.ndarray) -> float:
    """max over t₁ ≤ t₂ of y(t₂) − y(t₁) on the samples (0 for a non-increasing y)."""
    return float(np.max(y - np.minimum.accumulate(y)))


def richardson(coarse: float, fine: float) -> float:
    """The h → 0 limit of a first-order quantity from its values at h and h/2: 2 q(h/2) − q(h)."""
    return 2.0 * fine - coarse


def known_tv_run(ctx: Context, kd: float, stop_time: float, name: str, step: float = STEP) -> Run:
    """Design I (84) on :data:`FAST_MASS_ENVIRONMENT`, the law's model equal to it (known parameters), the operator
    idle (F_h* = 0: the master moves only by the reflected F_e), the slave started at v_s(0) = 0.05 m/s."""
    law = {"KD": kd, "B_s": FAST_MASS_SLAVE["B_s"], **FAST_MASS_ENVIRONMENT}
    return teleoperator(
        ctx,
        name,
        "known_tv",
        law,
        "smooth",
        FAST_MASS_ENVIRONMENT,
        step=step,
        stop_time=stop_time,
        operator={"amplitude": 0.0},
        slave=FAST_MASS_SLAVE,
        record=["controller.V"],
    )


def decay_time(run: Run, exponent_target: float) -> float:
    """The first sample time where ∫₀^t (B + K_D)/M dt (Eq. 85's decay exponent) reaches ``exponent_target``."""
    t = run.time
    M, B, _, _ = true_theta(run, t)
    exponent = cumulative_integral(t, (B + run.parameters["controller"]["KD"]) / M)
    return float(t[min(int(np.searchsorted(exponent, exponent_target)), len(t) - 1)])


def decay_and_rise(run: Run, t1: float) -> tuple[float, float, float, float]:
    """(−ln(s(t₁)/s(0)), ∫₀^t₁ (B + K_D)/M dt, the largest rise of ln V on [0, t₁], its prediction ∫(Ṁ − 2(B + K_D))/M
    over the worst interval) for a Design I run (Eqs. 85–87)."""
    t = run.time
    k1 = int(np.argmin(np.abs(t - t1)))
    kd = run.parameters["controller"]["KD"]
    M, B, _, dM = true_theta(run, t[: k1 + 1])
    s, V = run["controller.s"], run["controller.V"]
    log_v = cumulative_integral(t[: k1 + 1], (dM - 2.0 * (B + kd)) / M)  # ln V(t) − ln V(0) along Eq. (85)
    return (
        float(-np.log(s[k1] / s[0])),
        float(np.trapezoid((B + kd) / M, t[: k1 + 1])),
        largest_rise(np.log(V[: k1 + 1])),
        largest_rise(log_v),
    )


def known_tv_checks(ctx: Context) -> list[Check]:
    """Eq. (85) M ṡ = −(B + K_D) s and Eq. (87): V = ½ M s² decreases where K_D > ½Ṁ − B; a run with K_D above the
    threshold max_t(½Ṁ − B) and one below it (the counter-example: V rises where (87) fails, s decays anyway).
    Each at h and h/2: the first-order sampling error is extrapolated away (Richardson)."""
    g = "teleop.time_varying"
    T = 8.0
    probe = known_tv_run(ctx, 1.0, STEP, "known_tv_probe")  # the parameters only (one step)
    grid = np.arange(0.0, T + STEP / 2, STEP)
    threshold = kd_threshold(probe, grid)
    M, B, K, _ = true_theta(probe, grid)
    stale = np.sqrt(K.max() / M.min())  # the fastest rate a held input goes stale at: the environment's spring
    checks: list[Check] = []
    fig, ref = _figure(ctx, "teleop_time_varying.png")
    runs = {}
    for label, kd in (("satisfied", 2.0 * threshold), ("violated", 0.2 * threshold)):
        run = known_tv_run(ctx, kd, T, f"known_tv_{label}")
        fine = known_tv_run(ctx, kd, T, f"known_tv_{label}_h2", STEP / 2)
        runs[label] = run
        t1 = decay_time(run, 4.0)
        decay_h, predicted, rise_h, rise_pred = decay_and_rise(run, t1)
        decay_h2, _, rise_h2, _ = decay_and_rise(fine, t1)
        lam = ((B + kd) / M).max()
        second_order = (run.step * (stale + lam)) ** 2
        name = f"{g}.KD={kd:.3g}({label})"
        checks.append(
            relative(
                f"{name}.s_decay",
                f"Eq. (85) M(t) ṡ = −(B(t) + K_D) s: −ln(s(t₁)/s(0)) = ∫₀^t₁ (B + K_D)/M dt (t₁ = {t1:.3g} s) with "
                f"(87) {label}: K_D = {kd:.3g} against the threshold max(½Ṁ − B) = {threshold:.3g} — s → 0 "
                f"whatever (87); measured: Richardson limit of h = {run.step:g} s ({decay_h:.5g}) and h/2",
                richardson(decay_h, decay_h2),
                predicted,
                second_order,
                f"the held inputs err at first order (removed); the rest is O((h ω)²), ω = √(K_max/M_min) + max λ = "
                f"{stale + lam:.3g} 1/s (the environment's spring and the decay)",
                "",
                ref,
            )
        )
        checks.append(
            close(
                f"{name}.V_largest_rise",
                "V = ½ M s² (Eq. 86) rises by ln(V(t₂)/V(t₁)) = ∫(Ṁ − 2(B + K_D))/M dt over the worst interval: "
                f"0 when (87) holds (V̇ ≤ 0), > 0 where it fails; on [0, {t1:.3g}] s, Richardson limit of h "
                f"({rise_h:.4g}) and h/2",
                richardson(rise_h, rise_h2),
                rise_pred,
                second_order * max(rise_pred, 1.0),
                "as s_decay: O((h ω)²) after the extrapolation",
            )
        )
    if fig:
        _plot_known_tv(fig, runs, threshold)
    return checks


def _plot_known_tv(fig, runs: dict[str, Run], threshold: float) -> None:
    plt, path = fig
    f, (a1, a2) = plt.subplots(2, 1, figsize=(8, 6.5), sharex=True)
    for n, (label, run) in enumerate(runs.items()):
        t = run.time
        M, B, _, dM = true_theta(run, t)
        kd = run.parameters["controller"]["KD"]
        s_pred = run["controller.s"][0] * np.exp(-cumulative_integral(t, (B + kd) / M))
        a1.plot(t[::40], np.abs(run["controller.s"][::40]), f"C{n}o", ms=2.5, label=f"K_D = {kd:.3g} ({label}), co-sim")
        a1.plot(t, np.abs(s_pred), f"C{n}-", lw=1, label=f"K_D = {kd:.3g}, Eq. (85) closed form")
        a2.plot(t, run["controller.V"] / run["controller.V"][0], f"C{n}-", lw=1, label=f"V/V(0), K_D = {kd:.3g}")
        rising = (0.5 * dM - B) > kd
        a2.fill_between(
            t,
            0,
            1,
            where=rising,
            color=f"C{n}",
            alpha=0.2,
            transform=a2.get_xaxis_transform(),
            label=f"K_D < ½Ṁ − B (87 violated), K_D = {kd:.3g}",
        )
    a1.set_yscale("log")
    a1.set_ylim(1e-6, 0.1)
    a1.set_ylabel("|s| [m/s]")
    a1.set_title(f"Design I (84), known M(t): threshold of (87) max(½Ṁ − B) = {threshold:.3g} N·s/m")
    a1.legend(fontsize=8)
    a2.set_yscale("log")
    a2.set_ylim(1e-6, 2)
    a2.set_xlim(0, 4)
    a2.set_xlabel("t [s]")
    a2.set_ylabel("V / V(0) [-]")
    a2.legend(fontsize=8, loc="lower left")
    f.tight_layout()
    save(f, path)


# ---------------------------------------------------------------------------------------------------------------
# teleop.slotine_li: the constant-parameter law (70) against the time-varying laws on one time-varying environment

#: the scenario (c_param) adaptation gains of Eqs. (100), (105): unequal, the regressor columns differ in size
TV_GAINS = {
    "Gamma_theta[1]": 1e4,
    "Gamma_theta[2]": 1e4,
    "Gamma_theta[3]": 1e5,
    "Gamma_theta[4]": 1e5,
    "Gamma_theta[5]": 3e7,
    "Gamma_theta[6]": 3e7,
}
ENV_NAMES = ("M0", "M1", "omega_M", "B0", "B1", "omega_B", "K0", "K1", "omega_K")


def known_model(ctx: Context) -> dict[str, float]:
    """The smooth environment (FMU defaults) and slave as the model of the laws (84), (90): Δ_θ = Δ_M = 0."""
    env = fmu_parameters(ctx, environment_fmu("smooth"))
    sl = fmu_parameters(ctx, FMUS["slave"])
    return {**{n: env[n] for n in ENV_NAMES}, **{n: sl[n] for n in ("M_s", "B_s", "K_s")}}


def parametrized_model(ctx: Context) -> dict[str, float]:
    """For (97–101), (104–108): the environment's frequencies, the true θ_0 = [M_s + M0, M1, B_s + B0, B1, K_s + K0,
    K1] and ψ_0 = M1 as the monitoring references of V (Eq. 99), and :data:`TV_GAINS`; the initial estimates stay the
    FMUs' (half the true values)."""
    env = fmu_parameters(ctx, environment_fmu("smooth"))
    sl = fmu_parameters(ctx, FMUS["slave"])
    theta0 = [sl["M_s"] + env["M0"], env["M1"], sl["B_s"] + env["B0"], env["B1"], sl["K_s"] + env["K0"], env["K1"]]
    out = {n: env[n] for n in ("omega_M", "omega_B", "omega_K")}
    out.update({f"theta0_ref[{j + 1}]": x for j, x in enumerate(theta0)})
    out["psi0_ref"] = env["M1"]
    return {**out, **TV_GAINS}


def held_force_floor(run: Run) -> float:
    """A bound on |s| from the sampling alone: the slave holds τ_s − F_e over a step, which goes stale by at most
    max_k |Δ(τ_s − F_e)|; through M ṡ = −(B + K_D) s + δ this leaves |s| ≤ max|δ| M_max / (M_min (B_min + K_D))."""
    t = run.time
    M, B, _, _ = true_theta(run, t)
    net = run["controller.tau_s"] - run["environment.F_e"]
    return float(np.abs(np.diff(net)).max() * M.max() / (M.min() * (B.min() + run.parameters["controller"]["KD"])))


def slotine_li_checks(ctx: Context) -> list[Check]:
    """Eq. (70) on the smooth time-varying environment (the FMU's defaults: M1 = 0.2 kg at 2π, B1 = 5 N·s/m at π,
    K1 = 300 N/m at 3π rad/s) against Eqs. (84), (90) (known model, Δ = 0), (97–101) and (104–108) (parametrized,
    Δ = 0), all from wrong estimates: the error of (70) at the sideband ω_K + ω of the operator's ω is the one the
    uncancelled θ(t) drives, the time-varying laws remove it to their proofs' bounds."""
    g = "teleop.slotine_li"
    T = 20.0
    period = 2.0  # the common period of ω = π (operator), 2π, π, 3π (environment)
    base = ["controller.tau_s", "environment.F_e", "controller.V"]
    est = [f"controller.theta_hat[{j}]" for j in (1, 2, 3)]
    laws = {
        "70": ("adaptive", {}, est),
        "84": ("known_tv", known_model(ctx), []),
        "90": ("disturbed_tv", known_model(ctx), []),
        "97": ("param_tv", parametrized_model(ctx), est),
        "104": ("unparam_tv", parametrized_model(ctx), est),
    }
    runs = {
        eq: teleoperator(ctx, f"tv_{law}", law, p, "smooth", stop_time=T, record=base + r)
        for eq, (law, p, r) in laws.items()
    }
    checks: list[Check] = []
    fig, ref = _figure(ctx, "teleop_slotine_li.png")
    run = runs["70"]
    t = run.time
    env, ctl = run.parameters["environment"], run.parameters["controller"]
    omega = operator_omega(run)
    side = env["omega_K"] + omega
    M, B, K, dM = true_theta(run, t)
    sig = slave_signals(run)
    forcing = np.sum(sig.Y * (estimates(run) - np.array([M, B, K])), axis=0) - dM * run["slave.v_s"]
    filt = 1.0 / (M.mean() * 1j * side + B.mean() + ctl["KD"])
    predicted = abs(filt * phasor(t, forcing, side, T - period, T))
    measured = {eq: abs(phasor(r.time, r["controller.s"], side, T - period, T)) for eq, r in runs.items()}
    neglected = (env["M1"] * side + env["B1"]) / abs(1.0 / filt)
    checks.append(
        relative(
            f"{g}.eq70.sideband",
            f"(70) cannot follow θ(t): M ṡ + (B + K_D) s = Y(θ̂ − θ(t)) − Ṁ ẋ_s (Eq. 83 under 70) drives s at "
            f"ω_K + ω = {side:.3g} rad/s (K(t) x_s); amplitude over the last {period:g} s = |H(jω')| × the forcing's",
            measured["70"],
            predicted,
            neglected + run.step * side,
            "H = 1/(M̄ p + B̄ + K_D) with the mean M, B: the neglected variation (M1 ω' + B1)/|H⁻¹| plus the held "
            "inputs' h ω'",
            "m/s",
            ref,
        )
    )
    drift = {eq: estimate_drift(runs[eq], T) for eq in ("70", "97", "104")}
    checks.append(
        at_least(
            f"{g}.eq70.estimate_drift",
            "(70) has no guarantee for θ(t) ≠ const (θ̃̇ = θ̂̇ − θ̇ ≠ θ̂̇, Eq. 83): its estimate error does not settle — "
            f"the mean relative error ‖(θ̂ − θ(t))/θ̄‖ over [{2 * T / 3:.3g}, {T:g}] s over that on [{T / 3:.3g}, "
            f"{2 * T / 3:.3g}] s is not below 1 (the time-varying laws reach {drift['97']:.3g} for (97), "
            f"{drift['104']:.3g} for (104))",
            drift["70"],
            1.0,
            "no tolerance: the claim is that the error grows (or stays) rather than falls from one third to the next",
        )
    )
    for eq in ("97", "104"):
        checks.append(
            at_most(
                f"{g}.eq{eq}.estimate_settles",
                f"({eq}) with Δ = 0: θ̂(t) = Y_0(t)θ̂_0 does not drift: V of Eq. (99) is non-increasing, so the "
                "Γ⁻¹-weighted error of θ̂_0 cannot grow; the same ratio as for (70) (last third over second third of "
                "the mean relative error) is at most 1",
                drift[eq],
                1.0,
                "no tolerance: the drift criterion of the previous check, with the opposite claim",
            )
        )
    for eq in ("84", "90", "97", "104"):
        r = runs[eq]
        tr = r.time
        _, Br, _, _ = true_theta(r, tr)
        kd = r.parameters["controller"]["KD"]
        floor = held_force_floor(r)
        late = window(tr, T - period, T)
        if eq in ("84", "90"):
            bound, why = np.sqrt(2.0) * floor, "s ≡ 0 for the continuous law (s(0) = 0, Eq. 85): only the sampling"
            what = "Theorem 4/5 with Δ = 0: s ≡ 0, the co-simulation leaves the held-force floor"
        else:
            v_start = r["controller.V"][np.flatnonzero(late)[0]]
            bound = np.sqrt(2.0 / period) * (np.sqrt(v_start / (kd + Br.min())) + floor * np.sqrt(period))
            why = "∫ s² over the last period ≤ V(T − P)/(K_D + B_min) (V of Eq. 99 non-increasing) plus the floor"
            what = "Theorem 6/7 with Δ = 0: V̇ ≤ −(B + K_D) s² bounds the remaining error energy"
        checks.append(
            at_most(
                f"{g}.eq{eq}.sideband",
                f"({eq}) removes the {side:.3g} rad/s error of (70) (measured there {measured['70']:.3g} m/s): "
                f"{what}; the amplitude ≤ √(2/P) ‖s‖ over the last period",
                measured[eq],
                bound,
                why + f": held-force floor {floor:.3g} m/s",
                "m/s",
            )
        )
    for eq in ("97", "104"):
        law, parameters, _ = laws[eq]
        coarse = runs[eq].until(T / 2)
        fine = teleoperator(ctx, f"tv_{law}_h2", law, parameters, "smooth", step=STEP / 2, stop_time=T / 2, record=base)
        dev, decrease = lyapunov_deviation_tv(coarse)
        dev_half, _ = lyapunov_deviation_tv(fine)
        share = damping_share(coarse)
        omega_e = stale_rate(coarse)
        law_rate = "(B + K_D) s² (97)" if eq == "97" else "(B + K_D(1 + ‖Y‖² + Y_1²)) s² (104; σ = 0 below M_1, M_2)"
        checks.append(
            close(
                f"{g}.eq{eq}.lyapunov",
                f"V of Eq. (99) along ({eq}) with Δ = 0: V(t) = V(0) − ∫ {law_rate} dt on [0, {T / 2:g}] s in the "
                f"limit h → 0 (Richardson of h, h/2; at h: {np.abs(dev).max() / decrease:.2g}), relative to the "
                "decrease" + (f"; the terms K_D (‖Y‖² + Y_1²) s² carry {share:.2g} of it" if eq == "104" else ""),
                np.abs(richardson_deviation(dev, dev_half)).max() / decrease,
                0.0,
                (coarse.step * omega_e) ** 2,
                f"O((h ω)²) remainder, ω = √(K_max/M_min) = {omega_e:.3g} 1/s",
            )
        )
    if fig:
        _plot_slotine_li(fig, runs, side, predicted, measured)
    return checks


def estimate_drift(run: Run, stop_time: float) -> float:
    """Mean of ‖(θ̂(t) − θ(t))/θ̄‖ (θ̄ the run's mean of each true parameter) over the last third of [0, T] divided by
    its mean over the second third: > 1 when the estimate error grows, < 1 when it settles."""
    t = run.time
    M, B, K, _ = true_theta(run, t)
    theta = np.array([M, B, K])
    rel = np.linalg.norm((estimates(run) - theta) / theta.mean(axis=1, keepdims=True), axis=0)
    second = window(t, stop_time / 3, 2 * stop_time / 3)
    last = window(t, 2 * stop_time / 3, stop_time)
    return float(rel[last].mean() / rel[second].mean())


def lyapunov_deviation_tv(run: Run) -> tuple[np.ndarray, float]:
    """(V(t) − [V(0) − ∫ rate dt], V(0) − V(T)) for the parametrized laws with Δ = 0: rate = (B + K_D) s² (97–101,
    the verified V̇ of docs/teleoperator-fmus.md) plus K_D (‖Y‖² + Y_1²) s² for (104), Y_1 = ẋ_s + v."""
    t, s, V = run.time, run["controller.s"], run["controller.V"]
    _, B, _, _ = true_theta(run, t)
    kd = run.parameters["controller"]["KD"]
    rate = (B + kd) * s * s
    if "M1_bound" in run.parameters["controller"]:
        sig = slave_signals(run)
        rate = rate + kd * (np.sum(sig.Y**2, axis=0) + (run["slave.v_s"] + sig.v) ** 2) * s * s
    return V - (V[0] - cumulative_integral(t, rate)), float(V[0] - V[-1])


def damping_share(run: Run) -> float:
    """∫ K_D (‖Y‖² + Y_1²) s² dt / (V(0) − V(T)): the part of V's decrease the nonlinear damping of Eq. (104)
    carries."""
    t, s = run.time, run["controller.s"]
    sig = slave_signals(run)
    kd = run.parameters["controller"]["KD"]
    damping = kd * (np.sum(sig.Y**2, axis=0) + (run["slave.v_s"] + sig.v) ** 2) * s * s
    return float(np.trapezoid(damping, t) / (run["controller.V"][0] - run["controller.V"][-1]))


def _plot_slotine_li(fig, runs: dict[str, Run], side: float, predicted: float, measured: dict[str, float]) -> None:
    plt, path = fig
    f, (a1, a2) = plt.subplots(2, 1, figsize=(8, 6.5))
    for n, (eq, r) in enumerate(runs.items()):
        a1.plot(r.time, np.abs(velocity_error(r)), f"C{n}", lw=0.6, label=f"Eq. ({eq})")
    a1.set_yscale("log")
    a1.set_ylim(1e-7, 1e-1)
    a1.set_xlabel("t [s]")
    a1.set_ylabel("|v_s − v_m| [m/s]")
    a1.set_title("Time-varying environment: Slotine–Li (70) against the time-varying laws")
    a1.legend(fontsize=8, ncol=5)
    eqs = list(measured)
    a2.bar(range(len(eqs)), [measured[e] for e in eqs], color=[f"C{n}" for n in range(len(eqs))], label="co-sim")
    a2.axhline(predicted, color="k", ls="--", label="(70): predicted from the uncancelled θ(t)")
    a2.set_xticks(range(len(eqs)), [f"Eq. ({e})" for e in eqs])
    a2.set_yscale("log")
    a2.set_ylabel(f"|S| at {side:.3g} rad/s [m/s]")
    a2.legend(fontsize=8)
    f.tight_layout()
    save(f, path)


# ---------------------------------------------------------------------------------------------------------------
# teleop.design_ii: Design II (90) for time-varying parameters with unknown disturbances, Eqs. (88–94), Definition 4

#: scenario (c_disturbed)'s true environment; the law's nominal model is its FMU's defaults (Eqs. 88–89)
DISTURBED_ENVIRONMENT = {
    "M0": 0.5,
    "M1": 0.3,
    "omega_M": 3.0,
    "B1": 8.0,
    "omega_B": 5.0,
    "K0": 1100.0,
    "K1": 400.0,
    "omega_K": 11.0,
}
DESIGN_II_GAINS = (100.0, 200.0, 400.0, 800.0, 1600.0)


def nominal_theta(run: Run, t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(θ_0(t) = [M_0, B_0, K_0](t) (3, n), Ṁ_0(t)): the law's nominal model (Eqs. 88–89), its own parameters."""
    c = run.parameters["controller"]
    theta = np.array(
        [
            c["M_s"] + c["M0"] + c["M1"] * np.sin(c["omega_M"] * t),
            c["B_s"] + c["B0"] + c["B1"] * np.sin(c["omega_B"] * t),
            c["K_s"] + c["K0"] + c["K1"] * np.sin(c["omega_K"] * t),
        ]
    )
    return theta, c["M1"] * c["omega_M"] * np.cos(c["omega_M"] * t)


def disturbances(run: Run, t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(Δ_θ(t) = θ(t) − θ_0(t) (3, n), Δ_M(t) = Ṁ(t) − Ṁ_0(t)) of Eqs. (88–89), Ṁ's disturbance read as in the docs."""
    M, B, K, dM = true_theta(run, t)
    theta0, dM0 = nominal_theta(run, t)
    return np.array([M, B, K]) - theta0, dM - dM0


def exponential_steps(t: np.ndarray, rate: np.ndarray, drive: np.ndarray, y0: float) -> np.ndarray:
    """y of ẏ = −rate(t) y + drive(t) on the grid: each step exact for the step's mean rate and drive (rate ≥ 0)."""
    y = np.empty_like(t)
    y[0] = y0
    lam = 0.5 * (rate[1:] + rate[:-1])
    u = 0.5 * (drive[1:] + drive[:-1])
    h = np.diff(t)
    decay = np.exp(-lam * h)
    gain = np.where(lam * h > 1e-12, -np.expm1(-lam * h) / np.where(lam > 0, lam, 1.0), h)
    for k in range(len(h)):
        y[k + 1] = y[k] * decay[k] + u[k] * gain[k]
    return y


def design_ii_prediction(run: Run) -> tuple[np.ndarray, np.ndarray]:
    """(s, v_s − v_m) predicted by the scalar error equation of (83) under (90):
    M ṡ = −(B + K_D (1 + ‖Y‖² + ẋ_s²)) s − (Y Δ_θ + ẋ_s Δ_M), then ė = s − Λ e (s = ė + Λ e), with the recorded
    Y, ẋ_s as coefficients and the disturbances of the parameters."""
    t = run.time
    kd, lam = run.parameters["controller"]["KD"], run.parameters["controller"]["Lambda"]
    sig = slave_signals(run)
    M, B, _, _ = true_theta(run, t)
    d_theta, d_m = disturbances(run, t)
    x_dot = run["slave.v_s"]
    damping = B + kd * (1.0 + np.sum(sig.Y**2, axis=0) + x_dot**2)
    drive = np.sum(sig.Y * d_theta, axis=0) + x_dot * d_m
    s = exponential_steps(t, damping / M, -drive / M, float(sig.s[0]))
    e = exponential_steps(t, lam * np.ones_like(t), s, float(sig.e[0]))
    return s, s - lam * e


def design_ii_bound(run: Run) -> tuple[float, float, float]:
    """(sup |s| bound of Eqs. 91–92 with V(0) = ½ M s(0)², β = √(K_D k₀), k₀) from the proof: K_D > ½ max Ṁ_0 + ½ρ₂
    + k₀ (largest k₀), V̇ ≤ −(B + k₀) s² + (ρ₁² + ρ₂²)/(4 K_D), α₁k₀ = min 2(B + k₀)/M, V ≤ V(0) +
    (ρ₁² + ρ₂²)/(4 α₁k₀ K_D), |s| ≤ √(2V/M_min); ρ₁ = max ‖Δ_θ‖, ρ₂ = max |Δ_M| over the run."""
    t = run.time
    kd = run.parameters["controller"]["KD"]
    M, B, _, _ = true_theta(run, t)
    d_theta, d_m = disturbances(run, t)
    _, dM0 = nominal_theta(run, t)
    rho1, rho2 = float(np.linalg.norm(d_theta, axis=0).max()), float(np.abs(d_m).max())
    k0 = kd - 0.5 * dM0.max() - 0.5 * rho2
    alpha_k0 = float(np.min(2.0 * (B + k0) / M))
    v = 0.5 * M[0] * run["controller.s"][0] ** 2 + (rho1**2 + rho2**2) / (4.0 * alpha_k0 * kd)
    return float(np.sqrt(2.0 * v / M.min())), float(np.sqrt(kd * k0)), k0


def young_excess(run: Run) -> tuple[float, float]:
    """(largest rise of W(t) = V(t) − ∫₀ᵗ bound dt, ∫|bound| dt) for V = ½ M(t) s² (true M) and the proof's bound
    under Eq. (90): V̇ ≤ −(B + K_D − ½Ṁ) s² + (‖Δ_θ‖² + Δ_M²)/(4 K_D) (Young's inequality on −K_D s²‖Y‖² − s YΔ_θ and
    −K_D s² ẋ² − s ẋ Δ_M).  The bound holds iff W never rises."""
    t, s = run.time, run["controller.s"]
    kd = run.parameters["controller"]["KD"]
    M, B, _, dM = true_theta(run, t)
    d_theta, d_m = disturbances(run, t)
    bound = -(B + kd - 0.5 * dM) * s * s + (np.sum(d_theta**2, axis=0) + d_m**2) / (4.0 * kd)
    w = 0.5 * M * s * s - cumulative_integral(t, bound)
    return largest_rise(w), float(np.trapezoid(np.abs(bound), t))


SCALAR_LAMBDA = 1.0  # Λ small: the damping terms ẋ_s² (90) and Y_1² (104) are then as large as ‖Y‖²
SCALAR_KD = 5.0


def scalar_run(ctx: Context, law: str, step: float = STEP) -> Run:
    """Design II with Δ = 0 on :data:`FAST_MASS_ENVIRONMENT` (the law's model or parametrization exact, (104)'s
    estimates at the true θ_0, ψ_0 and frozen), operator idle, the slave started at v_s(0) = 0.5 m/s, Λ = 1,
    K_D = 5: s obeys a scalar linear equation whose coefficient holds every damping term."""
    env = fmu_parameters(ctx, environment_fmu("smooth"), FAST_MASS_ENVIRONMENT)
    sl = fmu_parameters(ctx, FMUS["slave"], {"B_s": 0.0})
    common = {"KD": SCALAR_KD, "Lambda": SCALAR_LAMBDA}
    if law == "disturbed_tv":
        parameters = {**common, **{n: env[n] for n in ENV_NAMES}, **{n: sl[n] for n in ("M_s", "B_s", "K_s")}}
    else:
        theta0 = [sl["M_s"] + env["M0"], env["M1"], sl["B_s"] + env["B0"], env["B1"], sl["K_s"] + env["K0"], env["K1"]]
        parameters = {**common, **{n: env[n] for n in ("omega_M", "omega_B", "omega_K")}}
        for j, x in enumerate(theta0):
            parameters |= {f"theta0_init[{j + 1}]": x, f"theta0_ref[{j + 1}]": x, f"Gamma_theta[{j + 1}]": 1e-12}
        parameters |= {"psi0_init": env["M1"], "psi0_ref": env["M1"], "Gamma_psi": 1e-12}
    return teleoperator(
        ctx,
        f"scalar_{law}",
        law,
        parameters,
        "smooth",
        FAST_MASS_ENVIRONMENT,
        step=step,
        stop_time=6.0,
        operator={"amplitude": 0.0},
        slave={"B_s": 0.0, "v0": 0.5},
    )


def scalar_decay_rate(run: Run) -> tuple[np.ndarray, np.ndarray]:
    """(the decay rate of s, the part of it from the nonlinear damping): M ṡ = −c s with c = B + K_D(1 + ‖Y‖² + ẋ_s²)
    under (90) (Eq. 83 with Δ = 0), c = B + ½Ṁ + K_D(1 + ‖Y‖² + Y_1²) under (104) (θ̂_0 = θ_0, ψ̂_0 = ψ_0: Z ψ_0 =
    ½Ṁ(ẋ_s + v) of Eq. 96 leaves ½Ṁ s), rate = c/M."""
    t = run.time
    kd = run.parameters["controller"]["KD"]
    sig = slave_signals(run)
    M, B, _, dM = true_theta(run, t)
    x_dot = run["slave.v_s"]
    if "M1_bound" in run.parameters["controller"]:
        nonlinear = kd * (np.sum(sig.Y**2, axis=0) + (x_dot + sig.v) ** 2)
        return (B + 0.5 * dM + kd + nonlinear) / M, nonlinear / M
    nonlinear = kd * (np.sum(sig.Y**2, axis=0) + x_dot**2)
    return (B + kd + nonlinear) / M, nonlinear / M


def scalar_checks(ctx: Context, g: str) -> list[Check]:
    """The scalar closed form s(t) = s(0) exp(−∫ c/M dt) for (90) and (104) with Δ = 0 (:func:`scalar_decay_rate`),
    at h and h/2 (Richardson)."""
    checks = []
    for law, eq in (("disturbed_tv", "90"), ("unparam_tv", "104")):
        run, fine = scalar_run(ctx, law), scalar_run(ctx, law, STEP / 2)
        t = run.time
        rate, nonlinear = scalar_decay_rate(run)
        exponent = cumulative_integral(t, rate)
        k1 = min(int(np.searchsorted(exponent, 4.0)), len(t) - 1)
        misses = []
        for r in (run, fine):  # measured − closed form, each with its own recorded coefficients, at t₁
            k = int(np.argmin(np.abs(r.time - t[k1])))
            closed = float(np.trapezoid(scalar_decay_rate(r)[0][: k + 1], r.time[: k + 1]))
            misses.append(float(-np.log(r["controller.s"][k] / r["controller.s"][0])) - closed)
        measured = exponent[k1] + richardson(*misses)
        share = float(np.trapezoid(nonlinear[: k1 + 1], t[: k1 + 1]) / exponent[k1])
        omega = stale_rate(run) + rate.max()
        extra = "ẋ_s²" if eq == "90" else "Y_1² (and ½Ṁ from Z, Eq. 96)"
        checks.append(
            relative(
                f"{g}.scalar_{eq}",
                f"({eq}) with Δ = 0, v_s(0) = 0.5 m/s, Λ = {SCALAR_LAMBDA:g}, K_D = {SCALAR_KD:g}: the closed form "
                f"−ln(s(t₁)/s(0)) = ∫₀^t₁ c/M dt (t₁ = {t[k1]:.3g} s), c with K_D(‖Y‖² + {extra}) — the nonlinear "
                f"damping carries {share:.2g} of the exponent; measured: the closed form plus the Richardson limit of "
                f"the misses at h, h/2 ({misses[0]:.3g}, {misses[1]:.3g})",
                measured,
                exponent[k1],
                (run.step * omega) ** 2,
                f"O((h ω)²) after the extrapolation, ω = √(K_max/M_min) + max c/M = {omega:.3g} 1/s",
            )
        )
    return checks


def design_ii_checks(ctx: Context) -> list[Check]:
    """Eq. (90) on scenario (c)'s disturbed environment for K_D = 100 … 1600: the error equation of the proof (with
    the damping K_D s (‖Y‖² + ẋ²)), the Young's-inequality bound on V̇, the bound (92) and its 1/β scaling (93–94)."""
    g = "teleop.design_ii"
    T = 10.0
    checks: list[Check] = []
    fig, ref = _figure(ctx, "teleop_design_ii.png")
    betas, measured_sup, predicted_sup, bounds = [], [], [], []
    runs: dict[float, Run] = {}
    for kd in DESIGN_II_GAINS:
        run = teleoperator(
            ctx,
            f"design_ii_{kd:g}",
            "disturbed_tv",
            {"KD": kd},
            "smooth",
            DISTURBED_ENVIRONMENT,
            stop_time=T,
            record=["controller.V"],
        )
        runs[kd] = run
        t, h = run.time, run.step
        env, ctl = run.parameters["environment"], run.parameters["controller"]
        s_pred, de_pred = design_ii_prediction(run)
        s = run["controller.s"]
        fastest = max(env[n] for n in ("omega_M", "omega_B", "omega_K")) + max(
            ctl[n] for n in ("omega_M", "omega_B", "omega_K")
        )
        fastest += operator_omega(run)
        name = f"{g}.KD={kd:g}"
        checks.append(
            close(
                f"{name}.error_equation",
                "the proof's error equation of (83) under (90), M ṡ = −(B + K_D(1 + ‖Y‖² + ẋ_s²)) s − "
                "(YΔ_θ + ẋ_s Δ_M), integrated from the recorded Y, ẋ_s and the known Δ: max |s − s_pred| / max |s|",
                np.abs(s - s_pred).max() / np.abs(s).max(),
                0.0,
                h * fastest,
                f"held inputs: the drive goes stale at its fastest frequency ω' ≤ {fastest:.3g} rad/s (the sum of the "
                "environment's, the model's and the operator's largest): relative error ≤ h ω'",
            )
        )
        excess, scale = young_excess(run)
        checks.append(
            at_most(
                f"{name}.young",
                "the step under Eq. (90): V = ½ M s² obeys V̇ ≤ −(B + K_D − ½Ṁ) s² + (‖Δ_θ‖² + Δ_M²)/(4K_D) (Young) — "
                "the largest rise of V − ∫ bound, relative to ∫|bound|",
                excess / scale,
                0.0,
                "a bound; the Young's step has slack K_D ‖s Y + Δ/(2K_D)‖² ≥ 0, far above the O(h) sampling",
            )
        )
        bound_s, beta, k0 = design_ii_bound(run)
        late = t >= T / 2
        sup_de = float(np.abs(velocity_error(run)[late]).max())
        checks.append(
            at_most(
                f"{name}.bound_94",
                f"Eqs. (92–94), Definition 4: sup |v_s − v_m| over [{T / 2:g}, {T:g}] s ≤ 2 × the |s| bound of (92) "
                f"(|ė| ≤ |s| + Λ|e|, |e| ≤ sup|s|/Λ), β = √(K_D k₀) = {beta:.4g}, k₀ = {k0:.4g}",
                sup_de,
                2.0 * bound_s,
                "a bound from the proof's constants (ρ₁, ρ₂ the largest disturbances over the run): no tolerance",
                "m/s",
                ref,
            )
        )
        betas.append(beta)
        measured_sup.append(sup_de)
        predicted_sup.append(float(np.abs(de_pred[late]).max()))
        bounds.append(2.0 * bound_s)
    log_beta = np.log(betas)
    slope = float(np.polyfit(log_beta, np.log(measured_sup), 1)[0])
    slope_pred = float(np.polyfit(log_beta, np.log(predicted_sup), 1)[0])
    span = float(log_beta[-1] - log_beta[0])
    checks.append(
        close(
            f"{g}.slope",
            f"the error's scaling with β = √(K_D k₀) (K_D = {', '.join(f'{k:g}' for k in DESIGN_II_GAINS)}): slope of "
            "log sup|v_s − v_m| against log β, measured and from the error equation",
            slope,
            slope_pred,
            2.0 * STEP * fastest / span,
            "each sup carries the error equation's relative O(h ω') error: slope error ≤ 2 h ω' / ln(β_max/β_min)",
        )
    )
    upper = log_beta >= np.median(log_beta)
    slope_upper = float(np.polyfit(log_beta[upper], np.log(np.array(measured_sup)[upper]), 1)[0])
    k_low = min(DESIGN_II_GAINS[i] for i in np.flatnonzero(upper))
    M, B, _, _ = true_theta(runs[k_low], runs[k_low].time)  # the environment is the same in every run
    neglected = B.max() / k_low + (fastest * M.max() / k_low) ** 2
    checks.append(
        close(
            f"{g}.slope_c/beta",
            "Eqs. (93–94): the error bound falls like c/β; the measured slope over the upper half of the gains "
            f"(K_D ≥ {k_low:g}) is −1 up to the terms the large-β limit neglects",
            slope_upper,
            -1.0,
            neglected,
            "s ≈ −(YΔ_θ + ẋΔ_M)/(B + K_D(1 + ‖Y‖² + ẋ²) + M jω'): the slope differs from −1 by ≤ B_max/K_D,min + "
            "(ω' M_max/K_D,min)²",
        )
    )
    checks += scalar_checks(ctx, g)
    if fig:
        _plot_design_ii(fig, betas, measured_sup, predicted_sup, bounds)
    return checks


def _plot_design_ii(fig, betas, measured, predicted, bounds) -> None:
    plt, path = fig
    f, ax = plt.subplots(figsize=(7, 5))
    ax.loglog(betas, measured, "o", label="co-sim: sup |v_s − v_m| over the second half")
    ax.loglog(betas, predicted, "-", label="error equation of (83) under (90)")
    ax.loglog(betas, bounds, "--", label="bound of Eqs. (92–94), proof constants")
    ref = measured[-1] * betas[-1] / np.array(betas)
    ax.loglog(betas, ref, ":", color="gray", label="slope −1 (c/β)")
    ax.set_xlabel("β = √(K_D k₀) [N·s/m]")
    ax.set_ylabel("sup |v_s − v_m| [m/s]")
    ax.set_title("Design II (90): tracking error against β")
    ax.legend(fontsize=8)
    f.tight_layout()
    save(f, path)


# ---------------------------------------------------------------------------------------------------------------
# teleop.mean_square: Design II (104–108) against its proof (109–110), Definition 5 (Eq. 67) for (90) and (104)

#: scenario (c_unparam)'s law: σ-modification bounds above the parametric part, the nominal initial estimates
UNPARAM_LAW = {
    "M1_bound": 1200.0,
    "M2_bound": 0.4,
    "theta0_init[1]": 2.5,
    "theta0_init[2]": 0.2,
    "theta0_init[3]": 25.0,
    "theta0_init[4]": 5.0,
    "theta0_init[5]": 1000.0,
    "theta0_init[6]": 300.0,
    "psi0_init": 0.2,
}
MEAN_SQUARE_GAINS = (25.0, 100.0, 400.0)
WINDOWS = (0.25, 0.5, 1.0, 2.0, 4.0, 8.0, 16.0)  # window lengths t₂ − t₁ of Eq. (67), s


def parametric_regressor(run: Run, t: np.ndarray) -> np.ndarray:
    """Y_0(t) of Eq. (95) with the law's frequencies, shape (n, 3, 6)."""
    c = run.parameters["controller"]
    y0 = np.zeros((len(t), 3, 6))
    for i, w in enumerate(("omega_M", "omega_B", "omega_K")):
        y0[:, i, 2 * i] = 1.0
        y0[:, i, 2 * i + 1] = np.sin(c[w] * t)
    return y0


def parametric_part(run: Run) -> tuple[np.ndarray, float]:
    """(θ_0, ψ_0) of Eqs. (102–103): least squares of θ(t) on Y_0(t)θ_0 and of Ṁ(t) on ω_M cos(ω_M t) ψ_0 (the law's
    ω_M) over the run — the decomposition with the smallest mean ‖Δ_θ‖², Δ_ψ/Y_1 (any θ_0 with ‖θ_0‖ < M_1 will do)."""
    t = run.time
    M, B, K, dM = true_theta(run, t)
    y0 = parametric_regressor(run, t)
    theta0 = np.linalg.lstsq(y0.reshape(-1, 6), np.array([M, B, K]).T.reshape(-1), rcond=None)[0]
    w = run.parameters["controller"]["omega_M"]
    z = w * np.cos(w * t)
    return theta0, float(z @ dM / (z @ z))


@dataclass(frozen=True)
class UnparamTerms:
    """V of Eq. (99) with the true M(t), and the terms of its derivative along (83) under (104–108)."""

    V: np.ndarray
    exact: np.ndarray  # V̇ = −(B + K_D(1 + ‖Y‖² + Y_1²)) s² − s(YΔ_θ + Δ_ψ) − σ_θ θ̃_0ᵀθ̂_0 − σ_ψ ψ̃_0 ψ̂_0
    bound: np.ndarray  # Eq. (109): −(B + K_D) s² + ‖Δ_θ‖²/(4K_D) + (Δ_ψ/Y_1)²/(4K_D)
    damping: np.ndarray  # K_D(‖Y‖² + Y_1²) s²
    sigma: np.ndarray  # σ_θ θ̃_0ᵀθ̂_0 + σ_ψ ψ̃_0 ψ̂_0 (≥ 0 when ‖θ_0‖ ≤ M_1, |ψ_0| ≤ M_2)
    theta0: np.ndarray
    psi0: float
    rho: float  # √(max ‖Δ_θ‖² + max (Δ_ψ/Y_1)²)


def unparam_terms(run: Run) -> UnparamTerms:
    """V and V̇ of the proof of Theorem 7 from the recorded s, θ̂_0, ψ̂_0, σ_θ, σ_ψ and the true parameters.

    With θ(t) = Y_0θ_0 + Δ_θ and ½Ṁ(ẋ_s + v) = Zψ_0 + Δ_ψ, (83) under (104) gives M ṡ = YY_0θ̃_0 + Zψ̃_0 − YΔ_θ − Δ_ψ
    − (B + ½Ṁ + K_D(1 + ‖Y‖² + Y_1²)) s; with (105–106) the θ̃, ψ̃ terms cancel in V̇ and ½Ṁ s² with ½Ṁ's."""
    t, s = run.time, run["controller.s"]
    c = run.parameters["controller"]
    kd = c["KD"]
    sig = slave_signals(run)
    M, B, K, dM = true_theta(run, t)
    theta0, psi0 = parametric_part(run)
    d_theta = np.array([M, B, K]).T - parametric_regressor(run, t) @ theta0  # (n, 3)
    d_psi_over_y1 = 0.5 * (dM - psi0 * c["omega_M"] * np.cos(c["omega_M"] * t))
    y1 = run["slave.v_s"] + sig.v
    est = np.array([run[f"controller.theta_hat0[{j}]"] for j in range(1, 7)]).T  # (n, 6)
    psi = run["controller.psi_hat0"]
    gamma = np.array([c[f"Gamma_theta[{j}]"] for j in range(1, 7)])
    err = est - theta0
    V = 0.5 * M * s * s + 0.5 * np.sum(err * err / gamma, axis=1) + 0.5 * (psi - psi0) ** 2 / c["Gamma_psi"]
    damping = kd * (np.sum(sig.Y**2, axis=0) + y1**2) * s * s
    sigma = run["controller.sigma_theta"] * np.sum(err * est, axis=1) + run["controller.sigma_psi"] * (psi - psi0) * psi
    drive = np.sum(sig.Y.T * d_theta, axis=1) + d_psi_over_y1 * y1
    exact = -(B + kd) * s * s - damping - s * drive - sigma
    bound = -(B + kd) * s * s + (np.sum(d_theta**2, axis=1) + d_psi_over_y1**2) / (4.0 * kd)
    rho = float(np.sqrt(np.max(np.sum(d_theta**2, axis=1)) + np.max(d_psi_over_y1**2)))
    return UnparamTerms(V, exact, bound, damping, sigma, theta0, psi0, rho)


def window_energy(t: np.ndarray, x: np.ndarray, lengths: Sequence[float], spacing: float = 0.25) -> np.ndarray:
    """E(L) = max over t₁ (every ``spacing`` s) of ∫_{t₁}^{t₁+L} x² dt for each L: Eq. (67)'s left side × L, worst."""
    energy = cumulative_integral(t, x * x)
    out = []
    for length in lengths:
        starts = np.arange(0.0, t[-1] - length + 1e-9, spacing)
        k0 = np.searchsorted(t, starts - 1e-9)
        k1 = np.searchsorted(t, starts + length - 1e-9)
        out.append(float((energy[k1] - energy[k0]).max()))
    return np.array(out)


def fit_gammas(lengths: np.ndarray, energy: np.ndarray) -> tuple[float, float]:
    """(γ₁, γ₂) of E(L) ≤ γ₁ + γ₂ L (Eq. 67 × L): γ₂ the least-squares slope over the longer half of the windows,
    γ₁ the smallest intercept with the line above every E(L)."""
    long = lengths >= np.median(lengths)
    gamma2 = float(np.polyfit(lengths[long], energy[long], 1)[0])
    return float(np.max(energy - gamma2 * lengths)), gamma2


def slope_and_stderr(x: Sequence[float], y: Sequence[float]) -> tuple[float, float]:
    """(b, SE(b)) of the least-squares line y = a + b x: SE(b) = √(Σ r²/(n − 2) / Σ (x − x̄)²), r the residuals."""
    x, y = np.asarray(x, dtype=float), np.asarray(y, dtype=float)
    dx = x - x.mean()
    b = float(dx @ (y - y.mean()) / (dx @ dx))
    r = y - y.mean() - b * dx
    return b, float(np.sqrt((r @ r) / (len(x) - 2) / (dx @ dx)))


def proof_gammas(run: Run, eq: str) -> tuple[float, float]:
    """(γ₁, γ₂) of Eq. (67) for v_s − v_m from the proofs: V̇ ≤ −(B + k) s² + ρ²/(4K_D) integrates to
    ∫_{t₁}^{t₂} s² ≤ (sup V + ρ² (t₂ − t₁)/(4K_D))/(B_min + k), and s = ė + Λe gives ∫ė² ≤ ∫s² + Λ e(t₁)²:
    γ₁ = sup V/(B_min + k) + Λ sup e², γ₂ = ρ²/(4K_D (B_min + k)); k = K_D for (104) (Eq. 109), k = k₀ for (90)."""
    t = run.time
    c = run.parameters["controller"]
    _, B, _, _ = true_theta(run, t)
    e2 = float(np.max(slave_signals(run).e ** 2))
    if eq == "104":
        terms = unparam_terms(run)
        k, sup_v, rho2 = c["KD"], float(terms.V.max()), terms.rho**2
    else:
        M = true_theta(run, t)[0]
        d_theta, d_m = disturbances(run, t)
        rho2 = float(np.max(np.sum(d_theta**2, axis=0)) + np.max(d_m**2))
        _, _, k = design_ii_bound(run)
        sup_v = float(np.max(0.5 * M * run["controller.s"] ** 2))
    return sup_v / (B.min() + k) + c["Lambda"] * e2, rho2 / (4.0 * c["KD"] * (B.min() + k))


def unparam_run(ctx: Context, kd: float, stop_time: float, step: float = STEP) -> Run:
    """Scenario (c_unparam): (104–108) on the disturbed environment (the law's frequencies are not the
    environment's)."""
    rec = ["controller.V", "controller.psi_hat0", "controller.sigma_theta", "controller.sigma_psi"]
    rec += [f"controller.theta_hat0[{j}]" for j in range(1, 7)]
    return teleoperator(
        ctx,
        f"unparam_{kd:.0f}_{'h2' if step < STEP else 'h'}",
        "unparam_tv",
        {**UNPARAM_LAW, "KD": kd},
        "smooth",
        DISTURBED_ENVIRONMENT,
        step=step,
        stop_time=stop_time,
        record=rec,
    )


def mean_square_checks(ctx: Context) -> list[Check]:
    """(104) against the proof of Theorem 7 (the V̇ identity with the σ-modification and the bound 109), and Definition
    5 for (104) and (90): γ₁, γ₂ fitted to the worst window energies, against the proofs' constants."""
    g = "teleop.mean_square"
    T = 20.0
    checks: list[Check] = []
    fig, ref = _figure(ctx, "teleop_mean_square.png")
    runs = {("104", kd): unparam_run(ctx, kd, T) for kd in MEAN_SQUARE_GAINS} | {
        ("90", kd): teleoperator(
            ctx, f"ms_90_{kd:g}", "disturbed_tv", {"KD": kd}, "smooth", DISTURBED_ENVIRONMENT, stop_time=T
        )
        for kd in MEAN_SQUARE_GAINS
    }
    # (104) against its proof, K_D = 100: the exact V̇ (Richardson of h, h/2 over [0, T/2]) and the bound (109)
    run = runs[("104", 100.0)]
    fine = unparam_run(ctx, 100.0, T / 2, STEP / 2)
    terms, terms_fine = unparam_terms(run), unparam_terms(fine)
    c = run.parameters["controller"]
    checks.append(
        at_most(
            f"{g}.eq104.assumption_A4",
            "assumptions (A4'), (A5') of Eqs. (102–103): the parametric part θ_0 (least squares of θ(t) on Y_0(t)) "
            f"is inside the σ-modification's bound, ‖θ_0‖ ≤ M_1 = {c['M1_bound']:g} (so σ_θ θ̃_0ᵀθ̂_0 ≥ 0)",
            float(np.linalg.norm(terms.theta0)),
            c["M1_bound"],
            f"a condition; |ψ_0| = {abs(terms.psi0):.3g} against M_2 = {c['M2_bound']:g}",
        )
    )
    t = run.time
    n = len(fine.time[::2])
    deviation = terms.V - terms.V[0] - cumulative_integral(t, terms.exact)
    deviation_fine = terms_fine.V - terms_fine.V[0] - cumulative_integral(fine.time, terms_fine.exact)
    scale = float(np.trapezoid(np.abs(terms.exact[:n]), t[:n]))
    share_damping = float(np.trapezoid(terms.damping[:n], t[:n]) / scale)
    share_sigma = float(np.trapezoid(np.abs(terms.sigma[:n]), t[:n]) / scale)
    omega_e = stale_rate(run)
    checks.append(
        close(
            f"{g}.eq104.identity",
            "the proof of Theorem 7 along the run (K_D = 100): V = ½M s² + ½θ̃_0ᵀΓ_θ⁻¹θ̃_0 + ½ψ̃_0²/Γ_ψ (true M, θ_0, "
            "ψ_0) has V̇ = −(B + K_D(1 + ‖Y‖² + Y_1²)) s² − s(YΔ_θ + Δ_ψ) − σ_θθ̃_0ᵀθ̂_0 − σ_ψψ̃_0ψ̂_0: Richardson limit "
            f"of the deviation over [0, {T / 2:g}] s, relative to ∫|V̇| (the damping carries {share_damping:.2g}, the "
            f"σ-terms {share_sigma:.2g})",
            float(np.abs(richardson_deviation(deviation, deviation_fine)).max() / scale),
            0.0,
            (run.step * omega_e) ** 2,
            f"O((h ω)²) remainder, ω = √(K_max/M_min) = {omega_e:.3g} 1/s; at h alone "
            f"{np.abs(deviation[:n]).max() / scale:.2g}",
        )
    )
    w = terms.V - cumulative_integral(t, terms.bound)
    checks.append(
        at_most(
            f"{g}.eq104.bound_109",
            "Eq. (109): V̇ ≤ −(B + K_D) s² + ρ₁²/(4K_D) + ρ₂²/(4K_D) (Young on the disturbance terms, σ-terms ≥ 0) with "
            "the pointwise ‖Δ_θ‖², (Δ_ψ/Y_1)²: the largest rise of V − ∫ bound, relative to ∫|bound|",
            largest_rise(w) / float(np.trapezoid(np.abs(terms.bound), t)),
            0.0,
            "a bound; its slack (the squares Young drops) is far above the O(h) sampling",
        )
    )
    # Definition 5: (1/(t₂ − t₁)) ∫ (v_s − v_m)² ≤ γ₁/(t₂ − t₁) + γ₂ over growing windows
    lengths = np.array(WINDOWS)
    fitted: dict[str, list[tuple[float, float]]] = {"104": [], "90": []}
    energies = {}
    for (eq, kd), r in runs.items():
        energy = window_energy(r.time, velocity_error(r), lengths)
        gamma1, gamma2 = fit_gammas(lengths, energy)
        proof1, proof2 = proof_gammas(r, eq)
        fitted[eq].append((gamma1, gamma2))
        energies[(eq, kd)] = (energy, gamma1, gamma2)
        name = f"{g}.eq{eq}.KD={kd:g}"
        checks.append(
            at_most(
                f"{name}.gamma2",
                f"Definition 5 (Eq. 67) for ({eq}): γ₂ fitted to the worst window energies E(L) (L = "
                f"{lengths[0]:g} … {lengths[-1]:g} s), against the proof's γ₂ = ρ²/(4K_D(B_min + k))",
                gamma2,
                proof2,
                "a bound from the proof's constants (ρ the largest disturbances over the run)",
                "m²/s²",
                ref,
            )
        )
        checks.append(
            at_most(
                f"{name}.gamma1",
                f"Definition 5 for ({eq}): γ₁ (the smallest intercept with E(L) ≤ γ₁ + γ₂L for the fitted γ₂) against "
                "the proof's γ₁ = sup V/(B_min + k) + Λ sup e²",
                gamma1,
                proof1,
                "a bound from the proof's constants",
                "m²/s",
            )
        )
    for eq, values in fitted.items():
        slope, stderr = slope_and_stderr(np.log(MEAN_SQUARE_GAINS), np.log([v[1] for v in values]))
        source = (
            "Eqs. (110–112), Theorem 7: ∫ s² ≤ α₀(ρ₁² + ρ₂²)(t₂ − t₁)/K_D + β₀"
            if eq == "104"
            else "the proof of Theorem 5: γ₂ = ρ²/(4K_D(B_min + k₀)), k₀ growing with K_D"
        )
        checks.append(
            at_most(
                f"{g}.eq{eq}.gamma2_vs_KD",
                f"{source}: the mean-square level γ₂ scales no worse than 1/K_D — the slope of log γ₂ against log K_D "
                f"(K_D = {', '.join(f'{k:g}' for k in MEAN_SQUARE_GAINS)}) for ({eq}) is at most −1",
                slope,
                -1.0,
                f"the paper bounds γ₂ by a constant over K_D (an upper bound, not the exact scaling): slope ≤ −1; "
                f"tolerance one standard error of the fitted slope ({stderr:.2g}, least squares over "
                f"{len(MEAN_SQUARE_GAINS)} gains, {len(MEAN_SQUARE_GAINS) - 2} degree of freedom)",
                tolerance=stderr,
            )
        )
    if fig:
        _plot_mean_square(fig, lengths, energies)
    return checks


def _plot_mean_square(fig, lengths: np.ndarray, energies: dict) -> None:
    plt, path = fig
    f, ax = plt.subplots(figsize=(7.5, 5))
    for n, ((eq, kd), (energy, gamma1, gamma2)) in enumerate(energies.items()):
        ax.loglog(lengths, energy / lengths, f"C{n}o", ms=4, label=f"({eq}), K_D = {kd:g}: co-sim")
        ax.loglog(lengths, gamma1 / lengths + gamma2, f"C{n}-", lw=1)
    ax.plot([], [], "k-", lw=1, label="fitted γ₁/(t₂ − t₁) + γ₂")
    ax.set_xlabel("t₂ − t₁ [s]")
    ax.set_ylabel("max over t₁ of mean (v_s − v_m)² [m²/s²]")
    ax.set_title("Definition 5 (Eq. 67): worst windowed mean square")
    ax.legend(fontsize=7, ncol=2)
    f.tight_layout()
    save(f, path)


GROUPS: list[Group] = [
    Group(
        "teleop.adaptive",
        "unknown constant environment: adaptive slave (70) with the force design (72), Definition 3",
        adaptive_checks,
        needs=(
            FMUS["operator"],
            FMUS["master"],
            FMUS["master_ft"],
            FMUS["four_channel"],
            FMUS["slave"],
            law_fmu("adaptive"),
            environment_fmu("constant"),
        ),
        quick=True,
        notes=(
            f"Co-simulates the teleoperator (operator F_h* = {OPERATOR['amplitude']:g} N sin(2π·"
            f"{OPERATOR['frequency']:g} Hz·t), master with the force design (72), adaptive slave (70), constant "
            f"environment) at h = {STEP:g} s and h/2, from the FMU's θ̂(0) = θ/2, plus a run without adaptation and one "
            "without C_m = −Z_m. Tolerances: F_h = F_e to 2 × the loop tolerance "
            f"({LOOP_TOLERANCE:g}); the reduced master to the RK4 error O((|λ|h)⁴); the update and V(0) to rounding; "
            "the Lyapunov identity as a first-order sampling error (ratio 2 at h : h/2) and its Richardson limit to "
            "O((hω)²); the frozen and adapted velocity-error amplitudes to the held inputs' h|p|/2."
        ),
    ),
    Group(
        "teleop.jumping",
        "jumping environment (73–75): per-interval adaptive slave (76–81) with the force design (72), Theorem 3",
        jumping_checks,
        needs=(FMUS["operator"], FMUS["master"], FMUS["slave"], law_fmu("jumping"), environment_fmu("jumping")),
        quick=True,
        notes=(
            f"Co-simulates scenario (b): B_e, K_e jump at t_k = {JUMP_ENVIRONMENT['t_k[1]']:g} s and "
            f"{JUMP_ENVIRONMENT['t_k[2]']:g} s, the per-interval law (76–81) with the switching times known, every "
            f"interval starting from B̂_i = {JUMP_INITIAL_B:g} N·s/m, K̂_i = {JUMP_INITIAL_K:g} N/m, at h = {STEP:g} s "
            "and h/2. The estimates' changes are exact sums of the held rates (rounding, 1e-9); V of Eq. (78) follows "
            "Eq. (82) to first order in h (Richardson limit to O((hω)²)), its change across t_k to one step's "
            "deviation; each interval's decay is a bound with the held inputs' h|p|/2 margin."
        ),
    ),
    Group(
        "teleop.time_varying",
        "known smooth time-varying parameters: Design I (84), the decay of Eq. (85) and the condition (87) on K_D",
        known_tv_checks,
        needs=(FMUS["operator"], FMUS["master"], FMUS["slave"], law_fmu("known_tv"), environment_fmu("smooth")),
        quick=False,
        notes=(
            f"Co-simulates Design I (84) with the known fast-mass environment (M1 = {FAST_MASS_ENVIRONMENT['M1']:g} kg "
            f"at {FAST_MASS_ENVIRONMENT['omega_M']:g} rad/s, B_s = {FAST_MASS_SLAVE['B_s']:g}), the operator idle, "
            f"v_s(0) = {FAST_MASS_SLAVE['v0']:g} m/s, for K_D = 2× and 0.2× the threshold max(½Ṁ − B) of (87), at "
            f"h = {STEP:g} s and h/2. The decay of s (Eq. 85) and the largest rise of ln V are Richardson limits, "
            "allowed the O((hω)²) remainder, ω = √(K_max/M_min) + the decay rate."
        ),
    ),
    Group(
        "teleop.slotine_li",
        "time-varying environment: the constant-parameter law (70) against the laws (84), (90), (97), (104)",
        slotine_li_checks,
        needs=(
            FMUS["operator"],
            FMUS["master"],
            FMUS["slave"],
            environment_fmu("smooth"),
            *(law_fmu(n) for n in ("adaptive", "known_tv", "disturbed_tv", "param_tv", "unparam_tv")),
        ),
        quick=False,
        notes=(
            "Co-simulates (70), (84), (90), (97–101), (104–108) on the smooth environment (FMU defaults) for 20 s, "
            f"the parametrized laws with the gains Γ_θ = {', '.join(f'{v:g}' for v in TV_GAINS.values())}. (70)'s "
            "sideband amplitude against the filtered uncancelled forcing, tolerance the neglected parameter variation "
            "plus hω'; the time-varying laws' amplitudes against their proofs' bounds plus the held-force floor; the "
            "drift ratios with no tolerance; the Lyapunov identities of (97), (104) as Richardson limits to O((hω)²)."
        ),
    ),
    Group(
        "teleop.design_ii",
        "Design II (90): disturbed time-varying parameters, the proof's error equation and bounds, the 1/β scaling",
        design_ii_checks,
        needs=(
            FMUS["operator"],
            FMUS["master"],
            FMUS["slave"],
            law_fmu("disturbed_tv"),
            law_fmu("unparam_tv"),
            environment_fmu("smooth"),
        ),
        quick=False,
        notes=(
            f"Co-simulates (90) on the disturbed environment (M1 = {DISTURBED_ENVIRONMENT['M1']:g} kg at "
            f"{DISTURBED_ENVIRONMENT['omega_M']:g} rad/s, K1 = {DISTURBED_ENVIRONMENT['K1']:g} N/m at "
            f"{DISTURBED_ENVIRONMENT['omega_K']:g} rad/s) for K_D = {', '.join(f'{k:g}' for k in DESIGN_II_GAINS)}, "
            f"and (90), (104) with Δ = 0 at Λ = {SCALAR_LAMBDA:g}, K_D = {SCALAR_KD:g}. The error equation to the "
            "held drive's relative h ω'; Young's step and the bound (92–94) with no tolerance; the slopes to the "
            "propagated O(hω') errors or the terms the large-β limit neglects; the scalar closed forms to O((hω)²)."
        ),
    ),
    Group(
        "teleop.mean_square",
        "Design II (104–108) against the proof of Theorem 7; Definition 5 (Eq. 67) for (90) and (104)",
        mean_square_checks,
        needs=(
            FMUS["operator"],
            FMUS["master"],
            FMUS["slave"],
            law_fmu("disturbed_tv"),
            law_fmu("unparam_tv"),
            environment_fmu("smooth"),
        ),
        quick=False,
        notes=(
            f"Co-simulates (104–108) and (90) on the disturbed environment for K_D = "
            f"{', '.join(f'{k:g}' for k in MEAN_SQUARE_GAINS)} (20 s) and (104) at h/2. The V̇ identity of Theorem 7's "
            "proof as a Richardson limit to O((hω)²); the bound (109) and the proofs' γ₁, γ₂ as bounds without "
            f"tolerance, γ₁, γ₂ fitted to the worst window energies (windows {WINDOWS[0]:g} … {WINDOWS[-1]:g} s); "
            "the 1/K_D scaling to one standard error of the fitted slope."
        ),
    ),
]
