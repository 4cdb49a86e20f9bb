"""The two-port checks (cosim/verify/two_port.py) and Llewellyn's criterion (cosim/analysis/stability.py).

The analyses are tested against numbers derived here independently: the hybrid parameters h of the force–position
and force-design two-ports written down from their equations of motion, Llewellyn's η of those closed forms, the
poles of the terminated teleoperator as eigenvalues of its mass–damper–spring state-space model, the transmitted
impedance of Lawrence's design (Z_e) and of the force design (Z_e C_s/(Z_s + C_s + Z_e)).  The quick groups are run
against the FMUs of ``check_fmus`` (every check must pass), and co-simulating a non-transparent controller under
Lawrence's predictions must fail the transparency and H11 = 0 checks.
"""

from __future__ import annotations

import cmath
import math

import control as ct
import numpy as np
import pytest

from cosim.analysis import hybrid_matrix, impedance
from cosim.analysis.stability import (
    hybrid_parameters,
    hybrid_parameters_at,
    llewellyn,
    llewellyn_eta,
    passive_poles,
)
from cosim.verify import Context, select
from cosim.verify import two_port as tp

S_TEST = 1j * np.array([0.3, 2.0, 17.0, 140.0])


def _at(G: ct.TransferFunction, s: complex) -> complex:
    return complex(G(s))


# ---------------------------------------------------------------------------------------------------------------
# cosim.analysis.stability


def test_hybrid_parameters_reproduce_the_paper_relation() -> None:
    """[F_h, v_e] = h [v_h, −F_e] holds for port variables that satisfy [F_h, v_h] = H [v_e, −F_e] (Eq. 68)."""
    rng = np.random.default_rng(1)
    H = rng.normal(size=(2, 2)) + 1j * rng.normal(size=(2, 2))
    v_e, F_e = complex(rng.normal(), rng.normal()), complex(rng.normal(), rng.normal())
    F_h, v_h = H @ np.array([v_e, -F_e])
    h = hybrid_parameters_at(H)
    assert np.allclose(h @ np.array([v_h, -F_e]), [F_h, v_e], rtol=1e-12, atol=1e-12)


def test_force_position_hybrid_parameters_from_its_equations() -> None:
    """Direct force reflection: Z_m v_h = F_h − K_f F_e and Z_s v_e = C_s (v_h − v_e) − F_e give, written out,
    h11 = Z_m, h12 = −K_f, h21 = C_s/(Z_s + C_s), h22 = 1/(Z_s + C_s)."""
    Zm, Zs, Cs, Kf = impedance(1.0, 2.0, 0.0), impedance(2.0, 5.0, 0.0), impedance(0.0, 50.0, 500.0), 0.7
    zero = ct.tf([0.0], [1.0])
    h = hybrid_parameters(hybrid_matrix(Zm, Zs, zero, Cs, Cs, Kf, zero, zero))
    for s in S_TEST:
        zm, zs, cs = 1.0 * s + 2.0, 2.0 * s + 5.0, 50.0 + 500.0 / s
        expected = [[zm, -Kf], [cs / (zs + cs), 1.0 / (zs + cs)]]
        for i in range(2):
            for j in range(2):
                assert _at(h[i][j], s) == pytest.approx(expected[i][j], rel=1e-9, abs=1e-12)
        hs = np.array([[_at(h[i][j], s) for j in range(2)] for i in range(2)])
        p = Kf * cs / (zs + cs)  # −h12 h21
        eta = (2 * zm.real * (1 / (zs + cs)).real + p.real) / abs(p)
        assert float(llewellyn_eta(hs)) == pytest.approx(eta, rel=1e-9)


