"""Reference ("golden") implementations of the paper's position-control laws.

Every function here is pure: numpy arrays in, numpy arrays out, no hidden
state. They are the reference the generated C code / FMU controllers are
tested against (to 1e-10), so each one is a short, literal transcription of
the equation it cites (equation numbers are those of
``../shared/paper/position-control.md`` as corrected by ``ERRATA.md``).

Conventions (the FMU stage must follow them)
--------------------------------------------
Names
    ``q`` joint position, ``qd`` joint velocity q̇ (the model API's name),
    ``q_d``, ``qd_d``, ``qdd_d`` desired position, velocity, acceleration.
Signals (Eqs. 6–7)
    e = q − q_d,  ė = q̇ − q̇_d,  v = q̇_d − Λ e,  v̇ = q̈_d − Λ ė,
    s = q̇ − v (= ė + Λ e).  The regressor is evaluated as
    ``Y = num.Y(q, qd, v, vd)``, i.e. D(q) v̇ + C(q, q̇) v + φ(q) = Y θ (Eq. 8).
    PD laws (Eqs. 47, 51, 52) use the opposite error q̃ = q_d − q, as the paper.
Gains
    ``Lambda``, ``KD``, ``Kp``, ``Kd``, ``chi0``, ``chi1`` (n × n) and
    ``Gamma`` (r × r) may be given as a scalar (× identity), a 1-D array (the
    diagonal) or a full matrix.
Γ versus Γ⁻¹
    ``Gamma`` is always the Γ of the Lyapunov function
    V = ½(sᵀ D s + θ̃ᵀ Γ θ̃) (Eqs. 15, 21).  The update laws divide by it:
    θ̂̇ = −Γ⁻¹ (Yᵀ s + σ θ̂) (Eqs. 14, 18, 32 with the ERRATA sign), computed
    as an elementwise division for a diagonal Γ and a linear solve for a full
    Γ — never an explicit inverse.  The adaptation *gain* is therefore Γ⁻¹:
    a larger Γ adapts more slowly.  (The teleoperation section's Eq. 70 writes
    Γ where this module writes Γ⁻¹; the FMU parameters follow this module.)
Norms
    ‖·‖ is the Euclidean norm (‖θ̂‖ in σ of Eq. 19, ‖q̇ + v‖ in m of Eq. 17).
    ‖u_t‖∞ in m3 (Eq. 28) is sup over τ ≤ t of maxᵢ |uᵢ(τ)| (the ℓ∞ norm in
    space, which makes Eq. 36, ‖u_t‖∞ ≤ k2 + maxᵢ λᵢ ‖u_t‖∞, hold as written).
sign
    ``np.sign`` (sign(0) = 0), which is also what Eq. (44) needs.

Discrete-time implementation (controller FMUs)
----------------------------------------------
At each communication point t_k the controller reads its inputs
(q, q̇, q_d, q̇_d, q̈_d, …) and, from its states at t_k, outputs
u_k = u(inputs_k, θ̂_k, m3_k) (direct feedthrough).  Over [t_k, t_k + h] the
inputs are held constant (zero-order hold) and the adaptation state is
integrated with one classical fixed-step RK4 step, the same scheme as the
plant FMU::

    theta_{k+1} = rk4_step(lambda th: robust_adaptive_update(Y_k, s_k, th, Gamma,
                                                             switching_sigma(th, M, sigma0)), theta_k, h)

(with held inputs Y_k and s_k are constant, so for the pure Slotine–Li law
(14) the RK4 step equals θ̂_k + h·θ̂̇_k; the σ term makes the rate depend on
θ̂ and RK4 matters).  Internal sub-steps h/N, if any, are N calls of
:func:`rk4_step` with h/N.

m3 of Eq. (28) is a discrete state, the running maximum of the torques
already output (rule "causal running sup"):

    m3_0 = m3_init (≥ 0, default 0),   u_k = u(…, m3_k),
    m3_{k+1} = max(m3_k, maxᵢ |u_{k,i}|).

Because the applied torque on [t_j, t_{j+1}) is the held u_j, m3_k is exactly
the sup of the applied torque over [0, t_k) — the left limit ‖u_{t_k⁻}‖∞.
This removes the algebraic loop of Eq. (27)–(28) (u depends on m3, which
depends on u(t) itself) without iteration, is unique and causal, and is exact
in the limit h → 0 for continuous u, since sup over [0, t) equals sup over
[0, t] then.  :func:`unmodeled_step` implements one such step.

Sampled-data caveat: in its linear branch φ3 acts as a gain,
m3 φ3 = (λ m3²/δ) s, which grows with m3 (and m3 never decreases). The
closed loop of Eq. (27) is then a high-gain loop on s, and a sampled
implementation needs roughly h·(K_D + m1² + m2² + λ m3²/δ)/λ_min(D) < 1; for
the two-link arm with m3 ≈ 20 N·m, λ = 0.5 and h = 2 ms, δ = 1 diverges while
δ = 5 works (see tests/test_control_laws.py).  Choose δ, or h, accordingly.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

ArrayLike = np.ndarray | float | list[float] | tuple[float, ...]

__all__ = [
    "bounding_signal",
    "inverse_dynamics_control",
    "inverse_dynamics_reference",
    "lyapunov",
    "pd_gravity",
    "pd_joint",
    "phi3",
    "phi_ji",
    "phi_vs",
    "rk4_step",
    "robust_adaptive_torque",
    "robust_adaptive_update",
    "slotine_li_signals",
    "slotine_li_torque",
    "slotine_li_update",
    "switching_sigma",
    "unmodeled_bounding_signals",
    "unmodeled_step",
    "unmodeled_torque",
    "unmodeled_torque_known_bounds",
]


# -- helpers -------------------------------------------------------------------------


def _vec(x: ArrayLike) -> np.ndarray:
    """A 1-D float array (scalars become length 1)."""
    return np.atleast_1d(np.asarray(x, dtype=float)).reshape(-1)


def _mat(K: ArrayLike, n: int) -> np.ndarray:
    """Gain as an n × n matrix: scalar → K·I, 1-D → diag(K), 2-D → K."""
    a = np.asarray(K, dtype=float)
    if a.ndim == 0:
        return float(a) * np.eye(n)
    if a.ndim == 1:
        if a.shape != (n,):
            raise ValueError(f"expected a diagonal of {n} gains, got shape {a.shape}")
        return np.diag(a)
    if a.shape != (n, n):
        raise ValueError(f"expected a {n}x{n} gain matrix, got shape {a.shape}")
    return a


def _solve_gamma(Gamma: ArrayLike, x: np.ndarray) -> np.ndarray:
    """Γ⁻¹ x: division for a scalar or diagonal Γ, a linear solve for a full Γ."""
    G = np.asarray(Gamma, dtype=float)
    if G.ndim == 0:
        return x / float(G)
    if G.ndim == 1:
        if G.shape != x.shape:
            raise ValueError(f"Gamma diagonal has shape {G.shape}, expected {x.shape}")
        return x / G
    if G.shape != (x.size, x.size):
        raise ValueError(f"Gamma has shape {G.shape}, expected {(x.size, x.size)}")
    return np.linalg.solve(G, x)


def _per_joint(x: ArrayLike, n: int, name: str) -> np.ndarray:
    a = np.asarray(x, dtype=float)
    if a.ndim == 0:
        return np.full(n, float(a))
    a = a.reshape(-1)
    if a.shape != (n,):
        raise ValueError(f"{name}: expected a scalar or {n} values, got shape {np.shape(x)}")
    return a


# -- Slotine–Li signals (Eqs. 6–7) -----------------------------------------------------


def slotine_li_signals(
    q: ArrayLike, qd: ArrayLike, q_d: ArrayLike, qd_d: ArrayLike, qdd_d: ArrayLike, Lambda: ArrayLike
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Tracking signals of Eqs. (6)–(7).

    e = q − q_d, ė = q̇ − q̇_d, v = q̇_d − Λ e, v̇ = q̈_d − Λ ė, s = q̇ − v
    (so s = ė + Λ e and ṡ = q̈ − v̇). None of them needs q̈.

    Returns ``(e, edot, v, vd, s)``.
    """
    q, qd, q_d, qd_d, qdd_d = (_vec(x) for x in (q, qd, q_d, qd_d, qdd_d))
    L = _mat(Lambda, q.size)
    e = q - q_d
    edot = qd - qd_d
    v = qd_d - L @ e
    vd = qdd_d - L @ edot
    s = qd - v
    return e, edot, v, vd, s


