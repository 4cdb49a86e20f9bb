"""The claims of the shipped scenarios (``examples/systems``), judged on their co-simulated results.

``cosim report`` runs each scenario and calls :func:`scenario_checks`; every number a claim is compared with is
computed here from the scenario's own parameters (the system file, else the FMU's start values): the Lyapunov
identities of the proofs (V(T) − V(0) = −∫ K_D s² …, Eqs. 15, 78/82, 99), the bounds they imply for the
estimates, F_h = F_e of the force design (Eq. 72), the transmitted impedance of Lawrence's design (Eq. 68).
Scenario (d)'s claims (delay margin, wave-variable passivity) use the analyses of :mod:`cosim.analysis`.
"""

from __future__ import annotations

import re
from collections.abc import Callable

import numpy as np

from ..analysis.delayed_teleop import realised_delay_steps
from ..analysis.linear import (
    TF,
    delayed_characteristic_roots,
    direct_force_reflection_loop,
    impedance,
    wave_variable_loop,
)
from ..master import Result
from ..system import System, start_values
from ..system import parameter_value as value
from .check import Check, at_least, at_most, close
from .delay import channel_energy, dominant_modes, hold_tolerance, identification_window, passivity_check
from .signals import envelope_rate, fundamental, integral

#: a claim that holds exactly in continuous time, computed from samples 1 ms apart with inputs held over each
#: step: the sampled-data loop differs by O(h) (relative to the quantity compared); the tests show it halves
#: with h.
SAMPLING = "O(h) of the held inputs (h = {h:g} s; halves with h)"


def _column(result: Result, name: str) -> np.ndarray:
    return np.asarray(result[name], dtype=float)


def _force_design(system: System, result: Result, name: str) -> Check:
    """F_h = F_e (Eq. 72): the reduced master realises it exactly; the loop is solved to loop_tolerance."""
    dF = np.abs(_column(result, "operator.F_h") - _column(result, "environment.F_e"))
    scale = max(float(np.max(np.abs(_column(result, "environment.F_e")))), 1.0)
    return at_most(
        f"{name}.force_tracking",
        "F_h = F_e: the force design (Eq. 72) with the master's own impedance cancelled",
        float(dF.max()),
        100 * system.loop_tolerance * scale,
        f"the acceleration loop is solved to loop_tolerance = {system.loop_tolerance:g} at every step (x 100 "
        "for the loop's gain), times max(|F_e|, 1 N)",
        "N",
    )


Quantities = Callable[[System, Result], tuple[np.ndarray, np.ndarray, np.ndarray]]  # t, V, dissipation


def _lyapunov(name: str, claim: str, system: System, result: Result, quantities: Quantities) -> list[Check]:
    """V(T) − V(0) = −∫ dissipation dt, an identity of the continuous-time proof.

    The sampled-data loop (inputs held over each step h) leaves a gap g(h) = ΔV − (−∫ …) of O(h): the scenario
    is run again at h/2, the gap must halve (ratio 0.5 + O(h)), and the extrapolation 2 x(h/2) − x(h) of both
    sides, which cancels the O(h) term, must agree within |g(h)|/2 (a purely O(h²) gap leaves exactly that;
    a wrong identity leaves its error whatever h)."""
    from dataclasses import replace

    from ..master import run

    def gap(sys_: System, res: Result) -> tuple[float, float]:
        t, V, dissipation = quantities(sys_, res)
        return float(V[-1] - V[0]), -integral(t, dissipation)

    dv1, p1 = gap(system, result)
    half = replace(system, step=system.step / 2)
    dv2, p2 = gap(half, run(half))
    g1, g2 = dv1 - p1, dv2 - p2
    h = system.step
    return [
        close(
            f"{name}.lyapunov_identity",
            claim + "; extrapolated from h and h/2",
            2 * dv2 - dv1,
            2 * p2 - p1,
            abs(g1) / 2,
            f"the O(h) gap of the held inputs is extrapolated away (gap at h = {h:g} s: {g1:.3g}); an O(h²) "
            "remainder is at most half the gap",
        ),
        close(
            f"{name}.lyapunov_gap_order",
            "the gap of the identity is the sampling's: it halves with the step",
            g2 / g1 if g1 != 0 else 0.0,
            0.5,
            0.15,
            "ratio 1/2 + O(h) for a first-order gap",
        ),
    ]


