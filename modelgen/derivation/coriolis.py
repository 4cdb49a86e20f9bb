"""The Christoffel-form Coriolis matrix C(q, q̇) in O(n³), from link Jacobians (Eq. 3).

The Christoffel symbols c_ijk = ½(∂D_kj/∂q_i + ∂D_ki/∂q_j − ∂D_ij/∂q_k) (Eq. 3, ERRATA) need all
n³ partials ∂D/∂q, each a sum over links: O(n⁴) terms.  The same matrix follows from the link
Jacobians alone.  With D = Σ_i J_iᵀ M_i J_i (body Jacobian J_i of link i, spatial inertia M_i,
spatial vectors ordered (linear, angular), × and ×* the motion and force cross products):

    C = Σ_i J_iᵀ [ M_i J̊_i + B_i(V_i) J_i ],   B_i(V) = ½ [ V×* M_i − M_i V× + (M_i V)⊼ ],

where V_i = J_i q̇ is the link's twist, (f)⊼ x = x ×* f, and column k of J̊_i is the rate of joint
k's axis expressed in frame i, J̊_ik = u_ik × J_ik with u_ik = Σ_{m<k} J_im q̇_m the twist of the
link joint k moves (Echeandía & Wensing, "Numerical methods to compute the Coriolis matrix and
Christoffel symbols for rigid-body systems", 2021).  Because B_i is skew up to the symmetric part
that V×* M − M V× cancels in Ḋ, Ḋ − 2C is skew (property 4); and C(q, x) y = C(q, y) x, the
Christoffel symmetry (the antisymmetric part of J̊_i(x) y is ½ V_x × J_i y, which the −½ M V×
term cancels), so this is the Christoffel C itself, not merely another factorisation with the same
C q̇.  Column k of link i then needs one 6-vector,

    F_ik = M_i ((u_ik − ½ V_i) × J_ik) + ½ [ V_i ×* (M_i J_ik) + J_ik ×* (M_i V_i) ],

and C_jk = Σ_i J_ijᵀ F_ik over the links i that both joints j and k move: O(n³) products of
recorded Jacobian entries for a chain, fewer for a tree.  The tests check it against the
Christoffel symbols of :mod:`.christoffel` and against Pinocchio.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence

import sympy as sp

from .kinematics import LinkKinematics
from .spatial import Vec, force_cross, inertia_times, motion_cross
from .tape import Tape


def coriolis_matrix(
    links: Sequence[LinkKinematics],
    tape: Tape,
    qd: Sequence[sp.Expr],
    theta: Sequence[sp.Symbol],
    progress: Callable[[int], None] | None = None,
) -> sp.Matrix:
    """C(q, q̇) of the module docstring, entries as tape leaves (linear in θ and q̇); ``progress(i)`` per link."""
    n = len(links)
    leaf = tape.leaf
    zero = sp.Integer(0)
    half = sp.Rational(1, 2)
    terms: dict[tuple[int, int], list[sp.Expr]] = {}
    for i, link in enumerate(links):
        if progress is not None:
            progress(i)
        chain = link.ancestors
        th = theta[10 * i : 10 * i + 10]
        cols = {k: list(link.jacobian_v[k]) + list(link.jacobian_w[k]) for k in chain}
        V = [leaf(sum((cols[k][r] * qd[k] for k in chain), zero)) for r in range(6)]
        MV = [leaf(x) for x in inertia_times(th, V)]
        u: Vec = [zero] * 6  # twist of the link that joint k moves, Σ_{m<k} J_im q̇_m
        for k in chain:
            Jk = cols[k]
            rel = [leaf(u[r] - half * V[r]) for r in range(6)]
            MJ = inertia_times(th, Jk)
            F = [
                a + half * (b + c)
                for a, b, c in zip(
                    inertia_times(th, motion_cross(rel, Jk)), force_cross(V, MJ), force_cross(Jk, MV), strict=True
                )
            ]
            F = [leaf(x) for x in F]
            for j in chain:
                entry = sum((cols[j][r] * F[r] for r in range(6) if cols[j][r] != 0), zero)
                if entry != 0:
                    terms.setdefault((j, k), []).append(entry)
            u = [leaf(u[r] + Jk[r] * qd[k]) for r in range(6)]
    C = sp.zeros(n, n)
    for (j, k), parts in sorted(terms.items()):
        C[j, k] = leaf(sp.Add(*parts))
    return C
