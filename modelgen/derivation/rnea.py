"""Recursive Newton–Euler inverse dynamics on the derivation's tape.

τ = D(q) q̈ + C(q, q̇) q̇ + φ(q) computed in O(n) by the classic recursion in
link frames (spatial vectors ordered (linear, angular)):

    forward   V_i = X_i V_{i-1} + S_i q̇_i
              A_i = X_i A_{i-1} + S_i q̈_i + V_i × S_i q̇_i,   A_0 = (−g, 0)
    backward  F_i = M_i A_i + V_i ×* (M_i V_i) + Σ_children X_cᵀ F_c,   τ_i = S_iᵀ F_i

(V_{i-1} stands for the velocity of the parent link p(i): the recursion runs over kinematic trees as
well as chains, children after their parents.)

with M_i the spatial inertia of link i from its ten standard parameters
(m, m c, I_o).  The vector C q̇ is the same for every factorisation of C, so
this gives h = C q̇ + φ = RNEA(q, q̇, 0) exactly as the Christoffel form does;
it is what the generated forward/inverse dynamics use (much cheaper than the
n×n C matrix).  The recursion is recorded as tape leaves (no derivatives).
"""

from __future__ import annotations

from collections.abc import Sequence

import sympy as sp

from .kinematics import LinkKinematics
from .spatial import Vec, force_cross, inertia_times
from .spatial import cross as _cross
from .tape import Tape


def _rt(R: list[list[sp.Expr]], x: Sequence[sp.Expr]) -> Vec:
    """Rᵀ x."""
    return [sum((R[r][c] * x[r] for r in range(3)), sp.Integer(0)) for c in range(3)]


def _r(R: list[list[sp.Expr]], x: Sequence[sp.Expr]) -> Vec:
    """R x."""
    return [sum((R[r][c] * x[c] for c in range(3)), sp.Integer(0)) for r in range(3)]


def rnea(
    links: Sequence[LinkKinematics],
    tape: Tape,
    qd: Sequence[sp.Symbol],
    qdd: Sequence[sp.Expr],
    theta: Sequence[sp.Symbol],
    gravity: bool = True,
) -> list[sp.Expr]:
    """Joint torques τ (tape values) of the recursion in the module docstring."""
    n = len(links)
    leaf = tape.leaf
    zero = sp.Integer(0)
    motion: list[tuple[Vec, Vec, Vec, Vec]] = []  # (v, ω, a, α) of every link
    forces: list[tuple[Vec, Vec]] = []
    for i, link in enumerate(links):
        if link.parent >= 0:
            v, w, a, al = motion[link.parent]
        else:
            v, w = [zero] * 3, [zero] * 3
            a = [-g for g in link.base_gravity] if gravity else [zero] * 3
            al = [zero] * 3
        R, p = link.rotation, link.position
        sv, sw = link.jacobian_v[i], link.jacobian_w[i]  # joint twist S_i in frame i
        # X_i V_{i-1}:  ω' = Rᵀ ω,  v' = Rᵀ (v + ω × p)
        wx = _rt(R, w)
        vx = _rt(R, [v[k] + c for k, c in enumerate(_cross(w, p))])
        alx = _rt(R, al)
        ax = _rt(R, [a[k] + c for k, c in enumerate(_cross(al, p))])
        w_new = [leaf(wx[k] + sw[k] * qd[i]) for k in range(3)]
        v_new = [leaf(vx[k] + sv[k] * qd[i]) for k in range(3)]
        # V_i × (S_i q̇_i):  [ω × s_v + v × s_ω ; ω × s_ω] q̇_i
        c1 = _cross(w_new, sv)
        c2 = _cross(v_new, sw)
        c3 = _cross(w_new, sw)
        a = [leaf(ax[k] + sv[k] * qdd[i] + (c1[k] + c2[k]) * qd[i]) for k in range(3)]
        al = [leaf(alx[k] + sw[k] * qdd[i] + c3[k] * qd[i]) for k in range(3)]
        v, w = v_new, w_new
        motion.append((v, w, a, al))
        th = theta[10 * i : 10 * i + 10]
        P = [leaf(x) for x in inertia_times(th, v + w)]  # momentum M_i V_i
        MA = inertia_times(th, a + al)
        VP = force_cross(v + w, P)
        f = [MA[k] + VP[k] for k in range(3)]
        nmom = [MA[k] + VP[k] for k in range(3, 6)]
        forces.append((f, nmom))
    tau: list[sp.Expr] = [zero] * n
    for i in range(n - 1, -1, -1):  # children come after their parents: their wrenches are complete here
        f, nmom = forces[i]
        f = [leaf(x) for x in f]
        nmom = [leaf(x) for x in nmom]
        link = links[i]
        sv, sw = link.jacobian_v[i], link.jacobian_w[i]
        tau[i] = leaf(sum((sv[k] * f[k] + sw[k] * nmom[k] for k in range(3)), zero))
        if link.parent >= 0:
            # carry the wrench into the parent's frame: f' = R f, n' = R n + p × (R f)
            Rf = _r(link.rotation, f)
            Rn = _r(link.rotation, nmom)
            pf = _cross(link.position, Rf)
            pf_, pn_ = forces[link.parent]
            forces[link.parent] = ([pf_[k] + Rf[k] for k in range(3)], [pn_[k] + Rn[k] + pf[k] for k in range(3)])
    return tau