# -- PD and inverse dynamics (Eqs. 47, 51–55) -------------------------------------------


def pd_joint(q: ArrayLike, qd: ArrayLike, q_d: ArrayLike, Kp: ArrayLike, Kd: ArrayLike) -> np.ndarray:
    """Independent-joint PD law, Eqs. (47)/(51): u = K_p (q_d − q) − K_d q̇.

    The error is q̃ = q_d − q (the paper's convention for PD). Derivative action
    is on the measured velocity only (no q̇_d), as in Eq. (47). Under gravity a
    set point q_d is not reached: the equilibrium q* satisfies
    K_p (q_d − q*) = φ(q*), i.e. the steady-state error is q̃_ss = +K_p⁻¹ φ(q*)
    (ERRATA: e_ss = +r d̄/(K̄ K_p) per joint with e = θ_d − θ_m).
    """
    q, qd, q_d = _vec(q), _vec(qd), _vec(q_d)
    n = q.size
    return _mat(Kp, n) @ (q_d - q) - _mat(Kd, n) @ qd


def pd_gravity(q: ArrayLike, qd: ArrayLike, q_d: ArrayLike, Kp: ArrayLike, Kd: ArrayLike, phi: ArrayLike) -> np.ndarray:
    """PD plus gravity compensation, Eq. (52): u = K_p (q_d − q) − K_d q̇ + φ(q).

    ``phi`` is the gravity vector φ(q) = ∂P/∂q evaluated at the measured q by the
    caller (``num.phi(q)``). Any set point is then an equilibrium with zero error.
    """
    return pd_joint(q, qd, q_d, Kp, Kd) + _vec(phi)


