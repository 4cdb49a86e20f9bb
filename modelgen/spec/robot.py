"""The validated robot description every loader produces.

A serial chain of joints from the base to the tip.  Joint i moves link i
relative to link i-1 (link 0 is the base)::

    T_{i-1,i}(q_i) = pre_i · Motion(axis_i, q_i) · post_i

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


@dataclass(frozen=True)
class RobotSpec:
    """A validated serial robot."""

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
    def dof(self) -> int:
        """Number of joints n."""
        return len(self.joints)

    def nominal_values(self, t: float = 0.0) -> dict[sp.Symbol, float]:
        """Map parameter symbol → value at time t."""
        return {p.symbol: p.value(t) for p in self.parameters.values()}

    @property
    def time_varying(self) -> tuple[Parameter, ...]:
        """The parameters that have a time profile."""
        return tuple(p for p in self.parameters.values() if p.time_varying)

    @property
    def has_actuators(self) -> bool:
        """True if every joint has a DC-motor actuator."""
        return bool(self.joints) and all(j.actuator is not None for j in self.joints)
