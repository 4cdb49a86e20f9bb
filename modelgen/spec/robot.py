"""The validated robot description every loader produces.

A kinematic tree of joints, parents before children (depth-first order).
Joint i moves link i relative to its parent link p(i) — link i-1 in a serial
chain, any earlier link in a tree (grippers with fingers, a torso with two
arms); the base is link 0::

    T_{p(i),i}(q_i) = pre_i · Motion(axis_i, q_i) · post_i

``Motion`` is a rotation by q_i about ``axis_i`` (revolute) or a translation
by q_i along it (prismatic); ``axis_i`` is a unit vector in the frame reached
after ``pre_i``.  Spong's standard DH row gives pre = I and
post = Rz(θ0)·Tz(d)·Tx(a)·Rx(α) (axis z); a URDF joint gives
pre = origin(xyz, rpy) and post = I; the planar shortcut gives
pre = Tx(length of the previous link), axis z, post = I.

The inertial data of link i are expressed in link frame i (the frame after
``post_i``): mass, centre of mass, and the inertia tensor about the centre of
mass in the axes of link frame i.

All numbers are SymPy expressions: exact numbers, or expressions of the named
parameters in :attr:`RobotSpec.parameters`.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import sympy as sp

from .profiles import TimeProfile

JOINT_TYPES = ("revolute", "prismatic")
REGRESSOR_KINDS = ("standard", "lumped")


@dataclass(frozen=True)
class Parameter:
    """A named parameter: symbol, nominal value, optional time profile."""

    name: str
    nominal: float
    profile: TimeProfile | None = None
    unit: str = ""
    description: str = ""

    @property
    def symbol(self) -> sp.Symbol:
        """The SymPy symbol that stands for the parameter."""
        return sp.Symbol(self.name, real=True)

    @property
    def time_varying(self) -> bool:
        """True if the parameter has a time profile."""
        return self.profile is not None

    def value(self, t: float = 0.0) -> float:
        """p(t): the profile value, or the nominal value if constant."""
        return self.profile.value(t) if self.profile is not None else self.nominal

    def rate(self, t: float = 0.0) -> float:
        """ṗ(t)."""
        return self.profile.rate(t) if self.profile is not None else 0.0


@dataclass(frozen=True)
class Inertial:
    """Mass, centre of mass (link frame) and inertia about the centre of mass.

    ``inertia`` is (ixx, iyy, izz, ixy, ixz, iyz), the elements of the inertia
    tensor (URDF convention: ixy is the tensor element, not its negative).
    """

    mass: sp.Expr
    com: tuple[sp.Expr, sp.Expr, sp.Expr]
    inertia: tuple[sp.Expr, sp.Expr, sp.Expr, sp.Expr, sp.Expr, sp.Expr]

    def tensor(self) -> sp.Matrix:
        """3×3 inertia tensor about the centre of mass."""
        ixx, iyy, izz, ixy, ixz, iyz = self.inertia
        return sp.Matrix([[ixx, ixy, ixz], [ixy, iyy, iyz], [ixz, iyz, izz]])


@dataclass(frozen=True)
class Actuator:
    """Permanent-magnet DC motor with gear (Eqs. 45, 50).

    J_m rotor inertia, B_m viscous friction, K_b back-emf constant, K_m torque
    constant, R armature resistance, r gear ratio with q = r·θ_m (r = 1/N for
    an N:1 reduction, the paper's convention).
    """

    Jm: sp.Expr
    Bm: sp.Expr
    Kb: sp.Expr
    Km: sp.Expr
    R: sp.Expr
    r: sp.Expr

    @property
    def reflected_inertia(self) -> sp.Expr:
        """J_k = J_m / r² (diagonal of J in Eq. 50)."""
        return self.Jm / self.r**2

    @property
    def reflected_damping(self) -> sp.Expr:
        """B̄_k = (B_m + K_b K_m / R) / r² (Eq. 50, joint side of Eq. 45)."""
        return (self.Bm + self.Kb * self.Km / self.R) / self.r**2


@dataclass(frozen=True)
class Mimic:
    """A joint that follows another: q_j = multiplier · q_leader + offset (URDF ``<mimic>``).

    ``leader`` is the index in :attr:`RobotSpec.joints` of a joint that is not a mimic itself.
    """

    leader: int
    multiplier: sp.Expr
    offset: sp.Expr


@dataclass(frozen=True)
class Joint:
    """One joint and the link it moves (see the module docstring)."""

    name: str
    type: str
    pre: sp.Matrix
    axis: tuple[sp.Expr, sp.Expr, sp.Expr]
    post: sp.Matrix
    link_name: str
    inertial: Inertial
    actuator: Actuator | None = None
    limits: dict[str, float] = field(default_factory=dict)
    #: index of the joint that moves the parent link (-1: the base); None: the previous joint (a serial chain)
    parent: int | None = None
    #: set when the joint follows another one instead of being a coordinate of its own
    mimic: Mimic | None = None


@dataclass(frozen=True)
class RobotSpec:
    """A validated robot: a serial chain or a kinematic tree (see the module docstring)."""

    name: str
    joints: tuple[Joint, ...]
    gravity: tuple[sp.Expr, sp.Expr, sp.Expr]
    parameters: dict[str, Parameter]
    source: str = "<memory>"
    regressor: str = "standard"
    theta: tuple[sp.Expr, ...] | None = None
    description: str = ""
    base: sp.Matrix = field(default_factory=lambda: sp.eye(4))
    #: ("kind:original", identifier) for every robot, joint or link name of the source file that is not a C
    #: identifier and was mapped to one (URDF import)
    renamed: tuple[tuple[str, str], ...] = ()

    @property
    def provenance(self) -> str:
        """How generated files name their origin: the robot's name (content), never the file's path, so that the
        same file read from any place gives the same bytes and GUIDs (the manifest records path and sha256)."""
        return f"robot {self.name}"

    @property
    def dof(self) -> int:
        """Number n of generalized coordinates: the joints that are not mimic joints."""
        return len(self.coordinates)

    @property
    def coordinates(self) -> tuple[Joint, ...]:
        """The joints whose positions are the coordinates q_1 … q_n (every joint but the mimic joints)."""
        return tuple(j for j in self.joints if j.mimic is None)

    def coordinate_map(self) -> tuple[tuple[int, sp.Expr, sp.Expr], ...]:
        """For every joint (mimic joints included): (k, m, b) with its position m·q_k + b, k a coordinate index.

        The reduction of the dynamics to the independent coordinates is the matrix G with G[j, k] = m.
        """
        index: dict[int, int] = {}
        for j, joint in enumerate(self.joints):
            if joint.mimic is None:
                index[j] = len(index)
        return tuple(
            (index[j], sp.Integer(1), sp.Integer(0))
            if joint.mimic is None
            else (index[joint.mimic.leader], joint.mimic.multiplier, joint.mimic.offset)
            for j, joint in enumerate(self.joints)
        )

    @property
    def parents(self) -> tuple[int, ...]:
        """p(i) for every joint: the index of the joint that moves its parent link, -1 for the base."""
        return tuple(i - 1 if j.parent is None else j.parent for i, j in enumerate(self.joints))

    @property
    def is_tree(self) -> bool:
        """True if some link has more than one moving child (not a serial chain)."""
        return any(p != i - 1 for i, p in enumerate(self.parents))

    def ancestors(self, i: int) -> tuple[int, ...]:
        """Joints from the base to joint i, i included (the joints that move link i)."""
        chain: list[int] = []
        parents = self.parents
        while i >= 0:
            chain.append(i)
            i = parents[i]
        return tuple(reversed(chain))

    def nominal_values(self, t: float = 0.0) -> dict[sp.Symbol, float]:
        """Map parameter symbol → value at time t."""
        return {p.symbol: p.value(t) for p in self.parameters.values()}

    @property
    def time_varying(self) -> tuple[Parameter, ...]:
        """The parameters that have a time profile."""
        return tuple(p for p in self.parameters.values() if p.time_varying)

    @property
    def has_actuators(self) -> bool:
        """True if every joint (every coordinate) has a DC-motor actuator."""
        return bool(self.coordinates) and all(j.actuator is not None for j in self.coordinates)
