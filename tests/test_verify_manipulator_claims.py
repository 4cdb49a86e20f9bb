"""cosim check's manipulator groups (cosim/verify/manipulator_claims.py): the closed forms against the derived model,
the predictions against independent solutions, the quick groups passing on freshly built FMUs, and checks that fail
when the co-simulated controller or plant is not the one the theory is applied to."""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
import scipy.optimize
import scipy.signal

import cosim.verify.manipulator_claims as mc
from cosim.verify import Context, select
from modelgen.evaluation import numeric

PAYLOAD_OVERRIDES = {"M2": 1.5, "I2": 0.125}


def _by_name(checks):
    return {c.name: c for c in checks}


# ------------------------------------------------------------------------------------------------------------------
# the closed forms of the ERRATA against the model modelgen derives (CasADi, recursive Newton-Euler)


@pytest.mark.parametrize("overrides", [{}, PAYLOAD_OVERRIDES])
def test_closed_forms_equal_the_derived_model(planar2, overrides):
    num = numeric(planar2, **overrides)
    arm = replace(mc.Arm(), **overrides)
    rng = np.random.default_rng(7)
    for _ in range(20):
        q, qd, v, vd = rng.uniform(-2, 2, (4, 2))
        assert np.allclose(mc.inertia(arm, q), num.D(q), atol=1e-12)
        assert np.allclose(mc.gravity(arm, q), num.phi(q), atol=1e-12)
        assert np.allclose(mc.regressor(q, qd, v, vd), num.Y(q, qd, v, vd), atol=1e-12)
        assert np.allclose(mc.inertia_rate(arm, q, qd), num.Ddot(q, qd), atol=1e-12)
    assert np.allclose(arm.theta(), num.theta, atol=1e-12)


# ------------------------------------------------------------------------------------------------------------------
# the predictions against independent solutions (scipy, the derived model)


def test_pd_equilibria_solve_the_closed_form(planar2):
    num = numeric(planar2, **PAYLOAD_OVERRIDES)
    unloaded = numeric(planar2)
    q_d = np.array(mc.SET_POINT)
    for model, phi_hat in ((None, lambda q: 0.0), (mc.PAYLOAD, num.phi), (mc.UNLOADED, unloaded.phi)):
        expected = scipy.optimize.fsolve(
            lambda q, phi_hat=phi_hat: mc.KP * (q_d - q) + phi_hat(q) - num.phi(q), q_d, xtol=1e-13
        )
        assert np.allclose(mc.pd_equilibrium(mc.PAYLOAD, model), expected - q_d, atol=1e-11)


def test_inverse_dynamics_equilibrium(planar2):
    num, model = numeric(planar2, **PAYLOAD_OVERRIDES), numeric(planar2)
    q_d = np.array(mc.SET_POINT)

    def torque_balance(q):
        return model.D(q) @ (-mc.CHI0 * (q - q_d)) + model.phi(q) - num.phi(q)

    expected = scipy.optimize.fsolve(torque_balance, q_d, xtol=1e-13) - q_d
    assert np.allclose(mc.inverse_dynamics_equilibrium(mc.UNLOADED), expected, atol=1e-11)
    assert np.all(np.abs(expected) > 1e-4)  # a real steady-state error


def test_leakage_equilibrium_of_the_sigma_law(planar2):
    """At rest with σ = σ0: u = Yθ̂ − (K_D + m²)s = φ and Yᵀs + σ0θ̂ = 0, solved with the derived Y and φ."""
    num = numeric(planar2, **PAYLOAD_OVERRIDES)
    sigma0, k0 = 0.05, 1.0
    loop = mc.robust_loop("robust_sigma", 1.0, k0=k0, M_bound=1.0, sigma0=sigma0)
    q_d = np.array(mc.SET_POINT)

    def residual(x):
        e, theta = x[:2], x[2:]
        q, s = q_d + e, mc.LAMBDA * e
        Y = num.Y(q, np.zeros(2), -mc.LAMBDA * e, np.zeros(2))
        m2 = (k0 * np.linalg.norm(mc.LAMBDA * e)) ** 2
        return np.concatenate([Y @ theta - (mc.KD + m2) * s - num.phi(q), Y.T @ s + sigma0 * theta])

    start = np.concatenate([[0.0, 0.0], num.theta])
    expected = scipy.optimize.fsolve(residual, start, xtol=1e-13)
    e, theta = mc.leakage_equilibrium(loop, sigma0)
    assert np.allclose(e, expected[:2], atol=1e-10)
    assert np.allclose(theta, expected[2:], atol=1e-8)


