"""A Pinocchio model built programmatically (not via URDF) from a :class:`RobotSpec`.

Frames: Pinocchio's joint frame i is the frame reached after ``pre_i`` and the
joint motion (the axis is invariant under the motion), so its placement
relative to joint frame i-1 is ``post_{i-1} · pre_i`` (``base · pre_1`` for
the first joint, relative to the world).  The link inertial, given in link
frame i = joint frame · ``post_i``, is attached with placement ``post_i``.

Pinocchio's joint torque regressor is expressed in the joint frames; the
helpers here also return it re-expressed in the link frames, i.e. for the
standard parameters ``[m, mc_x, mc_y, mc_z, Ixx, Ixy, Iyy, Ixz, Iyz, Izz]``
of each link about its link-frame origin (the order of Pinocchio's
``Inertia.toDynamicParameters``).
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import sympy as sp

from modelgen.spec import RobotSpec

from .rnea import parameter_transform

Array = np.ndarray

_COORDINATE_AXES = {
    ("revolute", 0): pin.JointModelRX,
    ("revolute", 1): pin.JointModelRY,
    ("revolute", 2): pin.JointModelRZ,
    ("prismatic", 0): pin.JointModelPX,
    ("prismatic", 1): pin.JointModelPY,
    ("prismatic", 2): pin.JointModelPZ,
}


def _values(robot: RobotSpec, t: float) -> dict[sp.Symbol, sp.Float]:
    return {k: sp.Float(v, 30) for k, v in robot.nominal_values(t).items()}


def _num(expr: object, values: dict[sp.Symbol, sp.Float]) -> float:
    return float(sp.sympify(expr).xreplace(values))


def _mat(m: sp.Matrix, values: dict[sp.Symbol, sp.Float]) -> Array:
    return np.array([[_num(x, values) for x in row] for row in m.tolist()], dtype=float)


def _se3(T: Array) -> pin.SE3:
    return pin.SE3(np.ascontiguousarray(T[:3, :3]), np.ascontiguousarray(T[:3, 3]))


def _joint_model(kind: str, axis: Array) -> pin.JointModel:
    for k in range(3):
        unit = np.zeros(3)
        unit[k] = 1.0
        if np.allclose(axis, unit, rtol=0.0, atol=1e-15):
            return _COORDINATE_AXES[(kind, k)]()
    if kind == "revolute":
        return pin.JointModelRevoluteUnaligned(axis)
    return pin.JointModelPrismaticUnaligned(axis)


class PinocchioRobot:
    """A Pinocchio ``(model, data)`` for a robot, with the quantities the tests need.

    With ``with_actuators`` (and a robot whose joints all have DC motors) the
    reflected rotor inertia ``J_k = J_m / r²`` becomes Pinocchio's
    ``model.armature`` (used by ``crba``, ``rnea`` and ``aba``) and the
    reflected damping ``B̄_k = (B_m + K_b K_m / R) / r²`` (Eq. 50) is added by
    :meth:`rnea` and :meth:`aba`; otherwise the model is the rigid body only.
    """

    def __init__(self, robot: RobotSpec, t: float = 0.0, with_actuators: bool = False):
        self.model, self.data, self.posts = _build(robot, t)
        self.n = robot.dof
        self.armature = np.zeros(self.n)
        self.damping = np.zeros(self.n)
        if with_actuators and robot.has_actuators:
            values = _values(robot, t)
            for k, joint in enumerate(robot.joints):
                act = joint.actuator
                assert act is not None
                keys = ("Jm", "Bm", "Kb", "Km", "R", "r")
                Jm, Bm, Kb, Km, R, r = (_num(getattr(act, key), values) for key in keys)
                self.armature[k] = Jm / r**2
                self.damping[k] = (Bm + Kb * Km / R) / r**2
            self.model.armature = self.armature.copy()
            self.data = self.model.createData()
        # π_joint = A_i π_link for every link, to re-express the regressor in the link frames.
        self._to_joint = [parameter_transform(post) for post in self.posts]

    def _args(self, *xs: Array) -> list[Array]:
        return [np.ascontiguousarray(np.asarray(x, dtype=float).reshape(self.n)) for x in xs]

    def mass_matrix(self, q: Array) -> Array:
        """D(q) (+ armature) by CRBA (Pinocchio fills only the upper triangle: symmetrized here)."""
        (q,) = self._args(q)
        M = np.array(pin.crba(self.model, self.data, q), copy=True)
        return np.triu(M) + np.triu(M, 1).T

    def nonlinear_effects(self, q: Array, qd: Array) -> Array:
        """C(q, q̇) q̇ + φ(q) (rigid body; without the actuator damping)."""
        q, qd = self._args(q, qd)
        return np.array(pin.nonLinearEffects(self.model, self.data, q, qd), copy=True)

    def gravity(self, q: Array) -> Array:
        """φ(q)."""
        (q,) = self._args(q)
        return np.array(pin.computeGeneralizedGravity(self.model, self.data, q), copy=True)

    def rnea(self, q: Array, qd: Array, qdd: Array) -> Array:
        """τ = D q̈ + C q̇ + φ (with actuators: + J q̈ + B̄ q̇)."""
        q, qd, qdd = self._args(q, qd, qdd)
        return np.array(pin.rnea(self.model, self.data, q, qd, qdd), copy=True) + self.damping * qd

    def aba(self, q: Array, qd: Array, tau: Array) -> Array:
        """q̈ from the articulated-body algorithm (inverse of :meth:`rnea`)."""
        q, qd, tau = self._args(q, qd, tau)
        return np.array(pin.aba(self.model, self.data, q, qd, tau - self.damping * qd), copy=True)

    def coriolis_matrix(self, q: Array, qd: Array) -> Array:
        """Pinocchio's ``computeCoriolisMatrix``."""
        q, qd = self._args(q, qd)
        return np.array(pin.computeCoriolisMatrix(self.model, self.data, q, qd), copy=True)

    def joint_parameters(self) -> Array:
        """Pinocchio's dynamic parameters of each body, about the *joint* frames."""
        return np.concatenate([self.model.inertias[i + 1].toDynamicParameters() for i in range(self.n)])

    def joint_torque_regressor_joint_frames(self, q: Array, qd: Array, qdd: Array) -> Array:
        """Pinocchio's joint torque regressor (n × 10n), parameters about the joint frames."""
        q, qd, qdd = self._args(q, qd, qdd)
        return np.array(pin.computeJointTorqueRegressor(self.model, self.data, q, qd, qdd), copy=True)

    def joint_torque_regressor(self, q: Array, qd: Array, qdd: Array) -> Array:
        """The joint torque regressor for the standard parameters about the *link* frames."""
        Y = self.joint_torque_regressor_joint_frames(q, qd, qdd)
        out = np.empty_like(Y)
        for i, A in enumerate(self._to_joint):
            out[:, 10 * i : 10 * i + 10] = Y[:, 10 * i : 10 * i + 10] @ A
        return out


