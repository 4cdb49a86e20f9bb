"""Tests of cosim.analysis against independent numbers (hand expansion, sympy, closed forms)."""

from __future__ import annotations

import control as ct
import numpy as np
import pytest
import sympy as sp

from cosim.analysis import (
    check_force_design,
    delay_margin,
    delayed_closed_loop_poles,
    direct_force_reflection_loop,
    force_design,
    hybrid_matrix,
    impedance,
    is_transparent,
    lawrence_transparent,
    pd_joint_loop,
    routh_array,
    transmitted_impedance,
    transmitted_impedance_response,
)

RNG = np.random.default_rng(20240611)
FREQS = np.array([0.05, 0.3, 1.0, 2.7, 10.0, 45.0, 300.0])


def _ev(G, w: float) -> complex:
    return complex(G(1j * w)) if isinstance(G, ct.TransferFunction) else complex(G)


def _tf_to_sympy(G: ct.TransferFunction, s: sp.Symbol) -> sp.Expr:
    num = [sp.nsimplify(float(c), rational=True) for c in np.atleast_1d(np.squeeze(G.num[0][0]))]
    den = [sp.nsimplify(float(c), rational=True) for c in np.atleast_1d(np.squeeze(G.den[0][0]))]
    return sp.Poly(num, s).as_expr() / sp.Poly(den, s).as_expr()


# ---------------------------------------------------------------------------
# PD joint loop, Eqs. (45)-(49)
# ---------------------------------------------------------------------------

J, B, KBAR, R_GEAR, KP, KD = 0.02, 0.1, 0.5, 0.01, 40.0, 2.0


def test_omega_coefficients_hand_expanded():
    loop = pd_joint_loop(J, B, KBAR, R_GEAR, KP, KD)
    # J s^2 + (B + Kbar Kd) s + Kbar Kp = 0.02 s^2 + (0.1 + 1.0) s + 20
    np.testing.assert_allclose(loop["Omega"], [0.02, 1.1, 20.0])
    assert loop["stable"]
    assert np.all(loop["poles"].real < 0)


def test_closed_loop_matches_block_diagram():
    """theta/theta_d from an independent feedback interconnection of plant (45) and PD (47)."""
    loop = pd_joint_loop(J, B, KBAR, R_GEAR, KP, KD)
    P = ct.tf([KBAR], [J, B, 0.0])  # V_a -> theta_m
    # V_a = Kp theta_d - (Kp + Kd s) theta_m
    T_ref = KP * ct.feedback(P, ct.tf([KD, KP], [1.0]))
    Pd = ct.tf([-R_GEAR], [J, B, 0.0])  # d_bar -> theta_m (open loop)
    for w in FREQS:
        s = 1j * w
        th_ref = complex(T_ref(s))
        assert th_ref == pytest.approx(complex(loop["theta_over_theta_d"](s)), rel=1e-9)
        assert 1 - th_ref == pytest.approx(complex(loop["e_over_theta_d"](s)), rel=1e-9)
        # disturbance: theta = Pd d / (1 + (Kp + Kd s) P), e = -theta
        th_d = complex(Pd(s)) / (1 + (KP + KD * s) * complex(P(s)))
        assert -th_d == pytest.approx(complex(loop["e_over_d_bar"](s)), rel=1e-9)


def test_eq49_numerators():
    loop = pd_joint_loop(J, B, KBAR, R_GEAR, KP, KD)
    np.testing.assert_allclose(np.squeeze(loop["e_over_theta_d"].num[0][0]), [J, B + KBAR * KD, 0.0])
    np.testing.assert_allclose(np.squeeze(loop["e_over_d_bar"].num[0][0]), [R_GEAR])


