"""The plant FMUs of a robot: ``<robot>_plant`` (Eqs. 3, 5, 50) and, for a robot with a DC motor on every
joint, ``<robot>_plant_voltage`` (Eqs. 45, 50: the armature voltages as inputs).

``<robot>_plant``: inputs ``tau[i]``; outputs ``q[i]``, ``qd[i]``, ``qdd[i]``, ``tau_applied[i]``;
parameters: every named parameter of the robot file and every numeric
inertial/actuator field (as ``<link>_mass``, ``<link>_com_x``, …,
``<joint>_Jm`` …), the initial state ``q0[i]``, ``qd0[i]``, the RK4 step
``solver_step``, and the unmodeled-dynamics terms of Eq. (5): ``h3_gain``,
``h3_time_constant`` (first-order actuator lag H3, ‖H3‖∞ = h3_gain) and
``h1_gain``, ``h1_time_constant`` (H1 acting on q̇).  Time-varying
parameters follow the profile of the robot file (fixed at generation).

``<robot>_plant_voltage``: inputs ``V_a[i]`` (armature voltage); the commanded joint torque is
u_k = K_mk/(r_k R_k) V_ak of Eq. (50) (the back-emf is the K_bk K_mk/R_k part of B̄, the inductance
neglected); outputs besides those of the torque plant the motor angle ``theta_m[i]`` = q_k/r_k and
velocity ``thetad_m[i]`` (q = r θ_m) and the armature current ``i_a[i]`` = (V_ak − K_bk θ̇_mk)/R_k.

Outputs at a communication point are those of the state reached with the
input held over the step, so no output depends directly on an input.
"""

from __future__ import annotations

import sympy as sp

from ..emit.c_expr import c_expr
from ..emit.model_functions import dynamics_files
from ..spec.profiles import TimeProfile
from ..spec.robot import RobotSpec
from .component import Component, ComponentBuilder
from .robot_models import RobotModels

DEFAULT_SOLVER_STEP = 1e-3


def _profile(index: int, name: str, profile: TimeProfile) -> dict[str, object]:
    """What the profile macro of templates/models/manipulator/_profile.c.j2 needs (C literals)."""
    r = repr
    out: dict[str, object] = {"index": index, "name": name, "kind": profile.kind}
    if profile.kind == "sine":
        out.update(
            offset=r(profile.offset),
            amplitude=r(profile.amplitude),
            omega=r(profile.omega),
            phase=r(profile.phase),
            rate_amplitude=r(profile.amplitude * profile.omega),
        )
        return out
    ts, vs = profile.times, profile.values
    out["points"] = [r(v) for v in vs]
    if profile.kind == "steps":
        out["jumps"] = [(r(tk), r(vk)) for tk, vk in zip(ts, vs[1:])]
        return out
    out.update(last_time=r(ts[-1]), last_value=r(vs[-1]))
    out["segments"] = [
        {"t0": r(ts[k]), "t1": r(ts[k + 1]), "v0": r(vs[k]), "slope": r((vs[k + 1] - vs[k]) / (ts[k + 1] - ts[k]))}
        for k in range(len(ts) - 1)
    ]
    return out


def _joint_units(robot: RobotSpec, i: int) -> tuple[str, str, str, str]:
    if robot.coordinates[i].type == "prismatic":
        return "m", "m/s", "m/s2", "N"
    return "rad", "rad/s", "rad/s2", "N.m"


