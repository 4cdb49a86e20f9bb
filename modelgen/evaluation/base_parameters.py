"""Base (identifiable) parameters: Y_b, θ_b and the map θ → θ_b.

Columns of Y are generally dependent (for the two-link arm only five
combinations of the nine θ* of Eq. (10) are identifiable, ERRATA).  Following
Gautier's numerical method, Y is sampled at random states, the columns are
scanned in order and a column is kept when it is not (numerically) in the
span of the columns kept before it.  The dropped columns satisfy
Y_dep = Y_b K, so that Y θ = Y_b (θ_ind + K θ_dep) = Y_b θ_b.  Y_b is a subset
of the symbolic columns of Y, hence exact; K is computed numerically at the
nominal geometry and its entries are snapped to short decimals (≤ 6 places) when they are
within 1e-12 of one, and to zero below 1e-9 of the largest entry.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
import sympy as sp

from .numeric import NumericModel, numeric

if TYPE_CHECKING:
    from ..derivation import SymbolicModel


@dataclass(frozen=True)
class BaseParameters:
    """Result of :func:`base_parameters`."""

    independent: tuple[int, ...]
    dependent: tuple[int, ...]
    K: np.ndarray  # Y[:, dependent] = Y[:, independent] @ K
    theta_b: sp.Matrix  # expressions of θ
    projection: sp.Matrix  # θ_b = projection · θ
    residual: float  # max |Y_dep − Y_b K| / max |Y| over the samples

    @property
    def count(self) -> int:
        """Number of base parameters."""
        return len(self.independent)

    def Y_b(self, model: SymbolicModel) -> sp.Matrix:
        """Y_b in closed form: the independent columns of ``model.Y`` (for small robots: it expands everything)."""
        Y = model.Y
        return sp.Matrix.hstack(*[Y[:, c] for c in self.independent])

    def values(self, theta: np.ndarray) -> np.ndarray:
        """θ_b for a numeric θ."""
        P = np.array(self.projection.tolist(), dtype=float)
        return P @ np.asarray(theta, dtype=float)


def _snap(x: float, zero: float) -> sp.Expr:
    """Exact short decimal for ``x`` when it is one to 1e-12, 0 below ``zero``."""
    if abs(x) < zero:
        return sp.Integer(0)
    for digits in range(0, 7):
        r = round(x, digits)
        if abs(x - r) <= 1e-12 * max(1.0, abs(x)):
            return sp.Rational(repr(r)) if digits else sp.Integer(int(r))
    return sp.Float(x, 15)


def base_parameters(
    model: SymbolicModel, samples: int | None = None, seed: int = 12345, num: NumericModel | None = None
) -> BaseParameters:
    """Compute the base parameters of ``model`` (see the module docstring); ``num``: its numeric model."""
    num = num or numeric(model)
    n = model.n
    theta = list(model.theta)
    r = len(theta)
    count = samples or max(30, (3 * r) // n + 10)
    rng = np.random.default_rng(seed)
    rows = []
    for _ in range(count):
        q, qd, v, vd = (rng.uniform(-np.pi, np.pi, n) for _ in range(4))
        rows.append(num.Y(q, qd, v, vd))
    W = np.vstack(rows)
    scale = max(float(np.abs(W).max()), 1e-300)
    independent: list[int] = []
    Q = np.zeros((W.shape[0], 0))
    for c in range(r):
        col = W[:, c]
        norm = float(np.linalg.norm(col))
        if norm <= 1e-10 * scale * np.sqrt(W.shape[0]):
            continue
        res = col - Q @ (Q.T @ col)
        res = res - Q @ (Q.T @ res)
        if np.linalg.norm(res) > 1e-8 * norm:
            independent.append(c)
            Q = np.column_stack([Q, res / np.linalg.norm(res)])
    dependent = [c for c in range(r) if c not in independent]
    Wb = W[:, independent]
    K = np.linalg.lstsq(Wb, W[:, dependent], rcond=None)[0] if dependent else np.zeros((len(independent), 0))
    zero = 1e-9 * max(1.0, float(np.abs(K).max()) if K.size else 1.0)
    K_exact = [[_snap(float(x), zero) for x in row] for row in K]
    K_num = np.array([[float(x) for x in row] for row in K_exact], dtype=float).reshape(K.shape)
    residual = float(np.abs(W[:, dependent] - Wb @ K_num).max() / scale) if dependent else 0.0
    P = sp.zeros(len(independent), r)
    for a, c in enumerate(independent):
        P[a, c] = 1
        for b, d in enumerate(dependent):
            P[a, d] = K_exact[a][b]
    theta_b = (P * sp.Matrix(theta)).applyfunc(sp.expand)
    return BaseParameters(tuple(independent), tuple(dependent), K_num, theta_b, P, residual)