def test_final_value_theorem_disturbance():
    d_bar = 3.5
    loop = pd_joint_loop(J, B, KBAR, R_GEAR, KP, KD)
    s = sp.Symbol("s")
    E = _tf_to_sympy(loop["e_over_d_bar"], s) * sp.nsimplify(d_bar) / s
    e_ss = float(sp.limit(s * E, s, 0))
    expected = R_GEAR * d_bar / (KBAR * KP)
    assert e_ss == pytest.approx(expected, rel=1e-12)
    assert loop["steady_state_error"](d_bar) == pytest.approx(expected, rel=1e-12)
    assert expected > 0  # e = theta_d - theta_m: a positive disturbance leaves theta_m short
    # and by simulation
    _t, y = ct.step_response(loop["e_over_d_bar"] * d_bar, T=np.linspace(0, 2.0, 2001))
    assert y[-1] == pytest.approx(expected, rel=1e-6)
    # a step reference leaves no error (type-1 numerator s in Eq. 49)
    assert complex(loop["e_over_theta_d"](0.0)) == 0


@pytest.mark.parametrize(
    ("args", "stable"),
    [
        ((J, B, KBAR, R_GEAR, KP, KD), True),
        ((J, B, KBAR, R_GEAR, -5.0, KD), False),
        ((J, -2.0, KBAR, R_GEAR, KP, 1.0), False),
    ],
)
def test_stability_routh_agrees_with_poles(args, stable):
    loop = pd_joint_loop(*args)
    assert loop["stable"] is stable
    assert bool(np.all(loop["poles"].real < 0)) is stable


def test_routh_array_third_order():
    # s^3 + 2 s^2 + 3 s + 10 : first column 1, 2, (6 - 10)/2 = -2, 10 -> unstable (2 sign changes)
    R = routh_array([1, 2, 3, 10])
    np.testing.assert_allclose(R[:, 0], [1, 2, -2, 10])
    assert np.sum(np.abs(np.diff(np.sign(R[:, 0]))) > 0) == np.sum(np.roots([1, 2, 3, 10]).real > 0)


# ---------------------------------------------------------------------------
# Impedance and hybrid matrix, Eqs. (56)-(68)
# ---------------------------------------------------------------------------


def test_impedance_is_velocity_to_force():
    Z = impedance(2.0, 3.0, 5.0)
    for w in FREQS:
        assert complex(Z(1j * w)) == pytest.approx(2.0 * 1j * w + 3.0 + 5.0 / (1j * w))
    # F = Z v with v = s x reproduces M s^2 x + B s x + K x
    s0 = 0.7 + 1.3j
    x = 0.4 - 0.2j
    assert complex(Z(s0)) * s0 * x == pytest.approx((2 * s0**2 + 3 * s0 + 5) * x)
    assert complex(impedance(1.0, 2.0, 0.0)(2j)) == pytest.approx(2j + 2.0)


def _symbolic_hybrid(eq59_sign: int = +1):
    """Solve Eqs. (56)-(59) symbolically for [F_h, v_m] in terms of [v_s, -F_e]."""
    Zm, Zs, Cm, Cs, C1, C2, C3, C4 = sp.symbols("Z_m Z_s C_m C_s C_1 C_2 C_3 C_4")
    Fh, vm, vs, Fe = sp.symbols("F_h v_m v_s F_e")
    tau_m = -Cm * vm - C4 * vs - C2 * Fe
    tau_s = -Cs * vs + eq59_sign * C1 * vm + C3 * Fh
    sol = sp.solve([sp.Eq(Zm * vm, tau_m + Fh), sp.Eq(Zs * vs, tau_s - Fe)], [Fh, vm], dict=True)[0]
    mFe = sp.Symbol("mF_e")  # -F_e
    Fh_e = sp.expand(sol[Fh].subs(Fe, -mFe))
    vm_e = sp.expand(sol[vm].subs(Fe, -mFe))
    H = sp.Matrix(
        [
            [sp.diff(Fh_e, vs), sp.diff(Fh_e, mFe)],
            [sp.diff(vm_e, vs), sp.diff(vm_e, mFe)],
        ]
    )
    return H, (Zm, Zs, Cm, Cs, C1, C2, C3, C4)