def test_second_order_fit_recovers_a_sampled_free_response():
    h, omega, zeta = 1e-3, 12.0, 0.3
    t = np.arange(3000) * h
    e = mc.free_response(t, 0.1, -0.4, omega**2, 2 * zeta * omega)
    fitted_omega, fitted_zeta, residual = mc.second_order_fit(e, h)
    assert fitted_omega == pytest.approx(omega, rel=1e-9)
    assert fitted_zeta == pytest.approx(zeta, rel=1e-9)
    assert residual < 1e-9


def test_held_second_order_is_the_zero_order_hold_discretisation():
    """The poles of Eq. (55) under a held acceleration, against scipy's ZOH of the double integrator."""
    chi0, chi1, h = 400.0, 8.0, 1e-3
    A, B = np.array([[0.0, 1.0], [0.0, 0.0]]), np.array([[0.0], [1.0]])
    Ad, Bd, *_ = scipy.signal.cont2discrete((A, B, np.eye(2), np.zeros((2, 1))), h, method="zoh")
    pole = np.log(np.linalg.eigvals(Ad - Bd @ np.array([[chi0, chi1]])).astype(complex)[0]) / h
    omega, zeta = mc.held_second_order(chi0, chi1, h)
    assert omega == pytest.approx(abs(pole), rel=1e-10)
    assert zeta == pytest.approx(-pole.real / abs(pole), rel=1e-10)
    assert mc.held_second_order(chi0, chi1, 1e-7) == pytest.approx((20.0, 0.2), rel=1e-5)


@pytest.mark.parametrize("oscillating", [False, True])
def test_settled_bounds_what_is_left_of_a_transient(oscillating):
    t = np.arange(0, 10, 1e-3)
    decay = np.exp(-0.8 * t) * (np.cos(3 * t) if oscillating else 1.0)
    x = np.column_stack([0.25 + 0.1 * decay, -0.5 + 0.3 * decay])
    end, left = mc.settled(t, x, 1.0)
    assert np.all(np.abs(end - [0.25, -0.5]) <= left)
    envelope = np.array([0.1, 0.3]) * np.exp(-0.8 * t[-1])
    assert np.all(left < 10 * envelope)  # and not vacuous
    growing = np.column_stack([np.exp(0.1 * t), np.exp(0.1 * t)])
    assert np.all(np.isinf(mc.settled(t, growing, 1.0)[1]))


def test_sign_flip_rate():
    assert np.allclose(mc.sign_flip_rate(np.column_stack([(-1.0) ** np.arange(100), np.ones(100)])), [1.0, 0.0])


# ------------------------------------------------------------------------------------------------------------------
# the groups on freshly built FMUs


def test_the_groups_are_discovered():
    names = {g.name for g in select(["manipulator"])}
    assert names == {
        "manipulator.slotine_li",
        "manipulator.sigma",
        "manipulator.sigma_varying",
        "manipulator.scalar",
        "manipulator.unmodeled",
        "manipulator.variable_structure",
        "manipulator.pd",
        "manipulator.inverse_dynamics",
    }
    assert {g.name for g in mc.GROUPS if g.quick} == {"manipulator.slotine_li", "manipulator.pd", "manipulator.scalar"}


@pytest.mark.parametrize("group", [g for g in mc.GROUPS if g.quick], ids=lambda g: g.name)
def test_quick_groups_pass(check_fmus, group):
    checks = group.run(Context(check_fmus, None, True))
    assert checks and all(c.passed for c in checks), [c.line() for c in checks if not c.passed]


@pytest.mark.slow
@pytest.mark.parametrize("group", [g for g in mc.GROUPS if not g.quick], ids=lambda g: g.name)
def test_full_groups_pass_and_draw(check_fmus, tmp_path, group):
    checks = group.run(Context(check_fmus, tmp_path, False))
    assert checks and all(c.passed for c in checks), [c.line() for c in checks if not c.passed]
    for figure in {c.figure for c in checks if c.figure}:
        assert (tmp_path / figure).stat().st_size > 10_000


def test_slotine_li_numbers(check_fmus):
    """The quick Slotine–Li run: the identity holds to round-off, the Γ counter-example misses by Γ²."""
    checks = _by_name(mc.slotine_li_checks(Context(check_fmus, None, True)))
    assert checks["manipulator.slotine_li.lyapunov_rate"].measured < 1e-11
    assert checks["manipulator.slotine_li.gamma_convention_counter"].measured < 1e-6  # per entry: Γ_k² exactly
    assert np.ptp(np.log10(mc.GAMMA)) > 0.5  # and the Γ_k differ, so a wrong entry would show
    # the increment misses −∫sᵀK_Ds by less than its tolerance, the mismatched model by far more
    inc = checks["manipulator.slotine_li.lyapunov_increment"]
    assert abs(inc.measured - inc.predicted) < 0.6 * inc.tolerance
    assert checks["manipulator.slotine_li.model_mismatch_detected"].measured > 10 * inc.tolerance