def test_llewellyn_verdicts() -> None:
    """Lawrence's ideal transmission is absolutely stable with η ≡ 1 (no margin); the force design (72) has
    h11 = 0, h12 = −1, h21 = C_s/(Z_s + C_s), so η = cos ∠h21 < 1: not absolutely stable."""
    arch = tp.architectures()
    w = np.logspace(-1, 3, 50)
    law = llewellyn(arch["lawrence"].hybrid(), w)
    assert law.absolutely_stable
    assert np.allclose(law.eta, 1.0, atol=1e-9)
    fd = llewellyn(arch["force_design"].hybrid(), w)
    zs, cs = 2.0 * 1j * w + 5.0, 50.0 + 500.0 / (1j * w)
    assert np.allclose(fd.eta, np.cos(np.angle(cs / (zs + cs))), rtol=1e-9)
    assert not fd.absolutely_stable and fd.poles_passive
    assert llewellyn(arch["position_position"].hybrid(), w).absolutely_stable
    assert not llewellyn(arch["force_position"].hybrid(), w).absolutely_stable


@pytest.mark.parametrize(
    ("num", "den", "passive"),
    [
        ([1.0], [1.0, 0.0], True),  # 1/s: a spring's admittance, simple pole at 0, residue 1
        ([-1.0], [1.0, 0.0], False),  # negative residue
        ([1.0], [1.0, -1.0], False),  # pole in Re s > 0
        ([1.0], [1.0, 0.0, 0.0], False),  # double pole at 0
        ([1.0, 0.0], [1.0, 0.0, 1.0], True),  # s/(s² + 1): residues 1/2 at ±j
        ([1.0], [1.0, 0.0, 1.0], False),  # 1/(s² + 1): residues ∓j/2
        ([2.0, 3.0], [1.0], True),  # 2 s + 3: a mass (pole at infinity, residue 2)
        ([-2.0, 3.0], [1.0], False),  # a negative mass
        ([1.0, 0.0, 0.0], [1.0], False),  # s²: double pole at infinity
    ],
)
def test_passive_poles(num: list[float], den: list[float], passive: bool) -> None:
    assert passive_poles(ct.tf(num, den)) is passive


def _state_space_poles(arch: tp.Architecture, operator: dict, environment: dict) -> np.ndarray:
    """The terminated teleoperator as M a + D v + K x = 0 in (x_m, x_s), written out from Eqs. (56)–(61)."""
    g, m, s = arch.gains, tp.MASTER, tp.SLAVE
    Mh, Bh, Kh = operator["M_h"], operator["B_h"], operator["K_h"]
    Me, Be, Ke = environment["M0"], environment["B0"], environment["K0"]
    if arch.force_design:  # the reduced master: M_h a_m + B_h v_m + K_h x_m = −F_e
        master = [(Mh, Me), (Bh, Be), (Kh, Ke)]
    else:  # M_m a_m + … = τ_m + F_h, F_h = −(M_h a_m + …), τ_m = −C_m v_m − C_4 v_s − C_2 F_e
        master = [
            (m["M_m"] + Mh, g["C4_a"] + g["C2"] * Me),
            (m["B_m"] + Bh + g["Kv_m"], g["C4_v"] + g["C2"] * Be),
            (m["K_m"] + Kh + g["Kx_m"], g["C4_x"] + g["C2"] * Ke),
        ]
    # M_s a_s + … = τ_s − F_e, τ_s = −C_s v_s + C_1 v_m + C_3 F_h
    slave = [
        (-g["C1_a"] + g["C3"] * Mh, s["M_s"] + Me),
        (-g["C1_v"] + g["C3"] * Bh, s["B_s"] + Be + g["Kv_s"]),
        (-g["C1_x"] + g["C3"] * Kh, s["K_s"] + Ke + g["Kx_s"]),
    ]
    M, D, K = (np.array([master[k], slave[k]]) for k in range(3))
    A = np.block([[np.zeros((2, 2)), np.eye(2)], [-np.linalg.solve(M, K), -np.linalg.solve(M, D)]])
    return np.linalg.eigvals(A)


@pytest.mark.parametrize("key", ["position_position", "force_position", "lawrence", "force_design"])
def test_closed_loop_poles_are_the_state_space_eigenvalues(key: str) -> None:
    arch = tp.architectures()[key]
    for operator, environment in (
        (tp.OPERATOR, tp.ENVIRONMENTS["free"]),
        (tp.OPERATOR, tp.ENVIRONMENTS["wall"]),
        (tp.LIGHT_OPERATOR, tp.SPRING),
    ):
        expected = np.sort_complex(_state_space_poles(arch, operator, environment))
        got = np.sort_complex(arch.poles(operator, environment))
        assert np.allclose(got, expected, rtol=1e-8, atol=1e-8)