def _printed_hybrid(syms, corrected_h22: bool = True):
    Zm, Zs, Cm, Cs, C1, C2, C3, C4 = syms
    D = 1 / (C1 + C3 * Zm + C3 * Cm)
    H11 = (Zm + Cm) * D * (Zs + Cs - C3 * C4) + C4
    H12 = -(Zm + Cm) * D * (1 - C3 * C2) - C2
    H21 = D * (Zs + Cs - C3 * C4)
    H22 = -D * (1 - C3 * C2) if corrected_h22 else -(1 - C3 * C2)
    return sp.Matrix([[H11, H12], [H21, H22]])


def test_symbolic_derivation_matches_printed_h11_h12_h21_and_corrected_h22():
    H, syms = _symbolic_hybrid(+1)
    P = _printed_hybrid(syms, corrected_h22=True)
    assert sp.simplify(H - P) == sp.zeros(2, 2)
    # the paper's printed H22 (without D) is not the derived one
    P_print = _printed_hybrid(syms, corrected_h22=False)
    assert sp.simplify(H[1, 1] - P_print[1, 1]) != 0


def test_printed_eq59_sign_breaks_lawrence_transparency():
    H, syms = _symbolic_hybrid(-1)
    Zm, Zs, Cm, Cs, C1, C2, C3, C4 = syms
    Hl = sp.simplify(H.subs({C1: Zs + Cs, C2: 1, C3: 1, C4: -(Zm + Cm)}))
    assert Hl != sp.Matrix([[0, -1], [1, 0]])
    H, syms = _symbolic_hybrid(+1)
    Hl = sp.simplify(H.subs({C1: Zs + Cs, C2: 1, C3: 1, C4: -(Zm + Cm)}))
    assert Hl == sp.Matrix([[0, -1], [1, 0]])


def _random_impedance(k0: float = 0.1) -> ct.TransferFunction:
    M, Bv, K = RNG.uniform(k0, 3.0, size=3)
    return impedance(M, Bv, K)


def _random_controller() -> ct.TransferFunction:
    # a PD position controller Kd + Kp/s, or a first-order lag filter
    if RNG.random() < 0.5:
        return impedance(0.0, RNG.uniform(1, 10), RNG.uniform(1, 50))
    return ct.tf([RNG.uniform(1, 10)], [RNG.uniform(0.01, 0.2), 1.0])


@pytest.mark.parametrize("trial", range(4))
def test_hybrid_matrix_numerically_vs_printed(trial):
    Zm, Zs = _random_impedance(), _random_impedance()
    Cm, Cs, C1, C2, C3, C4 = (_random_controller() for _ in range(6))
    H = hybrid_matrix(Zm, Zs, Cm, Cs, C1, C2, C3, C4)
    for w in FREQS:
        zm, zs, cm, cs, c1, c2, c3, c4 = (_ev(x, w) for x in (Zm, Zs, Cm, Cs, C1, C2, C3, C4))
        D = 1 / (c1 + c3 * zm + c3 * cm)
        expected = [
            [(zm + cm) * D * (zs + cs - c3 * c4) + c4, -(zm + cm) * D * (1 - c3 * c2) - c2],
            [D * (zs + cs - c3 * c4), -D * (1 - c3 * c2)],
        ]
        for i in range(2):
            for j in range(2):
                assert _ev(H[i][j], w) == pytest.approx(expected[i][j], rel=1e-7, abs=1e-12)


