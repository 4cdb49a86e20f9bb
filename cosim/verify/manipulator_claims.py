"""The paper's claims for the manipulator control laws (Eqs. 13–55), each as a check on a co-simulation.

draft
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field, replace

import numpy as np

from ..master import Result
from .check import Check, Context, Group, at_least, at_most, close
from .figures import pyplot, save
from .signals import cumulative_integral
from .systems import simulate

ROBOT = "planar2"
N_JOINTS = 2
N_THETA = 9
PLANT = f"{ROBOT}/fmi2/{ROBOT}_plant.fmu"


def controller_fmu(law: str) -> str:
    """The controller FMU of ``law`` relative to the FMU folder (``robust_unmodeled_eq27`` etc.)."""
    return f"{ROBOT}/fmi2/{ROBOT}_{law}.fmu"


def trajectory_fmu(kind: str) -> str:
    """The trajectory generator of ``kind`` (``sine``, ``cubic``, …) relative to the FMU folder."""
    return f"{ROBOT}/fmi2/{ROBOT}_trajectory_{kind}.fmu"


# ---------------------------------------------------------------------------------------------------------------
# The two-link arm in closed form (ERRATA.md, "Two-link planar manipulator"; the paper's Eqs. 10-11, Fig. 2)


@dataclass(frozen=True)
class Arm:
    """The named parameters of the two-link arm (SI units), as the plant and the controllers' models name them."""

    M1: float = 1.0
    M2: float = 1.0
    l1: float = 1.0
    l2: float = 1.0
    lc1: float = 0.5
    lc2: float = 0.5
    I1: float = 0.083333
    I2: float = 0.083333
    g: float = 9.81

    def parameters(self) -> dict[str, float]:
        """The FMU parameters (plant, or a controller's copy of the robot)."""
        return {k: getattr(self, k) for k in ("M1", "M2", "l1", "l2", "lc1", "lc2", "I1", "I2", "g")}

    def theta(self) -> np.ndarray:
        """θ* of Eq. (10): (M1lc1², M2l1², M2lc2², M2l1lc2, I1, I2, M1lc1g, M2l1g, M2lc2g)."""
        M1, M2, l1, lc1, lc2, g = self.M1, self.M2, self.l1, self.lc1, self.lc2, self.g
        return np.array(
            [
                M1 * lc1**2,
                M2 * l1**2,
                M2 * lc2**2,
                M2 * l1 * lc2,
                self.I1,
                self.I2,
                M1 * lc1 * g,
                M2 * l1 * g,
                M2 * lc2 * g,
            ]
        )


def inertia(arm: Arm, q: np.ndarray) -> np.ndarray:
    """D(q) of the ERRATA for q of shape (..., 2): shape (..., 2, 2)."""
    c2 = np.cos(q[..., 1])
    b = arm.M2 * arm.l1 * arm.lc2
    d22 = arm.M2 * arm.lc2**2 + arm.I2
    d11 = arm.M1 * arm.lc1**2 + arm.M2 * (arm.l1**2 + arm.lc2**2) + 2 * b * c2 + arm.I1 + arm.I2
    d12 = d22 + b * c2
    return np.stack([np.stack([d11, d12], -1), np.stack([d12, np.broadcast_to(d22, d12.shape)], -1)], -2)


def inertia_rate(arm: Arm, q: np.ndarray, qd: np.ndarray) -> np.ndarray:
    """dD/dt = (∂D/∂q2) q̇2 of the ERRATA's D: shape (..., 2, 2)."""
    r = -arm.M2 * arm.l1 * arm.lc2 * np.sin(q[..., 1]) * qd[..., 1]
    return np.stack([np.stack([2 * r, r], -1), np.stack([r, np.zeros_like(r)], -1)], -2)


def gravity(arm: Arm, q: np.ndarray) -> np.ndarray:
    """φ(q) = ∂P/∂q, P = (M1lc1 + M2l1) g sin q1 + M2lc2 g sin(q1 + q2) (ERRATA): shape (..., 2)."""
    a = (arm.M1 * arm.lc1 + arm.M2 * arm.l1) * arm.g * np.cos(q[..., 0])
    b = arm.M2 * arm.lc2 * arm.g * np.cos(q[..., 0] + q[..., 1])
    return np.stack([a + b, b], -1)


def regressor(q: np.ndarray, qd: np.ndarray, v: np.ndarray, vd: np.ndarray) -> np.ndarray:
    """Y(q, q̇, v, v̇) of the ERRATA (D v̇ + C v + φ = Y θ*), for arrays of shape (..., 2): shape (..., 2, 9)."""
    c1, c2, c12, s2 = np.cos(q[..., 0]), np.cos(q[..., 1]), np.cos(q[..., 0] + q[..., 1]), np.sin(q[..., 1])
    a1, a2 = vd[..., 0], vd[..., 1]
    zero = np.zeros_like(a1)
    row1 = [
        a1,
        a1,
        a1 + a2,
        c2 * (2 * a1 + a2) - s2 * (qd[..., 1] * v[..., 0] + (qd[..., 0] + qd[..., 1]) * v[..., 1]),
        a1,
        a1 + a2,
        c1,
        c1,
        c12,
    ]
    row2 = [zero, zero, a1 + a2, c2 * a1 + s2 * qd[..., 0] * v[..., 0], zero, a1 + a2, zero, zero, c12]
    return np.stack([np.stack(row1, -1), np.stack(row2, -1)], -2)


# ---------------------------------------------------------------------------------------------------------------
# The closed loop: trajectory generator -> controller -> plant, connected as a system file would connect them


def per_joint(name: str, values: list[float] | np.ndarray) -> dict[str, float]:
    """``{"name[1]": values[0], ...}``: an FMU array parameter (per joint, or per θ entry)."""
    return {f"{name}[{i + 1}]": float(x) for i, x in enumerate(values)}


@dataclass(frozen=True)
class Loop:
    """One closed loop of the two-link arm: what is co-simulated (every number the analysis reads is set here)."""

    law: str  # controller FMU suffix: slotine_li, robust_sigma, robust_unmodeled_eq27, pd, ...
    controller: dict[str, float]  # gains, Gamma[k], theta_hat0[k], ... (FMU parameter names)
    plant: Arm = Arm()
    model: Arm = Arm()  # the controller's copy of the robot: its nominal model and, for V, the reference θ
    q0: tuple[float, float] = (0.0, 0.0)
    unmodeled: dict[str, float] = field(default_factory=dict)  # h1_gain, h1_time_constant, h3_gain, ...
    trajectory: dict[str, float] = field(default_factory=dict)  # of the sine generator
    step: float = 1e-3
    stop_time: float = 5.0
    plant_fmu: str = PLANT
    fixed: tuple[str, ...] = ()  # parameters of ``plant`` the plant FMU fixes at generation (a time profile)

    def gain(self, name: str, count: int = N_JOINTS) -> np.ndarray:
        """The controller's parameter ``name[1..count]`` as set in this loop."""
        return np.array([self.controller[f"{name}[{i + 1}]"] for i in range(count)])

    def plant_value(self, name: str) -> float:
        """An unmodeled-dynamics parameter of the plant (0 when not set: the term is off)."""
        return float(self.unmodeled.get(name, 0.0))

    def with_(self, **changes: object) -> Loop:
        return replace(self, **changes)


def tracking(amplitude: tuple[float, float], omega: tuple[float, float]) -> dict[str, float]:
    """q_d = A (cos ωt − 1): a sine generator's parameters for a trajectory that starts at rest at q_d = 0."""
    params = {**per_joint("amplitude", amplitude), **per_joint("omega", omega)}
    return {**params, **per_joint("phase", [np.pi / 2] * N_JOINTS), **per_joint("offset", [-a for a in amplitude])}


def set_point(q: tuple[float, float]) -> dict[str, float]:
    """A constant q_d = q (the sine generator with zero amplitude)."""
    return {**per_joint("amplitude", [0.0] * N_JOINTS), **per_joint("offset", q)}


@dataclass(frozen=True)
class Run:
    """The recorded signals of a co-simulated loop (arrays: samples × joints)."""

    loop: Loop
    t: np.ndarray
    q: np.ndarray
    qd: np.ndarray
    qdd: np.ndarray  # the plant's acceleration at t_k with the previous torque still applied (left limit)
    applied: np.ndarray  # tau_applied of Eq. (5) at t_k, likewise the left limit
    q_d: np.ndarray
    qd_d: np.ndarray
    qdd_d: np.ndarray
    tau: np.ndarray
    e: np.ndarray
    s: np.ndarray
    theta_hat: np.ndarray | None
    V: np.ndarray
    sigma: np.ndarray
    m: np.ndarray

    @property
    def h(self) -> float:
        return self.loop.step

    def v(self) -> tuple[np.ndarray, np.ndarray]:
        """(v, v̇) of Eq. (6): v = q̇_d − Λe, v̇ = q̈_d − Λė."""
        lam = self.loop.gain("Lambda")
        return self.qd_d - lam * self.e, self.qdd_d - lam * (self.qd - self.qd_d)

    def regressor(self) -> np.ndarray:
        """Y(q, q̇, v, v̇) at every sample (ERRATA closed form)."""
        v, vd = self.v()
        return regressor(self.q, self.qd, v, vd)

    def window(self, start: float) -> np.ndarray:
        """Mask of the samples at t ≥ start."""
        return self.t >= start - 1e-9


def co_simulate(ctx: Context, loop: Loop) -> Result:
    """Run ``loop``; every output of the three FMUs is recorded."""
    named = {k: v for k, v in loop.plant.parameters().items() if k not in loop.fixed}
    plant = {**named, **per_joint("q0", loop.q0), **loop.unmodeled}
    components = {
        "trajectory": {"fmu": trajectory_fmu("sine"), "parameters": dict(loop.trajectory)},
        "controller": {"fmu": controller_fmu(loop.law), "parameters": {**loop.model.parameters(), **loop.controller}},
        "plant": {"fmu": loop.plant_fmu, "parameters": plant},
    }
    connections = []
    record = ["controller.V", "controller.sigma", "controller.m"]
    for i in range(1, N_JOINTS + 1):
        connections += [[f"trajectory.{v}[{i}]", f"controller.{v}[{i}]"] for v in ("q_d", "qd_d", "qdd_d")]
        connections += [[f"plant.{v}[{i}]", f"controller.{v}[{i}]"] for v in ("q", "qd")]
        connections.append([f"controller.tau[{i}]", f"plant.tau[{i}]"])
        record += [f"controller.e[{i}]", f"controller.s[{i}]", f"plant.qdd[{i}]", f"plant.tau_applied[{i}]"]
    if loop.law not in ("pd", "pd_gravity", "inverse_dynamics"):
        record += [f"controller.theta_hat[{k}]" for k in range(1, N_THETA + 1)]
    return simulate(ctx, f"{loop.law}_claims", components, connections, loop.step, loop.stop_time, record=record)


def run_loop(ctx: Context, loop: Loop) -> Run:
    """Co-simulate ``loop`` and collect its signals."""
    r = co_simulate(ctx, loop)

    def joints(name: str) -> np.ndarray:
        return np.column_stack([r[f"{name}[{i}]"] for i in range(1, N_JOINTS + 1)])

    theta = None
    if "controller.theta_hat[1]" in r.names:
        theta = np.column_stack([r[f"controller.theta_hat[{k}]"] for k in range(1, N_THETA + 1)])
    return Run(
        loop,
        r.time,
        joints("plant.q"),
        joints("plant.qd"),
        joints("plant.qdd"),
        joints("plant.tau_applied"),
        joints("trajectory.q_d"),
        joints("trajectory.qd_d"),
        joints("trajectory.qdd_d"),
        joints("controller.tau"),
        joints("controller.e"),
        joints("controller.s"),
        theta,
        r["controller.V"],
        r["controller.sigma"],
        r["controller.m"],
    )


# ---------------------------------------------------------------------------------------------------------------
# Reading the proofs' quantities off a run


def quadratic(x: np.ndarray, weight: np.ndarray) -> np.ndarray:
    """xᵀ W x per sample: W a vector (diagonal) or per-sample matrices (samples × n × n)."""
    if weight.ndim == 1:
        return np.sum(weight * x**2, axis=-1)
    return np.einsum("ki,kij,kj->k", x, weight, x)


def unmodeled_after(run: Run) -> np.ndarray:
    """d = H1[q̇] + H3[u] of Eq. (5) just after each sample t_k (the new torque u_k applied; NaN at k = 0).

    The plant's tau_applied = τ + h3 (x3 − τ) + x1 is recorded with u_{k−1} still applied, and x3, x1 are
    continuous, so right after t_k: d⁺_k = tau_applied_k − (1 − h3) u_{k−1} − h3 u_k."""
    h3 = run.loop.plant_value("h3_gain")
    d = np.full_like(run.tau, np.nan)
    d[1:] = run.applied[1:] - (1 - h3) * run.tau[:-1] - h3 * run.tau[1:]
    return d


@dataclass(frozen=True)
class Budget:
    """V(t2) − V(t1) of the controller's V against ∫ V̇ dt with the proof's expression of V̇ (trapezoid over the
    samples), and the sampling tolerance."""

    change: float
    predicted: float
    tolerance: float
    hold_estimate: float  # Σ h/2 J_k: the part of the defect the held torque explains (for the report)


def hold_jumps(run: Run, theta_star: np.ndarray | None) -> np.ndarray:
    """J_k, k = 1 … K: how much V̇ jumps at t_k when the new torque u_k (and, for the adaptive laws, the new Y_k, s_k
    of the update) replace the held ones: V̇(t_k⁻) − V̇(t_k⁺) = −(1 − h3) s_kᵀ(u_k − u_{k−1}) + θ̃_kᵀ(Y_kᵀs_k −
    Y_{k−1}ᵀs_{k−1}) (D q̈ jumps with the applied torque, of which H3 passes 1 − h3; the σ term of the update is
    continuous and cancels)."""
    h3 = run.loop.plant_value("h3_gain")
    jump = -(1 - h3) * np.sum(run.s[1:] * np.diff(run.tau, axis=0), axis=1)
    if run.theta_hat is not None and theta_star is not None:
        drive = np.einsum("kij,ki->kj", run.regressor(), run.s)  # Yᵀ s
        jump = jump + np.sum((run.theta_hat[1:] - theta_star) * np.diff(drive, axis=0), axis=1)
    return jump


def lyapunov_budget(run: Run, rate: np.ndarray, theta_star: np.ndarray | None, start: int = 0) -> Budget:
    """Integrate the proof's V̇ (``rate``: its value at every sample t_k with the torque u_k just applied, where
    it is exact) from sample ``start`` and compare with the change of V.

    Between samples the torque (and Y, s in θ̂̇) are held, so V̇ drifts from the proof's value and jumps back by
    J_k (:func:`hold_jumps`) at every sample: the defect of a step is about h J_k/2, and the tolerance is
    Σ h |J_k|, twice its absolute sum — O(h) over a fixed time."""
    jump = hold_jumps(run, theta_star)[start:]
    return Budget(
        float(run.V[-1] - run.V[start]),
        float(np.trapezoid(rate[start:], run.t[start:])),
        float(np.sum(run.h * np.abs(jump))),
        float(np.sum(run.h / 2 * jump)),
    )