def _build(robot: RobotSpec, t: float) -> tuple[pin.Model, pin.Data, list[Array]]:
    values = _values(robot, t)
    model = pin.Model()
    model.name = robot.name
    model.gravity.linear = np.array([_num(g, values) for g in robot.gravity])
    parent = 0
    previous = _mat(robot.base, values)  # placement of the next joint = previous · pre
    posts = []
    for joint in robot.joints:
        pre = _mat(joint.pre, values)
        post = _mat(joint.post, values)
        axis = np.array([_num(a, values) for a in joint.axis])
        axis = axis / np.linalg.norm(axis)
        jid = model.addJoint(parent, _joint_model(joint.type, axis), _se3(previous @ pre), joint.name)
        inertial = joint.inertial
        ixx, iyy, izz, ixy, ixz, iyz = (_num(x, values) for x in inertial.inertia)
        inertia = pin.Inertia(
            _num(inertial.mass, values),
            np.array([_num(c, values) for c in inertial.com]),
            np.array([[ixx, ixy, ixz], [ixy, iyy, iyz], [ixz, iyz, izz]]),
        )
        model.appendBodyToJoint(jid, inertia, _se3(post))
        parent = jid
        previous = post
        posts.append(post)
    return model, model.createData(), posts


def build_pinocchio(robot: RobotSpec, t: float = 0.0) -> tuple[pin.Model, pin.Data]:
    """``(model, data)`` for ``robot`` at its parameter values at time ``t``."""
    model, data, _ = _build(robot, t)
    return model, data
