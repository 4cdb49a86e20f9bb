"""Reference implementations of the teleoperation control laws (paper: "Adaptive Control of Teleoperation
Systems", Eqs. 56–108), 1-DOF, as pure functions.  The controller FMUs of :mod:`modelgen.fmu.teleop_controllers`
are checked against these to 1e-10.

Conventions
-----------
- Signals (Eq. 69 ff.): e = x_s − x_m, v = v_m − Λ e, v̇ = a_m − Λ (v_s − v_m), s = v_s − v,
  regressor Y = [v̇, v, x_s], θ = [M, B, K] of the slave + environment (Eq. 62).
- Update law: the paper's convention of Eq. (70), θ̂̇ = −Γ Yᵀ s (Γ multiplies, it is *not* Γ⁻¹ as in the
  manipulator FMUs of Eqs. 13–14), with V = ½(M s² + θ̃ᵀ Γ⁻¹ θ̃): a larger Γ adapts faster.
- Four-channel structure with the ERRATA sign of Eq. (59): τ_s = −C_s v_s + C_1 v_m + C_3 F_h; each channel
  optionally first order, C/(1 + T s), its filter state integrated exactly over a step with the input held
  (:func:`four_channel_filter_step`).
- Sampling rule of the FMUs (zero-order hold): at a communication point the outputs follow the inputs just set;
  over the step [t, t + h] the inputs are held, so the adaptation rates are constant (up to the indicator
  functions of Eq. 75) and the FMU integrates them exactly (:func:`adaptive_step`, :func:`jumping_step`).
  For the time-varying laws (Eqs. 97–108) the rates vary inside the step through Y_0(t), Z(t) (and σ of the
  estimate): σ = 0 (Eqs. 100–101) is still integrated exactly (:func:`param_tv_step`), the σ-modification
  (105–108) by RK4 sub-steps with the time advancing (:func:`unparam_tv_step`).
- Slave PD behind a wave-variable channel (:func:`wave_slave_pd_outputs`, :func:`wave_slave_pd_step`): the decoder
  and the PD law solved together; u_s and v_s are held over the step, x_c is integrated exactly (exponential).
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

# ---------------------------------------------------------------------------------------------------------------
# adaptive slave for unknown constant parameters (Eqs. 69–70)


def slave_signals(x_m: float, v_m: float, a_m: float, x_s: float, v_s: float, Lam: float):
    """(e, v, v̇, s, Y) of Eq. (69 ff.): e = x_s − x_m, v = v_m − Λe, v̇ = a_m − Λ(v_s − v_m), s = v_s − v,
    Y = [v̇, v, x_s]."""
    e = x_s - x_m
    v = v_m - Lam * e
    vd = a_m - Lam * (v_s - v_m)
    s = v_s - v
    return e, v, vd, s, np.array([vd, v, x_s])


def adaptive_torque(Y: np.ndarray, theta_hat: np.ndarray, s: float, KD: float) -> float:
    """Eq. (69/76): τ_s = Y θ̂ − K_D s."""
    return float(-KD * s + sum(float(Y[k]) * float(theta_hat[k]) for k in range(3)))


def adaptive_rate(Y: np.ndarray, s: float, Gamma: np.ndarray) -> np.ndarray:
    """Eq. (70): θ̂̇ = −Γ Yᵀ s, Γ diagonal (the paper's convention: Γ, not Γ⁻¹)."""
    return -np.asarray(Gamma, dtype=float) * np.asarray(Y, dtype=float) * s


def adaptive_step(theta_hat: np.ndarray, Y: np.ndarray, s: float, Gamma: np.ndarray, h: float) -> np.ndarray:
    """θ̂ after a step h with the inputs held: the rate (70) is constant, so θ̂ + h θ̂̇ is exact."""
    return np.asarray(theta_hat, dtype=float) - h * np.asarray(Gamma, dtype=float) * np.asarray(Y, dtype=float) * s


def adaptive_lyapunov(s: float, theta_hat: np.ndarray, theta: np.ndarray, Gamma: np.ndarray) -> float:
    """V = ½(M s² + θ̃ᵀ Γ⁻¹ θ̃), θ̃ = θ̂ − θ, M = θ[0]; V̇ = −(K_D + B) s² along Eq. (69) (Theorem of Eq. 70)."""
    tt = np.asarray(theta_hat, dtype=float) - np.asarray(theta, dtype=float)
    return float(0.5 * theta[0] * s * s + 0.5 * np.sum(tt * tt / np.asarray(Gamma, dtype=float)))


# ---------------------------------------------------------------------------------------------------------------
# jumping parameters (Eqs. 73–82)


def active_interval(t: float, t_k: Sequence[float]) -> int:
    """Index i (0-based) with f_{i+1}(t) = 1 (Eq. 75): interval i is [t_k[i−1], t_k[i]) with t_k[−1] = −∞ and
    t_k[l−1] = +∞ (the new value holds at a switching time, as in the jumping environment FMU)."""
    i = 0
    while i < len(t_k) and t >= t_k[i]:
        i += 1
    return i


def indicators(t: float, t_k: Sequence[float]) -> np.ndarray:
    """f(t) = (f_1(t), …, f_l(t)), l = len(t_k) + 1 (Eq. 75): exactly one entry is 1."""
    f = np.zeros(len(t_k) + 1)
    f[active_interval(t, t_k)] = 1.0
    return f


def indicator_integrals(a: float, b: float, t_k: Sequence[float]) -> np.ndarray:
    """∫_a^b f_i(t) dt for every interval i: the length of [a, b] ∩ [t_k[i−1], t_k[i])."""
    bounds = [-math.inf, *t_k, math.inf]
    return np.array([max(0.0, min(b, bounds[i + 1]) - max(a, bounds[i])) for i in range(len(t_k) + 1)])


def jumping_estimates(t: float, t_k: Sequence[float], M_hat: float, B_hat: np.ndarray, K_hat: np.ndarray):
    """θ̂(t) = [M̂, Σ B̂_i f_i(t), Σ K̂_i f_i(t)] (the estimate under Eq. 76)."""
    i = active_interval(t, t_k)
    return np.array([M_hat, B_hat[i], K_hat[i]])


def jumping_torque(t, t_k, M_hat, B_hat, K_hat, Y, s, KD) -> float:
    """Eq. (76): τ_s = Y θ̂(t) − K_D s with the active estimates."""
    return adaptive_torque(Y, jumping_estimates(t, t_k, M_hat, B_hat, K_hat), s, KD)


def jumping_rates(t, t_k, Y, s, gamma_m, gamma_b, gamma_k):
    """Eqs. (79–81): Ṁ = −γ_m v̇ s, B̂̇_i = −γ_bi f_i(t) v s, K̂̇_i = −γ_ki f_i(t) x_s s."""
    f = indicators(t, t_k)
    vd, v, x_s = (float(y) for y in Y)
    return (
        -gamma_m * vd * s,
        -np.asarray(gamma_b, dtype=float) * f * v * s,
        -np.asarray(gamma_k, dtype=float) * f * x_s * s,
    )


def jumping_step(t, h, t_k, M_hat, B_hat, K_hat, Y, s, gamma_m, gamma_b, gamma_k):
    """(M̂, B̂, K̂) after [t, t + h] with the inputs held: Eqs. (79–81) integrated exactly, the indicator f_i
    contributing the time spent in interval i (a switching time inside the step splits it)."""
    w = indicator_integrals(t, t + h, t_k)
    vd, v, x_s = (float(y) for y in Y)
    M_new = M_hat - h * gamma_m * vd * s
    B_new = np.asarray(B_hat, dtype=float) - np.asarray(gamma_b, dtype=float) * w * v * s
    K_new = np.asarray(K_hat, dtype=float) - np.asarray(gamma_k, dtype=float) * w * x_s * s
    return M_new, B_new, K_new


def jumping_lyapunov(s, M, B, K, M_hat, B_hat, K_hat, gamma_m, gamma_b, gamma_k) -> float:
    """Eq. (78): V = ½(M s² + M̃²/γ_m + Σ B̃_i²/γ_bi + Σ K̃_i²/γ_ki); V̇ = −(K_D + B(t)) s² (Eq. 82)."""
    Bt = np.asarray(B_hat, dtype=float) - np.asarray(B, dtype=float)
    Kt = np.asarray(K_hat, dtype=float) - np.asarray(K, dtype=float)
    return float(
        0.5 * M * s * s
        + 0.5 * (M_hat - M) ** 2 / gamma_m
        + 0.5 * np.sum(Bt * Bt / np.asarray(gamma_b, dtype=float))
        + 0.5 * np.sum(Kt * Kt / np.asarray(gamma_k, dtype=float))
    )


# ---------------------------------------------------------------------------------------------------------------
# known time-varying parameters (Eqs. 83–87)


def smooth_theta(t: float, p: dict) -> tuple[np.ndarray, float]:
    """(θ(t), Ṁ(t)) of teleop_slave + teleop_environment_smooth: M = M_s + M0 + M1 sin(ω_M t),
    B = B_s + B0 + B1 sin(ω_B t), K = K_s + K0 + K1 sin(ω_K t), Ṁ = M1 ω_M cos(ω_M t) (Eq. 83)."""
    theta = np.array(
        [
            p["M_s"] + p["M0"] + p["M1"] * math.sin(p["omega_M"] * t),
            p["B_s"] + p["B0"] + p["B1"] * math.sin(p["omega_B"] * t),
            p["K_s"] + p["K0"] + p["K1"] * math.sin(p["omega_K"] * t),
        ]
    )
    return theta, p["M1"] * p["omega_M"] * math.cos(p["omega_M"] * t)


def known_tv_torque(Y: np.ndarray, theta: np.ndarray, dM: float, v_s: float, s: float, KD: float) -> float:
    """Eq. (84): τ_s = Y θ(t) + Ṁ(t) ẋ_s − K_D s; with Eq. (83) it gives M(t) ṡ = −(B(t) + K_D) s (Eq. 85) and
    V = ½ M(t) s² with V̇ = −(B − ½Ṁ + K_D) s² ≤ 0 under (87)."""
    return float(dM * v_s - KD * s + sum(float(Y[k]) * float(theta[k]) for k in range(3)))


def disturbed_tv_torque(Y: np.ndarray, theta0: np.ndarray, dM0: float, v_s: float, s: float, KD: float) -> float:
    """Eq. (90), Design II for time-varying parameters with unknown disturbances:
    τ_s = Y θ_0(t) + Ṁ_0(t) ẋ_s − K_D s − K_D s ‖Y‖² − K_D s ẋ_s², θ_0(t), M_0(t) the controller's known nominal
    model (:func:`smooth_theta` of its own parameters), ‖Y‖ the Euclidean norm of Y = [v̇, v, x_s].

    Verified (by hand, and numerically in the tests): with Eq. (83), θ = θ_0 + Δ_θ (88) and Ṁ = Ṁ_0 + Δ_M (the
    disturbance of (89) enters through Ṁ, the only place M's model appears in (90)),
    M ṡ = −Y Δ_θ − Δ_M ẋ_s − (B + K_D) s − K_D s (‖Y‖² + ẋ_s²); Young's inequality on the two disturbance
    terms gives V̇ ≤ −(B + K_D − ½Ṁ) s² + (ρ1² + ρ2²)/(4K_D) for V = ½ M s² (Eq. 86), the bound under Eq. (90)."""
    Y = np.asarray(Y, dtype=float)
    yy = float(Y[0] * Y[0] + Y[1] * Y[1] + Y[2] * Y[2])
    return known_tv_torque(Y, theta0, dM0, v_s, s, KD) - KD * s * yy - KD * s * v_s * v_s


# ---------------------------------------------------------------------------------------------------------------
# adaptive control for unknown time-varying parameters (Eqs. 95–108)
#
# Parametrization of the smooth environment (teleop_slave + teleop_environment_smooth, Eq. 83):
#   θ(t) = Y_0(t) θ_0, Y_0(t) = blockdiag([1, sin ω_M t], [1, sin ω_B t], [1, sin ω_K t])   (3×6, Eq. 95)
#   θ_0 = [M_s + M0, M1, B_s + B0, B1, K_s + K0, K1]
#   ½ Ṁ(t)(ẋ_s + v) = Z ψ_0, Z = ½ ω_M cos(ω_M t)(ẋ_s + v), ψ_0 = M1                          (Eq. 96)


def tv_Y0(t: float, omega: Sequence[float]) -> np.ndarray:
    """Y_0(t) of Eq. (95) for ω = (ω_M, ω_B, ω_K): blockdiag([1, sin ω_M t], [1, sin ω_B t], [1, sin ω_K t])."""
    Y0 = np.zeros((3, 6))
    for k in range(3):
        Y0[k, 2 * k] = 1.0
        Y0[k, 2 * k + 1] = math.sin(omega[k] * t)
    return Y0


def tv_Z(t: float, omega_M: float, v_s: float, v: float) -> float:
    """Z of Eq. (96): ½ Ṁ(t)(ẋ_s + v) = Z ψ_0 with Z = ½ ω_M cos(ω_M t)(ẋ_s + v), ψ_0 = M1."""
    return 0.5 * omega_M * math.cos(omega_M * t) * (v_s + v)


def tv_estimate(t: float, omega: Sequence[float], theta_hat0: np.ndarray) -> np.ndarray:
    """θ̂(t) = Y_0(t) θ̂_0, the current estimate of θ(t) = [M, B, K](t) (Eq. 95)."""
    return tv_Y0(t, omega) @ np.asarray(theta_hat0, dtype=float)


def param_tv_torque(t, omega, Y, theta_hat0, psi_hat0, v_s, v, s, KD) -> float:
    """Eq. (97): τ_s = Y Y_0(t) θ̂_0 + Z ψ̂_0 − K_D s.

    Verified: with Eq. (83) M ẍ_s + Ṁ ẋ_s + B ẋ_s + K x_s = τ_s and ẋ_s = s + v, M ṡ = τ_s − Y θ − Ṁ ẋ_s − B s, so
    M ṡ = Y Y_0 θ̃_0 + Z ψ̂_0 − Ṁ(s + v) − (B + K_D) s (Eq. 98 with the factor Y_0 the OCR drops).  For V of
    Eq. (99), ½Ṁ s² − Ṁ ẋ_s s = −½Ṁ (ẋ_s + v) s = −Z ψ_0 s, hence V̇ = s Y Y_0 θ̃_0 + s Z ψ̃_0 − (B + K_D) s²
    + θ̃_0ᵀ Γ_θ⁻¹ θ̂̇_0 + ψ̃_0 Γ_ψ⁻¹ ψ̂̇_0, and the laws (100)–(101) leave V̇ = −(B + K_D) s² (the paper prints
    −K_D s², which is an upper bound since B > 0)."""
    W = np.asarray(Y, dtype=float) @ tv_Y0(t, omega)
    return float(W @ np.asarray(theta_hat0, dtype=float) + tv_Z(t, omega[0], v_s, v) * psi_hat0 - KD * s)


def unparam_tv_torque(t, omega, Y, theta_hat0, psi_hat0, v_s, v, s, KD) -> float:
    """Eq. (104): τ_s = Y Y_0 θ̂_0 + Z ψ̂_0 − K_D s − K_D s ‖Y‖² − K_D s Y_1², Y_1 = ẋ_s + v (the paper's remark
    under Eq. 103), ‖Y‖ the Euclidean norm of Y = [v̇, v, x_s].  The two damping terms dominate −s Y Δ_θ and
    −s Δ_ψ with |Δ_ψ| < |Y_1| ρ2 by Young's inequality, giving Eq. (109)."""
    Y = np.asarray(Y, dtype=float)
    Y1 = v_s + v
    yy = float(Y[0] * Y[0] + Y[1] * Y[1] + Y[2] * Y[2])
    return param_tv_torque(t, omega, Y, theta_hat0, psi_hat0, v_s, v, s, KD) - KD * s * yy - KD * s * Y1 * Y1


def sin_integral(omega: float, a: float, h: float) -> float:
    """∫_a^{a+h} sin(ω τ) dτ = (2/ω) sin(ω(a + h/2)) sin(ωh/2) (0 for ω = 0; no cancellation for small ωh)."""
    if omega == 0.0:
        return 0.0
    return 2.0 * math.sin(omega * (a + 0.5 * h)) * math.sin(0.5 * omega * h) / omega


def param_tv_rates(t, omega, Y, s, v_s, v, Gamma_theta, Gamma_psi):
    """Eqs. (100)–(101) at time t: θ̂̇_0 = −Γ_θ Y_0(t)ᵀ Yᵀ s, ψ̂̇_0 = −Γ_ψ Zᵀ s (Γ diagonal)."""
    W = np.asarray(Y, dtype=float) @ tv_Y0(t, omega)
    return -np.asarray(Gamma_theta, dtype=float) * W * s, -Gamma_psi * tv_Z(t, omega[0], v_s, v) * s


def param_tv_step(t, h, omega, theta_hat0, psi_hat0, Y, s, v_s, v, Gamma_theta, Gamma_psi):
    """(θ̂_0, ψ̂_0) after [t, t + h] with the inputs held (Y, s, ẋ_s, v constant): the rates (100)–(101) depend on
    time only through sin(ω τ) and cos(ω_M τ), integrated exactly,
    θ̂_0,2k −= Γ Y_k s h, θ̂_0,2k+1 −= Γ Y_k s ∫sin(ω_k τ)dτ, ψ̂_0 −= Γ_ψ s (ẋ_s + v) cos(ω_M(t + h/2)) sin(ω_M h/2)
    (= Γ_ψ s (ẋ_s + v) ½[sin ω_M(t + h) − sin ω_M t])."""
    G = np.asarray(Gamma_theta, dtype=float)
    th = np.array(theta_hat0, dtype=float)
    for k in range(3):
        th[2 * k] -= G[2 * k] * float(Y[k]) * s * h
        th[2 * k + 1] -= G[2 * k + 1] * float(Y[k]) * s * sin_integral(omega[k], t, h)
    wM = omega[0]
    psi = psi_hat0 - Gamma_psi * s * (v_s + v) * math.cos(wM * (t + 0.5 * h)) * math.sin(0.5 * wM * h)
    return th, psi


def tv_lyapunov(t, omega_M, s, theta_hat0, psi_hat0, theta0_ref, psi0_ref, Gamma_theta, Gamma_psi) -> float:
    """Eq. (99): V = ½ M(t) s² + ½ θ̃_0ᵀ Γ_θ⁻¹ θ̃_0 + ½ ψ̃_0² / Γ_ψ with the monitoring-only true θ_0, ψ_0
    (``theta0_ref``, ``psi0_ref``) and M(t) = θ_0,1 + θ_0,2 sin(ω_M t) from them."""
    ref = np.asarray(theta0_ref, dtype=float)
    M = ref[0] + ref[1] * math.sin(omega_M * t)
    tt = np.asarray(theta_hat0, dtype=float) - ref
    return float(
        0.5 * M * s * s
        + 0.5 * np.sum(tt * tt / np.asarray(Gamma_theta, dtype=float))
        + 0.5 * (psi_hat0 - psi0_ref) ** 2 / Gamma_psi
    )


def sigma_switch(norm: float, bound: float, sigma0: float) -> float:
    """Eqs. (107)–(108) (read as ERRATA's Eq. 19): 0 for ‖·‖ < M, σ0(‖·‖/M − 1) for M ≤ ‖·‖ < 2M, σ0 beyond."""
    if norm < bound:
        return 0.0
    if norm < 2.0 * bound:
        return sigma0 * (norm / bound - 1.0)
    return sigma0


def unparam_tv_rates(tau, omega, theta_hat0, psi_hat0, Y, s, v_s, v, Gamma_theta, Gamma_psi, bounds, sigma0):
    """Eqs. (105)–(108) at time τ: θ̂̇_0 = −Γ_θ Y_0ᵀ Yᵀ s − Γ_θ σ_θ θ̂_0, ψ̂̇_0 = −Γ_ψ Z s − Γ_ψ σ_ψ ψ̂_0 with
    σ_θ = σ(‖θ̂_0‖; M1, σ_θ0), σ_ψ = σ(|ψ̂_0|; M2, σ_ψ0); ``bounds`` = (M1, M2), ``sigma0`` = (σ_θ0, σ_ψ0)."""
    th = np.asarray(theta_hat0, dtype=float)
    G = np.asarray(Gamma_theta, dtype=float)
    st = sigma_switch(float(np.sqrt(np.sum(th * th))), bounds[0], sigma0[0])
    sp = sigma_switch(abs(psi_hat0), bounds[1], sigma0[1])
    dth, dpsi = param_tv_rates(tau, omega, Y, s, v_s, v, G, Gamma_psi)
    return dth - G * st * th, dpsi - Gamma_psi * sp * psi_hat0


def unparam_substeps(h: float, solver_step: float, Gamma_theta, Gamma_psi, sigma0) -> int:
    """RK4 sub-steps of a communication step h: the largest sub-step is min(solver_step, 0.5 / g) with
    g = max(Γ_θ,j σ_θ0, Γ_ψ σ_ψ0), the fastest leakage rate of (105)–(106), so |λ dt| ≤ ½ where σ is active."""
    g = max(max(float(x) for x in Gamma_theta) * sigma0[0], Gamma_psi * sigma0[1])
    dt_max = solver_step if not (g > 0.0 and 0.5 / g < solver_step) else 0.5 / g
    return max(1, math.ceil(h / dt_max - 1e-9))


def unparam_tv_step(
    t, h, omega, theta_hat0, psi_hat0, Y, s, v_s, v, Gamma_theta, Gamma_psi, bounds, sigma0, solver_step
):
    """(θ̂_0, ψ̂_0) after [t, t + h] with the inputs held: Eqs. (105)–(108) by classical RK4 with
    :func:`unparam_substeps` equal sub-steps, the time τ advancing inside the step (Y_0(τ), Z(τ)) — the same
    arithmetic as the FMU.  (σ depends on the estimate, so the σ = 0 closed form of :func:`param_tv_step` does
    not apply.)"""
    n = unparam_substeps(h, solver_step, Gamma_theta, Gamma_psi, sigma0)
    dt = h / n
    th = np.array(theta_hat0, dtype=float)
    psi = float(psi_hat0)

    def f(tau, a, b):
        return unparam_tv_rates(tau, omega, a, b, Y, s, v_s, v, Gamma_theta, Gamma_psi, bounds, sigma0)

    for i in range(n):
        tau = t + i * dt
        k1 = f(tau, th, psi)
        k2 = f(tau + 0.5 * dt, th + 0.5 * dt * k1[0], psi + 0.5 * dt * k1[1])
        k3 = f(tau + 0.5 * dt, th + 0.5 * dt * k2[0], psi + 0.5 * dt * k2[1])
        k4 = f(tau + dt, th + dt * k3[0], psi + dt * k3[1])
        th = th + dt / 6.0 * (k1[0] + 2.0 * k2[0] + 2.0 * k3[0] + k4[0])
        psi = psi + dt / 6.0 * (k1[1] + 2.0 * k2[1] + 2.0 * k3[1] + k4[1])
    return th, psi


# ---------------------------------------------------------------------------------------------------------------
# force design on the master (Eqs. 71–72)


def force_design_torque(x_m: float, v_m: float, a_m: float, F_e: float, M_m: float, B_m: float, K_m: float):
    """Eq. (58) with the design (72) C_m = −Z_m, C_2 = 1, C_4 = 0: τ_m = Z_m v_m − F_e
    = M_m a_m + B_m v_m + K_m x_m − F_e.  With Eq. (56) this gives F_h = F_e (Eq. 71: H11 = 0, H12 = −1)."""
    return M_m * a_m + B_m * v_m + K_m * x_m - F_e


def force_design_acceleration(x_m, v_m, F_h_star, F_e, M_h, B_h, K_h) -> float:
    """Master acceleration of master + force design (72) + operator (60): the master equation reduces to
    F_h = F_e, so Eq. (60) reads M_h ẍ_m + B_h ẋ_m + K_h x_m = F_h* − F_e (M_h > 0)."""
    return (F_h_star - F_e - B_h * v_m - K_h * x_m) / M_h


def force_design_master_step(x, v, F_h_star, F_e, M_h, B_h, K_h, h, solver_step):
    """(x_m, v_m) after a communication step h with F_h*, F_e held: RK4 with ceil(h / solver_step) equal
    sub-steps, the same arithmetic as the master FMU."""
    n = max(1, math.ceil(h / solver_step - 1e-9))
    dt = h / n

    def acc(x_, v_):
        return force_design_acceleration(x_, v_, F_h_star, F_e, M_h, B_h, K_h)

    for _ in range(n):
        k1x, k1v = v, acc(x, v)
        k2x = v + 0.5 * dt * k1v
        k2v = acc(x + 0.5 * dt * k1x, k2x)
        k3x = v + 0.5 * dt * k2v
        k3v = acc(x + 0.5 * dt * k2x, k3x)
        k4x = v + dt * k3v
        k4v = acc(x + dt * k3x, k4x)
        x, v = (
            x + dt / 6.0 * (k1x + 2.0 * k2x + 2.0 * k3x + k4x),
            v + dt / 6.0 * (k1v + 2.0 * k2v + 2.0 * k3v + k4v),
        )
    return x, v


# ---------------------------------------------------------------------------------------------------------------
# four-channel structure (Eqs. 58–59, 68)


def impedance_operator(a: float, v: float, x: float, ka: float, kv: float, kx: float) -> float:
    """C(v) = ka v̇ + kv v + kx ∫v, i.e. the operator ka s + kv + kx/s acting on a velocity (positions are the
    integrals of the velocities, x(0) the reference)."""
    return ka * a + kv * v + kx * x


FOUR_CHANNELS = ("m", "s", "1", "2", "3", "4")
"""The channels C_m, C_s, C_1, C_2, C_3, C_4 of Eqs. (58–59), in the order of the FMU's filter states; channel c
has the optional first-order filter with time constant ``g["Tf_" + c]`` (absent or 0: no filter)."""


def four_channel_inputs(sig: dict, g: dict) -> dict:
    """The unfiltered channels u_c at the signals ``sig`` (x_m, v_m, a_m, x_s, v_s, a_s, F_h, F_e): C_m, C_s,
    C_1, C_4 as (a s + v + x/s) on the velocities (:func:`impedance_operator`), C_2 F_e, C_3 F_h."""
    return {
        "m": impedance_operator(0.0, sig["v_m"], sig["x_m"], 0.0, g["Kv_m"], g["Kx_m"]),
        "s": impedance_operator(0.0, sig["v_s"], sig["x_s"], 0.0, g["Kv_s"], g["Kx_s"]),
        "1": impedance_operator(sig["a_m"], sig["v_m"], sig["x_m"], g["C1_a"], g["C1_v"], g["C1_x"]),
        "2": g["C2"] * sig["F_e"],
        "3": g["C3"] * sig["F_h"],
        "4": impedance_operator(sig["a_s"], sig["v_s"], sig["x_s"], g["C4_a"], g["C4_v"], g["C4_x"]),
    }


def four_channel_filter_state() -> dict:
    """The filter states y_c at rest (initialization: the transfer functions' zero initial condition)."""
    return dict.fromkeys(FOUR_CHANNELS, 0.0)


def four_channel_torques(sig: dict, g: dict, y: dict | None = None) -> tuple[float, float]:
    """Eqs. (58–59), ERRATA sign: τ_m = −C_m v_m − C_4 v_s − C_2 F_e, τ_s = −C_s v_s + C_1 v_m + C_3 F_h.

    ``sig``: x_m, v_m, a_m, x_s, v_s, a_s, F_h, F_e.  ``g``: C_m = Kv_m + Kx_m/s, C_s = Kv_s + Kx_s/s (PD on
    the velocity-integrated positions), C_1 = C1_a s + C1_v + C1_x/s on the master signals, C_4 = C4_a s + C4_v
    + C4_x/s on the slave signals, C_2, C_3 static gains; optional time constants ``Tf_<c>`` ≥ 0 of the
    first-order laws C_c/(1 + Tf_c s).  A channel with Tf_c > 0 contributes its filter state ``y[c]``
    (:func:`four_channel_filter_step`; ``y`` None: at rest), one with Tf_c = 0 its unfiltered value — the
    arithmetic of the plain law, so Tf = 0 everywhere gives the same bits as without filters.
    """
    u = four_channel_inputs(sig, g)
    y = four_channel_filter_state() if y is None else y
    c = {k: (y[k] if g.get("Tf_" + k, 0.0) > 0.0 else u[k]) for k in FOUR_CHANNELS}
    tau_m = -c["m"] - c["4"] - c["2"]
    tau_s = -c["s"] + c["1"] + c["3"]
    return tau_m, tau_s


def first_order_step(y: float, u: float, T: float, h: float) -> float:
    """The exact solution of T ẏ = u − y after a step h with u held, u + (y − u) e^{−h/T}; T = 0: y = u (no
    filter).  With a = 1 − e^{−h/T} (``expm1``): y + a (u − y) while a ≤ ½ (no cancellation for h ≪ T), else
    u + (y − u) e^{−h/T} (no cancellation when |y| ≫ |u| and a rounds to 1 for h ≫ T) — the FMU's arithmetic."""
    if T > 0.0:
        a = -math.expm1(-h / T)
        return y + a * (u - y) if a <= 0.5 else u + (y - u) * math.exp(-h / T)
    return u


def four_channel_filter_step(sig: dict, g: dict, y: dict, h: float) -> dict:
    """The filter states after a communication step h with the signals ``sig`` held (ZOH): every channel by
    :func:`first_order_step` of its unfiltered value (the FMU's arithmetic)."""
    u = four_channel_inputs(sig, g)
    return {k: first_order_step(y[k], u[k], g.get("Tf_" + k, 0.0), h) for k in FOUR_CHANNELS}


def first_order_channel(s: complex, a: float, v: float, x: float, T: float = 0.0) -> complex:
    """The first-order law (a s + v + x/s)/(1 + T s) at the Laplace variable s (acting on a velocity)."""
    return (a * s + v + x / s) / (1.0 + T * s)


def lawrence_transparent_gains(M_m, B_m, K_m, M_s, B_s, K_s, Kv_m, Kx_m, Kv_s, Kx_s) -> dict:
    """Lawrence's transparent design (ERRATA): C_1 = Z_s + C_s, C_2 = 1, C_3 = 1, C_4 = −(Z_m + C_m), with
    Z(s) = M s + B + K/s and C_m, C_s the PD laws; gives H = [[0, −1], [1, 0]] and Z_t = Z_e."""
    return {
        "Kv_m": Kv_m,
        "Kx_m": Kx_m,
        "Kv_s": Kv_s,
        "Kx_s": Kx_s,
        "C1_a": M_s,
        "C1_v": B_s + Kv_s,
        "C1_x": K_s + Kx_s,
        "C2": 1.0,
        "C3": 1.0,
        "C4_a": -M_m,
        "C4_v": -(B_m + Kv_m),
        "C4_x": -(K_m + Kx_m),
    }


def hybrid_matrix(s: complex, Zm: complex, Zs: complex, Cm: complex, Cs: complex, C1, C2, C3, C4) -> np.ndarray:
    """H of Eq. (68) at the Laplace variable s (impedances given at s), solved directly from Eqs. (56–59) in the
    frequency domain: Z_m v_m = τ_m + F_h, Z_s v_s = τ_s − F_e with (58) and the ERRATA form of (59); returns
    H with [F_h, v_h] = H [v_e, −F_e]."""
    del s
    # unknowns (F_h, v_m) given (v_s, F_e):
    #   master: F_h − (Z_m + C_m) v_m = C_4 v_s + C_2 F_e
    #   slave:  C_3 F_h + C_1 v_m = (Z_s + C_s) v_s + F_e
    A = np.array([[1.0, -(Zm + Cm)], [C3, C1]], dtype=complex)
    H = np.zeros((2, 2), dtype=complex)
    for col, (v_s, minus_F_e) in enumerate(((1.0, 0.0), (0.0, 1.0))):
        F_e = -minus_F_e
        rhs = np.array([C4 * v_s + C2 * F_e, (Zs + Cs) * v_s + F_e], dtype=complex)
        H[:, col] = np.linalg.solve(A, rhs)
    return H


# ---------------------------------------------------------------------------------------------------------------
# slave PD behind a wave-variable channel (Niemeyer–Slotine)


def wave_slave_pd_outputs(u_s: float, v_s: float, x_c: float, b: float, Kd: float, Kp: float) -> tuple[float, float]:
    """(F_s, v_sd): the channel's decoder v_sd = (r u_s − F_s)/b, r = √(2b), and the PD law
    F_s = Kd (v_sd − v_s) + Kp x_c solved together, F_s = (Kd r u_s − Kd b v_s + Kp b x_c)/(b + Kd)."""
    r = math.sqrt(2.0 * b)
    F = (Kd * r * u_s - Kd * b * v_s + Kp * b * x_c) / (b + Kd)
    return F, (r * u_s - F) / b


def wave_slave_pd_rate(u_s: float, v_s: float, b: float, Kd: float, Kp: float) -> tuple[float, float]:
    """(a, c) of ẋ_c = v_sd − v_s = a − c x_c with v_sd of :func:`wave_slave_pd_outputs` substituted:
    a = (r u_s − b v_s)/(b + Kd), c = Kp/(b + Kd) ≥ 0 (constants while u_s, v_s are held)."""
    r = math.sqrt(2.0 * b)
    return (r * u_s - b * v_s) / (b + Kd), Kp / (b + Kd)


def wave_slave_pd_step(x_c: float, u_s: float, v_s: float, b: float, Kd: float, Kp: float, h: float) -> float:
    """x_c after a step h with u_s, v_s held: the exact solution of ẋ_c = a − c x_c,
    x_c + h φ(c h)(a − c x_c), φ(z) = (1 − e^{−z})/z (φ(0) = 1; expm1, no cancellation for small c h)."""
    a, c = wave_slave_pd_rate(u_s, v_s, b, Kd, Kp)
    z = c * h
    phi = -math.expm1(-z) / z if z > 0.0 else 1.0
    return x_c + h * phi * (a - c * x_c)