def inverse_dynamics_reference(
    q_d: ArrayLike, qd_d: ArrayLike, qdd_d: ArrayLike, chi0: ArrayLike, chi1: ArrayLike
) -> np.ndarray:
    """The reference r̄ of Eq. (55) that makes V_a a tracking law.

    r̄ = q̈_d + χ1 q̇_d + χ0 q_d, so that −χ0 q − χ1 q̇ + r̄ equals the tracking form
    used by :func:`inverse_dynamics_control`.
    """
    q_d, qd_d, qdd_d = _vec(q_d), _vec(qd_d), _vec(qdd_d)
    n = q_d.size
    return qdd_d + _mat(chi1, n) @ qd_d + _mat(chi0, n) @ q_d


def inverse_dynamics_control(
    q: ArrayLike,
    qd: ArrayLike,
    q_d: ArrayLike,
    qd_d: ArrayLike,
    qdd_d: ArrayLike,
    Mbar: ArrayLike,
    hbar: ArrayLike,
    chi0: ArrayLike,
    chi1: ArrayLike,
) -> np.ndarray:
    """Inverse dynamics (computed torque) control, Eqs. (53)–(55).

    u = M̄(q) V_a + h̄(q, q̇)                          (Eq. 54)
    V_a = q̈_d − χ1 (q̇ − q̇_d) − χ0 (q − q_d)          (tracking form of Eq. 55)

    Eq. (55) writes V_a = −χ0 q − χ1 q̇ + r̄; the tracking form is that law with
    r̄ = q̈_d + χ1 q̇_d + χ0 q_d (:func:`inverse_dynamics_reference`). With the
    exact model, M̄ = D(q) + J and h̄ = (C(q, q̇) + B̄) q̇ + φ(q)
    (``num.mass_and_bias(q, qd)``), the closed loop (53) is q̈ = V_a, i.e. with
    e = q − q_d: ë + χ1 ė + χ0 e = 0, decoupled per joint for diagonal χ0, χ1.
    """
    q, qd, q_d, qd_d, qdd_d = (_vec(x) for x in (q, qd, q_d, qd_d, qdd_d))
    n = q.size
    Va = qdd_d - _mat(chi1, n) @ (qd - qd_d) - _mat(chi0, n) @ (q - q_d)
    return _mat(Mbar, n) @ Va + _vec(hbar)


# -- Slotine–Li adaptive control (Eqs. 13–15) ------------------------------------------------


