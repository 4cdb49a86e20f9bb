"""The Christoffel-form Coriolis matrix C(q, q̇) by composite bodies, O(n·depth) (Eq. 3).

The Christoffel symbols c_ijk = ½(∂D_kj/∂q_i + ∂D_ki/∂q_j − ∂D_ij/∂q_k) (Eq. 3, ERRATA) need all n³
partials ∂D/∂q, each a sum over links: O(n⁴) terms.  The same matrix follows from the link Jacobians
(Echeandía & Wensing, "Numerical methods to compute the Coriolis matrix and Christoffel symbols for
rigid-body systems", 2021).  With D = Σ_i J_iᵀ M_i J_i (body Jacobian J_i of link i, spatial inertia M_i,
spatial vectors ordered (linear, angular), × and ×* the motion and force cross products):

    C = Σ_i J_iᵀ [ M_i J̊_i + B_i J_i ],   B_i = ½ [ Ṁ_i + (M_i V_i)⊼ ],   Ṁ_i = V_i×* M_i − M_i V_i×,

where V_i is the link's twist, (f)⊼ x = x ×* f, and column k of J̊_i is the rate of joint k's axis, the
joint's Ṡ_k = V_k × S_k carried into frame i.  Ḋ − 2C is skew (property 4) and C(q, x) y = C(q, y) x (the
Christoffel symmetry), so this is the Christoffel C itself, not merely another factorisation with the same
C q̇.  The tests check it against the Christoffel symbols of :mod:`.christoffel` and against Pinocchio.

Grouping the links of a subtree (as the composite-rigid-body algorithm does for D, :mod:`.crba`) removes the
sum over links.  Three quantities compose over the subtree of link k, in frame k:

* the composite inertia M^c_k (:func:`.crba.composite_inertias`);
* the composite inertia rate Ṁ^c_k = Σ X_{i←k}ᵀ Ṁ_i X_{i←k}.  Ṁ_i is the time derivative of a rigid body's
  inertia, of the same structure with ṁ = 0, (m c)˙ = m v + ω × m c and
  İ_o = [ω]× I_o − I_o [ω]× + 2 (m c·v) 1 − v (m c)ᵀ − (m c) vᵀ, so it composes like M (nine numbers);
* the subtree's momentum h^c_k = Σ X*_{k←i} M_i V_i, a wrench carried up as in Newton–Euler.

Then, for joint j an ancestor of k or k itself, and for k a strict ancestor of j (S the joint twists,
F@j a wrench carried up to frame j):

    C_jk = S_jᵀ F1_k@j,   F1_k = M^c_k Ṡ_k + ½ (Ṁ^c_k S_k + S_k ×* h^c_k),
    C_jk = Ṡ_kᵀ F2_j@k + S_kᵀ F3_j@k,   F2_j = M^c_j S_j,   F3_j = ½ (Ṁ^c_j S_j − S_j ×* h^c_j),

and C_jk = 0 for joints on different branches (no link moves with both).  Per link a constant amount of
work, per pair (joint, ancestor) three wrench carries: O(n²) for a chain, and since the joint twists S
are constants, most of the products above are with known zeros and ones.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence

import sympy as sp

from .crba import composite_inertias
from .kinematics import LinkKinematics
from .spatial import Vec, cross, dot, force_cross, inertia_times, motion_cross, twist_to_child, wrench_to_parent
from .tape import Tape


def inertia_rate(theta_i: Sequence[sp.Expr], V: Sequence[sp.Expr], leaf: Callable[[sp.Expr], sp.Expr]) -> list[sp.Expr]:
    """The ten parameters of Ṁ = V×* M − M V× of a body with standard parameters ``theta_i`` and twist V = (v, ω).

    (0, m v + ω × h, [ω]× I − I [ω]× + 2 (h·v) 1 − v hᵀ − h vᵀ) with h = m c, in :data:`.spatial.STANDARD_NAMES`
    order (module docstring).
    """
    m, hx, hy, hz, ixx, ixy, iyy, ixz, iyz, izz = theta_i
    h = [hx, hy, hz]
    v, w = V[:3], V[3:]
    wh = cross(w, h)
    hdot = [m * v[k] + wh[k] for k in range(3)]
    I = [[ixx, ixy, ixz], [ixy, iyy, iyz], [ixz, iyz, izz]]
    wI = [  # [ω]× I
        [leaf(w[(r + 1) % 3] * I[(r + 2) % 3][c] - w[(r + 2) % 3] * I[(r + 1) % 3][c]) for c in range(3)]
        for r in range(3)
    ]
    hv = leaf(2 * (h[0] * v[0] + h[1] * v[1] + h[2] * v[2]))

    def rate(r: int, c: int) -> sp.Expr:
        # ([ω]× I − I [ω]×)_rc = (wI)_rc + (wI)_cr, because I is symmetric and [ω]× skew
        return wI[r][c] + wI[c][r] + (hv if r == c else 0) - v[r] * h[c] - h[r] * v[c]

    return [sp.Integer(0), *hdot, rate(0, 0), rate(0, 1), rate(1, 1), rate(0, 2), rate(1, 2), rate(2, 2)]


def coriolis_matrix(
    links: Sequence[LinkKinematics],
    tape: Tape,
    qd: Sequence[sp.Expr],
    theta: Sequence[sp.Symbol],
    progress: Callable[[int], None] | None = None,
) -> sp.Matrix:
    """C(q, q̇) of the module docstring, entries as tape leaves (linear in θ and q̇); ``progress(i)`` per link.

    ``qd`` holds one rate per joint (mimic joints included, :mod:`.reduction`).
    """
    n = len(links)
    leaf = tape.leaf
    half = sp.Rational(1, 2)
    S: list[Vec] = [list(link.jacobian_v[i]) + list(link.jacobian_w[i]) for i, link in enumerate(links)]
    V: list[Vec] = []
    Sdot: list[Vec] = []
    rates: list[list[sp.Expr]] = []
    momenta: list[Vec] = []
    for i, link in enumerate(links):  # forward: twists, joint-axis rates, each body's Ṁ and momentum
        if progress is not None:
            progress(i)
        th = theta[10 * i : 10 * i + 10]
        up = twist_to_child(link.rotation, link.position, V[link.parent], leaf) if link.parent >= 0 else [0] * 6
        Vi = [leaf(up[r] + S[i][r] * qd[i]) for r in range(6)]
        V.append(Vi)
        Sdot.append([leaf(x) for x in motion_cross(Vi, S[i])])
        rates.append(inertia_rate(th, Vi, leaf))
        momenta.append([leaf(x) for x in inertia_times(th, Vi)])
    Mc = composite_inertias(links, tape, [theta[10 * i : 10 * i + 10] for i in range(n)])
    Nc = composite_inertias(links, tape, rates)
    for i in range(n - 1, -1, -1):  # backward: the subtree's momentum h^c
        momenta[i] = [leaf(x) for x in momenta[i]]
        parent = links[i].parent
        if parent >= 0:
            carried = wrench_to_parent(links[i].rotation, links[i].position, momenta[i], leaf)
            momenta[parent] = [a + b for a, b in zip(momenta[parent], carried, strict=True)]
    C = sp.zeros(n, n)
    for k in range(n):
        NS = inertia_times(Nc[k], S[k])
        SH = force_cross(S[k], momenta[k])
        F1 = [leaf(a + half * (b + c)) for a, b, c in zip(inertia_times(Mc[k], Sdot[k]), NS, SH, strict=True)]
        F2 = [leaf(x) for x in inertia_times(Mc[k], S[k])]
        F3 = [leaf(half * (b - c)) for b, c in zip(NS, SH, strict=True)]
        C[k, k] = leaf(dot(S[k], F1))
        j = k
        while links[j].parent >= 0:  # ancestors a of k: C_ak from F1, C_ka from F2 and F3
            R, p = links[j].rotation, links[j].position
            F1, F2, F3 = ([leaf(x) for x in wrench_to_parent(R, p, F, leaf)] for F in (F1, F2, F3))
            j = links[j].parent
            C[j, k] = leaf(dot(S[j], F1))
            C[k, j] = leaf(dot(Sdot[j], F2) + dot(S[j], F3))
    return C
