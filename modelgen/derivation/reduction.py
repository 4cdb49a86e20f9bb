"""Mimic joints: the dynamics reduced exactly to the independent coordinates.

A mimic joint j moves as q_j = m_j q_k + b_j (URDF ``<mimic>``), so the positions of all N joints are
q_full = G q + b with G[j, k] = m_j (an N×n matrix of constants; the identity without mimic joints).
The kinematics are recorded as functions of q directly (:mod:`.kinematics`); the joint-space
quantities are first formed over all N joints with q̇_full = G q̇ (and v, v̇ likewise), then reduced.
Because G is constant, the Lagrangian L(G q + b, G q̇) of the reduced system gives exactly

    D_r = Gᵀ D G,   C_r(q, q̇) = Gᵀ C(q, G q̇) G,   φ_r = Gᵀ φ,   Y_r = Gᵀ Y(q, G q̇, G v, G v̇),

and the Christoffel symbols of D_r are those of D contracted with G (∂D_r/∂q_k = Gᵀ ∂D/∂q_k G, the
partials with respect to the independent q_k), so C_r is again the Christoffel C (Eq. 3) and
D_r v̇ + C_r v + φ_r = Y_r θ holds with the same θ.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import TypeVar

import sympy as sp

from ..spec.robot import RobotSpec

T = TypeVar("T")


@dataclass(frozen=True)
class CoordinateMap:
    """The columns of G: ``terms[k]`` = [(j, m_j)] of the joints that coordinate k moves."""

    joints: int  # N
    terms: tuple[tuple[tuple[int, sp.Expr], ...], ...]

    @classmethod
    def of(cls, robot: RobotSpec) -> CoordinateMap:
        """G of ``robot`` (:meth:`~modelgen.spec.RobotSpec.coordinate_map`)."""
        columns: list[list[tuple[int, sp.Expr]]] = [[] for _ in range(robot.dof)]
        for j, (k, m, _b) in enumerate(robot.coordinate_map()):
            columns[k].append((j, sp.sympify(m)))
        return cls(len(robot.joints), tuple(tuple(c) for c in columns))

    @property
    def identity(self) -> bool:
        """True without mimic joints (G = I)."""
        return all(len(c) == 1 and c[0] == (k, 1) for k, c in enumerate(self.terms))

    def expand(self, coordinate_values: Sequence[sp.Expr]) -> list[sp.Expr]:
        """G x: a joint-space vector (velocities, accelerations) from one over the coordinates."""
        full: list[sp.Expr] = [sp.Integer(0)] * self.joints
        for k, column in enumerate(self.terms):
            for j, m in column:
                full[j] = m * coordinate_values[k]
        return full

    def vector(self, full: Sequence[sp.Expr]) -> list[sp.Expr]:
        """Gᵀ f: a generalized force over the coordinates from one over all joints."""
        return [sp.Add(*(m * full[j] for j, m in column)) for column in self.terms]

    def matrix(self, full: sp.Matrix) -> sp.Matrix:
        """Gᵀ M G."""
        n = len(self.terms)
        return sp.Matrix(
            n,
            n,
            lambda a, b: sp.Add(*(ma * mb * full[j, k] for j, ma in self.terms[a] for k, mb in self.terms[b])),
        )

    def rows(self, full: sp.Matrix) -> sp.Matrix:
        """Gᵀ M (a regressor: rows over the joints, columns over θ)."""
        return sp.Matrix(len(self.terms), full.cols, lambda a, c: sp.Add(*(m * full[j, c] for j, m in self.terms[a])))

    def pairs(self, entries: dict[tuple[int, int], T]) -> dict[tuple[int, int], T]:
        """Gᵀ S G for a symmetric matrix given by its entries (j, k), j ≤ k, in joint indices (any ring values)."""
        index = {j: (k, m) for k, column in enumerate(self.terms) for j, m in column}
        out: dict[tuple[int, int], T] = {}
        for (j, k), value in entries.items():
            (a, ma), (b, mb) = index[j], index[k]
            key = (a, b) if a <= b else (b, a)
            # an off-diagonal joint pair (j, k) stands for both (j, k) and (k, j): on the diagonal it counts twice
            factor = ma * mb * (2 if a == b and j != k else 1)
            term = _scale(value, factor)
            out[key] = term if key not in out else out[key] + term  # type: ignore[operator]
        return out


def _scale(value: T, factor: sp.Expr) -> T:
    if factor == 1:
        return value
    scale = getattr(value, "scale", None)
    return scale(factor) if scale is not None else factor * value  # type: ignore[operator, return-value]
