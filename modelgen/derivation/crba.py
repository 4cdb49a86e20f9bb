"""The inertia matrix D(q) by the composite-rigid-body algorithm, O(n·depth) (Eq. 2).

D = Σ_i J_iᵀ M_i J_i sums, for every pair of joints (j, k), over all the links both move: O(n³) terms for a
chain.  Grouping the links of a subtree first gives the composite inertia M^c_i of the subtree of link i —
again a rigid-body inertia, ten standard parameters about the origin of frame i, linear in θ:

    M^c_i = M_i + Σ_{children c} X_cᵀ M^c_c X_c,

where carrying a body's (m, h = m c, I_o) from frame c into its parent's frame (rotation R, origin p) is

    m' = m,   h' = m p + R h,   I'_o = R I_o Rᵀ − [p]×[R h]× − [R h]×[p]× − m [p]×[p]×

(the parallel-axis theorem for a shift of the reference point).  Then, with S_i the joint twist in frame i,
F = M^c_i S_i is the wrench the subtree needs per unit q̈_i, D_ii = S_iᵀ F, and carrying F up the ancestors
(f' = R f, n' = R n + p × f') gives D_ji = S_jᵀ F in frame j.  Featherstone, *Rigid Body Dynamics
Algorithms*, §6.2.
"""

from __future__ import annotations

from collections.abc import Sequence

import sympy as sp

from .kinematics import LinkKinematics
from .spatial import Vec, inertia_times, wrench_to_parent
from .tape import Tape


def _carry_inertia(theta_c: Sequence[sp.Expr], R: list[list[sp.Expr]], p: Sequence[sp.Expr]) -> list[sp.Expr]:
    """The ten standard parameters of a body given in a child frame, about the parent frame's origin and axes."""
    m, hx, hy, hz, ixx, ixy, iyy, ixz, iyz, izz = theta_c
    I = [[ixx, ixy, ixz], [ixy, iyy, iyz], [ixz, iyz, izz]]
    Rh = [R[r][0] * hx + R[r][1] * hy + R[r][2] * hz for r in range(3)]
    RI = [[sum((R[r][a] * I[a][c] for a in range(3)), sp.Integer(0)) for c in range(3)] for r in range(3)]
    RIRt = [[sum((RI[r][a] * R[c][a] for a in range(3)), sp.Integer(0)) for c in range(3)] for r in range(3)]
    pp = sum((x * x for x in p), sp.Integer(0))
    ph = sum((a * b for a, b in zip(p, Rh)), sp.Integer(0))

    def shift(r: int, c: int) -> sp.Expr:
        # −[p]×[a]× − [a]×[p]× = 2 (p·a) 1 − p aᵀ − a pᵀ, and −[p]×[p]× = |p|² 1 − p pᵀ
        delta = 1 if r == c else 0
        return RIRt[r][c] + 2 * ph * delta - p[r] * Rh[c] - Rh[r] * p[c] + m * (pp * delta - p[r] * p[c])

    h = [m * p[r] + Rh[r] for r in range(3)]
    return [m, *h, shift(0, 0), shift(0, 1), shift(1, 1), shift(0, 2), shift(1, 2), shift(2, 2)]


def composite_inertias(
    links: Sequence[LinkKinematics], tape: Tape, params: Sequence[Sequence[sp.Expr]]
) -> list[list[sp.Expr]]:
    """M^c_i = M_i + Σ_children X_cᵀ M^c_c X_c for every link, as ten tape leaves each (module docstring).

    ``params[i]`` are the ten parameters of link i's own matrix M_i.  The carry is linear in them, so it
    applies to any matrix of the same structure (m 1, −[h]×; [h]×, I), e.g. the rate Ṁ of a moving body.
    """
    leaf = tape.leaf
    composite = [list(p) for p in params]
    for i in range(len(links) - 1, -1, -1):  # children come after their parents: a subtree is complete here
        composite[i] = [leaf(x) for x in composite[i]]
        parent = links[i].parent
        if parent >= 0:
            carried = _carry_inertia(composite[i], links[i].rotation, links[i].position)
            composite[parent] = [a + b for a, b in zip(composite[parent], carried, strict=True)]
    return composite


def inertia_matrix(
    links: Sequence[LinkKinematics], tape: Tape, theta: Sequence[sp.Symbol]
) -> dict[tuple[int, int], sp.Expr]:
    """D_jk (j ≤ k, nonzero entries) over all joints, as tape leaves linear in θ (see the module docstring)."""
    leaf = tape.leaf
    composite = composite_inertias(links, tape, [theta[10 * i : 10 * i + 10] for i in range(len(links))])
    D: dict[tuple[int, int], sp.Expr] = {}
    for i, link in enumerate(links):
        S = list(link.jacobian_v[i]) + list(link.jacobian_w[i])
        F: Vec = [leaf(x) for x in inertia_times(composite[i], S)]
        D[(i, i)] = leaf(sum((a * b for a, b in zip(S, F)), sp.Integer(0)))
        j = i
        while links[j].parent >= 0:
            F = [leaf(x) for x in wrench_to_parent(links[j].rotation, links[j].position, F, leaf)]
            j = links[j].parent
            Sj = list(links[j].jacobian_v[j]) + list(links[j].jacobian_w[j])
            entry = sum((a * b for a, b in zip(Sj, F)), sp.Integer(0))
            if entry != 0:
                D[(j, i)] = leaf(entry)
    return D