# ------------------------------------------------------------------------------------------------------------------
# the checks fail when the co-simulation is not what the theory is applied to


def test_a_controller_with_the_other_gamma_convention_fails(check_fmus, monkeypatch):
    """An FMU whose update is θ̂̇ = −ΓYᵀs (Eq. 70's reading) is our FMU with Γ⁻¹ as its parameter: the convention
    checks fail, while its own V still decreases as −sᵀK_Ds (the FMU is consistent with itself)."""
    original = mc.adaptive_loop

    def other_convention(law, stop_time, **controller):
        loop = original(law, stop_time, **controller)
        return loop.with_(controller={**loop.controller, **mc.per_joint("Gamma", 1 / mc.GAMMA)})

    monkeypatch.setattr(mc, "adaptive_loop", other_convention)
    checks = _by_name(mc.slotine_li_checks(Context(check_fmus, None, True)))
    assert not checks["manipulator.slotine_li.gamma_convention"].passed
    assert not checks["manipulator.slotine_li.gamma_convention_counter"].passed
    # V with the FMU's own Γ parameter still obeys the identity: the convention checks are what detect it
    assert checks["manipulator.slotine_li.lyapunov_rate"].passed
    assert checks["manipulator.slotine_li.lyapunov_increment"].passed


def test_pd_checks_fail_for_another_plant(check_fmus, monkeypatch):
    """The plant carries 0.1 kg more than the predictions assume: every gravity-dependent check fails."""
    original = mc.pd_loop

    def heavier(law, plant=mc.PAYLOAD, model=mc.PAYLOAD, stop_time=10.0):
        return original(law, plant=replace(plant, M2=plant.M2 + 0.1), model=model, stop_time=stop_time)

    monkeypatch.setattr(mc, "pd_loop", heavier)
    checks = _by_name(mc.pd_checks(Context(check_fmus, None, True)))
    for case in ("pd", "pd_gravity", "pd_gravity_wrong_model"):
        assert not checks[f"manipulator.pd.{case}.e1"].passed, case
    assert checks["manipulator.pd.pd_no_gravity.e1"].passed  # g = 0: no gravity to get wrong


# ------------------------------------------------------------------------------------------------------------------
# Theorem 1 with time-varying parameters (the plant of planar2_sine)


def test_varying_payload_closed_forms():
    """D(q, t), ∂D/∂t, θ*(t) of the affine decomposition against the ERRATA's D and θ* at M2(t) itself and a central
    difference in t; γ of the paper and of the triangle inequality by hand for M2 = 1.5 + 0.5 sin 2t, l1 = 1,
    lc2 = 0.5 (ρ2, ρ3, ρ4 = 1, 0.25, 0.5)."""
    payload = mc.VaryingPayload(mc.Arm(M2=1.5), amplitude=0.5, omega=2.0)
    t = np.array([0.0, 0.3, 1.7])
    q = np.array([[0.1, 0.2], [-0.4, 1.1], [0.7, -2.0]])
    for k in range(3):
        m2 = 1.5 + 0.5 * np.sin(2 * t[k])
        arm = mc.Arm(M2=m2)
        assert np.allclose(payload.inertia(q, t)[k], mc.inertia(arm, q[k]), rtol=0, atol=1e-14)
        assert np.allclose(payload.theta(t)[k], arm.theta(), rtol=0, atol=1e-14)
    dt = 1e-6
    central = (payload.inertia(q, t + dt) - payload.inertia(q, t - dt)) / (2 * dt)
    assert np.allclose(payload.inertia_rate_t(q, t), central, rtol=0, atol=1e-8)
    assert payload.gamma_paper() == pytest.approx(np.sqrt(1 + 4 * 0.25**2 + 6 * 0.5**2), rel=1e-12)
    assert payload.gamma_triangle() == pytest.approx(1 + 2 * 0.25 + np.sqrt(6) * 0.5, rel=1e-12)
    # at q2 = 0, ∂D/∂t = Ṁ2 [[2.25, 0.75], [0.75, 0.25]]: rank one, norm 2.5 |Ṁ2|, |Ṁ2| ≤ 1
    assert payload.sup_rate_norm() == pytest.approx(2.5, rel=1e-9)