def slotine_li_regressor(
    links: Sequence[LinkKinematics],
    tape: Tape,
    qd: Sequence[sp.Symbol],
    v: Sequence[sp.Symbol],
    vd: Sequence[sp.Symbol],
    theta: Sequence[sp.Symbol],
) -> sp.Matrix:
    """Y(q, q̇, v, v̇) with D v̇ + C(q, q̇) v + φ = Y θ, by a polarised Newton–Euler recursion.

    Christoffel's C is symmetric, C(q, a) b = C(q, b) a, so
    C(q, q̇) v = ½[c(q̇ + v) − c(q̇) − c(v)] with c(w) = C(q, w) w, the
    velocity term of the Newton–Euler recursion.  Polarising that recursion
    gives, per link i (V_i = J_i q̇, W_i = J_i v):

        a_i = X_i a_{i-1} + S_i v̇_i + ½ (V_i × S_i v_i + W_i × S_i q̇_i),   a_0 = (−g, 0)
        F_i = M_i a_i + ½ (V_i ×* M_i W_i + W_i ×* M_i V_i) = A_i θ_i

    and, because S_jᵀ X*_{j←i} = (J_i[:, j])ᵀ, the regressor block of link i is
    Y[j, θ_i] = J_i[:, j]ᵀ A_i for j ≤ i.  O(n²) products of recorded
    Jacobian entries, against O(n³) for the Christoffel sums; it is what the
    generated C evaluates, and tests check it against the Lagrangian Y.
    """
    n = len(links)
    leaf = tape.leaf
    zero = sp.Integer(0)
    Y = sp.zeros(n, 10 * n)
    accelerations: list[tuple[Vec, Vec]] = []
    for i, link in enumerate(links):
        if link.parent >= 0:
            a, al = accelerations[link.parent]
        else:
            a, al = [-g for g in link.base_gravity], [zero] * 3
        R, p = link.rotation, link.position
        sv, sw = link.jacobian_v[i], link.jacobian_w[i]
        Vv = [leaf(sum((link.jacobian_v[j][k] * qd[j] for j in range(i + 1)), zero)) for k in range(3)]
        Vw = [leaf(sum((link.jacobian_w[j][k] * qd[j] for j in range(i + 1)), zero)) for k in range(3)]
        Wv = [leaf(sum((link.jacobian_v[j][k] * v[j] for j in range(i + 1)), zero)) for k in range(3)]
        Ww = [leaf(sum((link.jacobian_w[j][k] * v[j] for j in range(i + 1)), zero)) for k in range(3)]
        alx = _rt(R, al)
        ax = _rt(R, [a[k] + c for k, c in enumerate(_cross(al, p))])
        # ½ (V × S v_i + W × S q̇_i), spatial motion cross product (v, ω) × (s_v, s_ω) = (ω × s_v + v × s_ω, ω × s_ω)
        b1 = [x * v[i] for x in _cross(Vw, sv)]
        b2 = [x * v[i] for x in _cross(Vv, sw)]
        b3 = [x * v[i] for x in _cross(Vw, sw)]
        c1 = [x * qd[i] for x in _cross(Ww, sv)]
        c2 = [x * qd[i] for x in _cross(Wv, sw)]
        c3 = [x * qd[i] for x in _cross(Ww, sw)]
        half = sp.Rational(1, 2)
        a = [leaf(ax[k] + sv[k] * vd[i] + half * (b1[k] + b2[k] + c1[k] + c2[k])) for k in range(3)]
        al = [leaf(alx[k] + sw[k] * vd[i] + half * (b3[k] + c3[k])) for k in range(3)]
        accelerations.append((a, al))
        th = theta[10 * i : 10 * i + 10]
        W, Vq = Wv + Ww, Vv + Vw
        MA = inertia_times(th, a + al)
        x = force_cross(Vq, inertia_times(th, W))
        y = force_cross(W, inertia_times(th, Vq))
        F = [MA[k] + half * (x[k] + y[k]) for k in range(6)]
        F = [sp.expand(e) for e in F]
        A = [[leaf(e.coeff(t)) for t in th] for e in F]  # F = A θ_i, linear in θ_i
        for j in range(i + 1):
            col = list(link.jacobian_v[j]) + list(link.jacobian_w[j])
            for l_ in range(10):
                entry = sum((col[r] * A[r][l_] for r in range(6) if col[r] != 0 and A[r][l_] != 0), zero)
                if entry != 0:
                    Y[j, 10 * i + l_] = leaf(entry)
    return Y
