"""Reference control laws (modelgen.control_laws) and trajectories (modelgen.trajectories).

Every expected value comes from an analytic formula, a defining property of
the law (e.g. the Lyapunov cancellation behind Eq. 14) or a second method
(finite differences, scipy.optimize, the analytic solution of a linear ODE) —
never from the function under test itself. The closed loops run the paper's
two-link arm (examples/robots/planar2*.yaml) with scipy's solve_ivp at
rtol = 1e-10 on ``num.forward_dynamics``.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Callable
from pathlib import Path

import numpy as np
import pytest
from reference import control_laws as cl
from reference import trajectories as tr
from scipy.integrate import solve_ivp
from scipy.optimize import fsolve

import modelgen

EXAMPLES = Path(__file__).resolve().parents[1] / "examples" / "robots"

FD_H = 1e-5  # central-difference step; truncation O(h²) ~ 1e-10, rounding ~ 1e-11


def fd(f: Callable[[float], np.ndarray], t: float, h: float = FD_H) -> np.ndarray:
    """Central finite difference of f at t."""
    return (f(t + h) - f(t - h)) / (2.0 * h)


def check_derivatives(gen: Callable[[float], tuple], times, tol: float = 1e-6) -> None:
    """q̇ and q̈ of a generator against central differences of q and q̇."""
    for t in times:
        _, qd, qdd = gen(t)
        np.testing.assert_allclose(qd, fd(lambda x: gen(x)[0], t), atol=tol, rtol=0)
        np.testing.assert_allclose(qdd, fd(lambda x: gen(x)[1], t), atol=tol, rtol=0)


# =====================================================================================
# trajectories
# =====================================================================================


def test_cubic_boundary_conditions_and_derivatives():
    q0, q1, T = np.array([0.2, -1.0]), np.array([1.4, 0.5]), 1.7
    v0, v1 = np.array([0.3, 0.0]), np.array([-0.2, 0.4])
    gen = lambda t: tr.cubic(q0, q1, T, t, v0=v0, v1=v1, t0=0.5)  # noqa: E731
    q, qd, _ = gen(0.5)
    np.testing.assert_allclose(q, q0, atol=1e-14)
    np.testing.assert_allclose(qd, v0, atol=1e-14)
    q, qd, _ = gen(0.5 + T)
    np.testing.assert_allclose(q, q1, atol=1e-14)
    np.testing.assert_allclose(qd, v1, atol=1e-13)
    # the cubic's acceleration is linear in time
    a = [gen(0.5 + x)[2] for x in (0.0, T / 2, T)]
    np.testing.assert_allclose(a[1], (a[0] + a[2]) / 2, atol=1e-12)
    check_derivatives(gen, np.linspace(0.6, 2.1, 7))
    # rest-to-rest default: the textbook 3τ² − 2τ³ blend
    tau = 0.3
    np.testing.assert_allclose(tr.cubic(q0, q1, T, tau * T)[0], q0 + (q1 - q0) * (3 * tau**2 - 2 * tau**3))


def test_quintic_boundary_conditions_continuity_and_derivatives():
    q0, q1, T = np.array([0.0, 0.5, -0.3]), np.array([1.0, -0.5, -0.3]), 2.0
    v0, v1 = np.array([0.5, 0.0, 0.1]), np.array([0.0, -0.3, 0.2])
    a0, a1 = np.array([0.0, 1.0, -0.4]), np.array([2.0, 0.0, 0.3])
    gen = lambda t: tr.quintic(q0, q1, T, t, v0=v0, v1=v1, a0=a0, a1=a1)  # noqa: E731
    for t, (p, v, a) in ((0.0, (q0, v0, a0)), (T, (q1, v1, a1))):
        got = gen(t)
        np.testing.assert_allclose(got[0], p, atol=1e-13)
        np.testing.assert_allclose(got[1], v, atol=1e-13)
        np.testing.assert_allclose(got[2], a, atol=1e-12)
    check_derivatives(gen, np.linspace(0.05, 1.95, 9))
    # rest-to-rest: the 10τ³ − 15τ⁴ + 6τ⁵ profile, symmetric about T/2
    q, qd, qdd = tr.quintic(q0, q1, T, 0.25 * T)
    tau = 0.25
    np.testing.assert_allclose(q, q0 + (q1 - q0) * (10 * tau**3 - 15 * tau**4 + 6 * tau**5), atol=1e-14)
    np.testing.assert_allclose(tr.quintic(q0, q1, T, T / 2)[2], 0.0, atol=1e-13)
    # held outside [0, T]
    for t, p in ((-1.0, q0), (T + 0.5, q1)):
        q, qd, qdd = tr.quintic(q0, q1, T, t)
        np.testing.assert_array_equal(q, p)
        np.testing.assert_array_equal(qd, 0.0)
        np.testing.assert_array_equal(qdd, 0.0)
    # rest-to-rest quintic is C² at the ends of the hold
    for t in (0.0, T):
        for side in (-1e-9, 1e-9):
            np.testing.assert_allclose(tr.quintic(q0, q1, T, t + side)[2], 0.0, atol=1e-7)


def test_lspb_profile_max_velocity_and_continuity():
    q0, q1, T = np.array([0.0, 2.0, 0.7]), np.array([1.0, -1.0, 0.7]), 2.0
    V = np.array([0.8, 2.4, 5.0])  # |Δ|/T = (0.5, 1.5, 0) < V ≤ 2|Δ|/T = (1, 3, 0)
    gen = lambda t: tr.lspb(q0, q1, T, t, V)  # noqa: E731
    tb = (V[:2] * T - np.abs(q1 - q0)[:2]) / V[:2]  # Spong: t_b = (q0 − q1 + V T)/V
    ts = np.linspace(0.0, T, 4001)
    qd = np.array([gen(t)[1] for t in ts])
    np.testing.assert_allclose(np.max(np.abs(qd[:, :2]), axis=0), V[:2], rtol=1e-12)
    np.testing.assert_array_equal(qd[:, 2], 0.0)  # Δ = 0: at rest, V ignored
    np.testing.assert_allclose(gen(T / 2)[1][:2], np.sign(q1 - q0)[:2] * V[:2], rtol=1e-14)
    np.testing.assert_allclose(gen(0.0)[0], q0, atol=1e-15)
    np.testing.assert_allclose(gen(T)[0], q1, atol=1e-14)
    np.testing.assert_allclose(gen(0.0)[1], 0.0, atol=1e-15)
    np.testing.assert_allclose(gen(T)[1], 0.0, atol=1e-15)
    # blend acceleration V/t_b, linear segment through the midpoint (q0 + q1)/2 at T/2
    np.testing.assert_allclose(np.abs(gen(0.5 * tb.min())[2][:2]), V[:2] / tb, rtol=1e-12)
    np.testing.assert_allclose(gen(T / 2)[0], (q0 + q1) / 2, atol=1e-14)
    # q and q̇ continuous at the breakpoints t_b, T − t_b
    for b in np.concatenate([tb, T - tb]):
        lo, hi = gen(b - 1e-9), gen(b + 1e-9)
        np.testing.assert_allclose(lo[0], hi[0], atol=1e-8)
        np.testing.assert_allclose(lo[1], hi[1], atol=1e-7)
    away = [t for t in np.linspace(0.05, 1.95, 20) if np.min(np.abs(np.concatenate([tb, T - tb]) - t)) > 1e-3]
    check_derivatives(gen, away)
    # bang-bang limit V = 2|Δ|/T is feasible: t_b = T/2, peak speed at T/2
    q, qd, _ = tr.lspb(0.0, 1.0, 2.0, 1.0, 1.0)
    np.testing.assert_allclose([q[0], qd[0]], [0.5, 1.0], rtol=1e-14)
    for bad in (0.5, 0.4, 1.2):  # V ≤ |Δ|/T or V > 2|Δ|/T
        with pytest.raises(ValueError, match="LSPB"):
            tr.lspb(0.0, 1.0, 2.0, 0.3, bad)


def test_via_points_blends():
    times = np.array([0.0, 1.0, 2.5, 4.0])
    P = np.array([[0.0, 0.0], [1.0, 0.5], [0.5, 1.0], [2.0, 0.0]])
    tb = 0.4
    gen = lambda t: tr.via_points(times, P, t, tb)  # noqa: E731
    # start and end at rest on the first and last point, held outside
    for t, p in ((0.0, P[0]), (-1.0, P[0]), (4.0, P[-1]), (5.0, P[-1])):
        q, qd, _ = gen(t)
        np.testing.assert_allclose(q, p, atol=1e-14)
        np.testing.assert_allclose(qd, 0.0, atol=1e-14)
    # interior straight segments have the slope between consecutive via points
    np.testing.assert_allclose(gen(1.75)[1], (P[2] - P[1]) / 1.5, rtol=1e-13)
    np.testing.assert_allclose(gen(1.75)[2], 0.0, atol=0)
    # first segment aims at P[1] from the anchor t0 + tb/2: slope (P1 − P0)/(t1 − t0 − tb/2)
    np.testing.assert_allclose(gen(0.5)[1], (P[1] - P[0]) / (1.0 - tb / 2), rtol=1e-13)
    # an interior via point is missed by |ΔV| t_b / 8 (parabola between two lines)
    v_in, v_out = (P[1] - P[0]) / (1.0 - tb / 2), (P[2] - P[1]) / 1.5
    np.testing.assert_allclose(gen(1.0)[0] - P[1], (v_out - v_in) * tb / 8, atol=1e-13)
    # continuity of q and q̇ everywhere (blend ends included), FD away from breakpoints
    breaks = np.array([0.0, tb, 1 - tb / 2, 1 + tb / 2, 2.5 - tb / 2, 2.5 + tb / 2, 4 - tb, 4.0])
    for b in breaks:
        lo, hi = gen(b - 1e-9), gen(b + 1e-9)
        np.testing.assert_allclose(lo[0], hi[0], atol=1e-8)
        np.testing.assert_allclose(lo[1], hi[1], atol=1e-7)
    away = [t for t in np.linspace(0.02, 3.98, 40) if np.min(np.abs(breaks - t)) > 1e-3]
    check_derivatives(gen, away)
    # q̇ integrates to q (trapezoid on a fine grid) — a second check of the bookkeeping
    ts = np.linspace(0.0, 4.0, 40001)
    qd = np.array([gen(t)[1] for t in ts])
    integral = np.sum((qd[1:] + qd[:-1]) / 2 * np.diff(ts)[:, None], axis=0)
    np.testing.assert_allclose(integral, P[-1] - P[0], atol=1e-7)
    with pytest.raises(ValueError, match="overlap"):
        tr.via_points(times, P, 1.0, 1.2)
    with pytest.raises(ValueError, match="increasing"):
        tr.via_points([0.0, 2.0, 1.0], P[:3], 1.0, 0.1)


def test_sinusoid():
    A, w, ph, c = np.array([0.5, 0.4]), np.array([1.0, 1.5]), np.array([0.0, 0.3]), np.array([0.2, 0.6])
    gen = lambda t: tr.sinusoid(A, w, ph, c, t)  # noqa: E731
    q, _, qdd = gen(0.7)
    np.testing.assert_allclose(q, [0.2 + 0.5 * math.sin(0.7), 0.6 + 0.4 * math.sin(1.05 + 0.3)], rtol=1e-15)
    np.testing.assert_allclose(qdd, -(w**2) * (q - c), rtol=1e-14)
    check_derivatives(gen, np.linspace(0.0, 5.0, 6))


# =====================================================================================
# control laws: algebraic properties
# =====================================================================================

RNG = np.random.default_rng(20240607)


def test_signals_match_eqs_6_7_and_vdot_is_dv_dt():
    Lam = np.array([[4.0, 0.5], [-0.3, 3.0]])  # non-symmetric, eigenvalues with positive real parts
    des = lambda t: tr.quintic([0.0, 0.5], [1.0, -0.5], 2.0, t)  # noqa: E731
    q_of = lambda t: np.array([0.3 * math.sin(2 * t), 0.1 + t**2 / 4])  # noqa: E731
    qd_of = lambda t: np.array([0.6 * math.cos(2 * t), t / 2])  # noqa: E731
    for t in (0.3, 1.1, 1.7):
        e, edot, v, vd, s = cl.slotine_li_signals(q_of(t), qd_of(t), *des(t), Lam)
        np.testing.assert_allclose(e, q_of(t) - des(t)[0], atol=1e-15)
        np.testing.assert_allclose(edot, fd(lambda x: q_of(x) - des(x)[0], t), atol=1e-8)
        np.testing.assert_allclose(s, edot + Lam @ e, atol=1e-14)  # Eq. (7)
        np.testing.assert_allclose(v, qd_of(t) - s, atol=1e-15)  # Eq. (6)
        v_of = lambda x: cl.slotine_li_signals(q_of(x), qd_of(x), *des(x), Lam)[2]  # noqa: E731
        np.testing.assert_allclose(vd, fd(v_of, t), atol=1e-8)  # v̇ = d v / d t, no q̈ needed


def test_slotine_li_update_cancels_cross_term(planar2):
    """With θ̂̇ of Eq. (14), sᵀ Y θ̃ + θ̃ᵀ Γ θ̂̇ = 0: the step from Eq. (15) to V̇ = −sᵀK_D s."""
    num = modelgen.numeric(planar2)
    r = num.theta.size
    B = RNG.normal(size=(r, r))
    for Gamma in (0.7, np.linspace(0.5, 2.0, r), B @ B.T + r * np.eye(r)):
        q, qd, v, vd, s = (RNG.normal(size=2) for _ in range(5))
        Y = num.Y(q, qd, v, vd)
        th_tilde = RNG.normal(size=r)
        rate = cl.slotine_li_update(Y, s, Gamma)
        G = Gamma * np.eye(r) if np.ndim(Gamma) == 0 else (np.diag(Gamma) if np.ndim(Gamma) == 1 else Gamma)
        assert abs(s @ Y @ th_tilde + th_tilde @ G @ rate) < 1e-10 * (1 + abs(s @ Y @ th_tilde))
        np.testing.assert_allclose(G @ rate, -Y.T @ s, atol=1e-12)  # Γ θ̂̇ = −Yᵀ s
    u = cl.slotine_li_torque(Y, th_tilde, s, np.diag([3.0, 5.0]))
    np.testing.assert_allclose(u, Y @ th_tilde - np.array([3.0 * s[0], 5.0 * s[1]]), atol=1e-14)
    # σ-modified law (18) reduces to (14) for σ = 0 and adds −Γ⁻¹ σ θ̂
    th = RNG.normal(size=r)
    np.testing.assert_allclose(cl.robust_adaptive_update(Y, s, th, 2.0, 0.0), -(Y.T @ s) / 2.0, atol=1e-15)
    np.testing.assert_allclose(cl.robust_adaptive_update(Y, s, th, 2.0, 0.3), -(Y.T @ s + 0.3 * th) / 2.0, atol=1e-15)


def test_lyapunov_value():
    s, D = np.array([1.0, -2.0]), np.array([[2.0, 0.5], [0.5, 1.0]])
    tt, G = np.array([1.0, 2.0, 3.0]), np.array([1.0, 0.5, 2.0])
    # sᵀDs = 2 − 2 + 4 = 4; θ̃ᵀΓθ̃ = 1 + 2 + 18 = 21
    assert cl.lyapunov(s, D, tt, G) == pytest.approx(12.5, abs=1e-15)
    assert cl.lyapunov(s, D, tt, np.diag(G)) == pytest.approx(12.5, abs=1e-15)
    assert cl.lyapunov(s, D, tt, 2.0) == pytest.approx(0.5 * (4 + 28), abs=1e-15)


def test_switching_sigma_eq19():
    M, s0 = 3.0, 0.8
    direction = np.array([1.0, 2.0, -2.0]) / 3.0  # unit vector
    sig = lambda r: cl.switching_sigma(r * direction, M, s0)  # noqa: E731
    assert sig(0.0) == 0.0 and sig(2.999) == 0.0
    assert sig(4.5) == pytest.approx(0.5 * s0, rel=1e-14)  # σ0 (‖θ‖/M − 1) at 1.5 M
    assert sig(6.0) == s0 and sig(100.0) == s0
    eps = 1e-9
    for r in (M, 2 * M):  # continuity at M and 2M (Fig. 3)
        assert abs(sig(r - eps) - sig(r + eps)) < 1e-8
        assert abs(sig(r) - sig(r + eps)) < 1e-8
    # monotone non-decreasing in ‖θ‖
    vals = [sig(r) for r in np.linspace(0, 8, 801)]
    assert np.all(np.diff(vals) >= 0)


def test_bounding_signal_and_robust_torque(planar2):
    qd, v = np.array([0.3, -1.2]), np.array([0.9, 0.4])
    m = cl.bounding_signal(qd, v, 2.5, f_q=1.5)
    assert m == pytest.approx(2.5 * math.hypot(1.2, -0.8) * 1.5, rel=1e-15)
    num = modelgen.numeric(planar2)
    Y = num.Y([0.1, 0.2], qd, v, [0.5, -0.5])
    th, s = num.theta * 0.9, np.array([0.05, -0.02])
    u = cl.robust_adaptive_torque(Y, th, s, [4.0, 6.0], m)
    np.testing.assert_allclose(u, Y @ th - (m**2 + np.array([4.0, 6.0])) * s, atol=1e-13)
    np.testing.assert_allclose(cl.robust_adaptive_torque(Y, th, s, 4.0, 0.0), cl.slotine_li_torque(Y, th, s, 4.0))


def test_phi3_eq30_continuity_sign_and_bound():
    lam, delta = np.array([0.4, 0.9]), np.array([0.05, 0.2])
    m3 = 2.0
    # at |s_i m3| = δ_i both branches give λ_i sign(s_i)
    for sign in (1.0, -1.0):
        s_edge = sign * delta / m3
        for eps in (-1e-10, 0.0, 1e-10):
            np.testing.assert_allclose(cl.phi3(s_edge * (1 + eps), m3, lam, delta), sign * lam, atol=1e-9)
    np.testing.assert_allclose(cl.phi3([0.01, -0.03], m3, lam, delta), [0.4 * 0.02 / 0.05, -0.9 * 0.06 / 0.2])
    np.testing.assert_allclose(cl.phi3([1.0, -1.0], m3, lam, delta), [0.4, -0.9])
    np.testing.assert_array_equal(cl.phi3([0.3, -0.7], 0.0, lam, delta), 0.0)  # m3 = 0 ⇒ linear branch, 0
    s_grid = np.linspace(-0.3, 0.3, 6001)
    for m in (0.0, 0.5, 2.0, 10.0):
        vals = np.array([cl.phi3([x, x], m, lam, delta) for x in s_grid])
        assert np.all(s_grid[:, None] * vals >= 0)  # sᵀφ3 ≥ 0 (used for Eq. 39)
        assert np.all(np.abs(vals) <= lam + 1e-15)
        assert np.max(np.abs(np.diff(vals, axis=0))) < 0.1  # no jump on a fine grid
        # Eq. (35): |m3 (|s_i| λ_i − s_i φ3i)| ≤ 2 λ_i δ_i (exactly: ≤ λ_i δ_i / 4)
        gap = np.abs(m * (np.abs(s_grid)[:, None] * lam - s_grid[:, None] * vals))
        assert np.all(gap <= lam * delta / 4 + 1e-15)


def test_phi_ji_variable_structure_limit_and_unmodeled_torque(planar2):
    s = np.array([0.2, -0.01])
    lam = np.array([0.5, 0.7])
    np.testing.assert_array_equal(cl.phi_vs(s, 3.0, lam), [0.5, -0.7])
    np.testing.assert_array_equal(cl.phi_vs([0.0, 0.2], 3.0, lam), [0.0, 0.7])  # Eq. (44): 0 where s m = 0
    np.testing.assert_allclose(cl.phi_ji(s, 3.0, lam, 1e-12), cl.phi_vs(s, 3.0, lam))  # δ → 0
    num = modelgen.numeric(planar2)
    Y = num.Y([0.4, -0.1], [0.2, 0.3], [0.1, 0.1], [0.0, 1.0])
    th = num.theta * 1.1
    m1, m2 = cl.unmodeled_bounding_signals(0.5, 0.25, 2, f1=2.0, f2=4.0)
    assert (m1, m2) == pytest.approx((0.5 * math.sqrt(2) * 2.0, 0.25 * math.sqrt(2) * 4.0), rel=1e-15)
    m3, delta, KD = 7.0, np.array([0.5, 0.5]), np.array([10.0, 8.0])
    u = cl.unmodeled_torque(Y, th, s, KD, m1, m2, m3, lam, delta)
    # by hand: |s m3| = (1.4, 0.07) → φ3 = (λ1, λ2·(−0.07)/0.5)
    phi3 = np.array([0.5, 0.7 * (-0.07) / 0.5])
    expected = Y @ th - (m1**2 + m2**2) * s - m3 * phi3 - KD * s
    np.testing.assert_allclose(u, expected, atol=1e-13)
    # with φ1, φ2 as linear terms the known-bounds form (41) differs, but with m1 = m2 = 0 they agree
    lam3, delta3 = np.vstack([lam, lam, lam]), np.vstack([delta, delta, delta])
    u41 = cl.unmodeled_torque_known_bounds(Y, th, s, KD, (0.0, 0.0, m3), lam3, delta3)
    np.testing.assert_allclose(u41, cl.unmodeled_torque(Y, th, s, KD, 0.0, 0.0, m3, lam, delta), atol=1e-13)
    u41 = cl.unmodeled_torque_known_bounds(Y, th, s, KD, (m1, m2, m3), [0.6, 0.3, 0.5], None)
    expected = Y @ th - KD * s - np.sign(s) * (0.6 * m1 + 0.3 * m2 + 0.5 * m3)
    np.testing.assert_allclose(u41, expected, atol=1e-13)


def test_unmodeled_step_running_sup():
    Y, th, s = np.eye(2), np.array([3.0, -5.0]), np.array([0.1, -0.2])
    u, m3 = cl.unmodeled_step(Y, th, s, 1.0, 0.0, 0.0, 0.0, 0.5, 0.1)
    np.testing.assert_allclose(u, th - s)  # m3_0 = 0 ⇒ no φ3 term in u_0
    assert m3 == pytest.approx(4.8)  # max |u_0|
    u, m3b = cl.unmodeled_step(Y, np.array([0.0, 0.0]), s, 1.0, 0.0, 0.0, m3, 0.5, 0.1)
    assert m3b == m3  # smaller torque: the running sup is kept
    np.testing.assert_allclose(u, -s - m3 * 0.5 * np.sign(s))  # |s m3| ≥ δ: saturated branch


def test_rk4_step_is_fourth_order_taylor():
    a, h, x0 = -1.3, 0.2, np.array([1.0, -2.0])
    z = a * h
    expected = x0 * (1 + z + z**2 / 2 + z**3 / 6 + z**4 / 24)  # RK4 on a linear ODE
    np.testing.assert_allclose(cl.rk4_step(lambda x: a * x, x0, h), expected, rtol=1e-15)
    # constant rate (held inputs, Eq. 14): RK4 = Euler
    rate = np.array([0.5, -0.25])
    np.testing.assert_allclose(cl.rk4_step(lambda x: rate, x0, h), x0 + h * rate, rtol=1e-15)


def test_pd_and_inverse_dynamics_formulas():
    q, qd, q_d = np.array([0.1, 0.5]), np.array([-0.2, 0.3]), np.array([0.4, 0.4])
    Kp, Kd = np.array([100.0, 50.0]), np.array([20.0, 10.0])
    np.testing.assert_allclose(cl.pd_joint(q, qd, q_d, Kp, Kd), [100 * 0.3 + 20 * 0.2, 50 * (-0.1) - 10 * 0.3])
    np.testing.assert_allclose(cl.pd_gravity(q, qd, q_d, Kp, Kd, [1.0, 2.0]), [35.0, -6.0])
    qd_d, qdd_d = np.array([0.2, -0.1]), np.array([1.0, 0.5])
    chi0, chi1 = np.array([25.0, 9.0]), np.array([10.0, 6.0])
    Mbar, hbar = np.array([[2.0, 0.3], [0.3, 1.0]]), np.array([0.5, -0.5])
    u = cl.inverse_dynamics_control(q, qd, q_d, qd_d, qdd_d, Mbar, hbar, chi0, chi1)
    rbar = cl.inverse_dynamics_reference(q_d, qd_d, qdd_d, chi0, chi1)
    np.testing.assert_allclose(rbar, qdd_d + chi1 * qd_d + chi0 * q_d)
    Va55 = -chi0 * q - chi1 * qd + rbar  # Eq. (55) as printed
    np.testing.assert_allclose(u, Mbar @ Va55 + hbar, atol=1e-13)


# =====================================================================================
# closed loops on the two-link arm
# =====================================================================================

RTOL, ATOL = 1e-10, 1e-12


def simulate(rhs, x0, breaks, t_eval):
    """solve_ivp on each interval between breakpoints (parameter jumps); states at t_eval."""
    out = np.empty((len(t_eval), len(x0)))
    x = np.asarray(x0, dtype=float)
    t_eval = np.asarray(t_eval)
    for a, b in itertools.pairwise(breaks):
        sol = solve_ivp(rhs, (a, b), x, method="DOP853", rtol=RTOL, atol=ATOL, dense_output=True)
        assert sol.success, sol.message
        idx = (t_eval >= a) & ((t_eval < b) | (b == breaks[-1]))
        if np.any(idx):
            out[idx] = sol.sol(t_eval[idx]).T
        x = sol.y[:, -1]
    return out


@pytest.fixture(scope="module")
def arm(planar2):
    return modelgen.numeric(planar2)


@pytest.fixture(scope="module")
def arm_payload():
    return modelgen.numeric(modelgen.derive(modelgen.load_robot(EXAMPLES / "planar2_payload.yaml")))


def test_slotine_li_lyapunov_decreases_and_error_converges(arm):
    """(a) Eqs. (13)–(15): V non-increasing, V + ∫ sᵀK_D s = V(0), e → 0, θ̂ bounded."""
    num = arm
    theta = num.theta
    Lam, KD = 5.0, np.array([10.0, 10.0])
    Gamma = np.array([0.1] * 6 + [0.002] * 3)  # Γ of V; adaptation gain Γ⁻¹ (fast on gravity terms)
    des = lambda t: tr.quintic([0.0, 0.5], [1.0, -0.5], 2.0, t)  # noqa: E731

    def rhs(t, x):
        q, qd, th = x[:2], x[2:4], x[4:-1]
        _, _, v, vd, s = cl.slotine_li_signals(q, qd, *des(t), Lam)
        Y = num.Y(q, qd, v, vd)
        u = cl.slotine_li_torque(Y, th, s, KD)
        return np.concatenate([qd, num.forward_dynamics(q, qd, u), cl.slotine_li_update(Y, s, Gamma), [s @ (KD * s)]])

    x0 = np.concatenate([des(0.0)[0] + [0.1, -0.1], des(0.0)[1], 0.5 * theta, [0.0]])
    ts = np.linspace(0.0, 5.0, 1001)
    X = simulate(rhs, x0, [0.0, 5.0], ts)
    V, E = np.empty(ts.size), np.empty(ts.size)
    for k, (t, x) in enumerate(zip(ts, X)):
        e, _, _, _, s = cl.slotine_li_signals(x[:2], x[2:4], *des(t), Lam)
        V[k] = 0.5 * (s @ num.D(x[:2]) @ s + (x[4:-1] - theta) @ (Gamma * (x[4:-1] - theta)))  # Eq. (15)
        E[k] = np.linalg.norm(e)
    assert np.all(np.diff(V) <= 1e-9), np.max(np.diff(V))
    np.testing.assert_allclose(V + X[:, -1], V[0], atol=1e-8)  # dV/dt = −sᵀ K_D s exactly
    assert V[-1] < 0.9 * V[0]
    assert np.max(E[ts >= 3.0]) < 1e-3, np.max(E[ts >= 3.0])
    # θ̂ bounded: θ̃ᵀΓθ̃ ≤ 2 V(0) along the whole solution
    th_tilde = X[:, 4:-1] - theta
    assert np.all(np.einsum("ki,i,ki->k", th_tilde, Gamma, th_tilde) <= 2 * V[0] + 1e-9)


def test_sigma_modification_bounded_and_k0_reduces_error(arm_payload):
    """(b) Eqs. (16)–(20) on the jumping payload: bounded signals; larger k0, smaller mean error."""
    num = arm_payload
    Lam, KD, Gamma, M, sigma0 = 5.0, 5.0, 1.0, 30.0, 1.0
    assert max(np.linalg.norm(num.theta_at(t)) for t in (0.0, 1.0, 3.0)) < M  # M bounds sup ‖θ*(t)‖
    A, w, ph, c = np.array([0.5, 0.4]), np.array([1.0, 1.5]), np.array([0.0, 0.3]), np.array([0.2, 0.6])
    des = lambda t: tr.sinusoid(A, w, ph, c, t)  # noqa: E731
    # a pessimistic initial estimate, 1.5 × the loaded parameters: ‖θ̂(0)‖ ≈ 42 > M, so σ acts from the start
    theta0 = 1.5 * num.theta_at(2.0)
    assert np.linalg.norm(theta0) > M
    ts = np.linspace(0.0, 4.0, 801)
    mse = {}
    for k0 in (0.0, 2.0, 5.0):

        def rhs(t, x, k0=k0):
            q, qd, th = x[:2], x[2:4], x[4:]
            _, _, v, vd, s = cl.slotine_li_signals(q, qd, *des(t), Lam)
            Y = num.Y(q, qd, v, vd)
            u = cl.robust_adaptive_torque(Y, th, s, KD, cl.bounding_signal(qd, v, k0))
            rate = cl.robust_adaptive_update(Y, s, th, Gamma, cl.switching_sigma(th, M, sigma0))
            return np.concatenate([qd, num.forward_dynamics(q, qd, u, t), rate])

        X = simulate(rhs, np.concatenate([des(0.0)[0], des(0.0)[1], theta0]), [0.0, 1.0, 3.0, 4.0], ts)
        assert np.all(np.isfinite(X))
        assert np.max(np.linalg.norm(X[:, 4:], axis=1)) < 2 * M
        assert np.max(np.abs(X[:, 2:4])) < 5.0
        err2 = np.sum((X[:, :2] - np.array([des(t)[0] for t in ts])) ** 2, axis=1)
        last = ts >= 2.0  # the last two seconds: loaded, then released at t = 3 s
        mse[k0] = float(np.mean(err2[last]))
    assert mse[2.0] < 0.8 * mse[0.0], mse
    assert mse[5.0] < 0.5 * mse[2.0], mse


def test_pd_gravity_reaches_set_point_plain_pd_does_not(arm):
    """(c) Eq. (52) has zero steady-state error; Eq. (51) settles where K_p (q_d − q*) = φ(q*)."""
    num = arm
    Kp, Kd = np.array([100.0, 60.0]), np.array([20.0, 10.0])
    q_d = np.array([math.pi / 4, math.pi / 6])
    x0 = np.zeros(4)
    ts = np.array([0.0, 8.0])

    def rhs_pdg(t, x):
        q, qd = x[:2], x[2:]
        return np.concatenate([qd, num.forward_dynamics(q, qd, cl.pd_gravity(q, qd, q_d, Kp, Kd, num.phi(q)))])

    def rhs_pd(t, x):
        q, qd = x[:2], x[2:]
        return np.concatenate([qd, num.forward_dynamics(q, qd, cl.pd_joint(q, qd, q_d, Kp, Kd))])

    xf = simulate(rhs_pdg, x0, [0.0, 8.0], ts)[-1]
    np.testing.assert_allclose(xf[:2], q_d, atol=1e-7)
    np.testing.assert_allclose(xf[2:], 0.0, atol=1e-6)
    xf = simulate(rhs_pd, x0, [0.0, 8.0], ts)[-1]
    q_star = fsolve(lambda q: Kp * (q_d - q) - num.phi(q), q_d, xtol=1e-12)
    np.testing.assert_allclose(xf[:2], q_star, atol=1e-7)
    e_ss = q_d - xf[:2]  # PD error convention q̃ = q_d − q
    assert np.min(np.abs(e_ss)) > 1e-2  # a visible steady-state error under gravity
    np.testing.assert_allclose(e_ss, num.phi(xf[:2]) / Kp, atol=1e-7)  # e_ss = +K_p⁻¹ φ(q*) (ERRATA sign)
    assert e_ss[0] > 0  # the arm sags below the set point


def _second_order_free_response(e0: float, ed0: float, chi0: float, chi1: float, t: np.ndarray) -> np.ndarray:
    """Analytic solution of ë + χ1 ė + χ0 e = 0, e(0) = e0, ė(0) = ė0."""
    disc = chi1**2 - 4 * chi0
    if abs(disc) < 1e-12:  # critically damped, double root −χ1/2
        a = -chi1 / 2
        return (e0 + (ed0 - a * e0) * t) * np.exp(a * t)
    if disc > 0:
        r1, r2 = (-chi1 + math.sqrt(disc)) / 2, (-chi1 - math.sqrt(disc)) / 2
        c2 = (ed0 - r1 * e0) / (r2 - r1)
        return (e0 - c2) * np.exp(r1 * t) + c2 * np.exp(r2 * t)
    alpha, beta = -chi1 / 2, math.sqrt(-disc) / 2
    return np.exp(alpha * t) * (e0 * np.cos(beta * t) + (ed0 - alpha * e0) / beta * np.sin(beta * t))


def test_inverse_dynamics_error_follows_linear_ode(arm):
    """(d) Eqs. (53)–(55) with the exact model: ë + χ1 ė + χ0 e = 0 per joint."""
    num = arm
    chi0, chi1 = np.array([25.0, 29.0]), np.array([10.0, 4.0])  # joint 1 critically damped, joint 2 −2 ± 5i
    A, w, ph, c = np.array([0.5, 0.4]), np.array([1.0, 1.5]), np.array([0.0, 0.3]), np.array([0.2, 0.6])
    des = lambda t: tr.sinusoid(A, w, ph, c, t)  # noqa: E731

    def rhs(t, x):
        q, qd = x[:2], x[2:]
        Mbar = num.D(q)  # no actuators in planar2.yaml: J = B̄ = 0
        hbar = num.C(q, qd) @ qd + num.phi(q)
        u = cl.inverse_dynamics_control(q, qd, *des(t), Mbar, hbar, chi0, chi1)
        return np.concatenate([qd, num.forward_dynamics(q, qd, u)])

    e0, ed0 = np.array([0.2, -0.3]), np.array([0.5, 0.1])
    q_d0, qd_d0, _ = des(0.0)
    ts = np.linspace(0.0, 4.0, 401)
    X = simulate(rhs, np.concatenate([q_d0 + e0, qd_d0 + ed0]), [0.0, 4.0], ts)
    E = X[:, :2] - np.array([des(t)[0] for t in ts])
    for i in range(2):
        np.testing.assert_allclose(E[:, i], _second_order_free_response(e0[i], ed0[i], chi0[i], chi1[i], ts), atol=1e-6)


def test_unmodeled_controller_with_causal_m3_stays_bounded(arm):
    """Eqs. (27)–(32) in a sampled loop with the documented m3 rule, against input and velocity
    unmodeled dynamics H3[u] = μ/(τ s + 1) u (μ < λ) and H1[q̇] = −b/(τ s + 1) q̇."""
    num = arm
    theta = num.theta
    h, n_steps = 2e-3, 1000
    Lam, KD, Gamma, M, sigma0 = 5.0, 10.0, np.array([0.1] * 6 + [0.002] * 3), 30.0, 1.0
    # δ large enough for the sampled loop: the linear branch of φ3 is a gain λ m3²/δ (see module docstring)
    lam, delta, mu, b, tau = 0.5, 5.0, 0.3, 0.5, 0.05
    des = lambda t: tr.quintic([0.0, 0.5], [1.0, -0.5], 1.5, t)  # noqa: E731
    x = np.concatenate([des(0.0)[0], des(0.0)[1], np.zeros(4)])  # q, q̇, filter states z3, z1
    th, m3 = 0.8 * theta, 0.0
    m3_hist, u_hist, e_hist = [], [], []
    for k in range(n_steps):
        t = k * h
        q, qd = x[:2], x[2:4]
        _, _, v, vd, s = cl.slotine_li_signals(q, qd, *des(t), Lam)
        Y = num.Y(q, qd, v, vd)
        m1, m2 = cl.unmodeled_bounding_signals(1.0, 0.0, 2, f1=float(np.max(np.abs(qd))), f2=0.0)
        m3_hist.append(m3)
        u, m3 = cl.unmodeled_step(Y, th, s, KD, m1, m2, m3, lam, delta)
        u_hist.append(u)
        e_hist.append(np.linalg.norm(q - des(t)[0]))

        def plant(y, u=u):
            q, qd, z3, z1 = y[:2], y[2:4], y[4:6], y[6:]
            return np.concatenate(
                [qd, num.forward_dynamics(q, qd, u + z3 + z1), (mu * u - z3) / tau, (-b * qd - z1) / tau]
            )

        x = cl.rk4_step(plant, x, h)  # plant, ZOH input

        def rate(p, Y=Y, s=s):
            return cl.robust_adaptive_update(Y, s, p, Gamma, cl.switching_sigma(p, M, sigma0))

        th = cl.rk4_step(rate, th, h)  # adaptation state, same RK4 over the held step
    u_hist = np.array(u_hist)
    running = np.maximum.accumulate(np.max(np.abs(u_hist), axis=1))
    np.testing.assert_array_equal(m3_hist[1:], running[:-1])  # m3_k = sup of torques output before t_k
    assert np.all(np.isfinite(x)) and np.all(np.isfinite(th))
    assert np.max(np.abs(u_hist)) < 200.0
    assert max(e_hist[-250:]) < 5e-3  # a residual error bounded as in Eq. (33)