def error_bound_from_tail(run: Run, window: float, jumps: np.ndarray) -> np.ndarray:
    """The bound on |e_i(t)| that V̇ = −sᵀK_Ds gives, at every t ≥ window (NaN before):
    e = e^{−Λ(t−t1)} e(t1) + ∫ e^{−Λ(t−τ)} s dτ and Cauchy–Schwarz with ∫_{t1}^{t} s_i² ≤ (V(t1) − V(t) + slack)/K_Di
    give |e_i(t)| ≤ e^{−Λ_i(t−t1)} |e_i(t1)| + √((V(t1) − V(t) + slack) / (2 Λ_i K_Di)), t1 = t − window; the
    slack is the sampling tolerance Σ h|J_k| (:func:`hold_jumps`) over [t1, t]."""
    lam, kd = run.loop.gain("Lambda"), run.loop.gain("KD")
    lag = round(window / run.h)
    slack = np.concatenate([[0.0], np.cumsum(run.h * np.abs(jumps))])
    out = np.full_like(run.e, np.nan)
    drop = np.maximum(run.V[:-lag] - run.V[lag:] + slack[lag:] - slack[:-lag], 0.0)
    out[lag:] = np.exp(-lam * window) * np.abs(run.e[:-lag]) + np.sqrt(drop[:, None] / (2 * lam * kd))
    return out


def mean_square(run: Run, start: float) -> float:
    """(1/(T − t1)) ∫_{t1}^{T} ‖e‖² dt, the mean tracking error of Eqs. (20), (33), (40), (43)."""
    mask = run.window(start)
    return float(np.trapezoid(np.sum(run.e[mask] ** 2, axis=1), run.t[mask]) / (run.t[-1] - run.t[mask][0]))


def settled(t: np.ndarray, x: np.ndarray, tau: float) -> tuple[np.ndarray, np.ndarray]:
    """(x(T), a bound on |x(∞) − x(T)|) per column, for a transient that decays geometrically, monotone or
    oscillating: with r1, r2 the ranges of x over [T − 2τ, T − τ] and [T − τ, T] and ρ = r2/r1 < 1, the ranges of
    the windows still to come sum to r2 ρ/(1 − ρ), and the limit lies within that of x(T) or inside the last window;
    twice r2/(1 − ρ) is returned (inf for ρ ≥ 1), at least round-off 1e-12 (1 + |x|)."""
    lag = round(tau / (t[1] - t[0]))
    last, before = x[-1 - lag :], x[-1 - 2 * lag : -lag]
    r2 = np.ptp(last, axis=0)
    r1 = np.ptp(before, axis=0)
    floor = 1e-12 * (1 + np.abs(x[-1]))
    with np.errstate(divide="ignore", invalid="ignore"):
        rho = np.where(r1 > 0, r2 / r1, np.inf)
        left = np.where(rho < 1, 2 * r2 / (1 - rho), np.inf)
    left = np.where(r2 <= floor, 0.0, left)  # no longer moving
    return x[-1], np.maximum(left, floor)


def settling_why(tau: float) -> str:
    """The ``why`` of a check against an equilibrium, read with :func:`settled` over windows of ``tau``."""
    return (
        f"what may be left of the transient (the ranges of e over the last two {tau:g}-s windows, decaying "
        "geometrically); at rest the sampled loop has the continuous equilibrium"
    )


def settled_checks(
    prefix: str, claim: Callable[[int], str], run: Run, predicted: np.ndarray, tau: float, figure: str
) -> list[Check]:
    """One check per joint: e_i(T) of ``run`` against the equilibrium ``predicted``, within what may be left of
    the transient (:func:`settled` over windows of ``tau``); ``claim(i)`` is the claim of joint i (0-based)."""
    e_end, left = settled(run.t, run.e, tau)
    return [
        close(
            f"{prefix}.e{i + 1}",
            claim(i),
            float(e_end[i]),
            float(predicted[i]),
            float(left[i]),
            settling_why(tau),
            unit="rad",
            figure=figure,
        )
        for i in range(N_JOINTS)
    ]


def newton(residual, x0: np.ndarray, tol: float = 1e-13, iterations: int = 60) -> np.ndarray:
    """A root of ``residual`` (R^n -> R^n) by Newton's method with a central-difference Jacobian."""
    x = np.array(x0, dtype=float)
    for _ in range(iterations):
        r = residual(x)
        if np.max(np.abs(r)) < tol:
            return x
        jac = np.empty((r.size, x.size))
        for j in range(x.size):
            dx = np.zeros_like(x)
            dx[j] = 1e-7 * max(1.0, abs(x[j]))
            jac[:, j] = (residual(x + dx) - residual(x - dx)) / (2 * dx[j])
        x = x - np.linalg.solve(jac, r)
    if np.max(np.abs(residual(x))) > 1e-9:
        raise ArithmeticError(f"Newton did not converge: residual {np.max(np.abs(residual(x))):.3g}")
    return x


def sign_flip_rate(x: np.ndarray) -> np.ndarray:
    """Per column: the fraction of steps at which sign(x) changes (1: a period-2 oscillation at the sampling rate)."""
    sign = np.sign(x)
    return np.mean(sign[1:] != sign[:-1], axis=0)


def figure_axes(rows: int, cols: int, size: tuple[float, float]):
    """(figure, axes array) of a matplotlib figure on the Agg backend (no display)."""
    return pyplot().subplots(rows, cols, figsize=size, squeeze=False)


def _save(fig, path) -> None:
    fig.tight_layout()
    save(fig, path)


# ---------------------------------------------------------------------------------------------------------------
# The common set-up: the arm carries a payload the controllers do not know; adaptive runs start from the estimate
# of the unloaded arm, with unequal Γ.

PAYLOAD = Arm(M2=1.5, I2=0.125)  # the plant: 0.5 kg more on link 2
UNLOADED = Arm()  # the robot file's nominal arm: the adaptive laws' initial estimate, the "wrong model"
#: Γ of V = ½(sᵀDs + θ̃ᵀΓθ̃), one weight per θ entry of Eq. (10) (a larger Γ_k adapts θ_k more slowly)
GAMMA = np.array([0.1, 0.2, 0.05, 0.1, 0.4, 0.2, 0.02, 0.04, 0.02])
LAMBDA = np.array([5.0, 5.0])
KD = np.array([10.0, 10.0])
TRACK = tracking((0.5, 0.3), (2.0, 3.0))
Q0 = (0.1, -0.1)  # initial error: q_d(0) = 0


def adaptive_loop(law: str, stop_time: float, **controller: float) -> Loop:
    """``law`` with the common set-up: the payload plant, the controller's model = the plant (so that its V is the
    proofs' V), θ̂(0) of the unloaded arm, unequal Γ."""
    gains = {
        **per_joint("Lambda", LAMBDA),
        **per_joint("KD", KD),
        **per_joint("Gamma", GAMMA),
        **per_joint("theta_hat0", UNLOADED.theta()),
    }
    return Loop(law, {**gains, **controller}, PAYLOAD, PAYLOAD, Q0, trajectory=TRACK, stop_time=stop_time)


# ---------------------------------------------------------------------------------------------------------------
# Slotine–Li (Eqs. 13–15)


def lyapunov_rate_at_samples(run: Run, arm: Arm) -> np.ndarray:
    """V̇ at t_k⁺ (the torque u_k just applied) from the records alone: sᵀD ṡ + ½ sᵀḊs + θ̃ᵀΓθ̂̇ with
    ṡ = q̈⁺ − v̇, q̈⁺ = q̈⁻ + D⁻¹(u_k − u_{k−1}) (the plant's q̈ is recorded with u_{k−1} applied) and
    θ̂̇ = (θ̂_{k+1} − θ̂_k)/h (exact: with Y and s held, the RK4 step of Eq. (14) is Euler's).
    Samples 1 … K−1 (the first has no previous torque, the last no next θ̂)."""
    D = inertia(arm, run.q)
    _, vd = run.v()
    qdd = run.qdd[1:-1] + np.linalg.solve(D[1:-1], np.diff(run.tau, axis=0)[:-1, :, None])[..., 0]
    sd = qdd - vd[1:-1]
    s = run.s[1:-1]
    rate = np.diff(run.theta_hat, axis=0)[1:] / run.h
    gamma = run.loop.gain("Gamma", N_THETA)
    theta_tilde = run.theta_hat[1:-1] - arm.theta()
    return (
        np.einsum("ki,kij,kj->k", s, D[1:-1], sd)
        + 0.5 * quadratic(s, inertia_rate(arm, run.q[1:-1], run.qd[1:-1]))
        + np.sum(theta_tilde * gamma * rate, axis=1)
    )


def u_bounded_check(name: str, law: str, run: Run) -> Check:
    """u bounded (Eq. 36, λ < 1): m3 = ‖u_t‖∞, the sup of |u| over the past, stops growing once the transient is
    over — the whole second half of the run adds nothing to it."""
    half = len(run.m) // 2
    return at_most(
        f"{name}.u_bounded",
        f"u bounded ({law}, max λ3 < 1): m3(T) = ‖u_T‖∞ is already reached by T/2 = {run.t[half]:g} s",
        float(run.m[-1]),
        float(run.m[half]),
        "m3 is a running sup: a torque still growing in the second half would raise it",
    )


def slotine_li_checks(ctx: Context) -> list[Check]:
    """Eqs. (13)–(15): V̇ = −sᵀK_Ds along the run, e → 0, θ̂ bounded, the Γ convention; the counter-example with
    a controller whose model is not the plant."""
    stop = 5.0 if ctx.quick else 20.0
    name = "manipulator.slotine_li"
    run = run_loop(ctx, adaptive_loop("slotine_li", stop))
    kd, gamma, theta_star = KD, GAMMA, PAYLOAD.theta()
    dissipation = quadratic(run.s, kd)  # sᵀ K_D s
    checks = []

    # V̇ = −sᵀ K_D s at the communication points, from the records (no sampling error there)
    vdot = lyapunov_rate_at_samples(run, PAYLOAD)
    scale = float(np.max(dissipation))
    checks.append(
        close(
            f"{name}.lyapunov_rate",
            "V̇ = −sᵀK_D s (proof of Eqs. 13–15): max |V̇ + sᵀK_Ds| at t_k⁺, from q̈, s, θ̂ recorded and D, Ḋ, θ* "
            "of the ERRATA, relative to max sᵀK_Ds",
            float(np.max(np.abs(vdot + dissipation[1:-1])) / scale),
            0.0,
            1e-9,
            "round-off: θ̂̇ is a difference of θ̂ over h, ε‖θ̂‖/h ≈ 1e-12 against rates of order 1",
        )
    )
    budget = lyapunov_budget(run, -dissipation, theta_star)
    checks.append(
        close(
            f"{name}.lyapunov_increment",
            f"V(T) − V(0) = −∫ sᵀK_D s dt over {stop:g} s (Eq. 15, θ̂(0) of the unloaded arm, unequal Γ)",
            budget.change,
            budget.predicted,
            budget.tolerance,
            f"the torque is held over h = {run.h:g} s: V̇ jumps by J_k at every sample; Σ h|J_k| (O(h); the "
            f"hold explains {budget.hold_estimate:.2g} of the defect)",
        )
    )
    if not ctx.quick:  # the defect is the hold's: first order in h, so the identity is exact as h → 0
        fine = run_loop(ctx, adaptive_loop("slotine_li", stop).with_(step=run.h / 2))
        budget_fine = lyapunov_budget(fine, -quadratic(fine.s, kd), theta_star)
        defects = [b.change - b.predicted for b in (budget, budget_fine)]
        rest = max(abs(d - b.hold_estimate) / abs(d) for d, b in zip(defects, (budget, budget_fine)))
        checks.append(
            close(
                f"{name}.lyapunov_defect_order",
                f"the defect V(T) − V(0) + ∫sᵀK_Ds is first order in h (h = {run.h:g} s and h/2): "
                "log2 of its ratio; V̇ = −sᵀK_Ds exactly as h → 0",
                float(np.log2(defects[0] / defects[1])),
                1.0,
                0.1,
                f"the part of the defect beyond the hold's first-order estimate is {100 * rest:.2g} % of it, "
                "which moves log2 by less than 0.1",
            )
        )
    theta_tilde = run.theta_hat - theta_star
    checks.append(
        at_most(
            f"{name}.theta_bounded",
            "θ̂ bounded: max θ̃ᵀΓθ̃ ≤ 2V(0) (V non-increasing)",
            float(np.max(quadratic(theta_tilde, gamma))),
            float(2 * run.V[0]),
            "twice the sampling tolerance of the increment",
            tolerance=2 * budget.tolerance,
        )
    )
    window = 2.0
    bound = error_bound_from_tail(run, window, hold_jumps(run, theta_star))
    checks.append(
        at_most(
            f"{name}.e_to_zero",
            f"e → 0: max_i |e_i(T)| ≤ the bound V̇ = −sᵀK_Ds gives from e(T − {window:g} s) and "
            f"V(T − {window:g} s) − V(T) (→ 0 as V converges)",
            float(np.max(np.abs(run.e[-1]))),
            float(np.max(bound[-1])),
            "a bound (Cauchy–Schwarz); the sampling tolerance of V over the window is added to its drop",
        )
    )

    # the Γ convention of the ERRATA: θ̂̇ = −Γ⁻¹ Yᵀ s; Eq. (70)'s reading (Γ for Γ⁻¹) would differ by Γ²
    drive = np.einsum("kij,ki->kj", run.regressor(), run.s)[:-1]
    rate = np.diff(run.theta_hat, axis=0) / run.h
    predicted_rate = -drive / gamma
    checks.append(
        close(
            f"{name}.gamma_convention",
            "θ̂̇ = −Γ⁻¹Yᵀs (Eq. 14, ERRATA): max |θ̂̇ − (−Γ⁻¹Yᵀs)| / max |θ̂̇|, Y of the ERRATA, Γ unequal",
            float(np.max(np.abs(rate - predicted_rate)) / np.max(np.abs(rate))),
            0.0,
            1e-9,
            "round-off of a difference over h (ε‖θ̂‖/h against the rates)",
        )
    )
    other = -drive * gamma  # Eq. (70)'s convention
    ratio = np.array([np.dot(other[:, k], rate[:, k]) / np.dot(rate[:, k], rate[:, k]) for k in range(N_THETA)])
    checks.append(
        close(
            f"{name}.gamma_convention_counter",
            "counter-example: Eq. (70)'s convention (θ̂̇ = −ΓYᵀs) misses the measured rate of every θ̂_k by the "
            "factor Γ_k²: max_k |log10 of the least-squares ratio − 2 log10 Γ_k|",
            float(np.max(np.abs(np.log10(ratio) - 2 * np.log10(gamma)))),
            0.0,
            1e-6,
            "round-off (the ratio is a least-squares slope over every step)",
        )
    )

    # counter-example: the controller's model is not the plant, so its V is not the proof's V
    mismatch = run_loop(ctx, adaptive_loop("slotine_li", stop).with_(model=UNLOADED))
    dissipation_m = quadratic(mismatch.s, kd)
    budget_m = lyapunov_budget(mismatch, -dissipation_m, theta_star)
    d_model = quadratic(mismatch.s, inertia(UNLOADED, mismatch.q) - inertia(PAYLOAD, mismatch.q)) / 2
    offset = float(
        np.dot(theta_star - UNLOADED.theta(), gamma * (mismatch.theta_hat[-1] - mismatch.theta_hat[0]))
        + d_model[-1]
        - d_model[0]
    )
    defect = budget_m.change - budget_m.predicted
    figure_path, figure_name = ctx.figure("manipulator_slotine_li.png")
    checks.append(
        close(
            f"{name}.model_mismatch",
            "counter-example: the controller's model is the unloaded arm (plant: payload): V(T) − V(0) + ∫sᵀK_Ds "
            "= (θ* − θ_c)ᵀΓ(θ̂(T) − θ̂(0)) + [½sᵀ(D_c − D)s]₀ᵀ, not 0",
            defect,
            offset,
            budget_m.tolerance,
            "the sampling tolerance Σ h|J_k| of this run",
            figure=figure_name,
        )
    )
    checks.append(
        at_least(
            f"{name}.model_mismatch_detected",
            "the mismatch is visible: |V(T) − V(0) + ∫sᵀK_Ds| exceeds the tolerance of lyapunov_increment",
            abs(defect),
            budget_m.tolerance,
            "the identity check of a matched model would fail on this run",
        )
    )
    if figure_path is not None:
        _slotine_li_figure(figure_path, run, mismatch, bound, predicted_rate, other, rate)
    return checks


