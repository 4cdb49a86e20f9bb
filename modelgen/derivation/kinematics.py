"""Recursive kinematics of a serial chain or a kinematic tree on a :class:`~modelgen.tape.Tape`.

For each link i, with parent link p(i), the module records (in link frame i):

* the body Jacobian columns (v_ij, ω_ij), j ≤ i, such that the body twist of
  link i is Σ_j (v_ij, ω_ij) q̇_j.  Column i is the joint twist carried through
  ``post_i`` (a constant); the columns of the joints j that move p(i) are those
  of link p(i) carried through the local transform: ω' = Rᵀω, v' = Rᵀ(v + ω × p);
  the columns of the other joints j < i (other branches of a tree) are zero —
  a link's Jacobian depends only on its ancestors;
* the gravity vector g_i = R_{0i}ᵀ g and the "height" h_i = g·p_{0i}, so that
  the potential energy (Eq. 2) is P = −Σ_i (m_i h_i + g_i·(m c)_i).

Indices i, j run over all joints, mimic joints included; a mimic joint's position is m q_k + b
(:meth:`~modelgen.spec.RobotSpec.coordinate_map`), so the recorded quantities are functions of the
coordinates q alone.  Everything is recorded through the tape, so partial derivatives with respect
to q come along (forward mode).
"""

from __future__ import annotations

from dataclasses import dataclass

import sympy as sp

from ..spec.robot import Joint, RobotSpec
from ..spec.transforms import joint_motion, position, rotation
from .tape import Tape


@dataclass
class LinkKinematics:
    """Recorded quantities of one link (entries are tape values)."""

    jacobian_v: list[list[sp.Expr]]  # jacobian_v[j] = 3 entries of v_ij
    jacobian_w: list[list[sp.Expr]]
    gravity: list[sp.Expr]  # g_i in link frame i
    height: sp.Expr  # h_i = g · p_0i
    rotation: list[list[sp.Expr]]  # R of the local transform T_{p(i),i} (frame i in the parent's frame)
    position: list[sp.Expr]  # p of the local transform
    base_gravity: list[sp.Expr]  # gravity in the frame of the parent link (the base frame for a root joint)
    parent: int = -1  # index of the parent link's joint, -1 for the base
    ancestors: tuple[int, ...] = ()  # the joints that move this link, base to tip, itself included


def motion(joint: Joint, q: sp.Symbol) -> sp.Matrix:
    """4×4 transform of the joint motion by q about/along the joint axis."""
    return joint_motion(joint.axis, joint.type == "prismatic", q)


def joint_twist(joint: Joint) -> tuple[list[sp.Expr], list[sp.Expr]]:
    """Joint twist (v, ω) expressed in the link frame (constant)."""
    Rp = rotation(joint.post)
    pp = position(joint.post)
    a = sp.Matrix(joint.axis)
    if joint.type == "prismatic":
        v = Rp.T * a
        w = sp.zeros(3, 1)
    else:
        v = Rp.T * a.cross(pp)
        w = Rp.T * a
    return [sp.expand(x) for x in v], [sp.expand(x) for x in w]


def record_kinematics(robot: RobotSpec, tape: Tape) -> list[LinkKinematics]:
    """Record the chain's kinematics on ``tape`` (see the module docstring)."""
    q = tape.q
    g_world = sp.Matrix(robot.gravity)
    Rb, pb = rotation(robot.base), position(robot.base)
    g_base = [sp.expand(x) for x in (Rb.T * g_world)]
    h_base: sp.Expr = sp.expand((g_world.T * pb)[0])
    zero = [sp.Integer(0)] * 3
    links: list[LinkKinematics] = []
    for i, (joint, parent, (k, m, b)) in enumerate(zip(robot.joints, robot.parents, robot.coordinate_map())):
        T = (joint.pre * motion(joint, m * q[k] + b) * joint.post).applyfunc(sp.expand)
        R = [[tape.define(T[r, c]) for c in range(3)] for r in range(3)]
        p = [tape.define(T[r, 3]) for r in range(3)]
        jv: list[list[sp.Expr]] = []
        jw: list[list[sp.Expr]] = []
        if parent >= 0:
            up = links[parent]
            for vj, wj in zip(up.jacobian_v, up.jacobian_w):
                if vj == zero and wj == zero:
                    jv.append(zero)
                    jw.append(zero)
                    continue
                # v + ω × p, then rotate into frame i
                vp = [
                    vj[0] + wj[1] * p[2] - wj[2] * p[1],
                    vj[1] + wj[2] * p[0] - wj[0] * p[2],
                    vj[2] + wj[0] * p[1] - wj[1] * p[0],
                ]
                jv.append([tape.define(sum(R[r][c] * vp[r] for r in range(3))) for c in range(3)])
                jw.append([tape.define(sum(R[r][c] * wj[r] for r in range(3))) for c in range(3)])
            g_prev, h_prev = up.gravity, up.height
        else:
            g_prev, h_prev = g_base, h_base
        while len(jv) < i:  # joints of other branches
            jv.append(zero)
            jw.append(zero)
        v_own, w_own = joint_twist(joint)
        jv.append(v_own)
        jw.append(w_own)
        g_i = [tape.define(sum(R[r][c] * g_prev[r] for r in range(3))) for c in range(3)]
        h_i = tape.define(h_prev + sum(g_prev[r] * p[r] for r in range(3)))
        chain = (links[parent].ancestors if parent >= 0 else ()) + (i,)
        links.append(LinkKinematics(jv, jw, g_i, h_i, R, p, list(g_prev), parent, chain))
    return links
