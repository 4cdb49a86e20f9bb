"""Controller FMUs of the paper for a robot: ``<robot>_<law>`` (Eqs. 13–19, 27–32, 41–44, 47, 51–55).

One model template per law (``templates/models/manipulator/<law>.c.j2``) on a shared base
(``controller.c.j2``: signals, the controller's nominal model, monitoring, adaptation).  The laws,
the conventions (ERRATA: e = q − q_d, v = q̇_d − Λe, s = q̇ − v, Γ⁻¹ in the update with
V = ½(sᵀDs + θ̃ᵀΓθ̃)) and the discrete-time rule are in docs/manipulator-fmus.md; the Python
references the tests compare with are ``tests/reference/control_laws.py``.
"""

from __future__ import annotations

import sympy as sp

from ..emit.c_expr import c_expr
from ..emit.model_functions import dynamics_files
from .component import Component, ComponentBuilder
from .plant import _joint_units
from .robot_models import RobotModels

LAWS = ("pd", "pd_gravity", "inverse_dynamics", "slotine_li", "robust_sigma", "robust_unmodeled")
STRUCTURES = ("eq27", "eq41", "eq44")
TITLES = {
    "pd": "independent-joint PD control (Eqs. 47, 51)",
    "pd_gravity": "PD control with gravity compensation (Eq. 52)",
    "inverse_dynamics": "inverse dynamics control (Eqs. 54-55)",
    "slotine_li": "Slotine-Li adaptive control (Eqs. 13-14)",
    "robust_sigma": "robust adaptive control with switching sigma and bounding signal (Eqs. 16-19)",
    "robust_unmodeled": "robust adaptive control for unmodeled dynamics (Eqs. 27-32, 41-44)",
}
ADAPTIVE = ("slotine_li", "robust_sigma", "robust_unmodeled")
#: The model functions each law calls (from <robot>_dynamics.c).
FUNCTIONS = {"pd": ("D",), "pd_gravity": ("D", "phi"), "inverse_dynamics": ("D", "h")}
_MONITOR = "Lambda of the monitored s = de/dt + Lambda e (Eq. 7; not part of this law)"


_POSITIVE, _NONNEGATIVE = "must be positive", "must be >= 0"


def _per_joint(law: str, structure: str) -> list[tuple[str, float, str, str]]:
    """The per-joint gains of ``law``: (name, start, description, what ``check`` requires: "" for a gain
    the law does not use)."""
    pd = [
        ("Lambda", 5.0, _MONITOR, ""),
        ("Kp", 100.0, "proportional gain", f"Kp {_POSITIVE} (Eqs. 47-49)"),
        ("Kd", 20.0, "derivative gain", f"Kd {_NONNEGATIVE} (Eqs. 47-49)"),
    ]
    gains = {
        "pd": pd,
        "pd_gravity": pd,
        "inverse_dynamics": [
            ("Lambda", 5.0, _MONITOR, ""),
            ("chi0", 100.0, "position gain chi0 (Eq. 55)", f"chi0 {_POSITIVE} (Eq. 55)"),
            ("chi1", 20.0, "velocity gain chi1", f"chi1 {_NONNEGATIVE} (Eq. 55)"),
        ],
        "slotine_li": [
            ("Lambda", 5.0, "Lambda of s = de/dt + Lambda e (Eq. 6)", f"Lambda {_POSITIVE} (Eq. 6)"),
            ("KD", 10.0, "K_D (Eq. 13)", f"KD {_POSITIVE} (Eq. 13)"),
        ],
        "robust_sigma": [
            ("Lambda", 5.0, "Lambda (Eq. 6)", f"Lambda {_POSITIVE} (Eq. 6)"),
            ("KD", 10.0, "K_D (Eq. 16)", f"KD {_POSITIVE} (Eq. 16)"),
        ],
        "robust_unmodeled": [
            ("Lambda", 5.0, "Lambda (Eq. 6)", f"Lambda {_POSITIVE} (Eq. 6)"),
            ("KD", 10.0, "K_D (Eq. 27)", f"KD {_POSITIVE} (Eq. 27)"),
        ],
    }[law]
    if law == "robust_unmodeled":  # eq27 uses phi_3 only (phi_1,2 = m s); eq44 has no deltas (sign)
        eq = "(Eq. 44)" if structure == "eq44" else "(Eqs. 30/41)"
        for j in (1, 2, 3) if structure != "eq27" else (3,):
            gains.append((f"lambda{j}", 0.5, f"lambda_{j}i of Eqs. (30)/(41)", f"lambda{j} {_POSITIVE} {eq}"))
            if structure != "eq44":
                gains.append((f"delta{j}", 0.01, f"delta_{j}i of Eqs. (30)/(41)", f"delta{j} {_NONNEGATIVE} {eq}"))
    return gains


