"""Values paired with their partial derivatives with respect to q.

Used to build the inertia-matrix coefficients D_l(q) and their derivatives
∂D_l/∂q_k by the product rule from link-Jacobian entries, without calling
SymPy's ``diff`` on growing expressions.
"""

from __future__ import annotations

from dataclasses import dataclass

import sympy as sp

ZERO = sp.Integer(0)


@dataclass(frozen=True)
class Dual:
    """``value`` and ``grad`` = (∂value/∂q_0, …, ∂value/∂q_{n-1})."""

    value: sp.Expr
    grad: tuple[sp.Expr, ...]

    @staticmethod
    def zero(n: int) -> Dual:
        """The constant 0."""
        return Dual(ZERO, (ZERO,) * n)

    def is_zero(self) -> bool:
        """True if the value is structurally zero."""
        return self.value == 0 and all(g == 0 for g in self.grad)

    def __add__(self, other: Dual) -> Dual:
        return Dual(self.value + other.value, tuple(a + b for a, b in zip(self.grad, other.grad)))

    def __sub__(self, other: Dual) -> Dual:
        return Dual(self.value - other.value, tuple(a - b for a, b in zip(self.grad, other.grad)))

    def __mul__(self, other: Dual) -> Dual:
        if self.is_zero() or other.is_zero():
            return Dual.zero(len(self.grad))
        return Dual(
            self.value * other.value,
            tuple(da * other.value + self.value * db for da, db in zip(self.grad, other.grad)),
        )

    def scale(self, c: sp.Expr) -> Dual:
        """c · self for a constant c."""
        return Dual(c * self.value, tuple(c * g for g in self.grad))


def dot(a: list[Dual], b: list[Dual]) -> Dual:
    """Σ_r a_r b_r."""
    total = Dual.zero(len(a[0].grad))
    for x, y in zip(a, b):
        total = total + x * y
    return total


def cross(a: list[Dual], b: list[Dual]) -> list[Dual]:
    """a × b."""
    return [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
