"""Independent numeric reference dynamics for a :class:`~modelgen.spec.RobotSpec`.

Written from scratch with numpy and body-frame spatial vector algebra
(Featherstone, *Rigid Body Dynamics Algorithms*, 2008): motion vectors are
``[ω; v]``, force vectors ``[n; f]``, both in the coordinates of a link frame.
Nothing of ``modelgen`` is used except the data classes that describe the
robot, so a bug in the symbolic derivation cannot hide here.

Conventions (those of :mod:`modelgen.spec`):

* ``T_{i-1,i}(q_i) = pre_i · Motion(axis_i, q_i) · post_i``, the axis given in
  the frame after ``pre_i`` (and unchanged by the motion about/along it);
* link i's mass, centre of mass and inertia about the centre of mass are given
  in link frame i (the frame after ``post_i``);
* link 0 is the base frame, placed at ``robot.base`` in the world, and
  ``robot.gravity`` is the gravity vector in world coordinates.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
import sympy as sp

from modelgen.spec import Inertial, RobotSpec

Array = np.ndarray


# -- evaluation of the SymPy entries ---------------------------------------------------------------
def _value(expr: object, values: dict[sp.Symbol, sp.Float]) -> float:
    return float(sp.sympify(expr).xreplace(values))


def _matrix(m: sp.Matrix, values: dict[sp.Symbol, sp.Float]) -> Array:
    return np.array([[_value(x, values) for x in row] for row in m.tolist()], dtype=float)


# -- spatial algebra -------------------------------------------------------------------------------
def skew(p: Array) -> Array:
    """3×3 cross-product matrix: ``skew(p) @ x == np.cross(p, x)``."""
    return np.array([[0.0, -p[2], p[1]], [p[2], 0.0, -p[0]], [-p[1], p[0], 0.0]])


def motion_transform(T: Array) -> Array:
    """6×6 Plücker transform of motion vectors from frame B to frame A, for ``T = T_AB``."""
    R, p = T[:3, :3], T[:3, 3]
    X = np.zeros((6, 6))
    X[:3, :3] = R
    X[3:, 3:] = R
    X[3:, :3] = skew(p) @ R
    return X


def inverse_transform(T: Array) -> Array:
    """Inverse of a 4×4 rigid transform."""
    R, p = T[:3, :3], T[:3, 3]
    Ti = np.eye(4)
    Ti[:3, :3] = R.T
    Ti[:3, 3] = -R.T @ p
    return Ti


def crm(v: Array) -> Array:
    """Spatial cross product for motion vectors, ``v ×``."""
    X = np.zeros((6, 6))
    X[:3, :3] = skew(v[:3])
    X[3:, 3:] = skew(v[:3])
    X[3:, :3] = skew(v[3:])
    return X


def crf(v: Array) -> Array:
    """Spatial cross product for force vectors, ``v ×* = −(v ×)ᵀ``."""
    return -crm(v).T


def spatial_inertia(mass: float, com: Array, inertia_com: Array) -> Array:
    """6×6 spatial inertia about the frame origin of a body with the given com and inertia."""
    C = skew(com)
    Mi = np.zeros((6, 6))
    Mi[:3, :3] = inertia_com + mass * C @ C.T
    Mi[:3, 3:] = mass * C
    Mi[3:, :3] = mass * C.T
    Mi[3:, 3:] = mass * np.eye(3)
    return Mi


def dynamic_parameters(mass: float, com: Array, inertia_com: Array) -> Array:
    """Standard parameters ``[m, mc_x, mc_y, mc_z, Ixx, Ixy, Iyy, Ixz, Iyz, Izz]`` about the origin.

    Pinocchio's order; the inertia is taken about the frame origin
    (parallel-axis theorem: ``I_o = I_c + m (|c|² 1 − c cᵀ)``).
    """
    Io = inertia_com + mass * (float(com @ com) * np.eye(3) - np.outer(com, com))
    h = mass * com
    return np.array([mass, h[0], h[1], h[2], Io[0, 0], Io[0, 1], Io[1, 1], Io[0, 2], Io[1, 2], Io[2, 2]])


def spatial_from_parameters(pi: Array) -> Array:
    """The 6×6 spatial inertia (about the origin) of a standard parameter vector (linear in ``pi``)."""
    m, hx, hy, hz, ixx, ixy, iyy, ixz, iyz, izz = pi
    H = skew(np.array([hx, hy, hz]))
    Mi = np.zeros((6, 6))
    Mi[:3, :3] = [[ixx, ixy, ixz], [ixy, iyy, iyz], [ixz, iyz, izz]]
    Mi[:3, 3:] = H
    Mi[3:, :3] = H.T
    Mi[3:, 3:] = m * np.eye(3)
    return Mi


def parameters_from_spatial(Mi: Array) -> Array:
    """Inverse of :func:`spatial_from_parameters`."""
    H = Mi[:3, 3:]
    h = np.array([H[2, 1], H[0, 2], H[1, 0]])
    Io = Mi[:3, :3]
    return np.array([Mi[3, 3], h[0], h[1], h[2], Io[0, 0], Io[0, 1], Io[1, 1], Io[0, 2], Io[1, 2], Io[2, 2]])


def parameter_transform(T_ab: Array) -> Array:
    """10×10 matrix A with ``π_a = A π_b``: standard parameters of a body given about frame b,
    re-expressed about frame a, where ``T_ab`` is the pose of frame b in frame a."""
    X_ba = motion_transform(inverse_transform(T_ab))  # motion: a coords -> b coords
    A = np.zeros((10, 10))
    for k in range(10):
        e = np.zeros(10)
        e[k] = 1.0
        A[:, k] = parameters_from_spatial(X_ba.T @ spatial_from_parameters(e) @ X_ba)
    return A


def _axis_rotation(axis: Array, angle: float) -> Array:
    """Rodrigues' formula: rotation by ``angle`` about the unit vector ``axis``."""
    K = skew(axis)
    return np.eye(3) + np.sin(angle) * K + (1.0 - np.cos(angle)) * K @ K