def _estimate_bound(name: str, claim: str, tilde_energy: np.ndarray, V0: float) -> Check:
    """½ θ̃ᵀ Γ⁻¹ θ̃ ≤ V(t) ≤ V(0): the estimates stay in the ball V(0) defines."""
    return at_most(
        f"{name}.estimates_bounded",
        claim,
        float(np.max(tilde_energy)),
        V0,
        "V is non-increasing; tolerance 1 % of V(0) for the sampled-data loop",
        tolerance=0.01 * abs(V0),
    )


def _planar2_slotine_li(system: System, result: Result) -> list[Check]:
    """Slotine–Li (Eqs. 13–15) with the controller's model equal to the plant: V̇ = −sᵀ K_D s."""
    name = system.name
    V = _column(result, "controller.V")
    theta = np.column_stack([_column(result, f"controller.theta_hat[{k}]") for k in range(1, 10)])
    theta_star = np.array([value(system, "controller", f"theta_hat0[{k}]") for k in range(1, 10)])
    gamma = np.array([value(system, "controller", f"Gamma[{k}]") for k in range(1, 10)])
    tilde = 0.5 * np.sum(gamma * (theta - theta_star) ** 2, axis=1)  # V = ½(sᵀDs + θ̃ᵀΓθ̃), θ̇ = −Γ⁻¹Yᵀs
    claim = "V(T) − V(0) = −∫ sᵀ K_D s dt (Eq. 15: V̇ = −sᵀ K_D s)"
    return [
        *_lyapunov(name, claim, system, result, _slotine_li_dissipation),
        _estimate_bound(name, "½ θ̃ᵀ Γ θ̃ ≤ V(0) (V non-increasing, Eq. 15)", tilde, float(V[0])),
    ]


def _planar2_robust_sigma(system: System, result: Result) -> list[Check]:
    """The switching σ of Eq. (19), recomputed from the recorded θ̂ and the law's M and σ0: 0 inside the ball
    ‖θ̂‖ < M, σ0 (‖θ̂‖/M − 1) up to 2M, σ0 beyond."""
    theta = np.column_stack([_column(result, f"controller.theta_hat[{k}]") for k in range(1, 10)])
    bound, sigma0 = value(system, "controller", "M_bound"), value(system, "controller", "sigma0")
    norm = np.linalg.norm(theta, axis=1)
    expected = np.where(norm < bound, 0.0, np.where(norm < 2 * bound, sigma0 * (norm / bound - 1), sigma0))
    return [
        at_most(
            f"{system.name}.sigma_switching",
            "σ = σ(‖θ̂‖) of Eq. (19): zero while ‖θ̂‖ < M, σ0 (‖θ̂‖/M − 1) up to 2M, σ0 beyond",
            float(np.abs(_column(result, "controller.sigma") - expected).max()),
            1e-12 * sigma0,
            "the same formula from the recorded estimates: rounding only",
        )
    ]