def test_varying_payload_is_read_from_the_robot_file(tmp_path):
    ctx = Context(tmp_path, robots=Path(__file__).resolve().parents[1] / "examples" / "robots")
    payload = mc.varying_payload(ctx)
    assert (payload.arm.M2, payload.amplitude, payload.omega) == (1.5, 0.5, 2.0)
    (tmp_path / "planar2_sine.yaml").write_text(
        "parameters:\n  M1: {value: 1.0, varies: {kind: sine, offset: 1, amplitude: 1, omega: 1}}\n"
    )
    with pytest.raises(ValueError, match="expected only M2 varying"):
        mc.varying_payload(Context(tmp_path, robots=tmp_path))


def test_sigma_varying_passes_and_needs_the_time_derivative_of_D(check_fmus, monkeypatch):
    """The group passes; an analysis that drops ∂D/∂t (Eq. 12) from the plant's V̇ misses the proof's identity."""
    checks = _by_name(mc.sigma_varying_checks(Context(check_fmus)))
    assert all(c.passed for c in checks.values()), [c.line() for c in checks.values() if not c.passed]
    assert checks["manipulator.sigma_varying.paper_gamma_counter"].measured == pytest.approx(
        2.5 / np.sqrt(2.75), rel=1e-3
    )
    monkeypatch.setattr(mc.VaryingPayload, "inertia_rate_t", lambda self, q, t: 0 * mc.inertia(self.unit(), q))
    checks = _by_name(mc.sigma_varying_checks(Context(check_fmus)))
    assert not checks["manipulator.sigma_varying.lyapunov_rate"].passed


def test_scalar_closed_form_passes_and_misses_a_wrong_damping(check_fmus, monkeypatch):
    """J = mass lc² + I = 2 · 0.25 + 0.1 of rotor1; the closed form holds for (27) and (41), and a damping without
    the m1² term (Eq. 29's φ1 = m1 s forgotten) leaves a miss that does not vanish with h."""
    J, theta = mc.scalar_inertia(Context(check_fmus))
    assert J == pytest.approx(0.6, rel=1e-15) and theta == pytest.approx([0.5, 0.1], rel=1e-15)
    checks = _by_name(mc.scalar_checks(Context(check_fmus)))
    assert all(c.passed for c in checks.values()), [c.line() for c in checks.values() if not c.passed]
    right = mc.scalar_damping

    def without_m1(law, qd, m3):
        return right(law, qd, m3) - (mc.SCALAR_GAINS["k10"] * qd) ** 2 * (law.endswith("eq27"))

    monkeypatch.setattr(mc, "scalar_damping", without_m1)
    checks = _by_name(mc.scalar_checks(Context(check_fmus)))
    assert not checks["manipulator.scalar.eq27.closed_form"].passed
    assert not checks["manipulator.scalar.eq27.miss_order"].passed
    assert checks["manipulator.scalar.eq41.closed_form"].passed  # (41) untouched


def test_theorem2_chain_holds_and_a_too_small_mu_breaks_its_a4_step(check_fmus):
    """Eqs. (34)–(37) along a 5 s run with the lag H3 only: every step holds with μ = 2 h3 (the L∞ gain of
    −h3 Ts/(1 + Ts)); with μ = h3/10, a lag nearly ignored, the (A4) step sᵀH3[u] ≤ m3 Σ μ|s_i| fails (along this
    run sᵀH3[u] reaches about 0.05 m3 Σ|s_i|)."""
    lag_only = {k: v for k, v in mc.UNMODELED.items() if k.startswith("h3_")}
    law = dict(k10=1.0, k20=1.0, M_bound=mc.theta_bound(1.2), sigma0=1.0)
    gains = {**mc.per_joint("lambda3", [0.5, 0.5]), **mc.per_joint("delta3", [5.0, 5.0])}
    loop = mc.robust_loop("robust_unmodeled_eq27", 5.0, **law, **gains).with_(step=5e-4, unmodeled=lag_only)
    run = mc.run_loop(Context(check_fmus), loop)
    h3 = lag_only["h3_gain"]
    checks = _by_name(mc.theorem2_chain_checks("chain", run, mc.PAYLOAD.theta(), 2 * h3))
    assert all(c.passed for c in checks.values()), [c.line() for c in checks.values() if not c.passed]
    assert not _by_name(mc.theorem2_chain_checks("chain", run, mc.PAYLOAD.theta(), h3 / 10))["chain.mu_step"].passed