@pytest.mark.parametrize("trial", range(3))
def test_hybrid_matrix_solves_the_two_port(trial):
    """Direct check: the returned H reproduces F_h, v_m of Eqs. (56)-(59) for a random (v_s, F_e)."""
    Zm, Zs = _random_impedance(), _random_impedance()
    Cm, Cs, C1, C2, C3, C4 = (_random_controller() for _ in range(6))
    H = hybrid_matrix(Zm, Zs, Cm, Cs, C1, C2, C3, C4)
    for w in FREQS:
        zm, zs, cm, cs, c1, c2, c3, c4 = (_ev(x, w) for x in (Zm, Zs, Cm, Cs, C1, C2, C3, C4))
        vs, Fe = complex(*RNG.normal(size=2)), complex(*RNG.normal(size=2))
        Fh = _ev(H[0][0], w) * vs + _ev(H[0][1], w) * (-Fe)
        vm = _ev(H[1][0], w) * vs + _ev(H[1][1], w) * (-Fe)
        tau_m = -cm * vm - c4 * vs - c2 * Fe
        tau_s = -cs * vs + c1 * vm + c3 * Fh
        assert zm * vm == pytest.approx(tau_m + Fh, rel=1e-8, abs=1e-10)
        assert zs * vs == pytest.approx(tau_s - Fe, rel=1e-8, abs=1e-10)


def test_transmitted_impedance_formula():
    Zm, Zs, Ze = _random_impedance(), _random_impedance(), _random_impedance()
    Cm, Cs, C1, C2, C3, C4 = (_random_controller() for _ in range(6))
    H = hybrid_matrix(Zm, Zs, Cm, Cs, C1, C2, C3, C4)
    Zt = transmitted_impedance(H, Ze)
    resp = transmitted_impedance_response(H, Ze, FREQS)
    for k, w in enumerate(FREQS):
        h = [[_ev(x, w) for x in row] for row in H]
        ze = _ev(Ze, w)
        expected = (h[0][0] - h[0][1] * ze) / (h[1][0] - h[1][1] * ze)
        assert _ev(Zt, w) == pytest.approx(expected, rel=1e-6)
        assert resp[k] == pytest.approx(expected, rel=1e-9)
    assert not is_transparent(H, Ze, FREQS)


@pytest.mark.parametrize("trial", range(3))
def test_lawrence_design_is_transparent(trial):
    Zm, Zs, Ze = _random_impedance(), _random_impedance(), _random_impedance()
    Cm, Cs = _random_controller(), _random_controller()
    C = lawrence_transparent(Zm, Zs, Cm, Cs)
    H = hybrid_matrix(Zm, Zs, Cm, Cs, *C)
    expected = [[0.0, -1.0], [1.0, 0.0]]
    freqs = RNG.uniform(0.01, 500.0, size=12)
    for w in freqs:
        for i in range(2):
            for j in range(2):
                assert _ev(H[i][j], w) == pytest.approx(expected[i][j], abs=1e-9)
    assert is_transparent(H, Ze, freqs)
    Zt = transmitted_impedance(H, Ze)
    for w in freqs:
        assert _ev(Zt, w) == pytest.approx(_ev(Ze, w), rel=1e-9)


@pytest.mark.parametrize("trial", range(3))
def test_force_design_gives_force_tracking(trial):
    Zm, Zs = _random_impedance(), _random_impedance()
    Cs, C1, C3 = _random_controller(), _random_controller(), RNG.uniform(0.2, 3.0)
    d = force_design(Zm)
    for w in FREQS:
        assert _ev(d["Cm"], w) == pytest.approx(-_ev(Zm, w))
    assert _ev(d["C2"], 1.0) == 1.0 and _ev(d["C4"], 1.0) == 0.0
    H = hybrid_matrix(Zm, Zs, d["Cm"], Cs, C1, d["C2"], C3, d["C4"])
    for w in RNG.uniform(0.01, 500.0, size=10):
        assert _ev(H[0][0], w) == pytest.approx(0.0, abs=1e-9)
        assert _ev(H[0][1], w) == pytest.approx(-1.0, abs=1e-9)
    assert check_force_design(Zm, Zs, Cs, C1, C3)
    # F_h = F_e for any environment: Z_t = Ze * v_s / v_h, i.e. F_h equals F_e
    Ze = _random_impedance()
    for w in FREQS:
        h = [[_ev(x, w) for x in row] for row in H]
        vs = 1.0
        Fe = _ev(Ze, w) * vs
        Fh = h[0][0] * vs + h[0][1] * (-Fe)
        assert Fh == pytest.approx(Fe, rel=1e-9)