def plant_component(models: RobotModels, voltage: bool = False) -> Component:
    """Build the plant :class:`Component` of a robot from its derived models; ``voltage``: the armature-voltage
    variant ``<robot>_plant_voltage`` (every joint needs an actuator)."""
    robot, model = models.robot, models.parametrized
    robot_p = model.robot
    if voltage and not robot.has_actuators:
        raise ValueError(f"{robot.name}: a voltage-driven plant needs a DC motor (actuator) on every joint")
    n = model.n
    params = list(robot_p.parameters.values())
    index = {p.symbol: k for k, p in enumerate(params)}
    names = {s: f"p[{k}]" for s, k in index.items()}
    rates = model.parameter_rates
    names.update({rates[s]: f"pd[{index[s]}]" for s in rates})
    robot_id = robot.name
    title = f"Plant of {robot.name}: rigid-body dynamics (Eqs. 3, 50) with unmodeled terms (Eq. 5)"
    if voltage:
        title = f"Plant of {robot.name} driven by the armature voltages of its DC motors (Eqs. 45, 50; Eq. 5)"
    b = ComponentBuilder(
        f"{robot_id}_plant_voltage" if voltage else f"{robot_id}_plant",
        title,
        "models/manipulator/plant.c.j2",
        robot.provenance,
    )
    for k, p in enumerate(params):
        if p.profile is None:  # time-varying parameters follow their profile (fixed at generation)
            unit = p.unit if p.unit in _KNOWN_UNITS else ""
            b.parameter(p.name, float(p.nominal), unit, p.description or p.name, member=f"par[{k}]")
    nominal = [float(p.nominal) for p in params]  # time-varying ones too (their profile overrides them)
    b.member("p", "par", max(len(params), 1), "named parameters", starts=nominal)
    for i in range(n):
        qu, vu, _au, _tu = _joint_units(robot, i)
        jn = robot.coordinates[i].name
        b.parameter(f"q0[{i + 1}]", 0.0, qu, f"initial position of joint {jn}")
        b.parameter(f"qd0[{i + 1}]", 0.0, vu, f"initial velocity of joint {jn}")
    b.parameter("solver_step", DEFAULT_SOLVER_STEP, "s", "largest RK4 step inside a communication step")
    b.parameter("h1_gain", 0.0, "", "gain of the unmodeled term H1[q'] added to the torque (Eq. 5)")
    b.parameter("h1_time_constant", 0.05, "s", "time constant of H1")
    b.parameter("h3_gain", 0.0, "", "share of the first-order actuator lag H3 (0 = ideal actuator, 1 = full lag)")
    b.parameter("h3_time_constant", 0.05, "s", "time constant of the actuator lag H3")
    for i in range(n):
        if voltage:
            b.input(f"V_a[{i + 1}]", "V", f"armature voltage of the motor of joint {robot.coordinates[i].name}")
        else:
            text = f"commanded joint torque/force u of joint {robot.coordinates[i].name}"
            b.input(f"tau[{i + 1}]", _joint_units(robot, i)[3], text)
    for label, unit_index, text in (
        ("q", 0, "position"),
        ("qd", 1, "velocity"),
        ("qdd", 2, "acceleration"),
        ("tau_applied", 3, "torque acting on the joint (after H1, H3)"),
    ):
        for i in range(n):
            unit = _joint_units(robot, i)[unit_index]
            b.output(f"{label}[{i + 1}]", unit, f"{text} of joint {robot.coordinates[i].name}")
    motors = []
    if voltage:
        for label, unit, text in (
            ("theta_m", "rad", "motor angle theta_m = q/r"),
            ("thetad_m", "rad/s", "motor velocity"),
            ("i_a", "A", "armature current (V_a - K_b thetad_m)/R"),
        ):
            for i in range(n):
                b.output(f"{label}[{i + 1}]", unit, f"{text} of joint {robot.coordinates[i].name}")
        for joint in robot_p.coordinates:
            a = joint.actuator
            motors.append({key: c_expr(sp.sympify(getattr(a, key)), names) for key in ("Km", "Kb", "R", "r")})
    b.member("x", "x", 4 * n, "state: q, qd, lag state x3, H1 state x1")
    checks = [
        {"name": joint.inertial.mass.name, "index": index[joint.inertial.mass]}
        for joint in robot_p.joints
        if joint.inertial.mass in index
    ]
    context = {
        "robot": robot_id,
        "n": n,
        "n_params": max(len(params), 1),
        "n_theta": len(model.theta_std),
        "n_geo": len(model.geometry_symbols),
        "varying": [_profile(k, p.name, p.profile) for k, p in enumerate(params) if p.profile is not None],
        "theta": [c_expr(sp.sympify(e), names) for e in model.theta_std_values],
        "theta_rate": [c_expr(sp.sympify(e), names) for e in model.theta_std_rates],
        "geo": [c_expr(s, names) for s in model.geometry_symbols],
        "J": [c_expr(sp.sympify(e), names) for e in model.J.diagonal()],
        "B": [c_expr(sp.sympify(e), names) for e in model.B_bar.diagonal()],
        "param_checks": checks,
        "voltage": voltage,
        "motors": motors,
    }
    extra = dynamics_files(robot_id, {k: models.parametrized_functions[k] for k in ("D", "h")})
    return b.build(context, runtime=("rt_linalg", "rt_ode"), extra_sources=extra, outputs_follow_inputs=False)


_KNOWN_UNITS = {"kg", "m", "kg.m2", "s", "N.m.s", "V.s/rad", "N.m/A", "Ohm", "1", "rad", "N.m", "N"}