def test_lawrence_gains_are_lawrences_design() -> None:
    """C_1 = Z_s + C_s and C_4 = −(Z_m + C_m) of the bodies and PD laws (the FMU parameters)."""
    g = tp.architectures()["lawrence"].gains
    m, s = tp.MASTER, tp.SLAVE
    assert (g["C1_a"], g["C1_v"], g["C1_x"]) == pytest.approx(
        (s["M_s"], s["B_s"] + tp.SLAVE_PD[0], s["K_s"] + tp.SLAVE_PD[1])
    )
    assert (g["C4_a"], g["C4_v"], g["C4_x"]) == pytest.approx(
        (-m["M_m"], -(m["B_m"] + tp.MASTER_PD[0]), -(m["K_m"] + tp.MASTER_PD[1]))
    )
    assert (g["C2"], g["C3"]) == (1.0, 1.0)


# ---------------------------------------------------------------------------------------------------------------
# the identification arithmetic


def test_identify_recovers_H_and_propagates_the_bounds() -> None:
    """Exact phasors of a known H with the two environments give H back; with no hold and no fit error the bound
    is zero; the first-order bound of a linear function is exact."""
    H = np.array([[3.0 - 1.0j, -1.2 + 0.1j], [0.9 + 0.2j, -0.01 - 0.02j]])
    runs = {}
    for key, Ze in (("free", 0.0), ("wall", 400.0 - 200.0j)):
        v_e = 0.02 + 0.01j
        F_e = Ze * v_e
        F_h, v_h = H @ np.array([v_e, -F_e])
        zero = dict.fromkeys(tp.SIGNALS, 0.0)
        runs[key] = tp.Run(5.0, 0.0, {"F_h": F_h, "v_h": v_h, "v_e": v_e, "F_e": F_e}, zero)
    idf = tp.identify(runs, 2.0 + 5.0j, 5.0 + 10.0j)
    assert np.allclose(idf.H, H, rtol=1e-12)
    assert np.all(idf.H_error == 0.0)
    assert idf.Zt == pytest.approx(runs["wall"].phasors["F_h"] / runs["wall"].phasors["v_h"])
    bound = np.array([[0.1, 0.2], [0.3, 0.4]])
    linear = tp.propagated(lambda A: float((2.0 * A[0, 0] - 3.0j * A[1, 1]).real), H, bound)
    assert linear == pytest.approx(2.0 * 0.1 + 3.0 * 0.4, rel=1e-6)


def test_step_and_window_fit_whole_periods() -> None:
    for omega in (1.0, 10.0, 100.0):
        h, stop, periods = tp.step_and_window(omega, -8.0)
        period = 2 * math.pi / omega
        assert period / h == pytest.approx(round(period / h), abs=1e-9)
        assert omega * h <= min(tp.OMEGA_H, omega * tp.H_MAX) + 1e-12  # h = min(H_MAX, OMEGA_H / ω)
        assert stop - periods * period >= math.log(1 / tp.SETTLE) / 8.0 - 1e-12
    with pytest.raises(ValueError, match="not stable"):
        tp.step_and_window(1.0, 0.5)


# ---------------------------------------------------------------------------------------------------------------
# the groups, co-simulated


def _by_name(checks: list) -> dict:
    return {c.name: c for c in checks}


