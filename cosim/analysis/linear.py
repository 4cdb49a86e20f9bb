"""Linear (frequency-domain) analysis of the paper's joint PD loop and 1-DOF teleoperator.

Plain functions on SISO :class:`control.TransferFunction` objects, after the
paper ``position-control.md`` with the corrections of ``ERRATA.md``:

* independent-joint PD control of a DC-motor joint, Eqs. (45)-(49);
* the four-channel teleoperator two-port, Eqs. (56)-(59), the hybrid matrix of
  Eq. (68), the transmitted impedance and the transparent (Lawrence) and
  force-tracking (Eq. 72) designs;
* communication time delay: delay margin of a loop ``L(s) e^{-sT}`` and the loop
  gain of a direct (position-forward / force-feedback) teleoperator.

Conventions
-----------
* All impedances act on **velocities**: ``F = Z(s) v``, so a mass-damper-spring
  ``M x'' + B x' + K x = F`` has ``Z(s) = M s + B + K/s`` (improper, which
  python-control accepts for transfer functions).
* Tracking error of the joint loop: ``e = theta_d - theta_m``.
* Feedback loops are **negative** feedback: closed loop ``1 / (1 + L(s) e^{-sT})``.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import control as ct
import numpy as np

TF = ct.TransferFunction
Hybrid = list[list[TF]]

__all__ = [
    "check_force_design",
    "delay_margin",
    "delayed_characteristic_roots",
    "delayed_closed_loop_poles",
    "direct_force_reflection_loop",
    "force_design",
    "hybrid_matrix",
    "impedance",
    "is_transparent",
    "lawrence_transparent",
    "pd_joint_loop",
    "routh_array",
    "transmitted_impedance",
    "transmitted_impedance_response",
    "wave_variable_loop",
]


def _as_tf(x: TF | float) -> TF:
    """A transfer function from a transfer function or a static gain."""
    if isinstance(x, ct.TransferFunction):
        return x
    return ct.tf([float(x)], [1.0])


_ZERO_RTOL = 1e-10


def _simplify(G: TF) -> TF:
    """Cancel common pole/zero pairs (``minreal``) when that does not change G(s) beyond round-off.

    A numerator below ``1e-10 |den|`` is round-off and gives the zero transfer function.
    """
    num = np.atleast_1d(np.squeeze(G.num[0][0]))
    den = np.atleast_1d(np.squeeze(G.den[0][0]))
    if np.max(np.abs(num)) <= _ZERO_RTOL * np.max(np.abs(den)):  # identically zero up to round-off
        return ct.tf([0.0], [1.0])
    reduced = G.minreal()
    # minreal rebuilds polynomials from roots; keep the result only if it is the same function
    s_test = 1j * np.array([0.013, 0.37, 1.9, 11.0, 230.0]) + np.array([0.05, 0.2, 0.1, 0.3, 1.0])
    g0 = np.array([complex(G(s)) for s in s_test])
    g1 = np.array([complex(reduced(s)) for s in s_test])
    if np.all(np.isfinite(g0)) and np.all(np.abs(g1 - g0) <= 1e-11 + 1e-10 * np.abs(g0)):
        return reduced
    return G


def _evalfr(G: TF | float, s: complex) -> complex:
    """G(s) for a transfer function or a static gain."""
    if isinstance(G, ct.TransferFunction):
        return complex(G(s))
    return complex(G)


# ---------------------------------------------------------------------------
# Independent-joint PD control, Eqs. (45)-(49)
# ---------------------------------------------------------------------------


def routh_array(coeffs: Sequence[float]) -> np.ndarray:
    """Routh array of the polynomial ``a0 s^n + a1 s^(n-1) + ... + an``.

    Rows are ``n + 1``; a zero in the first column is left as zero (no epsilon
    substitution), and the rows below it are then meaningless: such a polynomial
    is not Hurwitz anyway.
    """
    a = np.trim_zeros(np.asarray(coeffs, dtype=float), "f")
    n = len(a) - 1
    width = n // 2 + 1
    R = np.zeros((n + 1, width))
    R[0, : len(a[0::2])] = a[0::2]
    R[1, : len(a[1::2])] = a[1::2]
    for i in range(2, n + 1):
        pivot = R[i - 1, 0]
        if pivot == 0.0:
            break
        for j in range(width - 1):
            R[i, j] = (pivot * R[i - 2, j + 1] - R[i - 2, 0] * R[i - 1, j + 1]) / pivot
    return R


def _routh_stable(coeffs: Sequence[float]) -> bool:
    """Routh-Hurwitz: all roots in Re s < 0 iff the first column is nonzero and of one sign."""
    col = routh_array(coeffs)[:, 0]
    return bool(np.all(col > 0) or np.all(col < 0))


def pd_joint_loop(J_eff: float, B_eff: float, K_bar: float, r: float, Kp: float, Kd: float) -> dict[str, Any]:
    """Closed loop of one DC-motor joint under PD control, Eqs. (45)-(49).

    Plant (45), with ``K_bar = K_m / R`` (ERRATA)::

        J_eff theta_m'' + B_eff theta_m' = K_bar V_a - r d_bar

    PD law (47): ``V_a = Kp (theta_d - theta_m) - Kd s theta_m``.  With the error
    convention ``e = theta_d - theta_m`` the closed loop is::

        Omega(s) = J_eff s^2 + (B_eff + K_bar Kd) s + K_bar Kp                       (48)
        e(s) = [J_eff s^2 + (B_eff + K_bar Kd) s] / Omega(s) theta_d(s)
               + r / Omega(s) d_bar(s)                                                (49)

    so a step disturbance ``d_bar/s`` (and a step reference) leaves, by the
    final-value theorem, ``e_ss = + r d_bar / (K_bar Kp)`` (ERRATA; a positive
    disturbance torque makes ``theta_m`` lag below ``theta_d``).

    Returns a dict with

    * ``"Omega"``: coefficients ``[J_eff, B_eff + K_bar Kd, K_bar Kp]`` (highest power first);
    * ``"e_over_theta_d"``, ``"e_over_d_bar"``: transfer functions of Eq. (49);
    * ``"theta_over_theta_d"``, ``"theta_over_d_bar"``: the output transfer functions;
    * ``"steady_state_error"``: callable ``d_bar -> r d_bar / (K_bar Kp)``;
    * ``"poles"``, ``"routh"`` (array), ``"stable"`` (Routh-Hurwitz, agrees with the poles).
    """
    Omega = np.array([J_eff, B_eff + K_bar * Kd, K_bar * Kp], dtype=float)
    e_theta = ct.tf([J_eff, B_eff + K_bar * Kd, 0.0], Omega)
    e_d = ct.tf([float(r)], Omega)
    th_theta = ct.tf([K_bar * Kp], Omega)
    th_d = ct.tf([-float(r)], Omega)
    poles = np.roots(Omega)
    stable = _routh_stable(Omega)

    def steady_state_error(d_bar: float) -> float:
        """e_ss = r d_bar / (K_bar Kp) for a step disturbance d_bar (e = theta_d - theta_m)."""
        return r * d_bar / (K_bar * Kp)

    return {
        "Omega": Omega,
        "e_over_theta_d": e_theta,
        "e_over_d_bar": e_d,
        "theta_over_theta_d": th_theta,
        "theta_over_d_bar": th_d,
        "steady_state_error": steady_state_error,
        "poles": poles,
        "routh": routh_array(Omega),
        "stable": stable,
    }


# ---------------------------------------------------------------------------
# Teleoperator two-port, Eqs. (56)-(68)
# ---------------------------------------------------------------------------


def impedance(M: float, B: float, K: float) -> TF:
    """Mechanical impedance ``Z(s) = M s + B + K/s`` (velocity -> force).

    ``M x'' + B x' + K x = F``  gives  ``F(s) = Z(s) v(s)`` with ``v = s x``.
    Returned as ``(M s^2 + B s + K) / s``; for ``K = 0`` as ``M s + B``.
    """
    if K == 0.0:
        return ct.tf([float(M), float(B)], [1.0])
    return ct.tf([float(M), float(B), float(K)], [1.0, 0.0])


def hybrid_matrix(
    Zm: TF | float,
    Zs: TF | float,
    Cm: TF | float,
    Cs: TF | float,
    C1: TF | float,
    C2: TF | float,
    C3: TF | float,
    C4: TF | float,
    simplify: bool = True,
) -> Hybrid:
    """Hybrid matrix H of the four-channel teleoperator, Eq. (68) with the ERRATA corrections.

    ``[F_h, v_h]^T = H [v_e, -F_e]^T`` with ``v_h = v_m`` and ``v_e = v_s``.

    Derivation (Laplace domain, impedances on velocities)::

        Zm v_m = tau_m + F_h,             tau_m = -Cm v_m - C4 v_s - C2 F_e      (56), (58)
        Zs v_s = tau_s - F_e,             tau_s = -Cs v_s + C1 v_m + C3 F_h      (57), (59, ERRATA sign)

    The master equation gives ``F_h = (Zm + Cm) v_m + C4 v_s - C2 (-F_e)``;
    substituting it into the slave equation::

        (C1 + C3 Zm + C3 Cm) v_m = (Zs + Cs - C3 C4) v_s - (1 - C3 C2)(-F_e)

    so, with ``D = (C1 + C3 Zm + C3 Cm)^-1``::

        H21 = D (Zs + Cs - C3 C4)          H22 = -D (1 - C3 C2)   (ERRATA: the paper drops D)
        H11 = (Zm + Cm) H21 + C4           H12 = (Zm + Cm) H22 - C2

    which are the paper's printed H11, H12, H21 and the corrected H22.
    Entries are returned as ``[[H11, H12], [H21, H22]]``, pole/zero-cancelled with
    ``minreal`` when ``simplify`` is true.
    """
    Zm, Zs, Cm, Cs, C1, C2, C3, C4 = (_as_tf(x) for x in (Zm, Zs, Cm, Cs, C1, C2, C3, C4))
    den = C1 + C3 * Zm + C3 * Cm
    if simplify:
        den = _simplify(den)
    if not np.any(den.num[0][0]):
        raise ZeroDivisionError("C1 + C3 (Zm + Cm) is identically zero: D does not exist")
    D = 1 / den
    H21 = D * (Zs + Cs - C3 * C4)
    H22 = -D * (1 - C3 * C2)
    H11 = (Zm + Cm) * H21 + C4
    H12 = (Zm + Cm) * H22 - C2
    H = [[H11, H12], [H21, H22]]
    if simplify:
        H = [[_simplify(h) for h in row] for row in H]
    return H


def transmitted_impedance(H: Hybrid, Ze: TF | float, simplify: bool = True) -> TF:
    """Impedance felt by the operator, ``F_h = Z_t v_h``.

    With ``F_e = Ze v_e`` in Eq. (68): ``F_h = (H11 - H12 Ze) v_e`` and
    ``v_h = (H21 - H22 Ze) v_e``, so ::

        Z_t = (H11 - H12 Ze) (H21 - H22 Ze)^-1
    """
    Ze = _as_tf(Ze)
    (H11, H12), (H21, H22) = H
    num = _as_tf(H11) - _as_tf(H12) * Ze
    den = _as_tf(H21) - _as_tf(H22) * Ze
    if simplify:
        num, den = _simplify(num), _simplify(den)
    Zt = num / den
    return _simplify(Zt) if simplify else Zt


def transmitted_impedance_response(H: Hybrid, Ze: TF | float, freqs: Sequence[float] | np.ndarray) -> np.ndarray:
    """``Z_t(j w)`` on the grid ``freqs`` (rad/s), evaluated entry-wise (no polynomial algebra)."""
    out = []
    for w in np.asarray(freqs, dtype=float):
        s = 1j * w
        h = [[_evalfr(x, s) for x in row] for row in H]
        ze = _evalfr(Ze, s)
        out.append((h[0][0] - h[0][1] * ze) / (h[1][0] - h[1][1] * ze))
    return np.array(out)


def is_transparent(
    H: Hybrid, Ze: TF | float, freqs: Sequence[float] | np.ndarray, rtol: float = 1e-6, atol: float = 1e-9
) -> bool:
    """Transparency ``Z_t = Z_e`` (Eq. 63), checked numerically on a frequency grid.

    True iff ``|Z_t(j w) - Z_e(j w)| <= atol + rtol |Z_e(j w)|`` for every ``w`` in
    ``freqs`` (rad/s).
    """
    freqs = np.asarray(freqs, dtype=float)
    zt = transmitted_impedance_response(H, Ze, freqs)
    ze = np.array([_evalfr(Ze, 1j * w) for w in freqs])
    return bool(np.all(np.abs(zt - ze) <= atol + rtol * np.abs(ze)))


def lawrence_transparent(Zm: TF | float, Zs: TF | float, Cm: TF | float, Cs: TF | float) -> tuple[TF, TF, TF, TF]:
    """Lawrence's transparent four-channel design: ``(C1, C2, C3, C4)``.

    ``C1 = Zs + Cs, C2 = 1, C3 = 1, C4 = -(Zm + Cm)``, which with the corrected
    Eq. (59) gives ``H = [[0, -1], [1, 0]]`` and hence ``Z_t = Z_e`` for every ``Z_e``.
    """
    Zm, Zs, Cm, Cs = (_as_tf(x) for x in (Zm, Zs, Cm, Cs))
    return Zs + Cs, _as_tf(1.0), _as_tf(1.0), -(Zm + Cm)


def force_design(Zm: TF | float) -> dict[str, TF]:
    """Force-tracking design (72) [Lee and Chung]: ``Cm = -Zm, C2 = 1, C4 = 0``.

    Then ``Zm + Cm = 0``, so ``H11 = C4 = 0`` and ``H12 = -C2 = -1`` (condition (71),
    ``F_h = F_e``) for any ``C1, C3`` with ``C1 != 0``; see :func:`check_force_design`.
    """
    return {"Cm": -_as_tf(Zm), "C2": _as_tf(1.0), "C4": _as_tf(0.0)}


def check_force_design(
    Zm: TF | float,
    Zs: TF | float,
    Cs: TF | float,
    C1: TF | float,
    C3: TF | float,
    freqs: Sequence[float] | np.ndarray = (0.1, 1.0, 10.0, 100.0),
    tol: float = 1e-9,
) -> bool:
    """True iff the design (72) gives ``H11 = 0, H12 = -1`` (condition 71) at ``s = j w``."""
    d = force_design(Zm)
    H = hybrid_matrix(Zm, Zs, d["Cm"], Cs, C1, d["C2"], C3, d["C4"])
    for w in np.asarray(freqs, dtype=float):
        if abs(_evalfr(H[0][0], 1j * w)) > tol or abs(_evalfr(H[0][1], 1j * w) + 1.0) > tol:
            return False
    return True


# ---------------------------------------------------------------------------
# Communication time delay
# ---------------------------------------------------------------------------


def _closed_loop_stable(L: TF) -> bool:
    """Poles of ``1 / (1 + L)`` (characteristic polynomial ``den + num``) all in Re s < 0."""
    num = np.atleast_1d(np.squeeze(L.num[0][0]))
    den = np.atleast_1d(np.squeeze(L.den[0][0]))
    n = max(len(num), len(den))
    char = np.pad(den, (n - len(den), 0)) + np.pad(num, (n - len(num), 0))
    char = np.trim_zeros(char, "f")
    if len(char) <= 1:
        return bool(len(char) == 1 and char[0] != 0)
    return bool(np.all(np.roots(char).real < 0))


def delay_margin(loop_tf: TF) -> float:
    """Smallest delay ``T >= 0`` at which the negative-feedback loop ``L(s) e^{-sT}`` loses stability.

    ``e^{-j w T}`` has unit gain and phase ``-w T``, so closed-loop poles can reach
    the imaginary axis only at a gain-crossover frequency ``w_c`` (``|L(j w_c)| = 1``)
    once the extra lag ``w_c T`` eats the phase margin ``PM = pi + arg L(j w_c)``::

        T = min over crossovers of  (PM mod 2 pi) / w_c

    Crossovers come from :func:`control.stability_margins` (``returnall=True``);
    the phase is re-evaluated from the frequency response.

    Returns ``0.0`` if the undelayed closed loop is already unstable, or if
    ``|L(j inf)| >= 1`` (a biproper/improper loop: the delayed loop is then not
    stable for small delays, a neutral-type system), and ``inf`` if there is no
    crossover (``|L| < 1`` everywhere, stable for all delays).
    """
    L = _as_tf(loop_tf)
    if not _closed_loop_stable(L):
        return 0.0
    num = np.trim_zeros(np.atleast_1d(np.squeeze(L.num[0][0])), "f")
    den = np.trim_zeros(np.atleast_1d(np.squeeze(L.den[0][0])), "f")
    if len(num) > len(den) or (len(num) == len(den) and abs(num[0] / den[0]) >= 1.0):
        return 0.0
    _gm, _pm, _sm, _wpc, wgc, _wms = ct.stability_margins(L, returnall=True)
    wgc = np.atleast_1d(np.asarray(wgc, dtype=float))
    T = np.inf
    for w in wgc[wgc > 0]:
        pm = np.pi + np.angle(_evalfr(L, 1j * w))
        T = min(T, float(np.mod(pm, 2 * np.pi)) / w)
    return T


def direct_force_reflection_loop(
    Zm: TF | float,
    Zs: TF | float,
    Zh: TF | float,
    Ze: TF | float,
    Kf: float,
    Cs: TF | float,
    T: float | None = None,
) -> dict[str, Any]:
    """Direct (position-forward / force-feedback) teleoperator with one-way delay ``T``.

    Signals (velocities; impedances on velocities)::

        operator:     F_h = F_h* - Zh v_m                       (60)
        master:       Zm v_m = F_h - Kf F_e(t - T)              (56), tau_m = force reflection
        slave:        Zs v_s = Cs (v_m(t - T) - v_s) - F_e      (57), tau_s = slave tracking
        environment:  F_e = Ze v_s                              (61)

    ``Cs`` is the slave's master-tracking controller acting on the velocity
    error, e.g. a position PD ``Kp (x_m - x_s) + Kd (v_m - v_s)`` is
    ``Cs = Kd + Kp/s`` (``impedance(0, Kd, Kp)``).  Eliminating the slave::

        v_s = Cs / (Zs + Cs + Ze) e^{-sT} v_m
        (Zm + Zh) v_m = F_h* - Kf Ze Cs / (Zs + Cs + Ze) e^{-2sT} v_m

    so the loop is a negative-feedback loop ``L(s) e^{-2sT}`` with ::

        L(s) = Kf Ze Cs / ((Zm + Zh)(Zs + Cs + Ze))

    (delay appears as the **round trip** ``2T``) and
    ``v_m / F_h* = (Zm + Zh)^-1 / (1 + L(s) e^{-2sT})``.

    Returns a dict with ``"loop"`` (``L``), ``"round_trip_delay_margin"``
    (:func:`delay_margin` of ``L``), ``"delay_margin"`` (one-way, half of it),
    ``"stable"`` (callable ``T -> T < delay_margin``; valid for ``T`` below the
    first loss of stability, i.e. it answers "is the loop stable at one-way delay
    ``T``" when re-stabilisation at larger ``T`` is ignored) and, if ``T`` is
    given, ``"T"`` and ``"stable_at_T"``.
    """
    Zm, Zs, Zh, Ze, Cs = (_as_tf(x) for x in (Zm, Zs, Zh, Ze, Cs))
    L = _simplify(float(Kf) * Ze * Cs / ((Zm + Zh) * (Zs + Cs + Ze)))
    T2 = delay_margin(L)
    margin = T2 / 2.0

    def stable(T_one_way: float) -> bool:
        """True iff the one-way delay is below the delay margin."""
        return bool(T_one_way < margin)

    out: dict[str, Any] = {
        "loop": L,
        "round_trip_delay_margin": T2,
        "delay_margin": margin,
        "stable": stable,
    }
    if T is not None:
        out["T"] = float(T)
        out["stable_at_T"] = stable(float(T))
    return out


def delayed_closed_loop_poles(L: TF, T: float, pade_order: int = 12) -> np.ndarray:
    """Poles of ``1 / (1 + L(s) e^{-sT})`` with ``e^{-sT}`` replaced by a Padé approximant (a cross-check)."""
    num, den = ct.pade(T, pade_order)
    P = ct.tf(num, den)
    return np.asarray(ct.poles(ct.feedback(_as_tf(L) * P, 1)))


def _polys(G: TF) -> tuple[np.ndarray, np.ndarray]:
    """Numerator and denominator coefficients (highest power first) of a SISO transfer function."""
    return np.atleast_1d(np.squeeze(G.num[0][0])), np.atleast_1d(np.squeeze(G.den[0][0]))


def delayed_characteristic_roots(L: TF, T: float, pade_order: int = 12, tol: float = 1e-10) -> np.ndarray:
    """Roots of the exact characteristic quasi-polynomial of ``1 / (1 + L(s) e^{-sT})``.

    ``chi(s) = den(s) + num(s) e^{-sT}`` with ``L = num/den`` as given (no cancellation), so it
    also serves loops built from polynomials (e.g. :func:`wave_variable_loop`).  The poles of
    :func:`delayed_closed_loop_poles` (Padé approximant of ``e^{-sT}``) seed Newton's method on
    ``chi`` itself; seeds that converge (``|chi| <= tol (|den| + |num e^{-sT}|)``) are kept once
    each.  A delayed system has infinitely many roots; these are those near the Padé poles
    (the low-frequency ones, where the approximant is accurate), sorted by decreasing real
    part, so element 0 is the rightmost root found: its real part is the growth rate and its
    imaginary part the oscillation frequency (rad/s) of the dominant mode.
    """
    num, den = _polys(_as_tf(L))
    dnum, dden = np.polyder(num), np.polyder(den)
    if T == 0.0:
        n = max(len(num), len(den))
        char = np.pad(den, (n - len(den), 0)) + np.pad(num, (n - len(num), 0))
        roots = np.roots(np.trim_zeros(char, "f"))
        return roots[np.argsort(-roots.real, kind="stable")]

    def chi(s: complex) -> tuple[complex, complex, float]:
        e = np.exp(-s * T)
        a, b = np.polyval(den, s), np.polyval(num, s) * e
        return a + b, np.polyval(dden, s) + (np.polyval(dnum, s) - T * np.polyval(num, s)) * e, abs(a) + abs(b)

    found: list[complex] = []
    with np.errstate(all="ignore"):  # a seed far in the left half-plane may overflow e^{-sT}: it is dropped
        for s in np.asarray(delayed_closed_loop_poles(L, T, pade_order), dtype=complex):
            for _ in range(100):
                f, df, _scale = chi(s)
                if df == 0 or not np.isfinite(df):
                    break
                step = f / df
                s = s - step
                if abs(step) <= 1e-14 * (1.0 + abs(s)):
                    break
            f, _df, scale = chi(s)
            if np.isfinite(f) and np.isfinite(scale) and abs(f) <= tol * max(scale, 1e-300):
                if not any(abs(s - r) <= 1e-7 * (1.0 + abs(r)) for r in found):
                    found.append(complex(s))
    out = np.array(found, dtype=complex)
    return out[np.argsort(-out.real, kind="stable")]


def wave_variable_loop(Z_master: TF | float, Z_slave: TF | float, b: float) -> dict[str, Any]:
    """Linear loop of a teleoperator coupled through a wave-variable (scattering) channel.

    Port conventions of ``channel_wave`` (``modelgen.fmu.channel``): the master side is a load
    ``Z_master`` driven by the channel, ``Z_master v_m = F_h* - F_md`` (e.g. master + operator,
    ``Zm + Zh``); the slave side is a load ``F_s = Z_slave v_sd`` (e.g. the slave controller in
    series with slave + environment, ``1/Z_slave = 1/Z_c + 1/(Zs + Ze)``).  With the waves
    ``u = (b v + F)/r``, ``w = (b v - F)/r``, ``r = sqrt(2b)``, each termination reflects::

        u_m = Gamma_m w_m,   Gamma_m = (b - Z_master)/(b + Z_master)
        w_s = Gamma_s u_s,   Gamma_s = (b - Z_slave)/(b + Z_slave)

    and ``u_s = e^{-sT} u_m``, ``w_m = e^{-sT} w_s`` close the loop: the characteristic equation
    is ``1 - Gamma_m Gamma_s e^{-2sT} = 0``, a negative-feedback loop ``L e^{-2sT}`` with
    ``L = -Gamma_m Gamma_s`` over the **round trip** ``2T``.  ``L`` is built from polynomials
    (``Z = n/d``: ``L = -(b d_m - n_m)(b d_s - n_s) / ((b d_m + n_m)(b d_s + n_s))``) without
    cancellation, so its denominator + numerator e^{-2sT} is the characteristic quasi-polynomial
    (:func:`delayed_characteristic_roots`).  A passive termination (``Re Z(jw) >= 0``) has
    ``|Gamma(jw)| <= 1``: the loop gain never exceeds 1 and the coupled system is stable for
    every constant ``T`` (a simple root at ``s = 0`` appears when both terminations contain a
    spring, ``Z ~ K/s``, and ``T > 0``: constant waves with the ports at rest hold any constant
    force, a family of equilibria, the neutral mode of the position drift).  At ``T = 0`` the
    characteristic polynomial is ``2b (d_m n_s + n_m d_s)``, i.e. ``Z_master + Z_slave = 0``:
    the direct connection, whatever ``b`` (its root at ``s = 0`` is then the removable common
    factor ``s`` of ``d_m`` and ``d_s``).

    Returns ``"Gamma_m"``, ``"Gamma_s"`` (transfer functions), ``"loop"`` (``L``) and ``"b"``.
    """
    if not b > 0:
        raise ValueError(f"the wave impedance b must be positive, got {b!r}")
    nm, dm = _polys(_as_tf(Z_master))
    ns, ds = _polys(_as_tf(Z_slave))
    b = float(b)
    plus_m, minus_m = np.polyadd(b * dm, nm), np.polysub(b * dm, nm)
    plus_s, minus_s = np.polyadd(b * ds, ns), np.polysub(b * ds, ns)
    return {
        "Gamma_m": ct.tf(minus_m, plus_m),
        "Gamma_s": ct.tf(minus_s, plus_s),
        "loop": ct.tf(-np.polymul(minus_m, minus_s), np.polymul(plus_m, plus_s)),
        "b": b,
    }