def slotine_li_torque(Y: ArrayLike, theta_hat: ArrayLike, s: ArrayLike, KD: ArrayLike) -> np.ndarray:
    """Slotine–Li control law, Eq. (13): u = Y θ̂ − K_D s, 0 < K_D = K_Dᵀ."""
    Y, theta_hat, s = np.asarray(Y, dtype=float), _vec(theta_hat), _vec(s)
    return Y @ theta_hat - _mat(KD, s.size) @ s


def slotine_li_update(Y: ArrayLike, s: ArrayLike, Gamma: ArrayLike) -> np.ndarray:
    """Slotine–Li update law, Eq. (14): θ̂̇ = −Γ⁻¹ Yᵀ s, 0 < Γ = Γᵀ.

    With V of Eq. (15) this gives V̇ = −sᵀ K_D s for constant θ*.
    """
    Y, s = np.asarray(Y, dtype=float), _vec(s)
    return -_solve_gamma(Gamma, Y.T @ s)


def lyapunov(s: ArrayLike, D: ArrayLike, theta_tilde: ArrayLike, Gamma: ArrayLike) -> float:
    """Lyapunov function of Eqs. (15)/(21): V = ½ (sᵀ D s + θ̃ᵀ Γ θ̃), θ̃ = θ̂ − θ*.

    ``D`` is D(q(t), t) (the rigid-body inertia; add J for the actuated model
    of Eq. 50). ``Gamma`` as in the update laws (scalar, diagonal or matrix).
    """
    s, theta_tilde = _vec(s), _vec(theta_tilde)
    D = np.asarray(D, dtype=float)
    G = np.asarray(Gamma, dtype=float)
    if G.ndim == 0:
        quad = float(G) * float(theta_tilde @ theta_tilde)
    elif G.ndim == 1:
        quad = float(theta_tilde @ (G * theta_tilde))
    else:
        quad = float(theta_tilde @ (G @ theta_tilde))
    return 0.5 * (float(s @ (D @ s)) + quad)


# -- robust adaptive control for time-varying parameters (Eqs. 16–19) ---------------------------


def switching_sigma(theta_hat: ArrayLike, M: float, sigma0: float) -> float:
    """Switching σ-modification, Eq. (19) (Fig. 3), with ERRATA.

    σ = 0 for ‖θ̂‖ < M, σ0 (‖θ̂‖/M − 1) for M ≤ ‖θ̂‖ < 2M, σ0 for ‖θ̂‖ ≥ 2M;
    M > 0 an a-priori bound on sup ‖θ*(t)‖, σ0 > 0. Continuous in θ̂.
    """
    if not M > 0:
        raise ValueError(f"M must be > 0, got {M}")
    norm = float(np.linalg.norm(_vec(theta_hat)))
    if norm < M:
        return 0.0
    if norm < 2.0 * M:
        return sigma0 * (norm / M - 1.0)
    return float(sigma0)


def bounding_signal(qd: ArrayLike, v: ArrayLike, k0: float, f_q: float = 1.0) -> float:
    """Bounding signal of Eq. (17): m = k0 ‖q̇ + v‖ f(q).

    ``f_q`` is the value f(q) of the known function of assumption (A2),
    ‖∂D/∂t‖ ≤ γ f(q) (f = 1 for the two-link arm, after Eq. 12).
    """
    return float(k0) * float(np.linalg.norm(_vec(qd) + _vec(v))) * float(f_q)


def robust_adaptive_torque(Y: ArrayLike, theta_hat: ArrayLike, s: ArrayLike, KD: ArrayLike, m: float) -> np.ndarray:
    """Robust adaptive control law, Eqs. (16)–(17): u = Y θ̂ − m ψ − K_D s, ψ = m s,

    i.e. u = Y θ̂ − m² s − K_D s with m from :func:`bounding_signal`.
    """
    Y, theta_hat, s = np.asarray(Y, dtype=float), _vec(theta_hat), _vec(s)
    psi = m * s
    return Y @ theta_hat - m * psi - _mat(KD, s.size) @ s


def robust_adaptive_update(
    Y: ArrayLike, s: ArrayLike, theta_hat: ArrayLike, Gamma: ArrayLike, sigma: float
) -> np.ndarray:
    """σ-modified update law, Eqs. (18) and (32): θ̂̇ = −Γ⁻¹ (Yᵀ s + σ θ̂).

    ``sigma`` is σ(t) = :func:`switching_sigma` (θ̂(t), M, σ0) (or a constant σ0,
    the fixed σ-modification discussed before Eq. 40; σ = 0 gives Eq. 14).
    """
    Y, s, theta_hat = np.asarray(Y, dtype=float), _vec(s), _vec(theta_hat)
    return -_solve_gamma(Gamma, Y.T @ s + sigma * theta_hat)


