"""Stability of the teleoperator two-port: Llewellyn's absolute-stability criterion and the poles of the
terminated teleoperator (Eqs. 56–61, 68 with the ERRATA corrections).

Conventions
-----------
The paper's hybrid matrix H of Eq. (68) (:func:`cosim.analysis.hybrid_matrix`) expresses the master
port by the slave port, ``[F_h, v_h]^T = H [v_e, -F_e]^T``: a chain (transmission) form.  Llewellyn's
criterion is stated for the immittance parameters of a two-port whose port variables are an effort and
a flow with the power *into* the network ``e1 f1 + e2 f2``.  Here (force ~ voltage, velocity ~ current):

* port 1, the master: effort ``e1 = F_h`` (the operator's force on the master), flow ``f1 = v_h``;
* port 2, the slave: effort ``e2 = -F_e`` (the environment's force on the slave; the slave pushes the
  environment with ``F_e``, Eqs. 57, 61), flow ``f2 = v_e``; the power into the two-port is
  ``F_h v_h - F_e v_e``.

The standard hybrid (h) parameters are ``[e1, f2]^T = h [f1, e2]^T``, i.e. ``[F_h, v_e]^T = h [v_h, -F_e]^T``.
Solving the second row of Eq. (68) for ``v_e``::

    h11 = H11 / H21                      (the impedance at the master port, slave port force-free)
    h12 = -(H11 H22 - H12 H21) / H21     (= -det H / H21, force transmission from the slave port)
    h21 = 1 / H21                        (velocity transmission from the master port)
    h22 = -H22 / H21                     (the admittance at the slave port, master port at rest)

Hashtrudi-Zaad and Salcudean's ``[F_h, -v_e]^T = h' [v_h, F_e]^T`` flips the sign of both port-2
variables: ``h'12 = -h12``, ``h'21 = -h21``, the other two unchanged; the criterion below only uses
``h11``, ``h22`` and the product ``h12 h21``, so it is the same in either convention.  With Lawrence's
transparent H = [[0, -1], [1, 0]] (ERRATA) this gives h = [[0, -1], [1, 0]]: ``F_h = F_e``, ``v_e = v_h``.

Llewellyn's criterion: the two-port is *absolutely stable* (stable with every passive operator and every
passive environment) iff

(a) h11 and h22 have no poles in Re s > 0, and any on the imaginary axis (0 and infinity included) are
    simple with a real positive residue;
(b) Re h11(jω) >= 0 and Re h22(jω) >= 0 for every ω;
(c) η(ω) = (2 Re h11 Re h22 − Re(h12 h21)) / |h12 h21| >= 1 for every ω (Adams and Hannaford's form of
    2 Re h11 Re h22 − Re(h12 h21) − |h12 h21| >= 0; all four h terms are dimensionless products).

η = 1 with (b) at its bound is the lossless limit: the ideal transmission h = [[0, -1], [1, 0]] has
η ≡ 1, absolutely stable but with no margin.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import control as ct
import numpy as np

from .linear import Hybrid, _as_tf, _simplify

TF = ct.TransferFunction

__all__ = [
    "Llewellyn",
    "closed_loop_poles",
    "frequency_response",
    "hybrid_parameters",
    "hybrid_parameters_at",
    "llewellyn",
    "llewellyn_eta",
    "passive_poles",
]

#: tolerance of the criterion's inequalities (round-off of an exactly marginal design, e.g. Lawrence's η ≡ 1)
MARGIN_TOL = 1e-9


def frequency_response(G: TF | float, omegas: Sequence[float] | np.ndarray) -> np.ndarray:
    """G(jω) on ``omegas`` (rad/s) for a transfer function or a static gain."""
    s = 1j * np.atleast_1d(np.asarray(omegas, dtype=float))
    return np.asarray(_as_tf(G)(s), dtype=complex).reshape(s.shape)


def hybrid_parameters(H: Hybrid) -> Hybrid:
    """The standard hybrid parameters h of the paper's H (Eq. 68): ``[F_h, v_e] = h [v_h, -F_e]``.

    ``h11 = H11/H21``, ``h12 = -det H / H21``, ``h21 = 1/H21``, ``h22 = -H22/H21`` (module docstring).
    """
    (H11, H12), (H21, H22) = ((_as_tf(x) for x in row) for row in H)
    if not np.any(H21.num[0][0]):
        raise ZeroDivisionError("H21 is identically zero: the slave velocity is not set by the master port")
    det = _simplify(H11 * H22 - H12 * H21)
    return [
        [_simplify(H11 / H21), _simplify(-det / H21)],
        [_simplify(1 / H21), _simplify(-H22 / H21)],
    ]


def hybrid_parameters_at(H: np.ndarray) -> np.ndarray:
    """The same map on numbers: H (..., 2, 2) complex (the paper's, at some s) to h (..., 2, 2)."""
    H = np.asarray(H, dtype=complex)
    H11, H12, H21, H22 = H[..., 0, 0], H[..., 0, 1], H[..., 1, 0], H[..., 1, 1]
    det = H11 * H22 - H12 * H21
    h = np.empty_like(H)
    h[..., 0, 0] = H11 / H21
    h[..., 0, 1] = -det / H21
    h[..., 1, 0] = 1.0 / H21
    h[..., 1, 1] = -H22 / H21
    return h


def llewellyn_eta(h: np.ndarray) -> np.ndarray:
    """η = (2 Re h11 Re h22 − Re(h12 h21)) / |h12 h21| of hybrid parameters h (..., 2, 2) (condition c: η >= 1).

    A unilateral two-port (h12 h21 = 0) has η = +inf: condition (c) then reduces to (b).
    """
    h = np.asarray(h, dtype=complex)
    product = h[..., 0, 1] * h[..., 1, 0]
    both = 2.0 * h[..., 0, 0].real * h[..., 1, 1].real - product.real
    size = np.abs(product)
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.where(size > 0.0, both / np.where(size > 0.0, size, 1.0), np.inf)


def _polynomials(G: TF) -> tuple[np.ndarray, np.ndarray]:
    num = np.trim_zeros(np.atleast_1d(np.squeeze(G.num[0][0])).astype(float), "f")
    den = np.trim_zeros(np.atleast_1d(np.squeeze(G.den[0][0])).astype(float), "f")
    return (num if num.size else np.zeros(1)), den


def passive_poles(G: TF | float, tol: float = 1e-9) -> bool:
    """Condition (a) for one immittance: no pole in Re s > 0; poles on the imaginary axis (s = 0, ±jω0 and
    s = ∞, an improper G) simple with a real positive residue."""
    num, den = _polynomials(_simplify(_as_tf(G)))
    if not np.any(num):
        return True  # G = 0
    excess = len(num) - len(den)  # relative degree: > 0 is a pole at infinity of that order
    if excess > 1:
        return False
    if excess == 1 and not num[0] / den[0] > 0:
        return False  # G ~ (num0/den0) s at infinity: the residue must be positive
    poles = np.roots(den)
    scale = 1.0 + np.abs(poles)
    if np.any(poles.real > tol * scale):
        return False
    for p in poles[np.abs(poles.real) <= tol * scale]:
        if np.sum(np.abs(poles - p) <= 1e-6 * (1.0 + abs(p))) > 1:
            return False  # a multiple pole on the axis
        residue = np.polyval(num, p) / np.polyval(np.polyder(den), p)
        if not (residue.real > 0 and abs(residue.imag) <= 1e-6 * abs(residue)):
            return False
    return True


@dataclass(frozen=True)
class Llewellyn:
    """Llewellyn's criterion of a two-port evaluated on a frequency grid (module docstring)."""

    omegas: np.ndarray  # rad/s
    h: np.ndarray  # (n, 2, 2) hybrid parameters at jω
    re_h11: np.ndarray
    re_h22: np.ndarray
    eta: np.ndarray
    poles_passive: bool  # condition (a) for h11 and h22

    @property
    def absolutely_stable(self) -> bool:
        """(a), and (b), (c) on the grid, up to :data:`MARGIN_TOL`."""
        return bool(
            self.poles_passive
            and np.all(self.re_h11 >= -MARGIN_TOL * (1.0 + np.abs(self.h[:, 0, 0])))
            and np.all(self.re_h22 >= -MARGIN_TOL * (1.0 + np.abs(self.h[:, 1, 1])))
            and np.all(self.eta >= 1.0 - MARGIN_TOL)
        )

    @property
    def worst(self) -> tuple[float, float]:
        """(ω, η) where η is smallest on the grid."""
        k = int(np.argmin(self.eta))
        return float(self.omegas[k]), float(self.eta[k])


def llewellyn(H: Hybrid, omegas: Sequence[float] | np.ndarray) -> Llewellyn:
    """Llewellyn's criterion for the paper's H (Eq. 68) on the grid ``omegas`` (rad/s)."""
    omegas = np.asarray(omegas, dtype=float)
    h_tf = hybrid_parameters(H)
    h = np.empty((len(omegas), 2, 2), dtype=complex)
    for i in range(2):
        for j in range(2):
            h[:, i, j] = frequency_response(h_tf[i][j], omegas)
    return Llewellyn(
        omegas=omegas,
        h=h,
        re_h11=h[:, 0, 0].real,
        re_h22=h[:, 1, 1].real,
        eta=llewellyn_eta(h),
        poles_passive=passive_poles(h_tf[0][0]) and passive_poles(h_tf[1][1]),
    )


def _position_polynomial(G: TF) -> np.ndarray:
    """s G(s) as a polynomial (highest power first); G must be of the form P(s)/s or polynomial."""
    num, den = _polynomials(_simplify(G * ct.tf([1.0, 0.0], [1.0])))
    quotient, remainder = np.polydiv(num, den)
    if np.max(np.abs(remainder), initial=0.0) > 1e-9 * max(np.max(np.abs(num)), 1.0):
        raise ValueError(f"s·({G}) is not a polynomial: closed_loop_poles takes channels a s + v + x/s only")
    return np.atleast_1d(quotient)


def closed_loop_poles(
    Zh: TF | float,
    Ze: TF | float,
    Zm: TF | float,
    Zs: TF | float,
    Cm: TF | float,
    Cs: TF | float,
    C1: TF | float,
    C2: TF | float,
    C3: TF | float,
    C4: TF | float,
) -> np.ndarray:
    """Poles of the teleoperator terminated by the operator Z_h (Eq. 60) and the environment Z_e (Eq. 61).

    Eqs. (56)–(61) with the ERRATA sign of (59), F_h = F_h* − Z_h v_m, F_e = Z_e v_s::

        (Zm + Cm + Zh) v_m + (C4 + C2 Ze) v_s = F_h*
        −(C1 − C3 Zh) v_m + (Zs + Cs + Ze) v_s = C3 F_h*

    Every block is ``a s + v + x/s`` (a mass, damper, spring or a PD on positions), so s times each entry is
    a polynomial in s acting on the positions x_m, x_s, and the poles are the roots of the determinant of
    that polynomial matrix: every mode of the co-simulated states, also those that cancel in Z_t (e.g. the
    roots of C1 + C3 (Zm + Cm) = D⁻¹).  For the force design (72) Zm + Cm = 0 is the reduced master of
    ``teleop_master_force_design``.  Sorted by decreasing real part (element 0 is the slowest/growing mode).
    """
    Zh, Ze, Zm, Zs, Cm, Cs, C1, C2, C3, C4 = (_as_tf(x) for x in (Zh, Ze, Zm, Zs, Cm, Cs, C1, C2, C3, C4))
    P11 = _position_polynomial(Zm + Cm + Zh)
    P12 = _position_polynomial(C4 + C2 * Ze)
    P21 = _position_polynomial(-(C1 - C3 * Zh))
    P22 = _position_polynomial(Zs + Cs + Ze)
    det = np.trim_zeros(np.polysub(np.polymul(P11, P22), np.polymul(P12, P21)), "f")
    roots = np.roots(det) if det.size > 1 else np.array([], dtype=complex)
    return roots[np.argsort(-roots.real, kind="stable")]
