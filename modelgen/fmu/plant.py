"""The plant FMU of a robot: ``<robot>_plant`` (Eqs. 3, 5, 50).

Inputs ``tau[i]``; outputs ``q[i]``, ``qd[i]``, ``qdd[i]``, ``tau_applied[i]``;
parameters: every named parameter of the robot file and every numeric
inertial/actuator field (as ``<link>_mass``, ``<link>_com_x``, …,
``<joint>_Jm`` …), the initial state ``q0[i]``, ``qd0[i]``, the RK4 step
``solver_step``, and the unmodeled-dynamics terms of Eq. (5): ``h3_gain``,
``h3_time_constant`` (first-order actuator lag H3, ‖H3‖∞ = h3_gain) and
``h1_gain``, ``h1_time_constant`` (H1 acting on q̇).  Time-varying
parameters follow the profile of the robot file (fixed at generation).

Outputs at a communication point are those of the state reached with the
input held over the step, so no output depends directly on an input.
"""

from __future__ import annotations

from dataclasses import dataclass

import sympy as sp

from ..derivation import SymbolicModel
from ..emit.model_functions import c_expr, prototype
from ..package import environment
from ..spec.profiles import TimeProfile
from ..spec.robot import RobotSpec
from .component import Component, Field, Variable
from .robot_models import RobotModels

DEFAULT_SOLVER_STEP = 1e-3


def _profile_code(index: int, profile: TimeProfile) -> str:
    p, pd = f"p[{index}]", f"pd[{index}]"
    if profile.kind == "sine":
        arg = f"{profile.omega!r} * t + {profile.phase!r}"
        return (
            f"    {p} = {profile.offset!r} + {profile.amplitude!r} * sin({arg});\n"
            f"    {pd} = {profile.amplitude * profile.omega!r} * cos({arg});"
        )
    ts, vs = profile.times, profile.values
    if profile.kind == "steps":
        lines = [f"    {p} = {vs[0]!r};"]
        for tk, vk in zip(ts, vs[1:]):
            lines.append(f"    if (t >= {tk!r}) {p} = {vk!r};")
        return "\n".join(lines)
    lines = [f"    {p} = {vs[0]!r};", f"    if (t >= {ts[-1]!r}) {p} = {vs[-1]!r};"]
    for k in range(len(ts) - 1):
        slope = (vs[k + 1] - vs[k]) / (ts[k + 1] - ts[k])
        lines.append(
            f"    if (t >= {ts[k]!r} && t < {ts[k + 1]!r}) {{ {p} = {vs[k]!r} + {slope!r} * (t - {ts[k]!r}); "
            f"{pd} = {slope!r}; }}"
        )
    return "\n".join(lines)


@dataclass(frozen=True)
class PlantSources:
    """The plant component and the symbolic model it was made from."""

    component: Component
    model: SymbolicModel


def dynamics_sources(robot_id: str, functions: dict[str, str]) -> tuple[str, str]:
    """(header, source) of ``<robot>_dynamics`` holding only the given model functions."""
    guard = f"{robot_id.upper()}_DYNAMICS_H"
    prototypes = [prototype(text) for text in functions.values()]
    header = "\n".join([f"#ifndef {guard}", f"#define {guard}", "", *prototypes, "", "#endif", ""])
    source = "\n".join([f'#include <math.h>\n\n#include "{robot_id}_dynamics.h"\n', *functions.values()])
    return header, source


def _joint_units(robot: RobotSpec, i: int) -> tuple[str, str, str, str]:
    if robot.joints[i].type == "prismatic":
        return "m", "m/s", "m/s2", "N"
    return "rad", "rad/s", "rad/s2", "N.m"