def _slotine_li_figure(path, run: Run, mismatch: Run, bound: np.ndarray, rate_pred, rate_other, rate) -> None:
    fig, ax = figure_axes(2, 2, (11, 7.5))
    lost = cumulative_integral(run.t, quadratic(run.s, KD))
    held = np.concatenate([[0.0], np.cumsum(run.h / 2 * hold_jumps(run, PAYLOAD.theta()))])
    every = max(1, len(run.t) // 60)
    a = ax[0, 0]
    a.plot(run.t, run.V[0] - lost, "k-", label="V(0) − ∫sᵀK_Ds (proof)")
    a.plot(run.t, run.V[0] - lost + held, "k:", label="the same + Σ h J_k/2 (the torque's hold)")
    a.plot(run.t[::every], run.V[::every], "o", ms=4, mfc="none", label="V of the controller (co-simulation)")
    a.set(xlabel="t [s]", ylabel="V [J]", title="Eq. (15): V̇ = −sᵀK_Ds")
    a.legend()
    a = ax[0, 1]
    for i in range(N_JOINTS):
        a.semilogy(run.t, np.abs(run.e[:, i]), lw=0.8, label=f"|e{i + 1}| (co-simulation)")
    a.semilogy(run.t, np.max(bound, axis=1), "k--", label="bound from e(t − 2 s) and V(t − 2 s) − V(t)")
    a.set(xlabel="t [s]", ylabel="|e| [rad]", title="e → 0")
    a.legend(fontsize=8)
    a = ax[1, 0]
    k = np.arange(1, N_THETA + 1)

    def slope(pred: np.ndarray) -> np.ndarray:
        return np.array([np.dot(pred[:, j], rate[:, j]) / np.dot(pred[:, j], pred[:, j]) for j in range(N_THETA)])

    a.semilogy(k, np.ones(N_THETA), "k-", label="ERRATA: θ̂̇ = −Γ⁻¹Yᵀs (predicted ratio 1)")
    a.semilogy(k, 1 / GAMMA**2, "k--", label="Eq. (70) reading: θ̂̇ = −ΓYᵀs (predicted ratio Γ_k⁻²)")
    a.semilogy(k, slope(rate_pred), "o", mfc="none", label="measured θ̂̇_k / (−Γ⁻¹Yᵀs)_k")
    a.semilogy(k, slope(rate_other), "x", label="measured θ̂̇_k / (−ΓYᵀs)_k")
    a.set(xlabel="k (θ_k of Eq. 10)", ylabel="least-squares ratio [–]", title="Γ convention (Γ unequal)")
    a.legend(fontsize=8)
    a = ax[1, 1]
    lost_m = cumulative_integral(mismatch.t, quadratic(mismatch.s, KD))
    d_model = quadratic(mismatch.s, inertia(UNLOADED, mismatch.q) - inertia(PAYLOAD, mismatch.q)) / 2
    offset = (mismatch.theta_hat - mismatch.theta_hat[0]) @ (GAMMA * (PAYLOAD.theta() - UNLOADED.theta()))
    a.plot(mismatch.t, offset + d_model - d_model[0], "k-", label="(θ*−θ_c)ᵀΓΔθ̂ + Δ½sᵀ(D_c−D)s (predicted)")
    step = max(1, len(mismatch.t) // 60)
    a.plot(
        mismatch.t[::step],
        (mismatch.V - mismatch.V[0] + lost_m)[::step],
        "o",
        ms=4,
        mfc="none",
        label="V(t) − V(0) + ∫sᵀK_Ds (co-simulation)",
    )
    a.set(xlabel="t [s]", ylabel="[J]", title="counter-example: controller's model ≠ plant")
    a.legend(fontsize=8)
    _save(fig, path)


# ---------------------------------------------------------------------------------------------------------------
# The robust laws (Eqs. 16–44): their V̇ from the records, the sampled-data condition, set-point equilibria

#: the unmodeled dynamics of Eq. (5) the robust runs carry: H1 = h1/(1 + T s) on q̇ (‖H1‖ = γ1 = h1) and the
#: actuator lag H3 = −h3 T s/(1 + T s) on u, whose L∞-induced gain (the L1 norm of its impulse response) is μ = 2 h3
UNMODELED = {"h1_gain": 2.0, "h1_time_constant": 0.05, "h3_gain": 0.2, "h3_time_constant": 0.05}
SET_POINT = (0.3, 0.2)
SET_POINT_Q0 = (0.2, 0.3)


def robust_loop(law: str, stop_time: float, **controller: float) -> Loop:
    """The adaptive set-up with the estimate of twice the unloaded arm (‖θ̂(0)‖ > M: σ starts active) and the
    unmodeled dynamics on."""
    loop = adaptive_loop(law, stop_time, **per_joint("theta_hat0", 2 * UNLOADED.theta()), **controller)
    return loop.with_(unmodeled=dict(UNMODELED))


def theta_bound(factor: float) -> float:
    """M of Eq. (19) as a multiple of ‖θ*‖ of the plant (M ≥ sup‖θ*‖ is the theorems' assumption)."""
    return factor * float(np.linalg.norm(PAYLOAD.theta()))


def saturation(x: np.ndarray, lam: np.ndarray, delta: np.ndarray | None) -> np.ndarray:
    """φ of Eqs. (30), (41): λ sign(x) for |x| ≥ δ, λ x/δ inside; δ = None: the sign of Eq. (44)."""
    if delta is None:
        return lam * np.sign(x)
    return np.where(np.abs(x) >= delta, lam * np.sign(x), lam * x / delta)


def bounding_terms(run: Run) -> tuple[np.ndarray, np.ndarray]:
    """(Σ_j m_j sᵀφ_j, the torque without its m_j φ_j terms) at every sample, from the recorded s, q̇ and m,
    for the laws of Eqs. (16), (27), (41), (44): ψ = m s with m = k0‖q̇ + v‖ (Eq. 17); m1 = k10√n‖q̇‖,
    m2 = k20√n, m3 = ‖u_t‖∞ (Eq. 28) with φ1,2 = m s (29) and φ3 of (30), or the φ_j of (41) / (44)."""
    loop, s = run.loop, run.s
    if loop.law == "robust_sigma":
        damping = run.m[:, None] ** 2 * s
        return np.sum(s * damping, axis=1), run.tau + damping
    structure = loop.law.rsplit("_", 1)[1]
    root_n = np.sqrt(N_JOINTS)
    m = [loop.controller["k10"] * root_n * np.linalg.norm(run.qd, axis=1), loop.controller["k20"] * root_n, run.m]
    terms = np.zeros_like(s)
    for j, mj in enumerate(m, start=1):
        mj = np.broadcast_to(np.asarray(mj, dtype=float), s.shape[:1])[:, None]
        if structure == "eq27" and j < 3:
            terms = terms + mj**2 * s
            continue
        delta = None if structure == "eq44" else loop.gain(f"delta{j}")
        terms = terms + mj * saturation(s * mj, loop.gain(f"lambda{j}"), delta)
    return np.sum(s * terms, axis=1), run.tau + terms


def robust_rate(run: Run, theta_star: np.ndarray) -> np.ndarray:
    """The proofs' V̇ at t_k⁺ (first lines of Eqs. 22 and 34): −sᵀK_Ds − Σ_j m_j sᵀφ_j − σθ̃ᵀθ̂ + sᵀd, with the
    unmodeled torque d = H1[q̇] + H3[u] of the plant in place of Eq. (22)'s parameter-variation terms (NaN at
    k = 0, where d⁺ is not recorded)."""
    bounding, _ = bounding_terms(run)
    leak = run.sigma * np.sum((run.theta_hat - theta_star) * run.theta_hat, axis=1)
    return -quadratic(run.s, run.loop.gain("KD")) - bounding - leak + np.sum(run.s * unmodeled_after(run), axis=1)


def sampled_gain(run: Run) -> float:
    """max_k h (K_D + the law's gain on s) / λ_min(D(q_k)): below 2 the sampled s-loop is stable (the explicit
    Euler bound of ṡ = −D⁻¹ g s); the law's gain is m² (Eq. 16), m1² + m2² + λ3 m3²/δ3 (Eq. 27, linear branch),
    Σ λ_j m_j²/δ_j (Eq. 41)."""
    loop = run.loop
    if loop.law == "robust_sigma":
        gain = run.m**2
    else:
        root_n = np.sqrt(N_JOINTS)
        m1 = loop.controller["k10"] * root_n * np.linalg.norm(run.qd, axis=1)
        m2 = loop.controller["k20"] * root_n
        structure = loop.law.rsplit("_", 1)[1]
        if structure == "eq27":
            gain = m1**2 + m2**2 + np.max(loop.gain("lambda3") / loop.gain("delta3")) * run.m**2
        else:
            gain = sum(np.max(loop.gain(f"lambda{j}") / loop.gain(f"delta{j}")) * m**2 for j, m in ((1, m1), (2, m2)))
            gain = gain + np.max(loop.gain("lambda3") / loop.gain("delta3")) * run.m**2
    lowest = np.linalg.eigvalsh(inertia(loop.plant, run.q))[:, 0]
    return float(np.max(run.h * (np.max(loop.gain("KD")) + gain) / lowest))


def leakage_equilibrium(loop: Loop, sigma0: float, m3: float = 0.0) -> tuple[np.ndarray, np.ndarray]:
    """(e, θ̂) at rest at the set point when σ = σ0 (fixed leakage, or ‖θ̂‖ ≥ 2M in Eq. 19): q̇ = 0, v = −Λe,
    v̇ = 0, s = Λe, so Y is the gravity columns of the ERRATA's Y, θ̂̇ = 0 gives θ̂ = −Yᵀs/σ0, and the plant at rest
    needs u = φ(q) (H1, H3 pass no constant): φ(q) = Yθ̂ − (K_D + the law's damping) s with q = q_d + e, solved
    by Newton.  ``m3``: the law's ‖u_t‖∞ (a state the theory leaves free; the run's final value)."""
    q_set, lam, kd = np.array(SET_POINT), loop.gain("Lambda"), loop.gain("KD")
    zero = np.zeros(N_JOINTS)

    def parts(e: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        q, s = q_set + e, lam * e
        Y = regressor(q, zero, -lam * e, zero)
        theta = -Y.T @ s / sigma0
        if loop.law == "robust_sigma":
            damping = (loop.controller["k0"] * np.linalg.norm(lam * e)) ** 2 * s
        else:  # Eq. (27): m1 = 0 at rest, m2 = k20 √n, φ3 of Eq. (30)
            m2 = loop.controller["k20"] * np.sqrt(N_JOINTS)
            damping = m2**2 * s + m3 * saturation(s * m3, loop.gain("lambda3"), loop.gain("delta3"))
        return Y @ theta - kd * s - damping - gravity(loop.plant, q), theta

    e = newton(lambda e: parts(e)[0], zero)
    return e, parts(e)[1]


# ---------------------------------------------------------------------------------------------------------------
# σ-modification, Theorem 1 (Eqs. 16–26)


def sigma_checks(ctx: Context) -> list[Check]:
    """Theorem 1: V̇ of Eq. (22) along the run, σθ̃ᵀθ̂ ≥ 0 (Eq. 23–24), the mean-square error (20) against k0, and
    e → 0 at a set point without disturbances — against the counter-example M < ‖θ*‖."""
    name = "manipulator.sigma"
    stop, start = 20.0, 10.0
    theta_star = PAYLOAD.theta()
    base = robust_loop("robust_sigma", stop, k0=1.0, M_bound=theta_bound(1.2), sigma0=1.0)
    run = run_loop(ctx, base)
    checks = []
    budget = lyapunov_budget(run, robust_rate(run, theta_star), theta_star, start=1)
    checks.append(
        close(
            f"{name}.lyapunov_increment",
            "V(T) − V(t1) = ∫(−sᵀK_Ds − m²sᵀs − σθ̃ᵀθ̂ + sᵀd) dt (Eq. 22, first line, with the plant's unmodeled "
            "torque d = H1[q̇] + H3[u] in place of ∂D/∂t), θ̂(0) = 2 θ of the unloaded arm, Γ unequal",
            budget.change,
            budget.predicted,
            budget.tolerance,
            f"the torque and Y, s are held over h = {run.h:g} s: Σ h|J_k| (the hold explains "
            f"{budget.hold_estimate:.2g} of the defect)",
        )
    )
    leak = run.sigma * np.sum((run.theta_hat - theta_star) * run.theta_hat, axis=1)
    active = run.sigma > 0
    checks.append(
        at_least(
            f"{name}.sigma_term",
            f"σ(t) θ̃ᵀθ̂ ≥ 0 when M ≥ ‖θ*‖ (Eqs. 19, 23, used for Eq. 24; M = 1.2‖θ*‖): its minimum over the "
            f"{active.sum() * run.h:.2g} s where σ > 0",
            float(np.min(leak[active])) if active.any() else float("nan"),
            0.0,
            "an inequality: σ = 0 inside ‖θ̂‖ < M, and ‖θ̂‖ ≥ M ≥ ‖θ*‖ gives θ̃ᵀθ̂ ≥ ‖θ̂‖(‖θ̂‖ − ‖θ*‖) ≥ 0",
        )
    )

    gains = (0.5, 1.0, 2.0, 4.0)
    sweep = [run if k0 == 1.0 else run_loop(ctx, base.with_(controller={**base.controller, "k0": k0})) for k0 in gains]
    errors = np.array([mean_square(r, start) for r in sweep])
    slope = float(np.polyfit(np.log(gains), np.log(errors), 1)[0])
    checks.append(
        at_most(
            f"{name}.mean_square_vs_k0",
            f"the mean-square error (20) over [{start:g}, {stop:g}] s shrinks as k0 grows (k0 = "
            f"{', '.join(f'{k:g}' for k in gains)}: {', '.join(f'{x:.2g}' for x in errors)} rad²): the slope of "
            "log(mean square) against log k0 (the bound's γ²/k0² term falls like k0⁻²)",
            slope,
            0.0,
            "the sign: (20) bounds the error by α0(γ²/k0² + ρ) + β0/(t2 − t1), decreasing in k0",
        )
    )
    checks.append(
        at_most(
            f"{name}.sampled_data_condition",
            "the sweep stays where the sampled loop is stable: max h(K_D + m²)/λ_min(D) over the runs",
            max(sampled_gain(r) for r in sweep),
            2.0,
            "explicit Euler on ṡ = −D⁻¹(K_D + m²)s is stable below 2",
        )
    )

    # e → 0 without disturbances (ρ = γ = 0), and the counter-example M < ‖θ*‖/2: σ = σ0 near θ*, a set-point error
    sigma0 = 0.05
    still = base.with_(unmodeled={}, trajectory=set_point(SET_POINT), q0=SET_POINT_Q0, stop_time=30.0)
    still = still.with_(controller={**still.controller, "sigma0": sigma0})
    good = run_loop(ctx, still)
    e_good, left_good = settled(good.t, good.e, 2.0)
    checks.append(
        close(
            f"{name}.set_point_converges",
            "e → 0 when θ* is constant and M ≥ ‖θ*‖ (Theorem 1, ρ = γ = 0; set point, M = 1.2‖θ*‖): max |e_i(T)|",
            float(np.max(np.abs(e_good))),
            0.0,
            float(np.max(left_good)),
            settling_why(2.0),
        )
    )
    small_m = still.with_(controller={**still.controller, "M_bound": theta_bound(0.3)})
    bad = run_loop(ctx, small_m)
    e_bad, left_bad = settled(bad.t, bad.e, 2.0)
    e_pred, theta_pred = leakage_equilibrium(small_m, sigma0)
    figure_path, figure_name = ctx.figure("manipulator_sigma.png")
    checks.append(
        close(
            f"{name}.small_M_counter",
            f"counter-example M = 0.3‖θ*‖ < ‖θ*‖ (‖θ̂‖ = {np.linalg.norm(theta_pred):.3g} ≥ 2M at rest, so σ = σ0): "
            "e settles at the equilibrium of (16)–(19), φ(q) = Yθ̂ − (K_D + m²)Λe, θ̂ = −YᵀΛe/σ0: e1(T)",
            float(e_bad[0]),
            float(e_pred[0]),
            float(left_bad[0]),
            settling_why(2.0),
            unit="rad",
            figure=figure_name,
        )
    )
    checks.append(
        close(
            f"{name}.small_M_counter_e2",
            "the same, e2(T)",
            float(e_bad[1]),
            float(e_pred[1]),
            float(left_bad[1]),
            settling_why(2.0),
            unit="rad",
            figure=figure_name,
        )
    )
    if figure_path is not None:
        _sigma_figure(figure_path, run, budget, gains, errors, good, bad, e_pred)
    return checks


def _sigma_figure(path, run: Run, budget: Budget, gains, errors, good: Run, bad: Run, e_pred) -> None:
    fig, ax = figure_axes(1, 3, (15, 4.5))
    rate = robust_rate(run, PAYLOAD.theta())
    every = max(1, len(run.t) // 60)
    a = ax[0, 0]
    a.plot(run.t[1:], run.V[1] + cumulative_integral(run.t[1:], rate[1:]), "k-", label="V(t1) + ∫V̇ (Eq. 22)")
    a.plot(run.t[::every], run.V[::every], "o", ms=4, mfc="none", label="V of the controller (co-simulation)")
    a.set(xlabel="t [s]", ylabel="V [J]", title="Theorem 1: V̇ of Eq. (22), unmodeled dynamics on")
    a.legend()
    a = ax[0, 1]
    k = np.array(gains)
    a.loglog(k, errors, "o", label="co-simulation, mean of ‖e‖² over the last 10 s")
    a.loglog(k, errors[-1] * (k / k[-1]) ** -2.0, "k--", label="the bound's γ²/k0² shape (through the last point)")
    a.set_xticks(k, [f"{x:g}" for x in k])
    a.minorticks_off()
    a.set(xlabel="k0 of m = k0‖q̇ + v‖ [–]", ylabel="mean square error [rad²]", title="Eq. (20) against k0")
    a.legend(fontsize=8)
    a = ax[0, 2]
    for r, label in ((good, "M = 1.2‖θ*‖"), (bad, "M = 0.3‖θ*‖ (counter-example)")):
        a.plot(r.t[::every], r.e[::every, 0], ".", ms=3, label=f"e1, {label}")
        a.plot(r.t[::every], r.e[::every, 1], ".", ms=3, label=f"e2, {label}")
    a.axhline(e_pred[0], color="k", ls="--", lw=0.8, label="predicted e1, e2 at rest (σ = σ0)")
    a.axhline(e_pred[1], color="k", ls="--", lw=0.8)
    a.axhline(0.0, color="k", lw=0.8, label="e = 0 (Theorem 1)")
    a.set(xlabel="t [s]", ylabel="e [rad]", title="set point, no disturbance")
    a.set_ylim(-0.15, 0.15)
    a.legend(fontsize=8)
    _save(fig, path)


# ---------------------------------------------------------------------------------------------------------------
# σ-modification with time-varying parameters: Theorem 1 in its own setting (Eqs. 8, 12, 16–25)

TV_ROBOT = "planar2_sine"
TV_PLANT = f"{TV_ROBOT}/fmi2/{TV_ROBOT}_plant.fmu"
TV_K0 = (0.5, 1.0, 2.0, 4.0)


@dataclass(frozen=True)
class VaryingPayload:
    """The two-link arm whose link-2 mass varies as M2(t) = offset + amplitude sin(ω t) (the robot file's
    ``varies``).  D and θ* are affine in M2: D(q, t) = D(q)|_{M2=0} + M2(t) D_M(q), θ*(t) = θ*|_{M2=0} + M2(t) θ_M,
    with D_M, θ_M those of a unit point mass on link 2 (Eq. 12 is Ṁ2 D_M)."""

    arm: Arm  # every other parameter (its M2: the offset)
    amplitude: float
    omega: float

    def mass(self, t: np.ndarray) -> np.ndarray:
        return self.arm.M2 + self.amplitude * np.sin(self.omega * t)

    def mass_rate(self, t: np.ndarray) -> np.ndarray:
        return self.amplitude * self.omega * np.cos(self.omega * t)

    def unit(self) -> Arm:
        """∂(D, θ*)/∂M2: a unit mass on link 2, nothing else."""
        return replace(self.arm, M1=0.0, M2=1.0, I1=0.0, I2=0.0)

    def inertia(self, q: np.ndarray, t: np.ndarray) -> np.ndarray:
        return inertia(replace(self.arm, M2=0.0), q) + self.mass(t)[:, None, None] * inertia(self.unit(), q)

    def inertia_rate_q(self, q: np.ndarray, qd: np.ndarray, t: np.ndarray) -> np.ndarray:
        """(∂D/∂q) q̇ at fixed t."""
        return self.mass(t)[:, None, None] * inertia_rate(self.unit(), q, qd)

    def inertia_rate_t(self, q: np.ndarray, t: np.ndarray) -> np.ndarray:
        """∂D/∂t (Eq. 12) = Ṁ2 D_M(q)."""
        return self.mass_rate(t)[:, None, None] * inertia(self.unit(), q)

    def theta(self, t: np.ndarray) -> np.ndarray:
        return replace(self.arm, M2=0.0).theta() + self.mass(t)[:, None] * self.unit().theta()

    def theta_rate(self, t: np.ndarray) -> np.ndarray:
        return self.mass_rate(t)[:, None] * self.unit().theta()

    def sup_theta(self) -> float:
        """sup_t ‖θ*(t)‖ over a period (ρ0 of A1)."""
        t = np.linspace(0.0, 2 * np.pi / self.omega, 2001)
        return float(np.max(np.linalg.norm(self.theta(t), axis=1)))

    def rho(self) -> np.ndarray:
        """ρ_i = sup |θ̇*_i| (the paper's notation after Eq. 12)."""
        return np.abs(self.amplitude * self.omega * self.unit().theta())

    def gamma_paper(self) -> float:
        """The paper's γ after Eq. (12): (ρ1² + ρ2² + 4ρ3² + 6ρ4² + ρ5² + 4ρ6²)^{1/2}."""
        r = self.rho()
        return float(np.sqrt(r[0] ** 2 + r[1] ** 2 + 4 * r[2] ** 2 + 6 * r[3] ** 2 + r[4] ** 2 + 4 * r[5] ** 2))

    def gamma_triangle(self) -> float:
        """A bound of ‖∂D/∂t‖ by the triangle inequality over the θ_i of Eq. (12): Σ ρ_i ‖∂D/∂θ_i‖_F with
        ‖∂D/∂θ_i‖_F = 1, 1, 2, √6 (|cos q2| ≤ 1), 1, 2 — the paper's weights, not squared under one root."""
        r = self.rho()
        return float(r[0] + r[1] + 2 * r[2] + np.sqrt(6.0) * r[3] + r[4] + 2 * r[5])

    def sup_rate_norm(self) -> float:
        """sup over q2 and t of ‖∂D/∂t‖₂ (closed form on a grid of q2)."""
        q = np.column_stack([np.zeros(721), np.linspace(-np.pi, np.pi, 721)])
        return float(np.max(np.linalg.norm(inertia(self.unit(), q), ord=2, axis=(1, 2)))) * abs(
            self.amplitude * self.omega
        )


def varying_payload(ctx: Context) -> VaryingPayload:
    """The time profile of ``planar2_sine`` read from its robot file (``ctx.robots``): only M2 may vary, as a sine."""
    import yaml

    path = ctx.robots / f"{TV_ROBOT}.yaml"
    params = yaml.safe_load(path.read_text(encoding="utf-8"))["parameters"]
    varying = sorted(k for k, v in params.items() if isinstance(v, dict) and "varies" in v)
    if varying != ["M2"] or params["M2"]["varies"].get("kind") != "sine":
        raise ValueError(f"{path}: parameters: expected only M2 varying, as a sine; got {varying}")
    fields = set(Arm.__dataclass_fields__)
    values = {k: float(v["value"]) for k, v in params.items() if k in fields}
    varies = params["M2"]["varies"]
    arm = Arm(**{**values, "M2": float(varies["offset"])})
    return VaryingPayload(arm, float(varies["amplitude"]), float(varies["omega"]))


def sigma_switching(theta_hat: np.ndarray, M: float, sigma0: float) -> np.ndarray:
    """σ of Eq. (19) (ERRATA): 0 for ‖θ̂‖ < M, σ0(‖θ̂‖/M − 1) up to 2M, σ0 beyond."""
    norm = np.linalg.norm(theta_hat, axis=1)
    return np.where(norm < M, 0.0, np.where(norm < 2 * M, sigma0 * (norm / M - 1.0), sigma0))


@dataclass(frozen=True)
class VaryingRates:
    """V̇ at the samples t_k⁺ (torque u_k just applied), k = 1 … K−2, of V = ½(sᵀD(q, t)s + θ̃ᵀΓθ̃), θ̃ = θ̂ − θ*(t)."""

    t: np.ndarray
    measured: np.ndarray  # from the plant's records: sᵀDṡ + ½sᵀ(∂D/∂q q̇ + ∂D/∂t)s + θ̃ᵀΓ(θ̂̇ − θ̇*)
    proof: np.ndarray  # the first line of Eq. (22)
    square: np.ndarray  # −m²sᵀs − ½sᵀ(∂D/∂t)(q̇ + v): what the completed square of Eq. (22) bounds
    rest: np.ndarray  # sᵀK_Ds + σθ̃ᵀθ̂ + θ̃ᵀΓθ̇*: the other terms, so that V̇ = square − rest
    rate_norm: np.ndarray  # ‖∂D/∂t‖₂ along the run
    scale: float  # the largest term of the proof's V̇


def varying_rates(run: Run, payload: VaryingPayload) -> VaryingRates:
    """V̇ two ways at t_k⁺: from the plant (q̈⁺ = q̈⁻ + D⁻¹(u_k − u_{k−1}), the recorded q̈ being the left limit) and the
    update law θ̂̇ = −Γ⁻¹(Yᵀs + σθ̂) (Eq. 18, σ of Eq. 19 from θ̂), against the proof's first line of Eq. (22),
    −sᵀK_Ds − m²sᵀs − ½sᵀ(∂D/∂t)(q̇ + v) − σθ̃ᵀθ̂ − θ̃ᵀΓθ̇*, with m = k0‖q̇ + v‖ (Eq. 17, f = 1)."""
    loop, k = run.loop, slice(1, -1)
    t, q, qd, s = run.t[k], run.q[k], run.qd[k], run.s[k]
    D = payload.inertia(run.q, run.t)[k]
    v, vd = (x[k] for x in run.v())
    qdd = run.qdd[k] + np.linalg.solve(D, np.diff(run.tau, axis=0)[:-1, :, None])[..., 0]
    gamma, kd = loop.gain("Gamma", N_THETA), loop.gain("KD")
    theta_hat = run.theta_hat[k]
    tilde, theta_rate = theta_hat - payload.theta(t), payload.theta_rate(t)
    sigma = sigma_switching(theta_hat, loop.controller["M_bound"], loop.controller["sigma0"])
    drive = np.einsum("kij,ki->kj", regressor(q, qd, v, vd), s)  # Yᵀ s
    update = -(drive + sigma[:, None] * theta_hat) / gamma
    dDdt = payload.inertia_rate_t(q, t)
    measured = (
        np.einsum("ki,kij,kj->k", s, D, qdd - vd)
        + 0.5 * quadratic(s, payload.inertia_rate_q(q, qd, t) + dDdt)
        + np.sum(tilde * gamma * (update - theta_rate), axis=1)
    )
    m = loop.controller["k0"] * np.linalg.norm(qd + v, axis=1)
    square = -(m**2) * np.sum(s * s, axis=1) - 0.5 * np.einsum("ki,kij,kj->k", s, dDdt, qd + v)
    leak = sigma * np.sum(tilde * theta_hat, axis=1)
    drift = np.sum(tilde * gamma * theta_rate, axis=1)
    dissipation = quadratic(s, kd)
    terms = np.abs(np.column_stack([dissipation, square, leak, drift]))
    return VaryingRates(
        t,
        measured,
        -dissipation + square - leak - drift,
        square,
        dissipation + leak + drift,
        np.linalg.norm(dDdt, ord=2, axis=(1, 2)),
        float(terms.max()),
    )


def varying_loop(payload: VaryingPayload, k0: float, stop: float) -> Loop:
    """Eq. (16) on the plant of ``planar2_sine`` (M2 from its profile, fixed in the FMU), from three times the
    unloaded arm's θ (‖θ̂(0)‖ > M: σ starts active) with unequal Γ; M = 1.2 sup‖θ*(t)‖ (the theorem needs
    M ≥ sup‖θ*‖)."""
    loop = adaptive_loop(
        "robust_sigma",
        stop,
        k0=k0,
        M_bound=1.2 * payload.sup_theta(),
        sigma0=1.0,
        **per_joint("theta_hat0", 3 * UNLOADED.theta()),
    )
    return loop.with_(plant=payload.arm, model=payload.arm, plant_fmu=TV_PLANT, fixed=("M2",))


def sigma_varying_checks(ctx: Context) -> list[Check]:
    """Theorem 1 with θ*(t), ∂D/∂t ≠ 0: the first line of Eq. (22) along the run, the completed square behind
    Eq. (24) with a valid γ, the paper's γ as a counter-example, σθ̃ᵀθ̂ ≥ 0, and the mean-square error (20) against
    k0."""
    name = "manipulator.sigma_varying"
    stop, start = 20.0, 10.0
    payload = varying_payload(ctx)
    runs = {k0: run_loop(ctx, varying_loop(payload, k0, stop)) for k0 in TV_K0}
    run = runs[1.0]
    rates = varying_rates(run, payload)
    g_paper, g_tri, sup_rate = payload.gamma_paper(), payload.gamma_triangle(), payload.sup_rate_norm()
    k0 = run.loop.controller["k0"]
    checks = [
        at_least(
            f"{name}.M_covers_theta",
            "the theorem's M ≥ sup‖θ*(t)‖ (Eq. 19; ρ0 of A1 over a period of M2(t))",
            run.loop.controller["M_bound"],
            payload.sup_theta(),
            "a comparison",
        ),
        close(
            f"{name}.lyapunov_rate",
            "V̇ of V = ½(sᵀD(q,t)s + θ̃ᵀΓθ̃), θ̃ = θ̂ − θ*(t), from the plant's q̈ and D(q, t), ∂D/∂t of Eq. (12), "
            "equals the first line of Eq. (22), −sᵀK_Ds − m²sᵀs − ½sᵀ(∂D/∂t)(q̇+v) − σθ̃ᵀθ̂ − θ̃ᵀΓθ̇*: max "
            "difference at t_k⁺ relative to its largest term",
            float(np.max(np.abs(rates.measured - rates.proof)) / rates.scale),
            0.0,
            1e-8,
            "round-off of the closed forms and of the solve with D (condition number about 20)",
        ),
        at_most(
            f"{name}.A2_bound",
            f"(A2) ‖∂D/∂t‖ ≤ γ f(q), f = 1, with γ = Σ ρ_i ‖∂D/∂θ_i‖ = {g_tri:.4g} (triangle inequality over Eq. 12): "
            "max ‖∂D/∂t‖₂ / γ along the run",
            float(np.max(rates.rate_norm)) / g_tri,
            1.0,
            "an inequality",
        ),
        at_least(
            f"{name}.paper_gamma_counter",
            f"counter-example: the paper's γ = (ρ1² + ρ2² + 4ρ3² + 6ρ4² + ρ5² + 4ρ6²)^½ = {g_paper:.4g} (after "
            f"Eq. 12) is not a bound when several θ_i vary together (M2 moves θ2, θ3, θ4): sup ‖∂D/∂t‖₂ = "
            f"{sup_rate:.4g} in closed form; max ‖∂D/∂t‖₂ / γ along the run",
            float(np.max(rates.rate_norm)) / g_paper,
            1.0,
            "an inequality: the root of a sum of squares drops the cross terms of (Σ c_i θ̇_i)²",
        ),
        at_most(
            f"{name}.rate_bound",
            f"the completed square of Eq. (22), the step to Eq. (24): V̇ + sᵀK_Ds + σθ̃ᵀθ̂ + θ̃ᵀΓθ̇* ≤ γ²/(16k0²) "
            f"(k0 = {k0:g}, γ = {g_tri:.4g}), V̇ read off the plant (not the law): its maximum along the run",
            float(np.max(rates.measured + rates.rest)),
            g_tri**2 / (16 * k0**2),
            "an inequality (Cauchy–Schwarz with ‖∂D/∂t‖ ≤ γ, then −x² + γx/(2k0) ≤ γ²/(16k0²)), plus round-off",
            tolerance=1e-8 * rates.scale,
        ),
    ]
    sigma = sigma_switching(run.theta_hat, run.loop.controller["M_bound"], run.loop.controller["sigma0"])
    leak = sigma * np.sum((run.theta_hat - payload.theta(run.t)) * run.theta_hat, axis=1)
    active = sigma > 0
    checks.append(
        at_least(
            f"{name}.sigma_term",
            "σ(t) θ̃ᵀθ̂ ≥ 0 with θ*(t) varying, since M ≥ sup‖θ*‖ (Eqs. 19, 23): its minimum over the "
            f"{active.sum() * run.h:.2g} s where σ > 0",
            float(np.min(leak[active])) if active.any() else float("nan"),
            0.0,
            "an inequality: σ = 0 inside ‖θ̂‖ < M, and ‖θ̂‖ ≥ M ≥ ‖θ*‖ gives θ̃ᵀθ̂ ≥ ‖θ̂‖(‖θ̂‖ − ‖θ*‖) ≥ 0",
        )
    )
    errors = np.array([mean_square(runs[k], start) for k in TV_K0])
    slope = float(np.polyfit(np.log(TV_K0), np.log(errors), 1)[0])
    figure_path, figure_name = ctx.figure("manipulator_sigma_varying.png")
    checks.append(
        at_most(
            f"{name}.mean_square_vs_k0",
            f"the mean-square error (20) over [{start:g}, {stop:g}] s with θ*(t) varying shrinks as k0 grows (k0 = "
            f"{', '.join(f'{k:g}' for k in TV_K0)}: {', '.join(f'{x:.2g}' for x in errors)} rad²): the slope of "
            "log(mean square) against log k0",
            slope,
            0.0,
            "the sign: (20) bounds the error by α0(γ²/k0² + ρ) + β0/(t2 − t1), decreasing in k0",
            figure=figure_name,
        )
    )
    checks.append(
        at_most(
            f"{name}.sampled_data_condition",
            "the sweep stays where the sampled loop is stable: max h(K_D + m²)/λ_min(D(q, t)) over the runs",
            max(
                float(
                    np.max(
                        r.h * (np.max(r.loop.gain("KD")) + r.m**2) / np.linalg.eigvalsh(payload.inertia(r.q, r.t))[:, 0]
                    )
                )
                for r in runs.values()
            ),
            2.0,
            "explicit Euler on ṡ = −D⁻¹(K_D + m²)s is stable below 2",
        )
    )
    if figure_path is not None:
        _sigma_varying_figure(figure_path, rates, g_paper, g_tri, k0, errors)
    return [replace(c, figure=figure_name) for c in checks]


def _sigma_varying_figure(path, rates: VaryingRates, g_paper: float, g_tri: float, k0: float, errors) -> None:
    fig, axes = figure_axes(1, 3, (15, 4.5))
    ax = axes[0]
    a = ax[0]
    a.plot(rates.t, rates.rate_norm, lw=0.8, label="‖∂D/∂t‖₂ along the run (Eq. 12)")
    a.axhline(g_tri, color="k", ls="-", lw=1, label=f"γ, triangle inequality = {g_tri:.3g}")
    a.axhline(g_paper, color="r", ls="--", lw=1, label=f"the paper's γ = {g_paper:.3g}")
    a.set(xlabel="t [s]", ylabel="‖∂D/∂t‖ [kg·m²/s]", title="(A2): ∂D/∂t against γ")
    a.legend(fontsize=8)
    a = ax[1]
    a.plot(rates.t, rates.measured + rates.rest, lw=0.8, label="V̇ + sᵀK_Ds + σθ̃ᵀθ̂ + θ̃ᵀΓθ̇*, V̇ from the plant")
    a.axhline(g_tri**2 / (16 * k0**2), color="k", lw=1, label=f"γ²/(16k0²), k0 = {k0:g}")
    a.set(xlabel="t [s]", ylabel="[W]", title="the completed square of Eq. (22)")
    a.legend(fontsize=8)
    a = ax[2]
    a.loglog(TV_K0, errors, "o", label="co-simulation, mean of ‖e‖² over the last 10 s")
    a.set(xlabel="k0 of m = k0‖q̇ + v‖ [–]", ylabel="mean square error [rad²]", title="Eq. (20) against k0")
    a.set_xticks(TV_K0, [f"{k:g}" for k in TV_K0])
    a.set_xticks([], minor=True)
    a.legend(fontsize=8)
    _save(fig, path)


# ---------------------------------------------------------------------------------------------------------------
# The robust laws in a scalar case with a closed form (Eqs. 27–30, 41): one link about a vertical axis

SCALAR_ROBOT = "rotor1"
SCALAR_GAINS = {"Lambda[1]": 5.0, "KD[1]": 10.0, "k10": 1.0, "k20": 1.0, "M_bound": 10.0, "sigma0": 0.1}
SCALAR_LAYER = 50.0  # δ_j: wide enough that |s m_j| < δ_j throughout (the linear branch of Eqs. 30, 41)
SCALAR_E0 = 0.2  # rad: q(0), at rest; the set point is q_d = 0
SCALAR_T1 = (
    0.1  # s: s(t1) ≈ 0.12 s(0); later e (rate Λ) outlives s (rate c/J) and the held −JΛė term dominates the miss
)
SCALAR_LAWS = {
    "robust_unmodeled_eq27": {"lambda3[1]": 0.5, "delta3[1]": SCALAR_LAYER},
    "robust_unmodeled_eq41": {
        **{f"lambda{j}[1]": 0.5 for j in (1, 2, 3)},
        **{f"delta{j}[1]": SCALAR_LAYER for j in (1, 2, 3)},
    },
}


def scalar_fmu(kind: str) -> str:
    return f"{SCALAR_ROBOT}/fmi2/{SCALAR_ROBOT}_{kind}.fmu"


def scalar_inertia(ctx: Context) -> tuple[float, np.ndarray]:
    """(J = mass lc² + I, θ* = (mass lc², I)) of the one-link robot, read from its robot file (``ctx.robots``)."""
    import yaml

    path = ctx.robots / f"{SCALAR_ROBOT}.yaml"
    params = yaml.safe_load(path.read_text(encoding="utf-8"))["parameters"]
    mass, lc, inertia_ = (float(params[k]["value"]) for k in ("mass", "lc", "I"))
    return mass * lc**2 + inertia_, np.array([mass * lc**2, inertia_])


def scalar_run(ctx: Context, law: str, step: float) -> Result:
    """The law at the set point q_d = 0 from q(0) = SCALAR_E0 at rest, θ̂(0) = θ* with Γ = 10⁹ (θ̂ stays put:
    θ̃ ≈ 0), no unmodeled dynamics, ‖θ̂‖ < M (σ = 0)."""
    _, theta_star = scalar_inertia(ctx)
    controller = {
        **SCALAR_GAINS,
        **SCALAR_LAWS[law],
        **per_joint("theta_hat0", theta_star),
        **per_joint("Gamma", [1e9, 1e9]),
    }
    components = {
        "trajectory": {"fmu": scalar_fmu("trajectory_sine"), "parameters": {"amplitude[1]": 0.0, "offset[1]": 0.0}},
        "controller": {"fmu": scalar_fmu(law), "parameters": controller},
        "plant": {"fmu": scalar_fmu("plant"), "parameters": {"q0[1]": SCALAR_E0}},
    }
    connections = [[f"trajectory.{v}[1]", f"controller.{v}[1]"] for v in ("q_d", "qd_d", "qdd_d")]
    connections += [[f"plant.{v}[1]", f"controller.{v}[1]"] for v in ("q", "qd")] + [
        ["controller.tau[1]", "plant.tau[1]"]
    ]
    record = ["controller.s[1]", "controller.m", "controller.tau[1]", "plant.qd[1]"]
    return simulate(ctx, f"{SCALAR_ROBOT}_{law}", components, connections, step, SCALAR_T1, record=record)


def scalar_damping(law: str, qd: np.ndarray, m3: np.ndarray) -> np.ndarray:
    """c(t) of J ṡ = −c s, the paper's law at a set point with θ̂ = θ*: K_D + m1² + m2² + λ3 m3²/δ3 for Eq. (27)
    (φ1,2 = m s, φ3 of Eq. 30 in its linear branch), K_D + Σ λ_j m_j²/δ_j for Eq. (41); m1 = k10 √n |q̇|,
    m2 = k20 √n (n = 1), m3 = ‖u_t‖∞ (Eq. 28)."""
    g, c = SCALAR_LAWS[law], SCALAR_GAINS["KD[1]"]
    m = (SCALAR_GAINS["k10"] * np.abs(qd), SCALAR_GAINS["k20"] + 0 * qd, m3)
    if law == "robust_unmodeled_eq27":
        return c + m[0] ** 2 + m[1] ** 2 + g["lambda3[1]"] * m[2] ** 2 / g["delta3[1]"]
    return c + sum(g[f"lambda{j}[1]"] * m[j - 1] ** 2 / g[f"delta{j}[1]"] for j in (1, 2, 3))


def scalar_checks(ctx: Context) -> list[Check]:
    """s(t1) = s(0) exp(−∫ c/J dt) (the closed form of J ṡ = −c s) for Eqs. (27) and (41), from runs at h and h/2:
    the miss of the closed form is the held torque's O(h), and its Richardson limit must vanish."""
    J, _ = scalar_inertia(ctx)
    checks = []
    for law in SCALAR_LAWS:
        eq = law.rsplit("_eq", 1)[1]
        name = f"manipulator.scalar.eq{eq}"
        misses, layer = [], 0.0
        for h in (1e-3, 5e-4):
            r = scalar_run(ctx, law, h)
            s, m3, qd = r["controller.s[1]"], r["controller.m"], r["plant.qd[1]"]
            c = scalar_damping(law, qd, m3)
            exponent = -float(np.trapezoid(c, r.time)) / J
            misses.append(float(np.log(s[-1] / s[0])) - exponent)
            m = np.column_stack([SCALAR_GAINS["k10"] * np.abs(qd), SCALAR_GAINS["k20"] + 0 * qd, m3])
            layer = max(layer, float(np.max(np.abs(s[:, None] * m))) / SCALAR_LAYER)
            if h == 1e-3:
                first_exponent, sup_u = exponent, np.maximum.accumulate(np.abs(r["controller.tau[1]"]))
                sup_error = float(np.max(np.abs(m3[1:] - sup_u[:-1]))) / float(sup_u.max())
        limit = 2 * misses[1] - misses[0]
        checks += [
            at_most(
                f"{name}.linear_branch",
                f"Eq. ({eq}) stays in the linear branch of its saturations: max |s m_j| / δ_j < 1",
                layer,
                1.0,
                "a precondition of the closed form",
            ),
            close(
                f"{name}.m3_is_sup_u",
                "m3(t_k) = ‖u_t‖∞ = max_{j<k} |u_j| (Eq. 28, strictly causal): max difference relative to max |u|",
                sup_error,
                0.0,
                1e-12,
                "rounding",
            ),
            close(
                f"{name}.closed_form",
                f"J ṡ = −c s with c of Eq. ({eq}) at the set point, θ̂ = θ*: ln(s(t1)/s(0)) = −∫₀^t1 c/J dt "
                f"(t1 = {SCALAR_T1:g} s, J = {J:g} kg·m², exponent {first_exponent:.4g}): the Richardson limit of "
                f"the misses at h = 1 ms, 0.5 ms ({misses[0]:.3g}, {misses[1]:.3g})",
                limit,
                0.0,
                abs(misses[0]) / 2,
                "the held torque makes the miss O(h): extrapolated away, an O(h²) remainder is at most half of it",
            ),
            close(
                f"{name}.miss_order",
                "the miss of the closed form is the sampling's: it halves with the step",
                misses[1] / misses[0],
                0.5,
                0.15,
                "ratio 1/2 + O(h) for a first-order miss",
            ),
        ]
    return checks


# ---------------------------------------------------------------------------------------------------------------
# Unmodeled dynamics, Theorem 2 (Eqs. 27–40)


def actuator_lag_torque(run: Run) -> np.ndarray:
    """H3[u] = h3 (x3 − u) of the plant just after every sample, x3 the first-order lag of the held torque computed
    exactly (x3_{k+1} = a x3_k + (1 − a) u_k, a = e^{−h/T}) from x3(0) = tau_applied(0) (the plant starts its lag
    at the torque it is initialised with, and H1 on q̇(0) = 0 adds nothing)."""
    h3, lag = run.loop.plant_value("h3_gain"), run.loop.plant_value("h3_time_constant")
    a = np.exp(-run.h / lag)
    x3 = np.empty_like(run.tau)
    x3[0] = run.applied[0]
    for k in range(len(run.t) - 1):
        x3[k + 1] = a * x3[k] + (1 - a) * run.tau[k]
    return h3 * (x3 - run.tau)


def theorem2_chain_checks(name: str, run: Run, theta_star: np.ndarray, mu: float) -> list[Check]:
    """The inequality steps of Theorem 2's proof along a run with H1 = H2 = 0 and the lag H3 (so that (A3) holds
    with γ1, γ2 -> 0 and (A4) with μ): sᵀH3[u] ≤ Σ m3 μ_i|s_i| (A4, in Eq. 34), the bound (35), and V(t) − V(t1)
    against the integrals of the second line of (34) (σθ̃ᵀθ̂ ≥ 0 dropped) and of (37), V being the controller's
    (its model is the plant)."""
    loop, s, m3 = run.loop, run.s, run.m
    lam, delta, kd = loop.gain("lambda3"), loop.gain("delta3"), loop.gain("KD")
    root_n = np.sqrt(N_JOINTS)
    m12 = (loop.controller["k10"] * root_n * np.linalg.norm(run.qd, axis=1)) ** 2 + (
        loop.controller["k20"] * root_n
    ) ** 2
    phi3 = saturation(s * m3[:, None], lam, delta)
    lag = unmodeled_after(run)  # H3[u] at t_k⁺ (NaN at k = 0)
    k = slice(1, None)
    mu_step = np.sum(s * lag, axis=1)[k] - m3[k] * np.sum(mu * np.abs(s[k]), axis=1)
    eq35 = m3[:, None] * (np.abs(s) * lam - s * phi3)
    second_line = (
        -quadratic(s, kd)
        - m12 * np.sum(s * s, axis=1)
        - m3 * np.sum((lam - mu) * np.abs(s), axis=1)
        + np.sum(eq35, axis=1)
    )
    eq37 = -quadratic(s, kd) + 2 * float(np.sum(lam * delta))
    tol = float(np.sum(run.h * np.abs(hold_jumps(run, theta_star)[1:])))

    def excess(rate: np.ndarray) -> float:
        """max over t of V(t) − V(t1) − ∫_{t1}^t rate dt (t1 the first sample with H3[u] recorded)."""
        return float(np.max(run.V[1:] - run.V[1] - cumulative_integral(run.t[1:], rate[1:])))

    why = (
        f"an inequality; the held torque makes V̇ between samples differ from its value at t_k⁺: Σ h|J_k| = {tol:.2g} "
        "over the run"
    )
    return [
        at_most(
            f"{name}.mu_step",
            f"the (A4) step in Eq. (34): sᵀH3[u] ≤ m3 Σ μ_i|s_i| (μ = {mu:g}, H3[u] from the plant's tau_applied): "
            "max of the difference over the samples",
            float(np.max(mu_step)),
            0.0,
            "an inequality; H3[u] at t_k⁺ from the recorded torques, exact",
            "W",
        ),
        at_most(
            f"{name}.eq35",
            f"Eq. (35): m3(|s_i|λ_i − s_iφ3i) ≤ 2λ_iδ_i (λ3 = {lam.max():g}, δ3 = {delta.max():g}), φ3 of Eq. (30) "
            "at the recorded s, m3: max over samples and joints of its ratio to 2λ_iδ_i",
            float(np.max(eq35 / (2 * lam * delta))),
            1.0,
            "an inequality (the linear branch peaks at λδ/4)",
        ),
        at_most(
            f"{name}.eq34_second_line",
            "V(t) − V(t1) ≤ ∫ (−sᵀK_Ds − (m1² + m2²)sᵀs − m3 Σ(λ_i − μ_i)|s_i| + m3 Σ(|s_i|λ_i − s_iφ3i)) dt "
            "(Eq. 34 with H1 = H2 = 0, σθ̃ᵀθ̂ ≥ 0 dropped): the largest excess over the run",
            excess(second_line),
            0.0,
            why,
            "J",
            tolerance=tol,
        ),
        at_most(
            f"{name}.eq37",
            "V(t) − V(t1) ≤ ∫ (−sᵀK_Ds + 2 Σ λ_iδ_i) dt (Eq. 37 with γ1 = γ2 = 0): the largest excess over the run",
            excess(eq37),
            0.0,
            why,
            "J",
            tolerance=tol,
        ),
    ]


def unmodeled_checks(ctx: Context) -> list[Check]:
    """Theorem 2 with φ3 of Eq. (30): V̇ of Eq. (34) along the run, (A4) with μ = 2 h3 ≤ λ3, ‖u‖∞ of Eq. (36),
    the mean-square error (33) against δ (and the sampled-data counter-example), e → 0 without the unmodeled
    dynamics (39), the fixed σ0 of Eq. (40)."""
    name = "manipulator.unmodeled"
    stop, start, step = 20.0, 10.0, 5e-4
    theta_star = PAYLOAD.theta()
    lam3 = np.array([0.5, 0.5])
    law = dict(k10=1.0, k20=1.0, M_bound=theta_bound(1.2), sigma0=1.0, **per_joint("lambda3", lam3))
    base = robust_loop("robust_unmodeled_eq27", stop, **law, **per_joint("delta3", [5.0, 5.0])).with_(step=step)
    run = run_loop(ctx, base)
    checks = []
    budget = lyapunov_budget(run, robust_rate(run, theta_star), theta_star, start=1)
    checks.append(
        close(
            f"{name}.lyapunov_increment",
            "V(T) − V(t1) = ∫(−sᵀK_Ds − (m1² + m2²)sᵀs − m3sᵀφ3 − σθ̃ᵀθ̂ + sᵀ(H1[q̇] + H3[u])) dt (Eq. 34, first "
            "line; φ3 of Eq. 30 from the recorded s and m3), θ̂(0) = 2 θ of the unloaded arm, Γ unequal",
            budget.change,
            budget.predicted,
            budget.tolerance,
            f"the torque and Y, s are held over h = {run.h:g} s: Σ h|J_k| (the hold explains "
            f"{budget.hold_estimate:.2g} of the defect)",
        )
    )
    leak = run.sigma * np.sum((run.theta_hat - theta_star) * run.theta_hat, axis=1)
    active = run.sigma > 0
    checks.append(
        at_least(
            f"{name}.sigma_term",
            f"σθ̃ᵀθ̂ ≥ 0 (used for Eq. 37; M = 1.2‖θ*‖): its minimum over the {active.sum() * run.h:.2g} s where σ > 0",
            float(np.min(leak[active])) if active.any() else float("nan"),
            0.0,
            "an inequality (‖θ̂‖ ≥ M ≥ ‖θ*‖ where σ > 0)",
        )
    )
    mu = 2 * base.plant_value("h3_gain")
    m3_after = np.concatenate([run.m[1:], [np.nan]])  # ‖u_t‖∞ on [t_k, t_k+1): the sup of u_0 … u_k
    ratio = np.abs(actuator_lag_torque(run))[:-1] / m3_after[:-1, None]
    checks.append(
        at_most(
            f"{name}.mu",
            f"(A4): |H3^i[u](t)| ≤ μ ‖u_t‖∞ with μ = 2 h3 = {mu:g} ≤ λ3 = {lam3.max():g} (the L∞ gain of "
            "−h3 Ts/(1 + Ts): the L1 norm of its impulse response): max |H3[u]| / m3 over the run",
            float(np.max(ratio)),
            mu,
            "an inequality; H3[u] from the recorded torque, its lag computed exactly",
        )
    )
    checks.append(u_bounded_check(name, "Eq. 36 with φ3 of Eq. 30", run))
    # the proof's inequality chain (34) -> (37), on a run that meets (A3): H1 = H2 = 0 (γ1, γ2 -> 0), H3 on
    lag_only = {k: v for k, v in UNMODELED.items() if k.startswith("h3_")}
    checks += theorem2_chain_checks(f"{name}.chain", run_loop(ctx, base.with_(unmodeled=lag_only)), theta_star, mu)

    # the mean-square error (33) against δ, inside the sampled-data condition, and the counter-example below it
    deltas = (2.5, 5.0, 10.0, 20.0, 40.0)
    sweep = [
        run if d == 5.0 else run_loop(ctx, base.with_(controller={**base.controller, **per_joint("delta3", [d, d])}))
        for d in deltas
    ]
    errors = np.array([mean_square(r, start) for r in sweep])
    slope = float(np.polyfit(np.log(deltas), np.log(errors), 1)[0])
    checks.append(
        at_least(
            f"{name}.mean_square_vs_delta",
            f"the mean-square error (33) over [{start:g}, {stop:g}] s grows with δ (δ3 = "
            f"{', '.join(f'{d:g}' for d in deltas)}: {', '.join(f'{x:.2g}' for x in errors)} rad²): the slope of "
            "log(mean square) against log δ (the bound is affine in δ)",
            slope,
            0.0,
            "the sign: (33) bounds the error by α0(γ1²/k10² + γ2²/k20² + δ) + β0/(t2 − t1), increasing in δ",
        )
    )
    tiny = base.with_(controller={**base.controller, **per_joint("delta3", [0.25, 0.25])})
    chatter = run_loop(ctx, tiny)
    checks.append(
        at_least(
            f"{name}.small_delta_counter",
            "sampled-data counter-example: δ3 = 0.25 breaks the condition (h g/λ_min(D) = "
            f"{sampled_gain(chatter):.3g} > 2): φ3 chatters at the sampling rate and the mean-square error exceeds "
            "that at δ3 = 2.5, against (33)'s trend (ratio)",
            mean_square(chatter, start) / errors[0],
            1.0,
            "the discrete boundary layer is unstable; (33) holds for the continuous law",
        )
    )

    # without the unmodeled dynamics (Eq. 39): V̇ ≤ −sᵀK_Ds and e → 0
    clean = run_loop(ctx, base.with_(unmodeled={}))
    bound = error_bound_from_tail(clean, 2.0, hold_jumps(clean, theta_star))
    checks.append(
        at_most(
            f"{name}.e_to_zero_without_H",
            "H1 = H2 = H3 = 0 (Eq. 39): V̇ ≤ −sᵀK_Ds, so |e_i(T)| ≤ the bound from e(T − 2 s) and V(T − 2 s) − V(T)",
            float(np.max(np.abs(clean.e[-1]))),
            float(np.max(bound[-1])),
            "a bound (Cauchy–Schwarz); the sampling tolerance of V over the window is added to its drop",
        )
    )

    # the fixed σ0 of Eq. (40) at a set point: a steady error that grows with σ0 (the leakage equilibrium),
    # where the switching σ gives e → 0
    # (δ3 = 40: the step to the set point makes m3 large, and λ3m3²/δ3 must respect the sampled-data condition)
    still = base.with_(unmodeled={}, trajectory=set_point(SET_POINT), q0=SET_POINT_Q0, stop_time=30.0)
    still = still.with_(controller={**still.controller, **per_joint("delta3", [40.0, 40.0])})
    figure_path, figure_name = ctx.figure("manipulator_unmodeled.png")
    switching = run_loop(ctx, still.with_(controller={**still.controller, "sigma0": 0.05}))
    e_sw, left_sw = settled(switching.t, switching.e, 2.0)
    checks.append(
        close(
            f"{name}.switching_sigma_set_point",
            "switching σ (M = 1.2‖θ*‖), no unmodeled dynamics: e → 0 at a set point (Eq. 39): max |e_i(T)|",
            float(np.max(np.abs(e_sw))),
            0.0,
            float(np.max(left_sw)),
            settling_why(2.0),
        )
    )
    fixed_runs = []
    for sigma0 in (0.05, 0.1):
        fixed = still.with_(controller={**still.controller, "sigma0": sigma0, "M_bound": 1e-9})  # σ ≡ σ0
        r = run_loop(ctx, fixed)
        e_pred, _ = leakage_equilibrium(fixed, sigma0, float(r.m[-1]))
        fixed_runs.append((sigma0, r, e_pred))
        claim = (
            f"fixed σ0 = {sigma0:g} (Eq. 40, M → 0): no asymptotic tracking; e settles at the equilibrium "
            "φ(q) = Yθ̂ − (K_D + m2² + m3φ3/s)Λe, θ̂ = −YᵀΛe/σ0 (m3 the run's ‖u‖∞)"
        )
        checks += settled_checks(f"{name}.fixed_sigma0_{sigma0:g}", lambda _i, c=claim: c, r, e_pred, 2.0, figure_name)
    used = [*sweep, clean, switching, *(r for _, r, _ in fixed_runs)]
    checks.append(
        at_most(
            f"{name}.sampled_data_condition",
            "every run the predictions use is where the sampled loop is stable: max h(K_D + m1² + m2² + λ3m3²/δ3)"
            "/λ_min(D) over the δ sweep, the run without H and the set-point runs",
            max(sampled_gain(r) for r in used),
            2.0,
            "explicit Euler on ṡ = −D⁻¹ g s is stable below 2 (φ3's linear branch is a gain λ3m3²/δ3 on s)",
        )
    )
    if figure_path is not None:
        _unmodeled_figure(figure_path, run, deltas, errors, mean_square(chatter, start), switching, fixed_runs)
    return checks


def _unmodeled_figure(path, run: Run, deltas, errors, chatter_error: float, switching: Run, fixed_runs) -> None:
    fig, ax = figure_axes(1, 3, (15, 4.5))
    rate = robust_rate(run, PAYLOAD.theta())
    every = max(1, len(run.t) // 60)
    a = ax[0, 0]
    a.plot(run.t[1:], run.V[1] + cumulative_integral(run.t[1:], rate[1:]), "k-", label="V(t1) + ∫V̇ (Eq. 34)")
    a.plot(run.t[::every], run.V[::every], "o", ms=4, mfc="none", label="V of the controller (co-simulation)")
    a.set(xlabel="t [s]", ylabel="V [J]", title="Theorem 2: V̇ of Eq. (34), H1, H3 on")
    a.legend()
    a = ax[0, 1]
    d = np.array(deltas)
    a.loglog(d, errors, "o", label="co-simulation (sampled-data condition met)")
    a.loglog(d, errors[0] * d / d[0], "k--", label="the bound's δ shape (through the first point)")
    a.loglog([0.25], [chatter_error], "rx", ms=8, label="δ3 = 0.25: condition broken, chattering")
    a.set(xlabel="δ3 [N·m·rad/s]", ylabel="mean square error [rad²]", title="Eq. (33) against δ")
    a.legend(fontsize=8)
    a = ax[0, 2]
    a.plot(switching.t[::every], switching.e[::every, 0], ".", ms=3, label="e1, switching σ")
    for sigma0, r, e_pred in fixed_runs:
        a.plot(r.t[::every], r.e[::every, 0], ".", ms=3, label=f"e1, fixed σ0 = {sigma0:g}")
        a.axhline(e_pred[0], color="k", ls="--", lw=0.8)
    a.axhline(0.0, color="k", lw=0.8, label="e = 0 (Eq. 39)")
    a.plot([], [], "k--", lw=0.8, label="predicted e1 at rest (Eq. 40 case)")
    a.set(xlabel="t [s]", ylabel="e1 [rad]", title="set point, no unmodeled dynamics")
    a.legend(fontsize=8)
    _save(fig, path)


# ---------------------------------------------------------------------------------------------------------------
# Known bounds and the variable-structure limit (Eqs. 41–44)


def switching_amplitude(run: Run) -> np.ndarray:
    """w_i = Σ_j λ_ji m_j: the torque the sign terms of Eq. (44) switch per joint (samples × joints)."""
    loop = run.loop
    root_n = np.sqrt(N_JOINTS)
    m = (loop.controller["k10"] * root_n * np.linalg.norm(run.qd, axis=1), loop.controller["k20"] * root_n, run.m)
    return sum(
        loop.gain(f"lambda{j}") * np.broadcast_to(np.asarray(mj, dtype=float), run.t.shape)[:, None]
        for j, mj in enumerate(m, start=1)
    )


def chattering_band(run: Run, mask: np.ndarray) -> np.ndarray:
    """The band of s of a sampled relay: a step moves s by h D⁻¹(r − W sign s), and with the smooth torque r inside
    the switching one (|r_i| < w_i, the sliding condition of Eq. 42) a step changes s_i by at most
    2h Σ_j |(D⁻¹)_ij| w_j, so in sliding |s_i| stays below that (max over ``mask``)."""
    inverse = np.linalg.inv(inertia(run.loop.plant, run.q[mask]))
    return 2 * run.h * np.max(np.einsum("kij,kj->ki", np.abs(inverse), switching_amplitude(run)[mask]), axis=0)


def variable_structure_checks(ctx: Context) -> list[Check]:
    """Eq. (44): e → 0 up to the sampling (the band of a sampled relay, shrinking with h) with chattering; Eq. (41)
    with δ inside the sampled-data condition: no chattering; the counter-example λ3 > 1 (Eq. 31): ‖u‖ diverges."""
    name = "manipulator.variable_structure"
    stop, start = 10.0, 5.0
    lam3 = np.array([0.5, 0.5])
    # (42): λ1 ≥ γ1/k10 with γ1 = h1 = 2 and k10 = 1, λ2 ≥ γ2/k20 = 0 (no H2), μ = 2 h3 = 0.4 ≤ λ3 < 1
    gains = dict(k10=1.0, k20=1.0, **per_joint("lambda1", [2.5, 2.5]), **per_joint("lambda2", [0.5, 0.5]))
    base = robust_loop("robust_unmodeled_eq44", stop, **gains, **per_joint("lambda3", lam3))
    checks = []
    runs = {}
    for label, step in (("h", base.step), ("h/4", base.step / 4)):
        run = run_loop(ctx, base.with_(step=step))
        runs[label] = run
        window = run.window(start)
        band = chattering_band(run, window)
        lam = base.gain("Lambda")
        late = run.window(start + 1.0)
        e_bound = np.exp(-lam * 1.0) * np.max(np.abs(run.e[window]), axis=0) + band / lam
        checks.append(
            at_most(
                f"{name}.s_band_{label.replace('/', '_')}",
                f"Eq. (44), h = {step:g} s: the sampled relay keeps |s_i| within 2h Σ_j |D⁻¹_ij| w_j "
                f"(w = Σ λ_j m_j) over [{start:g}, {stop:g}] s: max_i |s_i| / band_i",
                float(np.max(np.max(np.abs(run.s[window]), axis=0) / band)),
                1.0,
                "a bound (one step of the relay); the smooth torque stays inside the switching one by (42)",
            )
        )
        checks.append(
            at_most(
                f"{name}.e_band_{label.replace('/', '_')}",
                f"e → 0 up to the sampling (Eq. 44: 'e(t) → 0 with possible chatterings'), h = {step:g} s: "
                f"max |e_i| over [{start + 1:g}, {stop:g}] s ≤ e^(−Λ·1 s) max|e_i| + band_i/Λ_i (e = s/(p + Λ)), "
                "∝ h: max_i of the ratio",
                float(np.max(np.max(np.abs(run.e[late]), axis=0) / e_bound)),
                1.0,
                "a bound: the L1 norm of 1/(p + Λ) is 1/Λ",
            )
        )
        flips = sign_flip_rate(run.s[window])
        checks.append(
            at_least(
                f"{name}.chattering_{label.replace('/', '_')}",
                f"chattering (Eq. 44), h = {step:g} s: the fraction of steps at which sign(s_i) flips, min over the "
                "joints (a period-2 relay oscillation: 1)",
                float(np.min(flips)),
                0.5,
                "more than every other step: the switching dominates (a smooth s flips about ω h/π ≈ 0.001)",
            )
        )
    checks.append(u_bounded_check(name, "Eq. 36 with φ3 of Eq. 44", runs["h"]))

    # Eq. (41) with a boundary layer the sampled loop resolves: no chattering
    layer = {**per_joint("delta1", [5.0, 5.0]), **per_joint("delta2", [5.0, 5.0]), **per_joint("delta3", [5.0, 5.0])}
    smooth_loop = base.with_(law="robust_unmodeled_eq41", step=base.step / 2)
    smooth_loop = smooth_loop.with_(controller={**smooth_loop.controller, **layer, "M_bound": theta_bound(1.2)})
    smooth_loop = smooth_loop.with_(controller={**smooth_loop.controller, "sigma0": 1.0})
    smooth = run_loop(ctx, smooth_loop)
    window = smooth.window(start)
    omega = max(TRACK["omega[1]"], TRACK["omega[2]"])
    checks.append(
        at_most(
            f"{name}.eq41_no_chattering",
            f"Eq. (41) with δ = 5 (h = {smooth.h:g} s, sampled-data gain {sampled_gain(smooth):.2g} < 2): the fraction "
            "of steps at which sign(s_i) flips, max over the joints",
            float(np.max(sign_flip_rate(smooth.s[window]))),
            10 * omega * smooth.h / np.pi,
            "a smooth s crosses zero about ω/π times a second (ω the fastest of the trajectory); ten times that",
        )
    )

    # counter-example: λ3 > 1 violates Eq. (31); (36) bounds nothing and m3 = ‖u_t‖∞ grows geometrically
    lam_bad = 1.1
    burst = run_loop(
        ctx, base.with_(stop_time=0.02, controller={**base.controller, **per_joint("lambda3", [lam_bad] * 2)})
    )
    tail = burst.t >= 0.01 - 1e-9
    growth = float(np.polyfit(burst.t[tail], np.log(burst.m[tail]), 1)[0])
    figure_path, figure_name = ctx.figure("manipulator_variable_structure.png")
    checks.append(
        at_least(
            f"{name}.lambda3_above_one_counter",
            f"counter-example λ3 = {lam_bad:g} ≥ 1 (Eq. 31 violated): m3 = ‖u_t‖∞ grows at least by λ3 a step "
            "(|u_i| ≥ λ3 m3 + … − |r_i| while the switching dominates): the growth rate of log m3 over 10–20 ms",
            growth,
            float(np.log(lam_bad) / burst.h),
            "a lower bound (the smooth part r grows with the chattering, which only speeds it up)",
            unit="1/s",
            figure=figure_name,
        )
    )
    if figure_path is not None:
        _variable_structure_figure(figure_path, runs, smooth, burst, start, lam_bad)
    return checks


def _variable_structure_figure(path, runs: dict[str, Run], smooth: Run, burst: Run, start: float, lam_bad) -> None:
    fig, ax = figure_axes(1, 3, (15, 4.5))
    a = ax[0, 0]
    for run in runs.values():
        zoom = run.t >= run.t[-1] - 0.05
        band = chattering_band(run, run.window(start))
        line = a.plot(run.t[zoom], run.s[zoom, 0], ".-", ms=3, lw=0.5, label=f"s1, Eq. (44), h = {run.h * 1e3:g} ms")
        a.axhline(band[0], color=line[0].get_color(), ls="--", lw=0.8)
        a.axhline(
            -band[0], color=line[0].get_color(), ls="--", lw=0.8, label=f"± predicted band, h = {run.h * 1e3:g} ms"
        )
    zoom = smooth.t >= smooth.t[-1] - 0.05
    a.plot(smooth.t[zoom], smooth.s[zoom, 0], "k-", lw=1.2, label="s1, Eq. (41), δ = 5 (no chattering)")
    a.set(xlabel="t [s]", ylabel="s1 [rad/s]", title="chattering of the variable structure (last 50 ms)")
    a.legend(fontsize=7)
    a = ax[0, 1]
    for label, run in runs.items():
        a.semilogy(run.t, np.max(np.abs(run.e), axis=1), lw=0.6, label=f"max|e_i|, Eq. (44), h = {run.h * 1e3:g} ms")
        band = chattering_band(run, run.window(start)) / run.loop.gain("Lambda")
        a.axhline(
            np.max(band),
            ls="--",
            color="k" if label == "h" else "gray",
            lw=0.8,
            label=f"predicted band/Λ, h = {run.h * 1e3:g} ms",
        )
    a.semilogy(
        smooth.t,
        np.max(np.abs(smooth.e), axis=1),
        lw=0.6,
        label=f"max|e_i|, Eq. (41), δ = 5, h = {smooth.h * 1e3:g} ms",
    )
    a.set(xlabel="t [s]", ylabel="|e| [rad]", title="e → 0 up to the sampling")
    a.legend(fontsize=7)
    a = ax[0, 2]
    k = np.arange(len(burst.t))
    a.semilogy(burst.t * 1e3, burst.m, "o", mfc="none", label=f"m3 = ‖u_t‖∞, λ3 = {lam_bad:g} (co-simulation)")
    ref = burst.m[len(k) // 2] * lam_bad ** (k - len(k) // 2)
    a.semilogy(burst.t * 1e3, ref, "k--", label="growth λ3 per step (the predicted lower rate)")
    base = runs["h"]
    a.semilogy(base.t[: len(k)] * 1e3, base.m[: len(k)], "s", mfc="none", label="m3, λ3 = 0.5")
    a.set(xlabel="t [ms]", ylabel="m3 [N·m]", title="counter-example λ3 > 1 (Eq. 31)")
    a.legend(fontsize=8)
    _save(fig, path)


# ---------------------------------------------------------------------------------------------------------------
# PD with and without gravity compensation (Eqs. 51, 52)

KP = np.array([100.0, 100.0])
KDPD = np.array([20.0, 20.0])


def pd_loop(law: str, plant: Arm = PAYLOAD, model: Arm = PAYLOAD, stop_time: float = 10.0) -> Loop:
    """A PD law of Eqs. (51)/(52) regulating the arm to the set point."""
    gains = {**per_joint("Lambda", LAMBDA), **per_joint("Kp", KP), **per_joint("Kd", KDPD)}
    return Loop(law, gains, plant, model, SET_POINT_Q0, trajectory=set_point(SET_POINT), stop_time=stop_time)


def pd_equilibrium(plant: Arm, model: Arm | None) -> np.ndarray:
    """e = q − q_d at rest under Eq. (51) (``model`` None) or (52): K_p(q_d − q) + φ̂(q) = φ(q), solved by Newton
    with φ of the ERRATA (φ̂ that of the controller's model)."""
    q_d = np.array(SET_POINT)

    def residual(e: np.ndarray) -> np.ndarray:
        q = q_d + e
        compensation = gravity(model, q) if model is not None else 0.0
        return -KP * e + compensation - gravity(plant, q)

    return newton(residual, np.zeros(N_JOINTS))


def pd_checks(ctx: Context) -> list[Check]:
    """Eq. (51) leaves the steady-state error of K_p(q_d − q) = φ(q); Eq. (52) removes it (with the plant's φ), and
    so does (51) without gravity; the counter-example (52) with a wrong φ̂."""
    name = "manipulator.pd"
    no_gravity = replace(PAYLOAD, g=0.0)
    cases = [
        ("pd", "Eq. (51), gravity on: a steady-state error where K_p(q_d − q) = φ(q)", pd_loop("pd"), PAYLOAD, None),
        ("pd_gravity", "Eq. (52), φ̂ = φ: no steady-state error", pd_loop("pd_gravity"), PAYLOAD, PAYLOAD),
        (
            "pd_no_gravity",
            "Eq. (51) without gravity (g = 0): asymptotic tracking of the set point",
            pd_loop("pd", plant=no_gravity),
            no_gravity,
            None,
        ),
        (
            "pd_gravity_wrong_model",
            "counter-example: Eq. (52) with φ̂ of the unloaded arm: K_p(q_d − q) = φ − φ̂",
            pd_loop("pd_gravity", model=UNLOADED),
            PAYLOAD,
            UNLOADED,
        ),
    ]
    figure_path, figure_name = ctx.figure("manipulator_pd.png")
    checks, shown = [], []
    for label, claim, loop, plant, model in cases:
        run = run_loop(ctx, loop)
        compensation = model if loop.law == "pd_gravity" else None
        predicted = pd_equilibrium(plant, compensation) if plant.g or compensation is not None else np.zeros(2)
        shown.append((label, run, predicted))
        checks += settled_checks(
            f"{name}.{label}", lambda i, c=claim: f"{c}: e{i + 1}(T) at rest", run, predicted, 1.0, figure_name
        )
    if figure_path is not None:
        fig, ax = figure_axes(1, 2, (12, 4.5))
        for i in range(N_JOINTS):
            a = ax[0, i]
            for (label, run, predicted), marker in zip(shown, ("o", "x", "+", "s")):
                every = max(1, len(run.t) // 80)
                line = a.plot(
                    run.t[::every], run.e[::every, i], marker, ms=4, mfc="none", label=f"{label} (co-simulation)"
                )
                a.axhline(predicted[i], color=line[0].get_color(), ls="--", lw=0.8)
            a.plot([], [], "k--", lw=0.8, label="predicted e at rest (closed form)")
            a.set(xlabel="t [s]", ylabel=f"e{i + 1} = q{i + 1} − q_d{i + 1} [rad]", title=f"joint {i + 1}")
            a.legend(fontsize=8)
        _save(fig, figure_path)
    return checks


# ---------------------------------------------------------------------------------------------------------------
# Inverse dynamics (Eqs. 54–55)

CHI0 = np.array([100.0, 400.0])
CHI1 = np.array([4.0, 8.0])


def inverse_dynamics_loop(model: Arm, trajectory: dict[str, float], q0: tuple[float, float], stop: float) -> Loop:
    gains = {**per_joint("Lambda", LAMBDA), **per_joint("chi0", CHI0), **per_joint("chi1", CHI1)}
    return Loop("inverse_dynamics", gains, PAYLOAD, model, q0, trajectory=trajectory, stop_time=stop)


def second_order_fit(e: np.ndarray, h: float) -> tuple[float, float, float]:
    """(ω_n, ζ, relative residual) of e_{k+1} = a1 e_k + a2 e_{k−1} fitted by least squares: a free second-order
    system sampled at h has exactly this form, with poles z = e^{p h}, p = −ζω_n ± jω_n√(1 − ζ²)."""
    A = np.column_stack([e[1:-1], e[:-2]])
    b = e[2:]
    (a1, a2), *_ = np.linalg.lstsq(A, b, rcond=None)
    pole = np.log(np.roots([1.0, -a1, -a2]).astype(complex)[0]) / h
    residual = float(np.sqrt(np.mean((A @ [a1, a2] - b) ** 2) / np.mean(b**2)))
    return float(abs(pole)), float(-pole.real / abs(pole)), residual


def held_second_order(chi0: float, chi1: float, h: float) -> tuple[float, float]:
    """(ω_n, ζ) of ë = a held over h with a_k = −χ1 ė_k − χ0 e_k (the acceleration command of Eq. 55 under a
    zero-order hold): the eigenvalues of [[1, h], [0, 1]] − [h²/2, h]ᵀ[χ0, χ1] mapped by p = ln z / h."""
    step = np.array([[1.0, h], [0.0, 1.0]]) - np.outer([h * h / 2, h], [chi0, chi1])
    pole = np.log(np.linalg.eigvals(step).astype(complex)[0]) / h
    return float(abs(pole)), float(-pole.real / abs(pole))


def inverse_dynamics_equilibrium(model: Arm) -> np.ndarray:
    """e at rest under Eq. (54) with the controller's model ``model``: the torque M̂(q)(−χ0 e) + φ̂(q) balances φ(q),
    so e = −χ0⁻¹ M̂(q)⁻¹ (φ(q) − φ̂(q)), q = q_d + e (Newton; M̂ = D̂, the arm has no motors)."""
    q_d = np.array(SET_POINT)

    def residual(e: np.ndarray) -> np.ndarray:
        q = q_d + e
        return inertia(model, q) @ (-CHI0 * e) + gravity(model, q) - gravity(PAYLOAD, q)

    return newton(residual, np.zeros(N_JOINTS))


def inverse_dynamics_checks(ctx: Context) -> list[Check]:
    """Eqs. (54)–(55) with the plant's model: e obeys ë + χ1ė + χ0e = 0 (fitted ω_n, ζ against √χ0,
    χ1/(2√χ0)); the counter-example with the unloaded arm as the controller's model."""
    name = "manipulator.inverse_dynamics"
    matched = run_loop(ctx, inverse_dynamics_loop(PAYLOAD, TRACK, Q0, 3.0))
    mismatched = run_loop(ctx, inverse_dynamics_loop(UNLOADED, TRACK, Q0, 3.0))
    checks = []
    misses, tolerances = [], []
    figure_path, figure_name = ctx.figure("manipulator_inverse_dynamics.png")
    for i in range(N_JOINTS):
        omega, zeta = float(np.sqrt(CHI0[i])), float(CHI1[i] / (2 * np.sqrt(CHI0[i])))
        omega_held, zeta_held = held_second_order(CHI0[i], CHI1[i], matched.h)
        omega_fit, zeta_fit, _ = second_order_fit(matched.e[:, i], matched.h)
        tol_omega, tol_zeta = 2 * abs(omega_held - omega), 2 * abs(zeta_held - zeta)
        why = f"twice the shift the torque's hold over h = {matched.h:g} s gives the poles (ZOH model: {{:.5g}})"
        checks.append(
            close(
                f"{name}.omega{i + 1}",
                f"Eqs. (54)–(55), model = plant, tracking a sine from e(0) ≠ 0: ω_n of e{i + 1} (fitted) = √χ0",
                omega_fit,
                omega,
                tol_omega,
                why.format(omega_held),
                unit="rad/s",
                figure=figure_name,
            )
        )
        checks.append(
            close(
                f"{name}.zeta{i + 1}",
                f"the same: ζ of e{i + 1} (fitted) = χ1/(2√χ0)",
                zeta_fit,
                zeta,
                tol_zeta,
                why.format(zeta_held),
                figure=figure_name,
            )
        )
        omega_bad, _, _ = second_order_fit(mismatched.e[:, i], mismatched.h)
        misses.append(abs(omega_bad - omega) / omega)
        tolerances.append(tol_omega / omega)
    checks.append(
        at_least(
            f"{name}.wrong_model_counter",
            "counter-example: the controller's model is the unloaded arm (plant: payload): e is no longer the "
            "designed linear system — the largest relative miss of the fitted ω_n against √χ0",
            max(misses),
            max(tolerances),
            "exceeds the tolerance of the matched case",
        )
    )
    still = run_loop(ctx, inverse_dynamics_loop(UNLOADED, set_point(SET_POINT), SET_POINT_Q0, 6.0))
    predicted = inverse_dynamics_equilibrium(UNLOADED)
    checks += settled_checks(
        f"{name}.wrong_model_set_point",
        lambda i: f"counter-example at a set point: e settles at −χ0⁻¹M̂⁻¹(φ − φ̂), not 0: e{i + 1}(T)",
        still,
        predicted,
        1.0,
        figure_name,
    )
    if figure_path is not None:
        _inverse_dynamics_figure(figure_path, matched, mismatched, still, predicted)
    return checks


def free_response(t: np.ndarray, e0: float, ed0: float, chi0: float, chi1: float) -> np.ndarray:
    """The solution of ë + χ1 ė + χ0 e = 0 from e0, ė0 (underdamped)."""
    sigma, omega_d = chi1 / 2, np.sqrt(chi0 - chi1**2 / 4)
    return np.exp(-sigma * t) * (e0 * np.cos(omega_d * t) + (ed0 + sigma * e0) / omega_d * np.sin(omega_d * t))


def _inverse_dynamics_figure(path, matched: Run, mismatched: Run, still: Run, predicted: np.ndarray) -> None:
    fig, ax = figure_axes(1, 3, (15, 4.5))
    ed0 = matched.qd[0] - matched.qd_d[0]
    for i in range(N_JOINTS):
        a = ax[0, i]
        every = max(1, len(matched.t) // 150)
        a.plot(
            matched.t,
            free_response(matched.t, matched.e[0, i], ed0[i], CHI0[i], CHI1[i]),
            "k-",
            lw=1,
            label="ë + χ1ė + χ0e = 0 (Eq. 55)",
        )
        a.plot(matched.t[::every], matched.e[::every, i], "o", ms=3, mfc="none", label="co-simulation, model = plant")
        a.plot(mismatched.t[::every], mismatched.e[::every, i], "x", ms=3, label="co-simulation, unloaded-arm model")
        a.set(
            xlabel="t [s]",
            ylabel=f"e{i + 1} [rad]",
            title=f"joint {i + 1}: √χ0 = {np.sqrt(CHI0[i]):g} rad/s, ζ = {CHI1[i] / (2 * np.sqrt(CHI0[i])):g}",
        )
        a.legend(fontsize=8)
    a = ax[0, 2]
    every = max(1, len(still.t) // 100)
    for i in range(N_JOINTS):
        line = a.plot(still.t[::every], still.e[::every, i], ".", ms=3, label=f"e{i + 1} (co-simulation)")
        a.axhline(predicted[i], color=line[0].get_color(), ls="--", lw=0.8, label=f"predicted e{i + 1} at rest")
    a.set(xlabel="t [s]", ylabel="e [rad]", title="counter-example: set point, unloaded-arm model")
    a.legend(fontsize=8)
    _save(fig, path)


# ---------------------------------------------------------------------------------------------------------------

_NEEDS_ADAPTIVE = (PLANT, trajectory_fmu("sine"))

GROUPS = [
    Group(
        "manipulator.slotine_li",
        "Slotine–Li adaptive control (Eqs. 13–15)",
        slotine_li_checks,
        needs=(*_NEEDS_ADAPTIVE, controller_fmu("slotine_li")),
        quick=True,
        notes="Two-link arm carrying 0.5 kg more on link 2 than the robot file; the controller's model is the plant "
        "(so its V is the proof's V), θ̂(0) that of the unloaded arm, Γ = diag(0.1 … 0.02) unequal; "
        "q_d = A(cos ωt − 1), e(0) = (0.1, −0.1) rad, h = 1 ms, 20 s (quick: 5 s).  V̇ is recomputed from the "
        "plant's q̈, s and θ̂ with D, Ḋ, Y, θ* of the ERRATA.  The sampling tolerance is Σ h|J_k| with J_k the jump "
        "of V̇ at t_k when the held torque is replaced.",
    ),
    Group(
        "manipulator.sigma",
        "σ-modification, Theorem 1 (Eqs. 16–26)",
        sigma_checks,
        needs=(*_NEEDS_ADAPTIVE, controller_fmu("robust_sigma")),
        quick=False,
        notes="Payload plant with unmodeled dynamics H1 = 2/(1 + 0.05 s) on q̇ and the actuator lag H3 (h3 = 0.2); "
        "θ̂(0) = twice the unloaded arm's θ (‖θ̂(0)‖ > M = 1.2‖θ*‖: σ starts active), σ0 = 1, Γ unequal, h = 1 ms. "
        "Our plant has no time-varying parameters, so the unmodeled torque d = tau_applied − tau takes the place of "
        "Eq. (22)'s ∂D/∂t terms.  Set points: q_d = (0.3, 0.2) rad, no disturbance, σ0 = 0.05.",
    ),
    Group(
        "manipulator.sigma_varying",
        "σ-modification with time-varying parameters, Theorem 1 in its setting (Eqs. 8, 12, 16–25)",
        sigma_varying_checks,
        needs=(TV_PLANT, trajectory_fmu("sine"), controller_fmu("robust_sigma")),
        quick=False,
        notes=f"The plant of `{TV_ROBOT}` (M2(t) from its robot file, fixed in the FMU: θ*(t) and ∂D/∂t of Eq. (12) "
        "vary) under Eq. (16) with the two-link arm's controller, θ̂(0) = 3 θ of the unloaded arm, Γ unequal, "
        f"M = 1.2 sup‖θ*(t)‖, σ0 = 1, k0 = {', '.join(f'{k:g}' for k in TV_K0)}, h = 1 ms, 20 s.  V̇ is read off "
        "the plant (q̈ at t_k⁺, D(q, t) and ∂D/∂t in closed form) and compared with the proof's first line of "
        "Eq. (22); its completed square is bounded with γ from the triangle inequality, and the paper's γ of "
        "Eq. (12) is shown not to bound ∂D/∂t when θ2, θ3, θ4 vary together.",
    ),
    Group(
        "manipulator.scalar",
        "The robust laws (27) and (41) in a scalar case with a closed form",
        scalar_checks,
        needs=tuple(scalar_fmu(k) for k in ("plant", "trajectory_sine", *SCALAR_LAWS)),
        quick=True,
        notes=f"One link about a vertical axis (`{SCALAR_ROBOT}`: D = J, C = 0, φ = 0) at the set point q_d = 0 from "
        f"q(0) = {SCALAR_E0:g} rad at rest; θ̂(0) = θ* with Γ = 10⁹ so that θ̃ ≈ 0; δ_j = {SCALAR_LAYER:g} keeps "
        "the saturations linear.  Then Eq. (8) with the law is J ṡ = −c(t) s, c = K_D + the law's damping, whose "
        "solution s(0) exp(−∫ c/J) is compared with the run (c from the recorded q̇ and m3), at h = 1 ms and 0.5 ms.",
    ),
    Group(
        "manipulator.unmodeled",
        "Unmodeled dynamics, Theorem 2 (Eqs. 27–40)",
        unmodeled_checks,
        needs=(*_NEEDS_ADAPTIVE, controller_fmu("robust_unmodeled_eq27")),
        quick=False,
        notes="Eq. (27) with φ3 of Eq. (30), k10 = k20 = 1, λ3 = 0.5, δ3 = 5, h = 0.5 ms, the set-up of "
        "manipulator.sigma.  μ of (A4) is the L∞-induced gain of H3 = −h3 Ts/(1 + Ts), 2 h3 = 0.4 ≤ λ3 (its H∞ "
        "norm is h3).  A sampled φ3 is a gain λ3m3²/δ3 on s in its linear branch, so δ3 must keep "
        "h(K_D + m1² + m2² + λ3m3²/δ3)/λ_min(D) < 2; the δ sweep stays inside, δ3 = 0.25 is the counter-example.",
    ),
    Group(
        "manipulator.variable_structure",
        "Known bounds and variable structure (Eqs. 41–44)",
        variable_structure_checks,
        needs=(
            *_NEEDS_ADAPTIVE,
            controller_fmu("robust_unmodeled_eq44"),
            controller_fmu("robust_unmodeled_eq41"),
        ),
        quick=False,
        notes="Eq. (44) (σ = 0) with the unmodeled dynamics of manipulator.sigma and gains meeting (42): λ1 = 2.5 ≥ "
        "γ1/k10 = 2, λ2 = 0.5, λ3 = 0.5 ≥ μ = 0.4; h = 1 ms and 0.25 ms.  Eq. (41) with δ = 5 at h = 0.5 ms.  A "
        "sampled relay cannot hold s = 0: it chatters in a band ∝ h, so 'e → 0' holds up to the sampling.",
    ),
    Group(
        "manipulator.pd",
        "PD control with and without gravity compensation (Eqs. 51, 52)",
        pd_checks,
        needs=(PLANT, trajectory_fmu("sine"), controller_fmu("pd"), controller_fmu("pd_gravity")),
        quick=True,
        notes="Set point q_d = (0.3, 0.2) rad from q(0) = (0.2, 0.3) rad, K_p = 100, K_d = 20, payload plant, 10 s "
        "at h = 1 ms.  The equilibria solve the closed forms with φ of the ERRATA by Newton.",
    ),
    Group(
        "manipulator.inverse_dynamics",
        "Inverse dynamics (Eqs. 54–55)",
        inverse_dynamics_checks,
        needs=(PLANT, trajectory_fmu("sine"), controller_fmu("inverse_dynamics")),
        quick=False,
        notes="χ0 = (100, 400), χ1 = (4, 8) (ζ = 0.2, ω_n = 10 and 20 rad/s), payload plant, tracking from "
        "e(0) = (0.1, −0.1) rad over 3 s at h = 1 ms; ω_n, ζ from a least-squares fit e_{k+1} = a1 e_k + a2 e_{k−1}.",
    ),
]
