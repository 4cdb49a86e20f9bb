"""Symbolic derivation: Euler–Lagrange D, C, φ and the regressor Y θ (Eqs. 1–12, 50).

:func:`derive` turns a :class:`~modelgen.spec.RobotSpec` into a :class:`SymbolicModel`.  The pieces,
each its own module: the straight-line program (:mod:`.tape`) with forward derivatives
(:mod:`.dual`), link kinematics (:mod:`.kinematics`), the Lagrangian construction
(:mod:`.lagrange`), recursive Newton–Euler forms (:mod:`.rnea`) and the lumped θ (:mod:`.lumped`).
"""

from .lagrange import SymbolicModel, derive

__all__ = ["SymbolicModel", "derive"]