# ---------------------------------------------------------------------------
# Time delay
# ---------------------------------------------------------------------------


@pytest.mark.parametrize("K", [0.5, 2.0, 7.0])
def test_delay_margin_integrator(K):
    assert delay_margin(ct.tf([K], [1.0, 0.0])) == pytest.approx(np.pi / (2 * K), rel=1e-9)


@pytest.mark.parametrize(("K", "tau"), [(3.0, 0.5), (1.5, 0.1), (10.0, 2.0)])
def test_delay_margin_first_order(K, tau):
    wc = np.sqrt(K**2 - 1) / tau
    expected = (np.pi - np.arctan(tau * wc)) / wc
    assert delay_margin(ct.tf([K], [tau, 1.0])) == pytest.approx(expected, rel=1e-9)


def test_delay_margin_is_the_stability_boundary():
    """Padé cross-check: stable just below the margin, unstable just above."""
    L = ct.tf([3.0], [0.5, 1.0])
    T = delay_margin(L)
    assert delayed_closed_loop_poles(L, 0.95 * T, 10).real.max() < 0
    assert delayed_closed_loop_poles(L, 1.05 * T, 10).real.max() > 0


def test_delay_margin_special_cases():
    assert delay_margin(ct.tf([0.5], [1.0, 1.0])) == np.inf  # |L| < 1 everywhere
    assert delay_margin(ct.tf([1.0], [1.0, -1.0]) * 0.5) == 0.0  # unstable already at T = 0
    assert delay_margin(ct.tf([2.0, 1.0], [1.0, 1.0])) == 0.0  # |L(j inf)| = 2 >= 1


def _dfr(Kf: float):
    return direct_force_reflection_loop(
        Zm=impedance(0.5, 2.0, 0.0),
        Zs=impedance(1.0, 1.0, 0.0),
        Zh=impedance(1.0, 5.0, 50.0),
        Ze=impedance(0.0, 3.0, 100.0),
        Kf=Kf,
        Cs=impedance(0.0, 10.0, 100.0),  # slave PD: Kd = 10, Kp = 100
        T=0.1,
    )


def test_direct_force_reflection_loop_gain():
    Zm, Zs, Zh, Ze, Cs = (
        impedance(0.5, 2.0, 0.0),
        impedance(1.0, 1.0, 0.0),
        impedance(1.0, 5.0, 50.0),
        impedance(0.0, 3.0, 100.0),
        impedance(0.0, 10.0, 100.0),
    )
    Kf = 0.7
    L = _dfr(Kf)["loop"]
    for w in FREQS:
        s = 1j * w
        zm, zs, zh, ze, cs = (complex(x(s)) for x in (Zm, Zs, Zh, Ze, Cs))
        # independent: v_s / v_m_delayed from the slave, F_e = Ze v_s, fed back through Kf to the master
        vs_over_vm = cs / (zs + cs + ze)
        assert complex(L(s)) == pytest.approx(Kf * ze * vs_over_vm / (zm + zh), rel=1e-9)


@pytest.mark.parametrize(("Kf", "stable"), [(0.7, True), (0.9, False)])
def test_direct_force_reflection_delay_classification(Kf, stable):
    d = _dfr(Kf)
    assert d["stable_at_T"] is stable
    assert d["delay_margin"] == pytest.approx(d["round_trip_delay_margin"] / 2)
    # independent: Padé approximant of the round-trip delay e^{-2sT}, T = 0.1 s
    poles = delayed_closed_loop_poles(d["loop"], 2 * 0.1, 10)
    assert bool(poles.real.max() < 0) is stable
