"""Homogeneous transforms with SymPy entries (exact where the input is exact)."""

from __future__ import annotations

from collections.abc import Sequence

import sympy as sp


def translation(x: sp.Expr = 0, y: sp.Expr = 0, z: sp.Expr = 0) -> sp.Matrix:
    """4×4 pure translation."""
    return sp.Matrix([[1, 0, 0, x], [0, 1, 0, y], [0, 0, 1, z], [0, 0, 0, 1]])


def joint_motion(axis: Sequence[sp.Expr], prismatic: bool, q: sp.Expr) -> sp.Matrix:
    """4×4 transform of a joint's motion by ``q`` along (prismatic) or about (revolute, Rodrigues) the unit
    ``axis``."""
    ax = sp.Matrix(axis)
    T = sp.eye(4)
    if prismatic:
        T[:3, 3] = ax * q
        return T
    c, s = sp.cos(q), sp.sin(q)
    K = sp.Matrix([[0, -ax[2], ax[1]], [ax[2], 0, -ax[0]], [-ax[1], ax[0], 0]])
    T[:3, :3] = (sp.eye(3) + s * K + (1 - c) * K * K).applyfunc(sp.expand)
    return T


def rot_x(a: sp.Expr) -> sp.Matrix:
    """4×4 rotation about x by angle ``a``."""
    c, s = sp.cos(a), sp.sin(a)
    return sp.Matrix([[1, 0, 0, 0], [0, c, -s, 0], [0, s, c, 0], [0, 0, 0, 1]])


def rot_y(a: sp.Expr) -> sp.Matrix:
    """4×4 rotation about y by angle ``a``."""
    c, s = sp.cos(a), sp.sin(a)
    return sp.Matrix([[c, 0, s, 0], [0, 1, 0, 0], [-s, 0, c, 0], [0, 0, 0, 1]])


def rot_z(a: sp.Expr) -> sp.Matrix:
    """4×4 rotation about z by angle ``a``."""
    c, s = sp.cos(a), sp.sin(a)
    return sp.Matrix([[c, -s, 0, 0], [s, c, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]])


def rpy(roll: sp.Expr, pitch: sp.Expr, yaw: sp.Expr) -> sp.Matrix:
    """URDF convention: R = Rz(yaw)·Ry(pitch)·Rx(roll) (fixed axes x, y, z)."""
    return rot_z(yaw) * rot_y(pitch) * rot_x(roll)


def origin(xyz: Sequence[sp.Expr], rpy_angles: Sequence[sp.Expr]) -> sp.Matrix:
    """URDF ``<origin xyz rpy>``: translation, then fixed-axis roll-pitch-yaw."""
    return translation(*xyz) * rpy(*rpy_angles)


def dh_standard(a: sp.Expr, alpha: sp.Expr, d: sp.Expr, theta: sp.Expr) -> sp.Matrix:
    """Spong's standard Denavit–Hartenberg link transform.

    A = Rz(θ)·Tz(d)·Tx(a)·Rx(α): frame i sits at the distal end of link i.
    """
    return rot_z(theta) * translation(0, 0, d) * translation(a, 0, 0) * rot_x(alpha)


def rotation(T: sp.Matrix) -> sp.Matrix:
    """Upper-left 3×3 block."""
    return T[:3, :3]


def position(T: sp.Matrix) -> sp.Matrix:
    """Upper-right 3×1 block."""
    return T[:3, 3]
