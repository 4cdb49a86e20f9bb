"""The spatial pieces of the composite-body Coriolis matrix (:mod:`modelgen.derivation.coriolis`), each against
an independent 6×6 construction in NumPy: the rate of a moving body's inertia Ṁ = V×* M − M V×, and the duality
of the twist and wrench transforms (the power F·x is frame-independent)."""

from __future__ import annotations

import numpy as np
import sympy as sp

from modelgen.derivation.coriolis import inertia_rate
from modelgen.derivation.spatial import inertia_times, twist_to_child, wrench_to_parent


def _skew(a: np.ndarray) -> np.ndarray:
    return np.array([[0, -a[2], a[1]], [a[2], 0, -a[0]], [-a[1], a[0], 0]])


def _spatial_inertia(theta: np.ndarray) -> np.ndarray:
    """[[m 1, −[h]×], [[h]×, I_o]] for (linear, angular) ordering, from the ten standard parameters."""
    m, hx, hy, hz, ixx, ixy, iyy, ixz, iyz, izz = theta
    h = np.array([hx, hy, hz])
    inertia = np.array([[ixx, ixy, ixz], [ixy, iyy, iyz], [ixz, iyz, izz]])
    return np.block([[m * np.eye(3), -_skew(h)], [_skew(h), inertia]])


def _motion_cross(V: np.ndarray) -> np.ndarray:
    v, w = V[:3], V[3:]
    return np.block([[_skew(w), _skew(v)], [np.zeros((3, 3)), _skew(w)]])


def _numbers(exprs) -> np.ndarray:
    return np.array([float(sp.sympify(e)) for e in exprs])


def test_inertia_rate_is_the_derivative_of_a_moving_body_inertia():
    rng = np.random.default_rng(11)
    for _ in range(5):
        theta = rng.normal(size=10)
        V = rng.normal(size=6)
        M = _spatial_inertia(theta)
        X = _motion_cross(V)
        expected = -X.T @ M - M @ X  # V×* = −(V×)ᵀ
        rate = _numbers(inertia_rate([sp.Float(x) for x in theta], [sp.Float(x) for x in V], lambda e: e))
        assert rate[0] == 0.0
        np.testing.assert_allclose(_spatial_inertia(rate), expected, rtol=1e-13, atol=1e-13)
        # and it acts on a twist as the inertia structure does (inertia_times is linear in the parameters)
        x = rng.normal(size=6)
        np.testing.assert_allclose(_numbers(inertia_times(list(rate), list(x))), expected @ x, atol=1e-12)


def test_twist_and_wrench_transforms_are_dual():
    rng = np.random.default_rng(12)
    for _ in range(5):
        R, _ = np.linalg.qr(rng.normal(size=(3, 3)))
        p = rng.normal(size=3)
        x_parent, F_child = rng.normal(size=6), rng.normal(size=6)
        x_child = _numbers(twist_to_child(R.tolist(), list(p), list(x_parent)))
        F_parent = _numbers(wrench_to_parent(R.tolist(), list(p), list(F_child)))
        np.testing.assert_allclose(np.dot(F_parent, x_parent), np.dot(F_child, x_child), rtol=1e-13)
        # the child frame sits at p with axes R: its angular velocity is Rᵀω and its origin moves with v + ω × p
        np.testing.assert_allclose(x_child[3:], R.T @ x_parent[3:], atol=1e-14)
        np.testing.assert_allclose(x_child[:3], R.T @ (x_parent[:3] + np.cross(x_parent[3:], p)), atol=1e-14)