# -- the reference robot ---------------------------------------------------------------------------
@dataclass(frozen=True)
class _Link:
    revolute: bool
    pre: Array
    axis: Array
    post: Array
    S: Array  # motion subspace in link-frame coordinates
    inertia: Array  # 6×6 spatial inertia about the link-frame origin
    params: Array  # standard parameters about the link-frame origin


class ReferenceRobot:
    """Numeric rigid-body dynamics of a serial :class:`RobotSpec` at fixed parameter values.

    ``D(q) q̈ + C(q, q̇) q̇ + φ(q) = τ``; actuators (rotor inertia, motor
    damping) are *not* included: this is the rigid-body model only.
    """

    def __init__(self, robot: RobotSpec, t: float = 0.0):
        values = {k: sp.Float(v, 30) for k, v in robot.nominal_values(t).items()}
        self.name = robot.name
        self.n = robot.dof
        self.base = _matrix(robot.base, values)
        g_world = np.array([_value(g, values) for g in robot.gravity])
        self.gravity_world = g_world
        self.gravity_base = self.base[:3, :3].T @ g_world
        links = []
        for joint in robot.joints:
            pre = _matrix(joint.pre, values)
            post = _matrix(joint.post, values)
            axis = np.array([_value(a, values) for a in joint.axis])
            axis = axis / np.linalg.norm(axis)
            revolute = joint.type == "revolute"
            zero = np.zeros(3)
            s_motion = np.concatenate([axis, zero]) if revolute else np.concatenate([zero, axis])
            S = motion_transform(inverse_transform(post)) @ s_motion
            mass, com, inertia_com = self._inertial(joint.inertial, values)
            links.append(
                _Link(
                    revolute,
                    pre,
                    axis,
                    post,
                    S,
                    spatial_inertia(mass, com, inertia_com),
                    dynamic_parameters(mass, com, inertia_com),
                )
            )
        self.links: tuple[_Link, ...] = tuple(links)

    @staticmethod
    def _inertial(inertial: Inertial, values: dict[sp.Symbol, sp.Float]) -> tuple[float, Array, Array]:
        mass = _value(inertial.mass, values)
        com = np.array([_value(c, values) for c in inertial.com])
        ixx, iyy, izz, ixy, ixz, iyz = (_value(x, values) for x in inertial.inertia)
        tensor = np.array([[ixx, ixy, ixz], [ixy, iyy, iyz], [ixz, iyz, izz]])
        return mass, com, tensor

    # -- kinematics ----------------------------------------------------------------------------------
    def joint_transform(self, i: int, qi: float) -> Array:
        """``T_{i-1,i}(q_i)`` as a 4×4 numpy array (i counts from 0)."""
        link = self.links[i]
        motion = np.eye(4)
        if link.revolute:
            motion[:3, :3] = _axis_rotation(link.axis, qi)
        else:
            motion[:3, 3] = link.axis * qi
        return link.pre @ motion @ link.post

    def forward_kinematics(self, q: Array) -> list[Array]:
        """World poses of link frames 1..n."""
        T = self.base.copy()
        poses = []
        for i, qi in enumerate(np.asarray(q, dtype=float)):
            T = T @ self.joint_transform(i, qi)
            poses.append(T)
        return poses

    def _transforms(self, q: Array) -> list[Array]:
        """Motion transforms ``X_i`` from link frame i-1 to link frame i."""
        return [motion_transform(inverse_transform(self.joint_transform(i, qi))) for i, qi in enumerate(q)]

    def standard_parameters(self) -> Array:
        """θ: the 10 standard parameters of every link (Pinocchio's order, about the link-frame origin)."""
        return np.concatenate([link.params for link in self.links])

    # -- dynamics --------------------------------------------------------------------------------------
    def rnea(self, q: Array, qd: Array, qdd: Array, gravity: bool = True) -> Array:
        """Recursive Newton–Euler inverse dynamics: τ = D q̈ + C q̇ + φ (φ only if ``gravity``)."""
        q, qd, qdd = (np.asarray(x, dtype=float).reshape(self.n) for x in (q, qd, qdd))
        X = self._transforms(q)
        v = np.zeros(6)
        a = np.zeros(6)
        if gravity:
            a[3:] = -self.gravity_base  # fictitious base acceleration −g
        forces = []
        for i, link in enumerate(self.links):
            v = X[i] @ v + link.S * qd[i]
            a = X[i] @ a + link.S * qdd[i] + crm(v) @ link.S * qd[i]
            forces.append(link.inertia @ a + crf(v) @ link.inertia @ v)
        tau = np.zeros(self.n)
        for i in range(self.n - 1, -1, -1):
            tau[i] = self.links[i].S @ forces[i]
            if i > 0:
                forces[i - 1] = forces[i - 1] + X[i].T @ forces[i]
        return tau

    def mass_matrix(self, q: Array) -> Array:
        """D(q) by the composite-rigid-body algorithm."""
        q = np.asarray(q, dtype=float).reshape(self.n)
        X = self._transforms(q)
        Ic = [link.inertia.copy() for link in self.links]
        for i in range(self.n - 1, 0, -1):
            Ic[i - 1] = Ic[i - 1] + X[i].T @ Ic[i] @ X[i]
        D = np.zeros((self.n, self.n))
        for i in range(self.n):
            F = Ic[i] @ self.links[i].S
            D[i, i] = self.links[i].S @ F
            for j in range(i - 1, -1, -1):
                F = X[j + 1].T @ F
                D[i, j] = D[j, i] = F @ self.links[j].S
        return D

    def gravity_torque(self, q: Array) -> Array:
        """φ(q) = ∂P/∂q."""
        zero = np.zeros(self.n)
        return self.rnea(q, zero, zero, gravity=True)

    def coriolis_times_qd(self, q: Array, qd: Array) -> Array:
        """C(q, q̇) q̇ (factorization independent)."""
        return self.rnea(q, qd, np.zeros(self.n), gravity=False)

    def potential_energy(self, q: Array) -> float:
        """P(q) = −Σ m_i gᵀ p_ci (world frame)."""
        P = 0.0
        for T, link in zip(self.forward_kinematics(q), self.links, strict=True):
            mass = link.params[0]
            com_world = T[:3, :3] @ (link.params[1:4] / mass) + T[:3, 3] if mass > 0 else T[:3, 3]
            P -= mass * float(self.gravity_world @ com_world)
        return P

    def mass_matrix_partials(self, q: Array) -> Array:
        """``dD[i] = ∂D/∂q_i`` (shape n×n×n), central differences with Richardson extrapolation."""
        q = np.asarray(q, dtype=float).reshape(self.n)
        dD = np.zeros((self.n, self.n, self.n))
        for i in range(self.n):
            e = np.zeros(self.n)
            e[i] = 1.0
            dD[i] = richardson_derivative(lambda s, e=e: self.mass_matrix(q + s * e))
        return dD

    def mass_matrix_dot(self, q: Array, qd: Array) -> Array:
        """Ḋ = Σ_i ∂D/∂q_i q̇_i, as a directional derivative (Richardson-extrapolated)."""
        q = np.asarray(q, dtype=float).reshape(self.n)
        qd = np.asarray(qd, dtype=float).reshape(self.n)
        scale = max(float(np.abs(qd).max()), 1e-300)
        return scale * richardson_derivative(lambda s: self.mass_matrix(q + (s / scale) * qd))

    def christoffel_coriolis(self, q: Array, qd: Array) -> Array:
        """C(q, q̇) from the Christoffel symbols of the first kind.

        ``c_kj = Σ_i ½ (∂d_kj/∂q_i + ∂d_ki/∂q_j − ∂d_ij/∂q_k) q̇_i``.
        """
        qd = np.asarray(qd, dtype=float).reshape(self.n)
        dD = self.mass_matrix_partials(q)  # dD[i, k, j] = ∂d_kj/∂q_i
        term1 = np.einsum("ikj,i->kj", dD, qd)
        term2 = np.einsum("jki,i->kj", dD, qd)
        term3 = np.einsum("kij,i->kj", dD, qd)
        return 0.5 * (term1 + term2 - term3)

    def regressor_times(self, q: Array, qd: Array, v: Array, vd: Array) -> Array:
        """Slotine–Li form ``Y(q, q̇, v, v̇) θ = D(q) v̇ + C(q, q̇) v + φ(q)`` (Christoffel C)."""
        v = np.asarray(v, dtype=float).reshape(self.n)
        vd = np.asarray(vd, dtype=float).reshape(self.n)
        return self.mass_matrix(q) @ vd + self.christoffel_coriolis(q, qd) @ v + self.gravity_torque(q)

    def forward_dynamics(self, q: Array, qd: Array, tau: Array) -> Array:
        """q̈ = D⁻¹ (τ − C q̇ − φ)."""
        rhs = np.asarray(tau, dtype=float) - self.rnea(q, qd, np.zeros(self.n), gravity=True)
        return np.linalg.solve(self.mass_matrix(q), rhs)


def richardson_derivative(f: Callable[[float], Array], h: float = 0.1, levels: int = 6) -> Array:
    """f'(0) by central differences at h, h/2, … extrapolated with a Richardson table.

    The central difference has an error series in even powers of h, so level j
    eliminates the h^(2j) term; with the defaults the truncation error is far
    below round-off (~1e-13 relative for trigonometric f).
    """
    table: list[list[Array]] = []
    for k in range(levels):
        step = h / 2.0**k
        row = [(f(step) - f(-step)) / (2.0 * step)]
        for j in range(1, k + 1):
            factor = 4.0**j
            row.append((factor * row[j - 1] - table[k - 1][j - 1]) / (factor - 1.0))
        table.append(row)
    return table[-1][-1]