def test_quick_groups_pass(check_fmus, tmp_path) -> None:
    """The quick subset (Lawrence's design and the force design at QUICK_OMEGAS): every check passes, the figures are
    written, and the predictions are the closed forms."""
    ctx = Context(check_fmus, tmp_path, quick=True)
    chosen = [g for g in select(quick=True) if g.name.startswith("two_port.")]
    assert {g.name for g in chosen} == {"two_port.lawrence", "two_port.force_design"}
    results = {g.name: g.run(ctx) for g in chosen}
    failed = [c.line() for checks in results.values() for c in checks if not c.passed]
    assert not failed, "\n".join(failed)
    for key in ("lawrence", "force_design"):
        assert (tmp_path / "figures" / f"two_port_{key}.png").stat().st_size > 10_000

    law = _by_name(results["two_port.lawrence"])
    fd = _by_name(results["two_port.force_design"])
    wall = tp.ENVIRONMENTS["wall"]
    for omega in tp.QUICK_OMEGAS:
        w, s = tp._w(omega), 1j * omega
        Ze = wall["M0"] * s + wall["B0"] + wall["K0"] / s
        # Lawrence: H = [[0, −1], [1, 0]], Z_t = Z_e
        assert law[f"two_port.lawrence.H12.magnitude@{w}"].predicted == pytest.approx(1.0, rel=1e-9)
        assert abs(law[f"two_port.lawrence.H12.phase@{w}"].predicted) == pytest.approx(180.0, rel=1e-9)
        assert law[f"two_port.lawrence.H21.magnitude@{w}"].predicted == pytest.approx(1.0, rel=1e-9)
        assert law[f"two_port.lawrence.Zt.magnitude@{w}"].predicted == pytest.approx(abs(Ze), rel=1e-9)
        assert law[f"two_port.lawrence.H11@{w}"].relation == "at_most"
        # the force design with the PD slave: H21 = (Z_s + C_s)/C_s, H22 = −1/C_s, Z_t = Z_e C_s/(Z_s + C_s + Z_e)
        zs, cs = 2.0 * s + 5.0, 50.0 + 500.0 / s
        assert fd[f"two_port.force_design.H21.magnitude@{w}"].predicted == pytest.approx(abs((zs + cs) / cs))
        assert fd[f"two_port.force_design.H22.phase@{w}"].predicted == pytest.approx(
            math.degrees(cmath.phase(-1.0 / cs))
        )
        Zt = Ze * cs / (zs + cs + Ze)
        assert fd[f"two_port.force_design.Zt.magnitude@{w}"].predicted == pytest.approx(abs(Zt), rel=1e-9)
        assert fd[f"two_port.force_design.transparency@{w}"].predicted == pytest.approx(abs(Zt / Ze - 1.0))
    # the verdicts: Lawrence absolutely stable (η ≥ 1), the force design not (η < 1)
    assert law["two_port.lawrence.llewellyn.verdict"].relation == "at_least"
    assert fd["two_port.force_design.llewellyn.verdict"].relation == "at_most"
    # the counter-example: its growth rate is the state-space model's rightmost eigenvalue
    for key, checks in (("lawrence", law), ("force_design", fd)):
        eig = _state_space_poles(tp.architectures()[key], tp.LIGHT_OPERATOR, tp.SPRING)
        predicted = checks[f"two_port.{key}.free_response.growth_rate"].predicted
        assert predicted == pytest.approx(float(eig.real.max()), rel=1e-8)
    assert law["two_port.lawrence.free_response.growth_rate"].measured < 0.0
    assert fd["two_port.force_design.free_response.growth_rate"].measured > 0.0


def test_checks_fail_when_the_controller_is_not_lawrences(check_fmus) -> None:
    """Lawrence's predictions against a co-simulation without the C_4 channel (C_4 = 0): H11 ≠ 0 and Z_t ≠ Z_e, so
    the H11 = 0 and the transparency checks must fail."""
    arch = tp.architectures()["lawrence"]
    broken = tp.Architecture(
        "lawrence", arch.title, {**arch.gains, "C4_a": 0.0, "C4_v": 0.0, "C4_x": 0.0}, arch.force_design
    )
    checks = _by_name(tp.check_architecture(Context(check_fmus), "lawrence", simulated=broken, omegas=(10.0,)))
    assert not checks["two_port.lawrence.H11@10"].passed
    assert not checks["two_port.lawrence.transparency@10"].passed
    assert not checks["two_port.lawrence.Zt.magnitude@10"].passed
    assert checks["two_port.lawrence.H12.magnitude@10"].passed  # H12 = −(Z_m + C_m) D (1 − C_3 C_2) − C_2 = −1 still
