"""Random spatial robots for the scaling benchmarks, written as URDF (deterministic for a seed).

    python bench/random_robots.py chain 20 out.urdf [--seed 7]
    python bench/random_robots.py tree 7 out.urdf        (a 1-DOF torso carrying two 7-DOF arms)

Every joint is revolute about x, y or z of a frame with a random offset and a random
roll-pitch-yaw, so no two consecutive axes are parallel by construction and nothing in the
kinematics simplifies: the derivation's worst case, as in the issue's measurements.
"""

from __future__ import annotations

import argparse
import random
import sys
from pathlib import Path

_AXES = ("1 0 0", "0 1 0", "0 0 1")


def _link(name: str, rng: random.Random) -> str:
    m = rng.uniform(0.5, 3.0)
    c = " ".join(f"{rng.uniform(-0.1, 0.1):.4f}" for _ in range(3))
    ixx, iyy, izz = (rng.uniform(0.02, 0.035) for _ in range(3))  # I1 + I2 > I3
    return (
        f'  <link name="{name}"><inertial><origin xyz="{c}" rpy="0 0 0"/><mass value="{m:.4f}"/>'
        f'<inertia ixx="{ixx:.5f}" ixy="0.001" ixz="0.0005" iyy="{iyy:.5f}" iyz="-0.0008" izz="{izz:.5f}"/>'
        "</inertial></link>\n"
    )


def _joint(name: str, parent: str, child: str, rng: random.Random) -> str:
    xyz = " ".join(f"{rng.uniform(-0.3, 0.3):.4f}" for _ in range(3))
    rpy = " ".join(f"{rng.uniform(-1.5, 1.5):.4f}" for _ in range(3))
    return (
        f'  <joint name="{name}" type="revolute"><parent link="{parent}"/><child link="{child}"/>'
        f'<origin xyz="{xyz}" rpy="{rpy}"/><axis xyz="{rng.choice(_AXES)}"/>'
        '<limit lower="-3" upper="3" effort="100" velocity="5"/></joint>\n'
    )


def chain_urdf(dof: int, seed: int = 7, name: str | None = None) -> str:
    """A random spatial serial chain of ``dof`` revolute joints."""
    rng = random.Random(seed)
    parts = [f'<robot name="{name or f"chain{dof}"}">\n', '  <link name="base"/>\n']
    for i in range(1, dof + 1):
        parts.append(_link(f"l{i}", rng))
        parts.append(_joint(f"j{i}", "base" if i == 1 else f"l{i - 1}", f"l{i}", rng))
    parts.append("</robot>\n")
    return "".join(parts)


def tree_urdf(arm_dof: int, seed: int = 7) -> str:
    """A 1-DOF torso carrying two random ``arm_dof``-DOF arms (1 + 2·arm_dof joints)."""
    rng = random.Random(seed)
    parts = [f'<robot name="dual{arm_dof}">\n', '  <link name="base"/>\n', _link("torso", rng)]
    parts.append(_joint("torso_joint", "base", "torso", rng))
    for side in ("left", "right"):
        for i in range(1, arm_dof + 1):
            parts.append(_link(f"{side}_l{i}", rng))
            parts.append(_joint(f"{side}_j{i}", "torso" if i == 1 else f"{side}_l{i - 1}", f"{side}_l{i}", rng))
    parts.append("</robot>\n")
    return "".join(parts)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("kind", choices=("chain", "tree"))
    parser.add_argument("dof", type=int, help="joints of the chain, or of each arm of the tree")
    parser.add_argument("out", type=Path)
    parser.add_argument("--seed", type=int, default=7)
    args = parser.parse_args()
    text = chain_urdf(args.dof, args.seed) if args.kind == "chain" else tree_urdf(args.dof, args.seed)
    args.out.write_text(text, encoding="utf-8")
    return 0


if __name__ == "__main__":
    sys.exit(main())