# -- unmodeled dynamics (Eqs. 27–32, 41–44) ----------------------------------------------------


def unmodeled_bounding_signals(k10: float, k20: float, n: int, f1: float, f2: float) -> tuple[float, float]:
    """Bounding signals m1, m2 of Eq. (28): m1 = k10 √n f1(q̇), m2 = k20 √n f2(q).

    ``f1``, ``f2`` are the values of the known bounds of assumption (A3),
    ‖(g1(q̇))_t‖∞ ≤ f1(q̇(t)), ‖(g2(q))_t‖∞ ≤ f2(q(t)), at the current state.
    """
    root_n = float(np.sqrt(n))
    return float(k10) * root_n * float(f1), float(k20) * root_n * float(f2)


def phi_ji(s: ArrayLike, m_j: float, lam_j: ArrayLike, delta_j: ArrayLike) -> np.ndarray:
    """Saturated switching function of Eq. (41) (Eq. 30 for j = 3), per joint i:

    φ_ji = λ_ji sign(s_i m_j)      if |s_i m_j| ≥ δ_ji,
    φ_ji = λ_ji s_i m_j / δ_ji     if |s_i m_j| < δ_ji,

    with δ_ji > 0 (Eqs. 31, 42). Continuous in s and m_j (both branches equal
    λ_ji sign(s_i m_j) at |s_i m_j| = δ_ji); sᵢ φ_ji has the sign of m_j.
    """
    s = _vec(s)
    n = s.size
    lam = _per_joint(lam_j, n, "lam")
    delta = _per_joint(delta_j, n, "delta")
    if np.any(delta <= 0):
        raise ValueError("delta must be > 0")
    x = s * m_j
    return np.where(np.abs(x) >= delta, lam * np.sign(x), lam * x / delta)


def phi3(s: ArrayLike, m3: float, lam: ArrayLike, delta: ArrayLike) -> np.ndarray:
    """φ3 of Eq. (30) (ERRATA): φ3i = λi sign(si m3) if |si m3| ≥ δi, else λi si m3/δi.

    0 < λi < 1 and δi > 0 (Eq. 31); λi bounds the gain μi of the unmodeled
    input dynamics H3 that Theorem 2 tolerates.
    """
    return phi_ji(s, m3, lam, delta)


def phi_vs(s: ArrayLike, m: float, lam: ArrayLike) -> np.ndarray:
    """Variable-structure limit δ → 0 of Eq. (41), Eq. (44):

    φ_ji = λ_ji sign(s_i m_j) if s_i m_j ≠ 0, and 0 if s_i m_j = 0.
    """
    s = _vec(s)
    return _per_joint(lam, s.size, "lam") * np.sign(s * m)


def unmodeled_torque(
    Y: ArrayLike,
    theta_hat: ArrayLike,
    s: ArrayLike,
    KD: ArrayLike,
    m1: float,
    m2: float,
    m3: float,
    lam: ArrayLike,
    delta: ArrayLike,
) -> np.ndarray:
    """Robust adaptive law for unmodeled dynamics, Eqs. (27)–(31):

    u = Y θ̂ − m1 φ1 − m2 φ2 − m3 φ3 − K_D s,  φ1 = m1 s,  φ2 = m2 s,  φ3 of Eq. (30),

    i.e. u = Y θ̂ − (m1² + m2²) s − m3 φ3(s, m3) − K_D s. ``m1``, ``m2`` from
    :func:`unmodeled_bounding_signals`; ``m3`` = ‖u_t‖∞ is a state — see the
    module docstring and :func:`unmodeled_step` for the discrete rule.
    θ̂ follows Eq. (32) = :func:`robust_adaptive_update`.
    """
    Y, theta_hat, s = np.asarray(Y, dtype=float), _vec(theta_hat), _vec(s)
    phi1 = m1 * s
    phi2 = m2 * s
    return Y @ theta_hat - m1 * phi1 - m2 * phi2 - m3 * phi3(s, m3, lam, delta) - _mat(KD, s.size) @ s