def plant_component(models: RobotModels) -> PlantSources:
    """Build the plant :class:`Component` of a robot from its derived models."""
    robot, model = models.robot, models.parametrized
    robot_p = model.robot
    n = model.n
    params = list(robot_p.parameters.values())
    index = {p.symbol: k for k, p in enumerate(params)}
    names = {s: f"p[{k}]" for s, k in index.items()}
    rates = model.parameter_rates
    names.update({rates[s]: f"pd[{index[s]}]" for s in rates})
    theta = [c_expr(sp.sympify(e), names) for e in model.theta_std_values]
    theta_rate = [c_expr(sp.sympify(e), names) for e in model.theta_std_rates]
    geo = [c_expr(s, names) for s in model.geometry_symbols]
    J = [c_expr(sp.sympify(e), names) for e in model.J.diagonal()]
    B = [c_expr(sp.sympify(e), names) for e in model.B_bar.diagonal()]
    varying = [
        {"name": p.name, "kind": p.profile.kind, "code": _profile_code(k, p.profile)}
        for k, p in enumerate(params)
        if p.profile is not None
    ]
    checks = []
    for joint in robot_p.joints:
        m = joint.inertial.mass
        if m in index:
            checks.append(
                {"name": m.name, "index": index[m], "condition": f"d->par[{index[m]}] > 0.0", "expected": "positive"}
            )
    robot_id = robot.name
    model_id = f"{robot_id}_plant"
    env = environment()
    model_c = env.get_template("fmu/plant_model.c.j2").render(
        model_identifier=model_id,
        robot=robot_id,
        n=n,
        source=robot.source,
        n_params=max(len(params), 1),
        n_theta=len(model.theta_std),
        n_geo=len(model.geometry_symbols),
        params=[{"name": p.name, "start": repr(float(p.nominal))} for p in params],
        solver_step=repr(DEFAULT_SOLVER_STEP),
        varying=varying,
        theta=theta,
        theta_rate=theta_rate,
        geo=geo,
        J=J,
        B=B,
        param_checks=checks,
    )
    functions = models.parametrized_functions
    header, dynamics_c = dynamics_sources(robot_id, {k: functions[k] for k in ("D", "h")})

    variables = [Variable("time", "time", "independent", "continuous", description="simulation time", unit="s")]
    for k, p in enumerate(params):
        if p.profile is not None:
            continue
        variables.append(
            Variable(
                p.name,
                f"par[{k}]",
                "parameter",
                "fixed",
                start=float(p.nominal),
                initial="exact",
                unit=p.unit if p.unit in _KNOWN_UNITS else "",
                description=p.description or p.name,
            )
        )
    for i in range(n):
        qu, vu, _au, _tu = _joint_units(robot, i)
        jn = robot.joints[i].name
        variables.append(
            Variable(
                f"q0[{i + 1}]",
                f"q0[{i}]",
                "parameter",
                "fixed",
                start=0.0,
                initial="exact",
                unit=qu,
                description=f"initial position of joint {jn}",
            )
        )
        variables.append(
            Variable(
                f"qd0[{i + 1}]",
                f"qd0[{i}]",
                "parameter",
                "fixed",
                start=0.0,
                initial="exact",
                unit=vu,
                description=f"initial velocity of joint {jn}",
            )
        )
    variables += [
        Variable(
            "solver_step",
            "solver_step",
            "parameter",
            "fixed",
            start=DEFAULT_SOLVER_STEP,
            initial="exact",
            unit="s",
            description="largest RK4 step inside a communication step",
        ),
        Variable(
            "h1_gain",
            "h1_gain",
            "parameter",
            "fixed",
            start=0.0,
            initial="exact",
            description="gain of the unmodeled term H1[q'] added to the torque (Eq. 5)",
        ),
        Variable(
            "h1_time_constant",
            "h1_time_constant",
            "parameter",
            "fixed",
            start=0.05,
            initial="exact",
            unit="s",
            description="time constant of H1",
        ),
        Variable(
            "h3_gain",
            "h3_gain",
            "parameter",
            "fixed",
            start=0.0,
            initial="exact",
            description="share of the first-order actuator lag H3 (0 = ideal actuator, 1 = full lag)",
        ),
        Variable(
            "h3_time_constant",
            "h3_time_constant",
            "parameter",
            "fixed",
            start=0.05,
            initial="exact",
            unit="s",
            description="time constant of the actuator lag H3",
        ),
    ]
    for i in range(n):
        _qu, _vu, _au, tu = _joint_units(robot, i)
        variables.append(
            Variable(
                f"tau[{i + 1}]",
                f"tau[{i}]",
                "input",
                "continuous",
                start=0.0,
                unit=tu,
                description=f"commanded joint torque/force u of joint {robot.joints[i].name}",
            )
        )
    for label, unit_index, text in (
        ("q", 0, "position"),
        ("qd", 1, "velocity"),
        ("qdd", 2, "acceleration"),
        ("tau_applied", 3, "torque acting on the joint (after H1, H3)"),
    ):
        for i in range(n):
            unit = _joint_units(robot, i)[unit_index]
            variables.append(
                Variable(
                    f"{label}[{i + 1}]",
                    f"{label}[{i}]",
                    "output",
                    "continuous",
                    unit=unit,
                    description=f"{text} of joint {robot.joints[i].name}",
                )
            )
    fields = [
        Field("time"),
        Field("par", max(len(params), 1), "named parameters"),
        Field("q0", n),
        Field("qd0", n),
        Field("solver_step"),
        Field("h1_gain"),
        Field("h1_time_constant"),
        Field("h3_gain"),
        Field("h3_time_constant"),
        Field("tau", n, "inputs"),
        Field("q", n),
        Field("qd", n),
        Field("qdd", n),
        Field("tau_applied", n),
        Field("x", 4 * n, "state: q, qd, lag state x3, H1 state x1"),
    ]
    component = Component(
        model_identifier=model_id,
        description=f"Plant of {robot.name}: rigid-body dynamics (Eqs. 3, 50) with unmodeled terms (Eq. 5)",
        variables=variables,
        fields=fields,
        model_source=model_c,
        extra_sources={f"{robot_id}_dynamics.c": dynamics_c, f"{robot_id}_dynamics.h": header},
        source=robot.source,
    )
    return PlantSources(component, model)


_KNOWN_UNITS = {"kg", "m", "kg.m2", "s", "N.m.s", "V.s/rad", "N.m/A", "Ohm", "1", "rad", "N.m", "N"}
