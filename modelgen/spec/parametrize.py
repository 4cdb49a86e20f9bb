"""Every numeric inertial and actuator field of a robot as a named parameter.

The plant and controller FMUs expose masses, centres of mass, inertias and
motor constants as parameters even where the robot file gives numbers; they
are derived from ``parametrize(robot)``.
"""

from __future__ import annotations

from dataclasses import replace

import sympy as sp

from .robot import Actuator, Inertial, Parameter, RobotSpec

#: Names (``<link>_<suffix>``) and units of the ten inertial fields, in the order of :class:`Inertial`.
INERTIAL_FIELDS = (
    ("mass", "kg"),
    ("com_x", "m"),
    ("com_y", "m"),
    ("com_z", "m"),
    ("ixx", "kg.m2"),
    ("iyy", "kg.m2"),
    ("izz", "kg.m2"),
    ("ixy", "kg.m2"),
    ("ixz", "kg.m2"),
    ("iyz", "kg.m2"),
)
#: Units of the motor constants of :class:`Actuator` (Eqs. 45, 50), named ``<joint>_<key>``.
ACTUATOR_UNITS = {"Jm": "kg.m2", "Bm": "N.m.s", "Kb": "V.s/rad", "Km": "N.m/A", "R": "Ohm", "r": "1"}


def _unique(name: str, taken: set[str]) -> str:
    base, k = name, 2
    while name in taken:
        name = f"{base}_{k}"
        k += 1
    taken.add(name)
    return name


def parametrize(robot: RobotSpec) -> RobotSpec:
    """The same robot with every numeric inertial and actuator field a named parameter (standard θ)."""
    params = dict(robot.parameters)
    taken = set(params)
    joints = []
    # the source file's own names, where they were mapped to identifiers (URDF import)
    source_names = {(key.split(":", 1)[0], safe): key.split(":", 1)[1] for key, safe in robot.renamed}

    def named(kind: str, name: str) -> str:
        original = source_names.get((kind, name))
        return name if original is None else f"{name} (URDF {kind} {original!r})"

    for joint in robot.joints:
        inertial = joint.inertial
        values = [inertial.mass, *inertial.com, *inertial.inertia]
        new = []
        for (suffix, unit), value in zip(INERTIAL_FIELDS, values):
            if sp.sympify(value).is_number:
                name = _unique(f"{joint.link_name}_{suffix}", taken)
                params[name] = Parameter(
                    name, float(value), unit=unit, description=f"{suffix} of {named('link', joint.link_name)}"
                )
                new.append(params[name].symbol)
            else:
                new.append(value)
        inertial = Inertial(new[0], tuple(new[1:4]), tuple(new[4:10]))  # type: ignore[arg-type]
        actuator = joint.actuator
        if actuator is not None:
            fields = {}
            for key, unit in ACTUATOR_UNITS.items():
                value = getattr(actuator, key)
                if sp.sympify(value).is_number:
                    name = _unique(f"{joint.name}_{key}", taken)
                    params[name] = Parameter(
                        name, float(value), unit=unit, description=f"motor {key} of {named('joint', joint.name)}"
                    )
                    fields[key] = params[name].symbol
                else:
                    fields[key] = value
            actuator = Actuator(**fields)
        joints.append(replace(joint, inertial=inertial, actuator=actuator))
    return replace(robot, joints=tuple(joints), parameters=params, regressor="standard", theta=None)
