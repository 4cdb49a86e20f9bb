"""The Lagrangian construction term by term: ∂D/∂q, Christoffel symbols and the regressor (Eqs. 2, 3, 8).

D = Σ_l θ_l D_l(q) over the ten standard parameters θ_l of every link.  The partials ∂D_l/∂q_k come
from the product rule on recorded Jacobian entries (:mod:`.dual`), the Christoffel symbols
c_ijk = ½(∂D_kj/∂q_i + ∂D_ki/∂q_j − ∂D_ij/∂q_k) (ERRATA, after Eq. 3) from those, and the Slotine–Li
regressor column by column, Y_l = D_l v̇ + C_l(q, q̇) v + φ_l (Eq. 8, v ≠ q̇).

This is the textbook route and costs O(n⁴) terms (n³ partials, each a sum over the links), so the
derivation no longer takes it: :mod:`.coriolis` gives the same C in O(n²) and :mod:`.rnea` the same
Y in O(n²).  It is computed only when asked for — by the lumped parametrization (whose monomials
of Eq. 10 are read off this Y's closed form) and by the tests, as a second, independent method.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import sympy as sp

from .dual import Dual
from .spatial import STANDARD_NAMES, pair_coefficients

if TYPE_CHECKING:
    from .lagrange import SymbolicModel


@dataclass(frozen=True)
class ChristoffelForms:
    """∂D/∂q (``dD[i]`` = ∂D/∂q_i), C from the Christoffel symbols and the standard-parameter Y, in tape symbols."""

    dD: list[sp.Matrix]
    C: sp.Matrix
    Y_std: sp.Matrix


def christoffel_forms(model: SymbolicModel) -> ChristoffelForms:
    """The forms of the module docstring for ``model`` (recorded on its tape)."""
    tape, n = model.tape, model.n
    qd, v, vd = model.qd, model.v, model.vd

    def dual(x: sp.Expr) -> Dual:
        return Dual(sp.sympify(x), tape.grad(x))

    Dl: list[dict[tuple[int, int], Dual]] = []
    phil: list[list[sp.Expr]] = []
    for link in model.links:
        V = [[dual(x) for x in col] for col in link.jacobian_v]
        W = [[dual(x) for x in col] for col in link.jacobian_w]
        coeffs: list[dict[tuple[int, int], Dual]] = [{} for _ in STANDARD_NAMES]
        for a, j in enumerate(link.ancestors):
            for k in link.ancestors[a:]:
                for p, d in enumerate(pair_coefficients(V[j], W[j], V[k], W[k])):
                    if not d.is_zero():
                        coeffs[p][(j, k)] = Dual(tape.leaf(d.value), tuple(tape.leaf(g) for g in d.grad))
        G = model.coordinates
        Dl += coeffs if G.identity else [G.pairs(c) for c in coeffs]  # mimic joints (:mod:`.reduction`)
        phil.append([-x for x in tape.grad(link.height)])
        phil += [[-x for x in tape.grad(g)] for g in link.gravity]
        phil += [[sp.Integer(0)] * n for _ in range(6)]

    def entry(dl: dict[tuple[int, int], Dual], j: int, k: int) -> Dual | None:
        return dl.get((j, k) if j <= k else (k, j))

    def value(dl: dict[tuple[int, int], Dual], j: int, k: int) -> sp.Expr:
        d = entry(dl, j, k)
        return d.value if d is not None else sp.Integer(0)

    def part(dl: dict[tuple[int, int], Dual], j: int, k: int, i: int) -> sp.Expr:
        d = entry(dl, j, k)
        return d.grad[i] if d is not None else sp.Integer(0)

    Y_std = sp.zeros(n, len(Dl))
    for l_, dl in enumerate(Dl):
        if not dl and all(x == 0 for x in phil[l_]):
            continue
        for k in range(n):
            acc = phil[l_][k]
            for j in range(n):
                acc += value(dl, k, j) * vd[j]
                for i in range(n):
                    gamma = part(dl, k, j, i) + part(dl, k, i, j) - part(dl, i, j, k)
                    if gamma != 0:
                        acc += sp.Rational(1, 2) * gamma * qd[i] * v[j]
            Y_std[k, l_] = tape.leaf(acc)
    theta = model.theta_std
    dD = [sp.zeros(n, n) for _ in range(n)]
    for j in range(n):
        for k in range(j, n):
            for i in range(n):
                dD[i][j, k] = dD[i][k, j] = tape.leaf(
                    sum((th * part(dl, j, k, i) for th, dl in zip(theta, Dl)), sp.Integer(0))
                )
    C = sp.zeros(n, n)
    for k in range(n):
        for j in range(n):
            C[k, j] = tape.leaf(
                sum(
                    (sp.Rational(1, 2) * (dD[i][k, j] + dD[j][k, i] - dD[k][i, j]) * qd[i] for i in range(n)),
                    sp.Integer(0),
                )
            )
    return ChristoffelForms(dD, C, Y_std)