def _slotine_li_dissipation(system: System, result: Result) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(t, V, sᵀ K_D s) of a Slotine–Li controller with any number of joints (its recorded s[1], s[2], …)."""
    joints = range(1, 1 + sum(1 for name in result.names if name.startswith("controller.s[")))
    s = np.column_stack([_column(result, f"controller.s[{i}]") for i in joints])
    KD = np.array([value(system, "controller", f"KD[{i}]") for i in joints])
    return result.time, _column(result, "controller.V"), np.sum(KD * s**2, axis=1)


def _slave_damping(system: System, t: np.ndarray) -> np.ndarray:
    """B(t) = B_s + B_e(t) of the slave system (Eq. 62; the smooth environment's B_e = B0 + B1 sin ω_B t, Eq. 83)."""
    B = value(system, "slave", "B_s") + value(system, "environment", "B0") + 0 * t
    if "B1" in start_values(system.components["environment"].fmu):
        B = B + value(system, "environment", "B1") * np.sin(value(system, "environment", "omega_B") * t)
    return B


def _slave_dissipation(system: System, result: Result) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(t, V, (K_D + B(t)) s²) of a slave law whose proof gives V̇ = −(K_D + B) s²."""
    t, s = result.time, _column(result, "controller.s")
    return t, _column(result, "controller.V"), (value(system, "controller", "KD") + _slave_damping(system, t)) * s**2


def _teleop_a(system: System, result: Result) -> list[Check]:
    """Adaptive slave (Eq. 70) + force design (72): M ṡ = Y θ̃ − (K_D + B) s gives V̇ = −(K_D + B) s²."""
    name, V = system.name, _column(result, "controller.V")
    theta = np.column_stack([_column(result, f"controller.theta_hat[{k}]") for k in (1, 2, 3)])
    ref = np.array([value(system, "controller", f"theta_ref[{k}]") for k in (1, 2, 3)])
    gamma = np.array([value(system, "controller", f"Gamma[{k}]") for k in (1, 2, 3)])
    tilde = 0.5 * np.sum((theta - ref) ** 2 / gamma, axis=1)
    return [
        _force_design(system, result, name),
        *_lyapunov(
            name,
            "V(T) − V(0) = −∫ (K_D + B) s² dt (proof of Eq. 70, B = B_s + B_e)",
            system,
            result,
            _slave_dissipation,
        ),
        _estimate_bound(name, "½ θ̃ᵀ Γ⁻¹ θ̃ ≤ V(0) (Eq. 70, the paper's Γ)", tilde, float(V[0])),
    ]


def _teleop_b(system: System, result: Result) -> list[Check]:
    """Jumping parameters (Eqs. 73–82): the active interval is the environment's; V̇ = −(K_D + B(t)) s² (Eq. 82)."""
    name = system.name
    mismatch = np.abs(_column(result, "controller.active") - _column(result, "environment.active"))
    return [
        _force_design(system, result, name),
        at_most(
            f"{name}.active_interval",
            "the controller's active interval f_i(t) = 1 is the environment's (Eq. 75, known switching times)",
            float(mismatch.max()),
            0.0,
            "an index: exact",
        ),
        *_lyapunov(name, "V(T) − V(0) = −∫ (K_D + B(t)) s² dt (Eq. 82)", system, result, _jumping_dissipation),
    ]


def _jumping_dissipation(system: System, result: Result) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    s = _column(result, "controller.s")
    active = _column(result, "environment.active").round().astype(int)
    B_k = np.array([value(system, "environment", f"B_k[{i}]") for i in (1, 2, 3)])
    B = value(system, "slave", "B_s") + B_k[active - 1]
    return result.time, _column(result, "controller.V"), (value(system, "controller", "KD") + B) * s**2


def _teleop_c_disturbed(system: System, result: Result) -> list[Check]:
    return [_force_design(system, result, system.name)]


def _teleop_c_param(system: System, result: Result) -> list[Check]:
    """Design I (Eqs. 95–101): V of Eq. (99) with V̇ = −(B + K_D) s²; the estimates stay in the ball of V(0)."""
    name, V = system.name, _column(result, "controller.V")
    theta = np.column_stack([_column(result, f"controller.theta_hat0[{j}]") for j in range(1, 7)])
    ref = np.array([value(system, "controller", f"theta0_ref[{j}]") for j in range(1, 7)])
    gamma = np.array([value(system, "controller", f"Gamma_theta[{j}]") for j in range(1, 7)])
    psi = _column(result, "controller.psi_hat0")
    tilde = 0.5 * np.sum((theta - ref) ** 2 / gamma, axis=1)
    tilde += 0.5 * (psi - value(system, "controller", "psi0_ref")) ** 2 / value(system, "controller", "Gamma_psi")
    return [
        _force_design(system, result, name),
        *_lyapunov(name, "V(T) − V(0) = −∫ (B(t) + K_D) s² dt (Eq. 99, Theorem 6)", system, result, _slave_dissipation),
        _estimate_bound(name, "½ (θ̃0ᵀ Γθ⁻¹ θ̃0 + ψ̃0²/Γψ) ≤ V(0) (Eq. 99)", tilde, float(V[0])),
    ]


def _teleop_c_unparam(system: System, result: Result) -> list[Check]:
    """Design II (Eqs. 102–108): σ_θ is zero while |θ̂0| < M_1 and σ_ψ while |ψ̂0| < M_2 (Eqs. 107–108)."""
    name = system.name
    theta = np.column_stack([_column(result, f"controller.theta_hat0[{j}]") for j in range(1, 7)])
    norm, psi = np.linalg.norm(theta, axis=1), np.abs(_column(result, "controller.psi_hat0"))
    M1, M2 = value(system, "controller", "M1_bound"), value(system, "controller", "M2_bound")
    inside_theta = _column(result, "controller.sigma_theta")[norm < M1]
    inside_psi = _column(result, "controller.sigma_psi")[psi < M2]
    return [
        _force_design(system, result, name),
        at_most(
            f"{name}.sigma_switching",
            "σ_θ = 0 while |θ̂0| < M_1 and σ_ψ = 0 while |ψ̂0| < M_2 (Eqs. 107–108)",
            float(max(np.max(np.abs(inside_theta), initial=0.0), np.max(np.abs(inside_psi), initial=0.0))),
            0.0,
            "exact: the switching σ of Eq. (19) is zero inside the ball",
        ),
    ]


def _teleop_e(system: System, result: Result) -> list[Check]:
    """Scenario (e): Slotine–Li on the two-link arm, the controller's model equal to the loaded plant."""
    claim = "V(T) − V(0) = −∫ sᵀ K_D s dt (Eq. 15, delayed reference)"
    return _lyapunov(system.name, claim, system, result, _slotine_li_dissipation)


def _teleop_f(system: System, result: Result) -> list[Check]:
    """Lawrence's transparent design (Eq. 68, ERRATA): F_h = F_e, and F_h/v_m = Z_e(jω) in steady state."""
    name, t, h = system.name, result.time, system.step
    omega = 2 * np.pi * value(system, "operator", "frequency")
    Me, Be, Ke = (value(system, "environment", k) for k in ("M0", "B0", "K0"))
    Ze = complex(Be, Me * omega - Ke / omega)  # Z_e(jω) = M_e jω + B_e + K_e/(jω), on velocities
    Fh, vm = _column(result, "operator.F_h"), _column(result, "master.v_m")
    Zt = fundamental(t, Fh, omega, 2) / fundamental(t, vm, omega, 2)
    Fe = _column(result, "environment.F_e")
    checks = [
        at_most(
            f"{name}.transmitted_impedance",
            "Z_t = Z_e (Definition 1, Eq. 63): |F_h/v_m − Z_e(jω)| / |Z_e| at the operator's frequency",
            abs(Zt - Ze) / abs(Ze),
            omega * h,
            f"the held inputs err by O(ωh) = {omega * h:.2g}",
        )
    ]
    checks.append(
        at_most(
            f"{name}.force_tracking",
            "F_h = F_e (H11 = 0, H12 = −1), relative to max |F_e|",
            float(np.max(np.abs(Fh - Fe)) / np.max(np.abs(Fe))),
            omega * h,
            f"O(ωh) = {omega * h:.2g} of the held inputs",
        )
    )
    vs = _column(result, "slave.v_s")
    checks.append(
        at_most(
            f"{name}.velocity_tracking",
            "v_s = v_m (H21 = 1, H22 = 0), relative to max |v_m|",
            float(np.max(np.abs(vs - vm)) / np.max(np.abs(vm))),
            omega * h,
            f"O(ωh) = {omega * h:.2g} of the held inputs",
        )
    )
    return checks


def _body(system: System, component: str, m: str, b: str, k: str) -> TF:
    """M s + B + K/s of a body or environment of the system (:func:`~cosim.analysis.impedance`, on velocities)."""
    return impedance(*(value(system, component, n) for n in (m, b, k)))


def _tracker(system: System) -> TF:
    """The slave's PD on the delayed master motion, C_s = Kd + Kp/s; the four-channel law must feed the same gains
    forward (C_1) as it applies locally (C_s), else it is no direct force reflection."""
    local = (value(system, "tracker", "Kv_s"), value(system, "tracker", "Kx_s"))
    forward = (value(system, "tracker", "C1_v"), value(system, "tracker", "C1_x"))
    if local != forward or value(system, "tracker", "C1_a") != 0.0:
        raise ValueError(
            f"tracker: expected C1 = C_s (Kv_s, Kx_s) = {local} for direct force reflection, got {forward}"
        )
    return impedance(0.0, *local)


def force_reflection_loop(system: System) -> dict:
    """:func:`~cosim.analysis.direct_force_reflection_loop` of a direct force-reflection system laid out as
    scenario (d) (components ``operator``, ``master``, ``feedback`` (τ_m = −C2 F_e(t − T)), ``channel``,
    ``tracker`` (C_s = C_1), ``slave``, ``environment``), from its parameters: L(s) = K_f Z_e C_s / ((Z_m + Z_h)
    (Z_s + C_s + Z_e)) and its one-way delay margin T* (half the round-trip margin of L e^{-2sT})."""
    missing = [
        c
        for c in ("operator", "master", "feedback", "channel", "tracker", "slave", "environment")
        if c not in system.components
    ]
    if missing:
        raise ValueError(
            f"{system.source}: components: expected those of a direct force-reflection system like "
            f"teleop_d_force_reflection, missing {', '.join(missing)}"
        )
    return direct_force_reflection_loop(
        _body(system, "master", "M_m", "B_m", "K_m"),
        _body(system, "slave", "M_s", "B_s", "K_s"),
        _body(system, "operator", "M_h", "B_h", "K_h"),
        _body(system, "environment", "M0", "B0", "K0"),
        value(system, "feedback", "C2"),
        _tracker(system),
    )


def force_reflection_margin_curve(system: System, parameter: str, values: np.ndarray) -> np.ndarray:
    """The one-way delay margin T* (s) of :func:`force_reflection_loop` with ``parameter`` (``COMP.NAME``, any
    parameter the loop depends on: the force gain ``feedback.C2``, a body's mass, the wall's stiffness) set to
    each of ``values`` (``inf`` where the loop is stable for every delay, 0 where it is unstable without delay)."""
    from ..system import with_parameters

    return np.array(
        [force_reflection_loop(with_parameters(system, [parameter], [float(v)]))["delay_margin"] for v in values]
    )


def _teleop_d_force_reflection(system: System, result: Result) -> list[Check]:
    """Direct force reflection over the delay (scenario d): the rightmost root of 1 + L e^{-2sT} (L of
    :func:`~cosim.analysis.direct_force_reflection_loop`, from this system's parameters) against the growing
    oscillation of the master."""
    name, h = system.name, system.step
    loop = force_reflection_loop(system)
    T = value(system, "channel", "delay")
    steps = realised_delay_steps(T, h)
    modes = dominant_modes(delayed_characteristic_roots(loop["loop"], 2 * steps * h))
    window = identification_window(modes, h)
    end = float(result.time[-1])
    if window.stop > end:
        raise ValueError(f"stop_time: expected at least {window.stop:.3g} s to identify the oscillation, got {end:g}")
    sigma, omega = envelope_rate(result.time, _column(result, "master.v_m"), window.start)
    s1 = complex(modes[0])
    tol = hold_tolerance(s1, h)
    why = (
        f"zero-order holds at h = {h:g} s move the root by up to |s| omega h = {tol:.2g}; identification over "
        f"[{window.start:.3g}, {end:.3g}] s"
    )
    T_star = loop["delay_margin"]
    return [
        at_least(
            f"{name}.beyond_margin",
            "the delay exceeds the delay margin T* of python-control (phase margin / crossover of L)",
            steps * h,
            T_star,
            "a comparison",
            "s",
        ),
        close(
            f"{name}.growth_rate",
            "growth rate of v_m = Re of the rightmost root of 1 + L(s) e^{-2sT} = 0",
            sigma,
            s1.real,
            tol + window.rate_tolerance,
            why,
            "1/s",
        ),
        close(
            f"{name}.frequency",
            "frequency of v_m = Im of that root",
            omega,
            s1.imag,
            tol + window.frequency_tolerance,
            why,
            "rad/s",
        ),
    ]


def _teleop_d_wave(system: System, result: Result) -> list[Check]:
    """Wave variables (scenario d, part 2): decay at the rightmost non-zero root of 1 − Γ_m Γ_s e^{-2sT}, a passive
    channel, and the static force and drift of the channel's compliance T/b in series."""
    name, h = system.name, system.step
    T, b = value(system, "channel", "delay"), value(system, "channel", "b")
    Kd, Kp = value(system, "tracker", "Kd"), value(system, "tracker", "Kp")
    Zh = _body(system, "operator", "M_h", "B_h", "K_h")
    Zs_e = _body(system, "slave", "M_s", "B_s", "K_s") + _body(system, "environment", "M0", "B0", "K0")
    Zc = impedance(0.0, Kd, Kp)
    wave = wave_variable_loop(_body(system, "master", "M_m", "B_m", "K_m") + Zh, 1 / (1 / Zc + 1 / Zs_e), b)
    steps = realised_delay_steps(T, h)
    modes = dominant_modes(delayed_characteristic_roots(wave["loop"], 2 * steps * h))
    window = identification_window(modes, h)
    sigma, omega = envelope_rate(result.time, _column(result, "master.v_m"), window.start)
    s1 = complex(modes[0])
    tol = hold_tolerance(s1, h)
    why = f"zero-order holds at h = {h:g} s: |s| omega h = {tol:.2g}; identification from {window.start:.3g} s"
    E, transit = channel_energy(result, T)
    # at rest every spring carries F: operator K_h, wall K_e, PD spring Kp, and the channel, whose slave side
    # moves F T / b less than the master side (v_sd = v_m - (F_md + F_s)/b over the delay)
    F_star = value(system, "operator", "amplitude")
    K_h, K_e = value(system, "operator", "K_h"), value(system, "environment", "K0")
    F = F_star / (1 + K_h * (1 / K_e + 1 / Kp + steps * h / b))
    # the sampled PD spring is softer by h / (2 (b + Kd)) (x_c integrated over held samples): a relative shift of
    # at most K_h h / (2 (b + Kd)) in F; twice that is the tolerance
    shift = K_h * h / (b + Kd)
    drift = _column(result, "master.x_m")[-1] - _column(result, "tracker.x_sd")[-1]
    return [
        close(
            f"{name}.decay_rate",
            "decay rate = Re of the rightmost non-zero root of 1 − Γ_m Γ_s e^{-2sT}",
            sigma,
            s1.real,
            tol + window.rate_tolerance,
            why,
            "1/s",
        ),
        close(
            f"{name}.frequency",
            "frequency = Im of that root",
            omega,
            s1.imag,
            tol + window.frequency_tolerance,
            why,
            "rad/s",
        ),
        passivity_check(f"{name}.channel_energy", "wave channel", E),
        close(
            f"{name}.energy_in_transit",
            "E(t) = ½ ∫_{t−T}^t (u_m² + w_s²) dt, the wave energy in transit (max difference)",
            float(np.abs(E - transit).max()),
            0.0,
            1e-10 * float(np.abs(E).max()),
            "an identity of the sampled channel: rounding only",
            "J",
        ),
        close(
            f"{name}.static_force",
            "at rest F_e = F*/(1 + K_h (1/K_e + 1/Kp + T/b)): the channel is a compliance T/b in series",
            float(_column(result, "environment.F_e")[-1]),
            F,
            shift * F,
            f"the held PD spring is softer by h/(2(b + Kd)): relative shift <= K_h h/(2(b + Kd)), tolerance twice "
            f"that ({shift:.2g})",
            "N",
        ),
        close(
            f"{name}.position_drift",
            "at rest the master leads the slave's set point by F T / b (the drift of wave variables)",
            float(drift),
            F * steps * h / b,
            F * h / (b + Kd) + shift * F * steps * h / b,
            "the held PD spring's extra compliance h/(2(b + Kd)) shows in x_c = x_sd − x_s: twice it, F h/(b + Kd), "
            "plus the static force's relative tolerance",
            "m",
        ),
    ]


#: scenario (system) name -> its claims
CLAIMS: dict[str, Callable[[System, Result], list[Check]]] = {
    "planar2_slotine_li": _planar2_slotine_li,
    "planar2_robust_sigma": _planar2_robust_sigma,
    "teleop_a_adaptive": _teleop_a,
    "teleop_b_jumping": _teleop_b,
    "teleop_c_disturbed": _teleop_c_disturbed,
    "teleop_c_param": _teleop_c_param,
    "teleop_c_unparam": _teleop_c_unparam,
    "teleop_d_force_reflection": _teleop_d_force_reflection,
    "teleop_d_wave": _teleop_d_wave,
    "teleop_e_two_link_slave": _teleop_e,
    "teleop_f_lawrence": _teleop_f,
}


_ESTIMATE = re.compile(r"^(?P<base>\w+?)_hat(?P<zero>0?)(?P<k>_k)?(?P<index>\[\d+\])?$")


def _reference_name(var: str) -> str | None:
    """The parameter holding the true value of estimate ``var``, by the laws' naming: theta_hat[k] → theta_ref[k],
    theta_hat0[j] → theta0_ref[j], psi_hat0 → psi0_ref, B_hat_k[i] → B_ref[i] (the jumping law's intervals)."""
    m = _ESTIMATE.match(var)
    if m is None:
        return None
    return f"{m['base']}{m['zero']}_ref{m['index'] or ''}"


def true_parameters(system: System, result: Result) -> dict[str, np.ndarray]:
    """The true value of each recorded estimate that the scenario states, keyed by the estimate's column.

    The teleoperation laws take the true parameters of slave + environment for their V (``theta_ref``,
    ``theta0_ref``, ``psi0_ref``, ``M_ref``/``B_ref``/``K_ref``; tests/test_scenario_truths.py checks that the
    shipped scenarios set them to the slave and environment FMUs' physics); the jumping law's current estimates
    θ̂ = (M̂, B̂_i, K̂_i) follow the active interval i.  The manipulator controllers' θ* (``theta_star[k]``
    outputs, their model of the plant) are paired by :func:`cosim.analysis.plot.recorded_truths`."""
    out: dict[str, np.ndarray] = {}
    n = len(result.time)
    known_of = {c: {**start_values(spec.fmu), **spec.parameters} for c, spec in system.components.items()}
    for column in result.names:
        comp, _, var = column.rpartition(".")
        if comp not in system.components:
            continue
        known = known_of[comp]
        ref = _reference_name(var)
        if ref is not None and ref.startswith(("theta0_ref", "psi0_ref")) and not _parametrizable(known, known_of):
            continue  # Design II: θ(t) ≠ Y_0(t) θ_0 for any θ_0, so no θ_0 is the truth (Eqs. 102–104)
        if ref is not None and ref in known:
            out[column] = np.full(n, float(known[ref]))
        elif var in ("theta_hat[1]", "theta_hat[2]", "theta_hat[3]") and "M_ref" in known:
            active = result.names.index(f"{comp}.active") if f"{comp}.active" in result.names else None
            if var == "theta_hat[1]":
                out[column] = np.full(n, float(known["M_ref"]))
            elif active is not None:
                i = result.values[:, active].round().astype(int)
                name = "B_ref" if var == "theta_hat[2]" else "K_ref"
                out[column] = np.array([float(known[f"{name}[{k}]"]) for k in i])
    return out


def _parametrizable(controller: dict[str, float], components: dict[str, dict[str, float]]) -> bool:
    """θ(t) = Y_0(t) θ_0 holds (Eq. 95): some component with the controller's ω_M, ω_B, ω_K (the environment)."""
    keys = ("omega_M", "omega_B", "omega_K")
    if not all(k in controller for k in keys):
        return False
    return any(
        other is not controller and all(k in other and float(other[k]) == float(controller[k]) for k in keys)
        for other in components.values()
    )


def parameter_jumps(system: System) -> list[float]:
    """The switching times t_k[i] (Eq. 75) that any component of ``system`` declares, sorted, inside the run."""
    times = set()
    for spec in system.components.values():
        known = {**start_values(spec.fmu), **spec.parameters}
        for name, v in known.items():
            if re.fullmatch(r"t_k\[\d+\]", name) and 0.0 < float(v) < system.stop_time:
                times.add(float(v))
    return sorted(times)


def scenario_checks(system: System, result: Result) -> list[Check]:
    """The claims of a shipped scenario on its result ([] for a system without registered claims)."""
    claims = CLAIMS.get(system.name)
    return [] if claims is None else claims(system, result)


__all__ = ["CLAIMS", "parameter_jumps", "scenario_checks", "start_values", "true_parameters", "value"]
