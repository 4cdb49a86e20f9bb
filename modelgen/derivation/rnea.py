"""Recursive Newton–Euler inverse dynamics on the derivation's tape.

τ = D(q) q̈ + C(q, q̇) q̇ + φ(q) computed in O(n) by the classic recursion in
link frames (spatial vectors ordered (linear, angular)):

    forward   V_i = X_i V_{i-1} + S_i q̇_i
              A_i = X_i A_{i-1} + S_i q̈_i + V_i × S_i q̇_i,   A_0 = (−g, 0)
    backward  F_i = M_i A_i + V_i ×* (M_i V_i) + Σ_children X_cᵀ F_c,   τ_i = S_iᵀ F_i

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
from .tape import Tape

Vec = list[sp.Expr]


def _cross(a: Sequence[sp.Expr], b: Sequence[sp.Expr]) -> Vec:
    return [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]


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
    v: Vec = [zero] * 3
    w: Vec = [zero] * 3
    a: Vec = [-g for g in links[0].base_gravity] if gravity else [zero] * 3
    al: Vec = [zero] * 3
    forces: list[tuple[Vec, Vec]] = []
    for i, link in enumerate(links):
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
        m, hx, hy, hz, ixx, ixy, iyy, ixz, iyz, izz = theta[10 * i : 10 * i + 10]
        h = [hx, hy, hz]
        I = [[ixx, ixy, ixz], [ixy, iyy, iyz], [ixz, iyz, izz]]

        def momentum(lin: Vec, ang: Vec, h: Vec = h, I: list = I, m: sp.Expr = m) -> tuple[Vec, Vec]:
            hw = _cross(h, ang)
            hv = _cross(h, lin)
            return (
                [m * lin[k] - hw[k] for k in range(3)],
                [hv[k] + sum((I[k][c] * ang[c] for c in range(3)), zero) for k in range(3)],
            )

        p_lin, p_ang = momentum(v, w)
        p_lin = [leaf(x) for x in p_lin]
        p_ang = [leaf(x) for x in p_ang]
        ma_lin, ma_ang = momentum(a, al)
        # V ×* P = [ω × p_lin ; v × p_lin + ω × p_ang]
        t1 = _cross(w, p_lin)
        t2 = _cross(v, p_lin)
        t3 = _cross(w, p_ang)
        f = [ma_lin[k] + t1[k] for k in range(3)]
        nmom = [ma_ang[k] + t2[k] + t3[k] for k in range(3)]
        forces.append((f, nmom))
    tau: list[sp.Expr] = [zero] * n
    child: tuple[Vec, Vec] | None = None
    for i in range(n - 1, -1, -1):
        f, nmom = forces[i]
        if child is not None:
            cf, cn, R, p = child
            f = [f[k] + cf[k] for k in range(3)]
            nmom = [nmom[k] + cn[k] for k in range(3)]
        f = [leaf(x) for x in f]
        nmom = [leaf(x) for x in nmom]
        link = links[i]
        sv, sw = link.jacobian_v[i], link.jacobian_w[i]
        tau[i] = leaf(sum((sv[k] * f[k] + sw[k] * nmom[k] for k in range(3)), zero))
        # carry the wrench into frame i-1: f' = R f, n' = R n + p × (R f)
        Rf = _r(link.rotation, f)
        Rn = _r(link.rotation, nmom)
        pf = _cross(link.position, Rf)
        child = ([x for x in Rf], [Rn[k] + pf[k] for k in range(3)], link.rotation, link.position)
    return tau


def _inertia_times(theta_i: Sequence[sp.Symbol], lin: Vec, ang: Vec) -> tuple[Vec, Vec]:
    """M_i x for the spatial inertia of the ten standard parameters (linear, angular)."""
    m, hx, hy, hz, ixx, ixy, iyy, ixz, iyz, izz = theta_i
    h = [hx, hy, hz]
    inertia = [[ixx, ixy, ixz], [ixy, iyy, iyz], [ixz, iyz, izz]]
    hw = _cross(h, ang)
    hv = _cross(h, lin)
    return (
        [m * lin[k] - hw[k] for k in range(3)],
        [hv[k] + sum((inertia[k][c] * ang[c] for c in range(3)), sp.Integer(0)) for k in range(3)],
    )


def _force_cross(v: Vec, w: Vec, f: Vec, n: Vec) -> tuple[Vec, Vec]:
    """(v, ω) ×* (f, n) = (ω × f, v × f + ω × n)."""
    a = _cross(w, f)
    b = _cross(v, f)
    c = _cross(w, n)
    return a, [b[k] + c[k] for k in range(3)]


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
    a: Vec = [-g for g in links[0].base_gravity]
    al: Vec = [zero] * 3
    for i, link in enumerate(links):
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
        th = theta[10 * i : 10 * i + 10]
        f, nm = _inertia_times(th, a, al)
        mw_l, mw_a = _inertia_times(th, Wv, Ww)
        mv_l, mv_a = _inertia_times(th, Vv, Vw)
        x1, x2 = _force_cross(Vv, Vw, mw_l, mw_a)
        y1, y2 = _force_cross(Wv, Ww, mv_l, mv_a)
        F = [f[k] + half * (x1[k] + y1[k]) for k in range(3)] + [nm[k] + half * (x2[k] + y2[k]) for k in range(3)]
        F = [sp.expand(e) for e in F]
        A = [[leaf(e.coeff(t)) for t in th] for e in F]  # F = A θ_i, linear in θ_i
        for j in range(i + 1):
            col = list(link.jacobian_v[j]) + list(link.jacobian_w[j])
            for l_ in range(10):
                entry = sum((col[r] * A[r][l_] for r in range(6) if col[r] != 0 and A[r][l_] != 0), zero)
                if entry != 0:
                    Y[j, 10 * i + l_] = leaf(entry)
    return Y
