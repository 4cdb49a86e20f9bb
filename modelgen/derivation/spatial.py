"""Spatial-vector algebra on SymPy expressions: 6-vectors ordered (linear, angular).

A twist is (v, ω), a wrench (f, n), both in the frame of one link.  The spatial inertia of a link
is given by its ten standard parameters θ_i = (m, m c_x, m c_y, m c_z, I_xx, I_xy, I_yy, I_xz, I_yz,
I_zz) about the link frame's origin (:func:`standard_parameters`).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import TypeVar

import sympy as sp

from ..spec.robot import Inertial

Vec = list[sp.Expr]
Rotation = Sequence[Sequence[sp.Expr]]
Leaf = Callable[[sp.Expr], sp.Expr]
T = TypeVar("T")


def _same(x: sp.Expr) -> sp.Expr:
    return x


STANDARD_NAMES = ("m", "mx", "my", "mz", "Ixx", "Ixy", "Iyy", "Ixz", "Iyz", "Izz")


def standard_parameters(inertial: Inertial) -> list[sp.Expr]:
    """The ten standard parameters of a link about its frame origin.

    (m, m c, I_o) with I_o = I_c + m (cᵀc·1 − c cᵀ) (parallel-axis theorem), in
    Pinocchio's order (m, mc_x, mc_y, mc_z, I_xx, I_xy, I_yy, I_xz, I_yz, I_zz).
    """
    m = inertial.mass
    c = sp.Matrix(inertial.com)
    Io = inertial.tensor() + m * ((c.T * c)[0] * sp.eye(3) - c * c.T)
    Io = Io.applyfunc(sp.expand)
    return [
        m,
        sp.expand(m * c[0]),
        sp.expand(m * c[1]),
        sp.expand(m * c[2]),
        Io[0, 0],
        Io[0, 1],
        Io[1, 1],
        Io[0, 2],
        Io[1, 2],
        Io[2, 2],
    ]


def pair_coefficients(vj: Sequence[T], wj: Sequence[T], vk: Sequence[T], wk: Sequence[T]) -> list[T]:
    """The ten coefficients of the standard parameters in D_jk = J_jᵀ M J_k for one link.

    With body-Jacobian columns (v_j, ω_j), (v_k, ω_k): (v_j·v_k, v_j × ω_k + v_k × ω_j, and the six
    products ω_j ω_kᵀ + ω_k ω_jᵀ that multiply I_xx … I_zz), in :data:`STANDARD_NAMES` order.  Works on
    SymPy values and on :class:`~.dual.Dual` numbers alike.
    """
    cjk = [vj[1] * wk[2] - vj[2] * wk[1], vj[2] * wk[0] - vj[0] * wk[2], vj[0] * wk[1] - vj[1] * wk[0]]
    ckj = [vk[1] * wj[2] - vk[2] * wj[1], vk[2] * wj[0] - vk[0] * wj[2], vk[0] * wj[1] - vk[1] * wj[0]]
    return [
        vj[0] * vk[0] + vj[1] * vk[1] + vj[2] * vk[2],
        *(a + b for a, b in zip(cjk, ckj, strict=True)),
        wj[0] * wk[0],
        wj[0] * wk[1] + wj[1] * wk[0],
        wj[1] * wk[1],
        wj[0] * wk[2] + wj[2] * wk[0],
        wj[1] * wk[2] + wj[2] * wk[1],
        wj[2] * wk[2],
    ]


def cross(a: Sequence[sp.Expr], b: Sequence[sp.Expr]) -> Vec:
    """a × b of 3-vectors."""
    return [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]


def inertia_times(theta_i: Sequence[sp.Expr], x: Sequence[sp.Expr]) -> Vec:
    """M_i x: the wrench (m v − h × ω, h × v + I_o ω) of the twist x = (v, ω), h = m c."""
    m, hx, hy, hz, ixx, ixy, iyy, ixz, iyz, izz = theta_i
    h = [hx, hy, hz]
    lin, ang = x[:3], x[3:]
    hw = cross(h, ang)
    hv = cross(h, lin)
    return [m * lin[k] - hw[k] for k in range(3)] + [
        hv[0] + ixx * ang[0] + ixy * ang[1] + ixz * ang[2],
        hv[1] + ixy * ang[0] + iyy * ang[1] + iyz * ang[2],
        hv[2] + ixz * ang[0] + iyz * ang[1] + izz * ang[2],
    ]


def motion_cross(x: Sequence[sp.Expr], y: Sequence[sp.Expr]) -> Vec:
    """x × y of twists: (ω × v_y + v × ω_y, ω × ω_y) with x = (v, ω), y = (v_y, ω_y)."""
    a = cross(x[3:], y[:3])
    b = cross(x[:3], y[3:])
    return [a[k] + b[k] for k in range(3)] + cross(x[3:], y[3:])


def force_cross(x: Sequence[sp.Expr], f: Sequence[sp.Expr]) -> Vec:
    """x ×* f of a twist x = (v, ω) and a wrench f = (f, n): (ω × f, v × f + ω × n)."""
    b = cross(x[:3], f[:3])
    c = cross(x[3:], f[3:])
    return cross(x[3:], f[:3]) + [b[k] + c[k] for k in range(3)]


def twist_to_child(R: Rotation, p: Sequence[sp.Expr], x: Sequence[sp.Expr], leaf: Leaf = _same) -> Vec:
    """A twist x = (v, ω) of the parent frame in the frame of a child at (R, p): (Rᵀ(v + ω × p), Rᵀω).

    ``leaf`` records the intermediate v + ω × p (e.g. :meth:`~.tape.Tape.leaf`), which all three rows use.
    """
    v = x[:3]
    w = x[3:]
    wp = cross(w, p)
    vp = [leaf(v[k] + wp[k]) for k in range(3)]
    return [R[0][c] * vp[0] + R[1][c] * vp[1] + R[2][c] * vp[2] for c in range(3)] + [
        R[0][c] * w[0] + R[1][c] * w[1] + R[2][c] * w[2] for c in range(3)
    ]


def wrench_to_parent(R: Rotation, p: Sequence[sp.Expr], F: Sequence[sp.Expr], leaf: Leaf = _same) -> Vec:
    """A wrench F = (f, n) of a child frame at (R, p) in its parent's frame: (R f, R n + p × R f).

    ``leaf`` records the intermediate R f, which the moment uses again.
    """
    f = [leaf(R[r][0] * F[0] + R[r][1] * F[1] + R[r][2] * F[2]) for r in range(3)]
    n = [R[r][0] * F[3] + R[r][1] * F[4] + R[r][2] * F[5] for r in range(3)]
    pf = cross(p, f)
    return f + [n[r] + pf[r] for r in range(3)]


def dot(a: Sequence[sp.Expr], b: Sequence[sp.Expr]) -> sp.Expr:
    """aᵀb, skipping structural zeros."""
    return sp.Add(*[x * y for x, y in zip(a, b, strict=True) if x != 0 and y != 0])