def controller_component(models: RobotModels, law: str, structure: str = "eq27") -> Component:
    """The :class:`Component` of controller ``law`` for a robot, from its derived models."""
    if law not in LAWS:
        raise ValueError(f"law must be one of {', '.join(LAWS)}")
    if structure not in STRUCTURES:
        raise ValueError(f"structure must be one of {', '.join(STRUCTURES)}")
    robot, model = models.robot, models.parametrized
    robot_p = model.robot
    lumped = models.model if robot.regressor == "lumped" else model
    if lumped.geometry_symbols != model.geometry_symbols:  # parametrize() names inertial numbers only
        raise ValueError(f"{robot.name}: the lumped and the parametrized model disagree on the geometry")
    n = model.n
    params = list(robot_p.parameters.values())
    index = {p.symbol: k for k, p in enumerate(params)}
    names = {s: f"p[{k}]" for s, k in index.items()}
    theta_def = list(lumped.theta_definition)
    values = {k: sp.Float(v) for k, v in robot_p.nominal_values(0.0).items()}
    theta_nominal = [float(sp.sympify(e).xreplace(values)) for e in theta_def]
    r = len(theta_def)
    adaptive = law in ADAPTIVE
    sigma = law == "robust_sigma" or (law == "robust_unmodeled" and structure != "eq44")
    m_bound = 2.0 * float(sp.sqrt(sum(t**2 for t in theta_nominal)))
    robot_id = robot.name
    suffix = law if law != "robust_unmodeled" else f"{law}_{structure}"
    template = f"models/manipulator/{law}.c.j2"
    b = ComponentBuilder(
        f"{robot_id}_{suffix}", f"{TITLES[law]} for {robot.name}", template, robot.provenance, TITLES[law]
    )
    for k, p in enumerate(params):
        if p.profile is None:
            b.parameter(p.name, float(p.nominal), "", f"controller's model: {p.description or p.name}", f"par[{k}]")
    nominal = [float(p.nominal) for p in params]  # time-varying ones too (not exposed)
    b.member("p", "par", max(len(params), 1), "the controller's copy of the named parameters", starts=nominal)
    gain_checks = []
    for name, start, text, required in _per_joint(law, structure):
        b.parameters(name, [start] * n, "", lambda i, text=text: f"{text}, joint {i + 1}")
        if required:
            gain_checks.append({"name": name, "strict": _POSITIVE in required, "what": required})
    if adaptive:
        b.parameters("Gamma", [1.0] * r, "", lambda k: f"adaptation weight Gamma_{k + 1} (rate -Y^T s / Gamma)")
        b.parameters("theta_hat0", theta_nominal, "", lambda k: f"initial estimate of theta_{k + 1} = {theta_def[k]}")
        b.parameter("solver_step", 1e-3, "s", "largest RK4 step for the adaptation states")
    if sigma:
        b.parameter("sigma0", 0.1, "", "sigma_0 of the switching sigma (Eq. 19)")
        b.parameter("M_bound", m_bound, "", "M, bound on ||theta*|| (Eq. 19)")
    if law == "robust_sigma":
        b.parameter("k0", 0.1, "", "k_0 of the bounding signal m = k0 ||qd + v|| (Eq. 17)")
    if law == "robust_unmodeled":
        b.parameter("k10", 0.1, "", "k_10 of m1 = k10 sqrt(n) ||qd|| (Eq. 28)")
        b.parameter("k20", 0.1, "", "k_20 of m2 = k20 sqrt(n) (Eq. 28)")
    for label, unit_index, text in (
        ("q_d", 0, "desired position"),
        ("qd_d", 1, "desired velocity"),
        ("qdd_d", 2, "desired acceleration"),
        ("q", 0, "measured position"),
        ("qd", 1, "measured velocity"),
    ):
        for i in range(n):
            b.input(f"{label}[{i + 1}]", _joint_units(robot, i)[unit_index], f"{text}, joint {i + 1}")
    inputs = b.inputs
    for i in range(n):
        b.output(f"tau[{i + 1}]", _joint_units(robot, i)[3], f"joint torque u_{i + 1}", depends_on=inputs)
    for label, unit_index, text in (("e", 0, "tracking error e = q - q_d"), ("s", 1, "s = de/dt + Lambda e (Eq. 7)")):
        for i in range(n):
            unit = _joint_units(robot, i)[unit_index]
            b.output(f"{label}[{i + 1}]", unit, f"{text}, joint {i + 1}", depends_on=inputs)
    if adaptive:
        for k in range(r):
            b.output(f"theta_hat[{k + 1}]", "", f"estimate of theta_{k + 1} = {theta_def[k]}", group="x")
        for k in range(r):
            b.output(
                f"theta_star[{k + 1}]",
                "",
                f"theta*_{k + 1} = {theta_def[k]} of the controller's model parameters (the reference of V, Eq. 15)",
            )
        b.member("x", "carry", r, "what rounding took from theta_hat (compensated sums, rt_rk4)")
    b.output("V", "", "Lyapunov value (Eqs. 15, 21)", depends_on=inputs)
    b.output("sigma", "", "switching sigma (Eq. 19)")
    b.output(
        "m",
        "",
        "bounding signal m (Eq. 17) or m3 (Eq. 28)",
        depends_on=inputs if law == "robust_sigma" else (),
    )
    if law == "robust_unmodeled":
        b.member("x", "m3", comment="sup of |u_i| over the past communication points (Eq. 28)")
    context = {
        "gain_checks": gain_checks,
        "robot": robot_id,
        "n": n,
        "law": law,
        "structure": structure,
        "adaptive": adaptive,
        "sigma": sigma,
        "n_params": max(len(params), 1),
        "n_theta_std": len(model.theta_std),
        "n_theta": r,
        "n_geo": len(lumped.geometry_symbols),
        "theta_std": [c_expr(sp.sympify(e), names) for e in model.theta_std_values],
        "theta": [c_expr(sp.sympify(e), names) for e in theta_def],
        "geo": [c_expr(s, names) for s in lumped.geometry_symbols],
        "J": [c_expr(sp.sympify(e), names) for e in model.J.diagonal()],
        "B": [c_expr(sp.sympify(e), names) for e in model.B_bar.diagonal()],
    }
    # D, C, phi from the standard-parameter model; Y from the robot's own parametrization.
    available = {
        **models.parametrized_functions,
        "Y": (models.functions if lumped is not model else models.parametrized_functions)["Y"],
    }
    dynamics = dynamics_files(robot_id, {k: available[k] for k in FUNCTIONS.get(law, ("D", "Y"))})
    runtime = ("rt_adaptive", "rt_ode") if adaptive else ()
    return b.build(
        context,
        runtime=runtime,
        extra_sources=dynamics,
        update_reads_outputs=law == "robust_unmodeled",
        precision_generic=True,
    )
