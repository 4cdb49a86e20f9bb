"""cosim/verify/teleop_claims.py: the quick teleoperation groups pass, wrong predictions fail, closed forms."""

from __future__ import annotations

import numpy as np
import pytest

from cosim.verify import teleop_claims as tc
from cosim.verify.check import Context
from cosim.verify.signals import cumulative_integral

QUICK = [g for g in tc.GROUPS if g.quick]


def _by_name(checks):
    return {c.name: c for c in checks}


# ---------------------------------------------------------------------------------------------------------------
# (a) the quick groups pass


@pytest.mark.parametrize("group", QUICK, ids=[g.name for g in QUICK])
def test_quick_group_passes(check_fmus, group):
    checks = group.run(Context(check_fmus, quick=True))
    assert checks
    failed = [c.line() for c in checks if not c.passed]
    assert not failed, "\n".join(failed)
    assert group.notes


# ---------------------------------------------------------------------------------------------------------------
# (b) counter-examples: a wrong prediction, or a run that violates a condition, must fail


def test_lyapunov_identity_without_B_fails(check_fmus, monkeypatch):
    """A wrong dissipation V̇ = −K_D s² (B omitted) for the law (70): the identity checks must fail."""

    def without_b(run):
        t, s, V = run.time, run["controller.s"], run["controller.V"]
        predicted = V[0] - cumulative_integral(t, run.parameters["controller"]["KD"] * s * s)
        return V - predicted, float(V[0] - V[-1])

    monkeypatch.setattr(tc, "adaptive_lyapunov_deviation", without_b)
    checks = _by_name(tc.adaptive_checks(Context(check_fmus, quick=True)))
    assert not checks["teleop.adaptive.lyapunov.limit"].passed
    assert checks["teleop.adaptive.force_design.F_h-F_e"].passed  # the rest is unaffected


def test_law_with_wrong_switching_time_is_detected(check_fmus, monkeypatch):
    """The law (76–81) told a wrong t_1 (Eq. 75 violated): its active interval is not the environment's."""
    right = tc.jumping_law_parameters

    def wrong(ctx):
        p = right(ctx)
        return {**p, "t_k[1]": p["t_k[1]"] + 0.5}

    monkeypatch.setattr(tc, "jumping_law_parameters", wrong)
    checks = _by_name(tc.jumping_checks(Context(check_fmus, quick=True)))
    assert not checks["teleop.jumping.active_interval"].passed


def test_condition_87_violated_lets_V_rise(check_fmus):
    """K_D below max(½Ṁ − B) (Eq. 87 violated): the claim "V = ½ M s² never rises" must fail on that run,
    while it holds with K_D above the threshold."""
    ctx = Context(check_fmus, quick=True)
    probe = tc.known_tv_run(ctx, 1.0, tc.STEP, "test_known_tv_probe")
    threshold = tc.kd_threshold(probe, np.arange(0.0, 4.0, tc.STEP))
    assert threshold > 0
    rises = {}
    for label, kd in (("violated", 0.2 * threshold), ("satisfied", 2.0 * threshold)):
        run = tc.known_tv_run(ctx, kd, 2.0, f"test_known_tv_{label}")
        rises[label] = tc.largest_rise(np.log(run["controller.V"]))
    claim = tc.at_most("V_non_increasing", "V̇ ≤ 0", rises["violated"], 0.0, "a bound", tolerance=1e-3)
    assert not claim.passed
    assert rises["satisfied"] <= 1e-3


# ---------------------------------------------------------------------------------------------------------------
# (c) closed-form helpers against textbook numbers


def test_slope_and_stderr_textbook():
    # x = 1, 2, 3; y = 1, 2, 2: b = Sxy/Sxx = 1/2, residuals −1/6, 1/3, −1/6, SSR = 1/6, SE = √((1/6)/1/2) = √(1/12)
    b, se = tc.slope_and_stderr([1.0, 2.0, 3.0], [1.0, 2.0, 2.0])
    assert b == pytest.approx(0.5, rel=1e-12)
    assert se == pytest.approx(np.sqrt(1.0 / 12.0), rel=1e-12)
    b, se = tc.slope_and_stderr([0.0, 1.0, 2.0, 3.0], [1.0, 3.0, 5.0, 7.0])  # exact line: no error
    assert (b, se) == (pytest.approx(2.0), pytest.approx(0.0, abs=1e-12))


def test_frozen_tracking_textbook():
    # θ̂ = θ: perfect tracking, X_s/X_m = 1 at every frequency
    g = tc.frozen_tracking((2.0, 5.0, 300.0), (2.0, 5.0, 300.0), 10.0, 40.0)
    for w in (0.1, 3.0, 100.0):
        assert complex(g(1j * w)) == pytest.approx(1.0, abs=1e-12)
    # M = 1, B = K = 0, no model (θ̂ = 0), K_D = Λ = 1: ẍ_s = −(ė + e), e = x_s − x_m → (p² + p + 1) X_s = (p + 1) X_m
    g = tc.frozen_tracking((0.0, 0.0, 0.0), (1.0, 0.0, 0.0), 1.0, 1.0)
    for w in (0.5, 1.0, 2.0):
        p = 1j * w
        assert complex(g(p)) == pytest.approx((p + 1) / (p * p + p + 1), rel=1e-12)


def test_exponential_steps_textbook():
    # ẏ = −a y + u, constant a, u: y = u/a + (y0 − u/a) e^{−a t}
    t = np.linspace(0.0, 2.0, 201)
    a, u, y0 = 3.0, 1.5, 2.0
    y = tc.exponential_steps(t, np.full_like(t, a), np.full_like(t, u), y0)
    assert y == pytest.approx(u / a + (y0 - u / a) * np.exp(-a * t), rel=1e-12)


def test_window_energy_and_fit_gammas():
    t = np.arange(0.0, 20.0 + 1e-9, 0.01)
    lengths = np.array([1.0, 2.0, 4.0, 8.0])
    energy = tc.window_energy(t, np.full_like(t, 2.0), lengths)  # ∫ 2² dt over L = 4 L
    assert energy == pytest.approx(4.0 * lengths, rel=1e-9)
    gamma1, gamma2 = tc.fit_gammas(lengths, 0.5 + 3.0 * lengths)
    assert (gamma1, gamma2) == (pytest.approx(0.5), pytest.approx(3.0))


def test_active_interval_and_largest_rise():
    p = {"t_k[1]": 3.0, "t_k[2]": 6.0}
    got = tc.active_interval(p, np.array([0.0, 2.999, 3.0, 5.0, 6.0, 7.0]))
    assert list(got) == [1, 1, 2, 2, 3, 3]
    assert tc.largest_rise(np.array([3.0, 1.0, 2.5, 0.0, 1.0])) == pytest.approx(1.5)
    assert tc.largest_rise(np.array([3.0, 2.0, 1.0])) == 0.0
