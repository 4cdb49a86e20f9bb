"""Lumped parametrization: θ as monomials of the named parameters (Eq. 10).

With ``regressor: lumped`` every named parameter (masses, lengths, inertias,
g …) is absorbed into θ, so that Y contains only the states and numbers.
Expanding τ = Σ_l Y_std,l θ_std,l(p) and grouping its terms by their factor
in the named parameters gives the distinct monomials μ(p) and their columns:
D v̇ + C v + φ = Σ_μ Y_μ μ(p).  For the paper's two-link arm this yields the
nine-element θ* of Eq. (10).
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import sympy as sp

from ..errors import RobotSpecError

if TYPE_CHECKING:
    from .lagrange import SymbolicModel


def tidy(expr: sp.Expr) -> sp.Expr:
    """Light trigonometric tidy-up for display (small expressions only)."""
    expr = sp.expand(expr)
    if sp.count_ops(expr) > 400:
        return expr
    return sp.factor_terms(sp.trigsimp(expr))


def lump(model: SymbolicModel) -> tuple[tuple[sp.Expr, ...], sp.Matrix]:
    """Return (θ monomials, Y) of the lumped parametrization of ``model``."""
    robot = model.robot
    params = [p.symbol for p in robot.parameters.values()]
    pset = set(params)
    state = set(model.q) | set(model.qd) | set(model.v) | set(model.vd)
    Y_full = model.tape.substitute(list(model.Y_std_compact))
    r = len(model.theta_std)
    columns: dict[sp.Expr, list[sp.Expr]] = {}
    kinetic: set[sp.Expr] = set()
    for k in range(model.n):
        tau = sum((Y_full[k * r + l_] * model.theta_std_values[l_] for l_ in range(r)), sp.Integer(0))
        for term in sp.Add.make_args(sp.expand(tau)):
            if term == 0:
                continue
            rest, monomial = term.as_independent(*params, as_Add=False)
            if monomial == 1 or not (monomial.free_symbols & pset):
                raise RobotSpecError(
                    robot.source,
                    "regressor",
                    "every inertial quantity to be a named parameter when regressor is 'lumped' "
                    "(a term carries no parameter)",
                    str(rest),
                )
            if monomial.free_symbols & state:
                raise RobotSpecError(robot.source, "regressor", "a dynamics linear in the lumped parameters", str(term))
            col = columns.setdefault(monomial, [sp.Integer(0)] * model.n)
            col[k] += rest
            if rest.free_symbols & (set(model.v) | set(model.vd)):
                kinetic.add(monomial)
    monomials = list(columns)
    if robot.theta is not None:
        wanted = [sp.expand(t) for t in robot.theta]
        missing = [m for m in monomials if m not in wanted]
        extra = [w for w in wanted if w not in columns]
        if missing or extra or len(set(wanted)) != len(wanted):
            detail = f"missing {missing}" if missing else f"not in the dynamics {extra}" if extra else "duplicates"
            raise RobotSpecError(robot.source, "theta", f"exactly the monomials {sorted(map(str, monomials))}", detail)
        monomials = wanted
    else:
        monomials.sort(key=lambda m: (m not in kinetic, sp.default_sort_key(m)))
    Y = sp.Matrix(model.n, len(monomials), lambda k, c: tidy(columns[monomials[c]][k]))
    return tuple(monomials), Y