def unmodeled_torque_known_bounds(
    Y: ArrayLike,
    theta_hat: ArrayLike,
    s: ArrayLike,
    KD: ArrayLike,
    m: tuple[float, float, float],
    lam: ArrayLike,
    delta: ArrayLike | None,
) -> np.ndarray:
    """Eq. (27) with all three φ_j from Eq. (41) (known bounds, assumption A3a):

    u = Y θ̂ − Σ_{j=1..3} m_j φ_j − K_D s.

    ``m`` = (m1, m2, m3); ``lam`` and ``delta`` have shape (3, n) (row j − 1 is
    λ_j·, δ_j·; a scalar, or 3 values — one per j — broadcast), with
    λ_1i ≥ γ_1i/k10, λ_2i ≥ γ_2i/k20 (Eq. 42; the paper prints k10 twice),
    0 < λ_3i < 1. ``delta=None`` gives the variable-structure law (44).
    """
    Y, theta_hat, s = np.asarray(Y, dtype=float), _vec(theta_hat), _vec(s)
    n = s.size
    lam3 = _per_j(lam, n, "lam")
    u = Y @ theta_hat - _mat(KD, n) @ s
    if delta is None:
        for j in range(3):
            u = u - m[j] * phi_vs(s, m[j], lam3[j])
        return u
    delta3 = _per_j(delta, n, "delta")
    for j in range(3):
        u = u - m[j] * phi_ji(s, m[j], lam3[j], delta3[j])
    return u


def _per_j(x: ArrayLike, n: int, name: str) -> np.ndarray:
    """(3, n) array from a scalar, a length-3 sequence (one value per j) or a (3, n) array."""
    a = np.asarray(x, dtype=float)
    if a.ndim == 0:
        return np.full((3, n), float(a))
    if a.ndim == 1 and a.size == 3:
        return np.repeat(a.reshape(3, 1), n, axis=1)
    if a.shape != (3, n):
        raise ValueError(f"{name}: expected a scalar, 3 values or a (3, {n}) array, got shape {a.shape}")
    return a


def unmodeled_step(
    Y: ArrayLike,
    theta_hat: ArrayLike,
    s: ArrayLike,
    KD: ArrayLike,
    m1: float,
    m2: float,
    m3: float,
    lam: ArrayLike,
    delta: ArrayLike,
) -> tuple[np.ndarray, float]:
    """One communication step of the m3 state of Eq. (28) ("causal running sup").

    Computes u_k = :func:`unmodeled_torque` (…, m3 = m3_k, …) and returns
    ``(u_k, m3_next)`` with m3_next = max(m3_k, maxᵢ |u_k,i|). Start with
    m3_0 = m3_init ≥ 0 (default 0). m3_k is then the sup of the applied
    (zero-order-held) torque over [0, t_k); this converges to ‖u_t‖∞ of
    Eq. (28) as the step h → 0 and needs no algebraic-loop iteration.
    """
    if m3 < 0:
        raise ValueError(f"m3 must be >= 0, got {m3}")
    u = unmodeled_torque(Y, theta_hat, s, KD, m1, m2, m3, lam, delta)
    return u, max(float(m3), float(np.max(np.abs(u))))


# -- integration of the adaptation state ------------------------------------------------------


def rk4_step(f: Callable[[np.ndarray], np.ndarray], x: ArrayLike, h: float) -> np.ndarray:
    """One classical fixed-step Runge–Kutta (RK4) step of ẋ = f(x):

    k1 = f(x), k2 = f(x + h/2 k1), k3 = f(x + h/2 k2), k4 = f(x + h k3),
    x⁺ = x + h/6 (k1 + 2 k2 + 2 k3 + k4).

    ``f`` is autonomous because the controller's inputs are held constant over
    the communication step (zero-order hold); e.g. for Eq. (18)
    ``f = lambda th: robust_adaptive_update(Y_k, s_k, th, Gamma, switching_sigma(th, M, sigma0))``.
    """
    x = _vec(x)
    k1 = _vec(f(x))
    k2 = _vec(f(x + 0.5 * h * k1))
    k3 = _vec(f(x + 0.5 * h * k2))
    k4 = _vec(f(x + h * k3))
    return x + (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4)
