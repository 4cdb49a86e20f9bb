"""Controller FMUs of the paper for a robot: ``<robot>_<law>``.

Laws (``law``):

``pd``                u = K_p (q_d − q) − K_d q̇                      (Eqs. 47, 51)
``pd_gravity``        u = K_p (q_d − q) − K_d q̇ + φ̂(q)              (Eq. 52)
``inverse_dynamics``  u = M̂(q) a + ĥ(q, q̇), a = q̈_d − χ1 ė − χ0 e    (Eqs. 54–55)
``slotine_li``        u = Y θ̂ − K_D s,  θ̂̇ = −Γ⁻¹ Yᵀ s                 (Eqs. 13–14)
``robust_sigma``      u = Y θ̂ − m² s − K_D s, m = k0‖q̇ + v‖,
                      θ̂̇ = −Γ⁻¹(Yᵀ s + σ(θ̂) θ̂), switching σ        (Eqs. 16–19)
``robust_unmodeled``  u = Y θ̂ − Σ_j m_j φ_j − K_D s, m1 = k10√n‖q̇‖, m2 = k20√n,
                      m3 = ‖u_t‖∞, φ_j by ``structure``: ``eq27`` (φ1,2 = m s,
                      φ3 of Eq. 30), ``eq41`` (saturations of Eq. 41),
                      ``eq44`` (the variable-structure limit, δ → 0)      (Eqs. 27–32, 41–44)

Conventions (ERRATA): e = q − q_d, v = q̇_d − Λe, s = q̇ − v, Γ⁻¹ in the
update law with V = ½(sᵀDs + θ̃ᵀΓθ̃).  Gains are diagonal (per joint / per
parameter).  The controller's model of the robot (φ̂, M̂, ĥ, and the
reference θ for V) comes from its own copy of the robot's named parameters.
m3 is the supremum of |u_k| over the past communication points (strictly
causal, so no algebraic loop).
"""

from __future__ import annotations

import sympy as sp

from ..emit.model_functions import c_expr
from ..package import environment
from .component import Component, Field, Variable
from .plant import _joint_units, dynamics_sources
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


def controller_component(models: RobotModels, law: str, structure: str = "eq27") -> Component:
    """The :class:`Component` of controller ``law`` for a robot, from its derived models."""
    if law not in LAWS:
        raise ValueError(f"law must be one of {', '.join(LAWS)}")
    if structure not in STRUCTURES:
        raise ValueError(f"structure must be one of {', '.join(STRUCTURES)}")
    robot, model = models.robot, models.parametrized
    robot_p = model.robot
    lumped = models.model if robot.regressor == "lumped" else model
    n = model.n
    params = list(robot_p.parameters.values())
    index = {p.symbol: k for k, p in enumerate(params)}
    names = {s: f"p[{k}]" for s, k in index.items()}
    theta_def = list(lumped.theta_definition)
    values = robot_p.nominal_values(0.0)
    theta_nominal = [
        repr(float(sp.sympify(e).xreplace({k: sp.Float(v) for k, v in values.items()}))) for e in theta_def
    ]
    r = len(theta_def)
    adaptive = law in ADAPTIVE
    sigma = law == "robust_sigma" or (law == "robust_unmodeled" and structure != "eq44")
    m_bound = 2.0 * float(sp.sqrt(sum(float(t) ** 2 for t in theta_nominal)))
    doc = [TITLES[law] + ":"]
    doc += [line.strip() for line in __doc__.split("\n\n")[1].splitlines() if line.startswith(f"``{law}``")]
    robot_id = robot.name
    suffix = law if law != "robust_unmodeled" else f"{law}_{structure}"
    model_id = f"{robot_id}_{suffix}"
    model_c = (
        environment()
        .get_template("fmu/controller_model.c.j2")
        .render(
            model_identifier=model_id,
            title=TITLES[law],
            robot=robot_id,
            n=n,
            source=robot.source,
            law_doc=[TITLES[law]],
            law=law,
            structure=structure,
            adaptive=adaptive,
            sigma=sigma,
            n_params=max(len(params), 1),
            n_theta_std=len(model.theta_std),
            n_theta=r,
            n_geo=len(lumped.geometry_symbols),
            params=[{"name": p.name, "start": repr(float(p.nominal))} for p in params],
            theta_nominal=theta_nominal,
            theta_std=[c_expr(sp.sympify(e), names) for e in model.theta_std_values],
            theta=[c_expr(sp.sympify(e), names) for e in theta_def],
            geo=[c_expr(s, names) for s in lumped.geometry_symbols],
            J=[c_expr(sp.sympify(e), names) for e in model.J.diagonal()],
            B=[c_expr(sp.sympify(e), names) for e in model.B_bar.diagonal()],
            m_bound=repr(m_bound),
        )
    )
    # D, C, phi from the standard-parameter model; Y from the robot's own parametrization.
    fn_std = models.parametrized_functions
    fn_reg = models.functions if lumped is not model else fn_std
    needed = {"pd": ("D", "phi"), "pd_gravity": ("D", "phi"), "inverse_dynamics": ("D", "h")}.get(law, ("D", "Y"))
    available = {"D": fn_std["D"], "h": fn_std["h"], "phi": fn_std["phi"], "Y": fn_reg["Y"]}
    header, dynamics_c = dynamics_sources(robot_id, {k: available[k] for k in needed})

    v: list[Variable] = [Variable("time", "time", "independent", "continuous", unit="s", description="time")]

    def par(name: str, field: str, start: float, description: str, unit: str = "") -> None:
        v.append(
            Variable(
                name, field, "parameter", "fixed", start=start, initial="exact", unit=unit, description=description
            )
        )

    for k, p in enumerate(params):
        if p.profile is None:
            par(p.name, f"par[{k}]", float(p.nominal), f"controller's model: {p.description or p.name}")
    per_joint = {
        "pd": [("Kp", 100.0, "proportional gain"), ("Kd", 20.0, "derivative gain")],
        "pd_gravity": [("Kp", 100.0, "proportional gain"), ("Kd", 20.0, "derivative gain")],
        "inverse_dynamics": [("chi0", 100.0, "position gain chi0 (Eq. 55)"), ("chi1", 20.0, "velocity gain chi1")],
        "slotine_li": [("Lambda", 5.0, "Lambda of s = de/dt + Lambda e (Eq. 6)"), ("KD", 10.0, "K_D (Eq. 13)")],
        "robust_sigma": [("Lambda", 5.0, "Lambda (Eq. 6)"), ("KD", 10.0, "K_D (Eq. 16)")],
        "robust_unmodeled": [("Lambda", 5.0, "Lambda (Eq. 6)"), ("KD", 10.0, "K_D (Eq. 27)")],
    }[law]
    if law == "robust_unmodeled":
        for j in (1, 2, 3):
            per_joint.append((f"lambda{j}", 0.5, f"lambda_{j}i of Eqs. (30)/(41)"))
            if structure != "eq44":
                per_joint.append((f"delta{j}", 0.01, f"delta_{j}i of Eqs. (30)/(41)"))
    for name, start, text in per_joint:
        for i in range(n):
            par(f"{name}[{i + 1}]", f"{name}[{i}]", start, f"{text}, joint {i + 1}")
    if adaptive:
        for k in range(r):
            par(f"Gamma[{k + 1}]", f"Gamma[{k}]", 1.0, f"adaptation weight Gamma_{k + 1} (rate -Y^T s / Gamma)")
        for k in range(r):
            par(
                f"theta_hat0[{k + 1}]",
                f"theta_hat0[{k}]",
                float(theta_nominal[k]),
                f"initial estimate of theta_{k + 1} = {theta_def[k]}",
            )
        par("solver_step", "solver_step", 1e-3, "largest RK4 step for the adaptation states", "s")
    if sigma:
        par("sigma0", "sigma0", 0.1, "sigma_0 of the switching sigma (Eq. 19)")
        par("M_bound", "M_bound", m_bound, "M, bound on ||theta*|| (Eq. 19)")
    if law == "robust_sigma":
        par("k0", "k0", 0.1, "k_0 of the bounding signal m = k0 ||qd + v|| (Eq. 17)")
    if law == "robust_unmodeled":
        par("k10", "k10", 0.1, "k_10 of m1 = k10 sqrt(n) ||qd|| (Eq. 28)")
        par("k20", "k20", 0.1, "k_20 of m2 = k20 sqrt(n) (Eq. 28)")
    inputs = []
    for label, unit_index, text in (
        ("q_d", 0, "desired position"),
        ("qd_d", 1, "desired velocity"),
        ("qdd_d", 2, "desired acceleration"),
        ("q", 0, "measured position"),
        ("qd", 1, "measured velocity"),
    ):
        for i in range(n):
            name = f"{label}[{i + 1}]"
            inputs.append(name)
            v.append(
                Variable(
                    name,
                    f"{label}[{i}]",
                    "input",
                    "continuous",
                    start=0.0,
                    unit=_joint_units(robot, i)[unit_index],
                    description=f"{text}, joint {i + 1}",
                )
            )
    for i in range(n):
        v.append(
            Variable(
                f"tau[{i + 1}]",
                f"tau[{i}]",
                "output",
                "continuous",
                unit=_joint_units(robot, i)[3],
                description=f"joint torque u_{i + 1}",
                depends_on=tuple(inputs),
            )
        )
    for label, text in (("e", "tracking error e = q - q_d"), ("s", "s = de/dt + Lambda e (Eq. 7)")):
        for i in range(n):
            v.append(
                Variable(
                    f"{label}[{i + 1}]",
                    f"{label}[{i}]",
                    "output",
                    "continuous",
                    description=f"{text}, joint {i + 1}",
                    depends_on=tuple(inputs),
                )
            )
    if adaptive:
        for k in range(r):
            v.append(
                Variable(
                    f"theta_hat[{k + 1}]",
                    f"theta_hat[{k}]",
                    "output",
                    "continuous",
                    description=f"estimate of theta_{k + 1} = {theta_def[k]}",
                )
            )
    v.append(
        Variable("V", "V", "output", "continuous", description="Lyapunov value (Eqs. 15, 21)", depends_on=tuple(inputs))
    )
    v.append(Variable("sigma", "sigma", "output", "continuous", description="switching sigma (Eq. 19)"))
    v.append(
        Variable(
            "m",
            "m",
            "output",
            "continuous",
            description="bounding signal m (Eq. 17) or m3 (Eq. 28)",
            depends_on=tuple(inputs) if law == "robust_sigma" else (),
        )
    )
    fields = [Field("time"), Field("par", max(len(params), 1))]
    fields += [
        Field(name, n)
        for name in (
            "Kp",
            "Kd",
            "chi0",
            "chi1",
            "Lambda",
            "KD",
            "lambda1",
            "lambda2",
            "lambda3",
            "delta1",
            "delta2",
            "delta3",
        )
    ]
    fields += [Field("Gamma", r), Field("theta_hat0", r), Field("theta_hat", r, "adaptation state")]
    fields += [Field(name) for name in ("solver_step", "sigma0", "M_bound", "k0", "k10", "k20", "m3")]
    fields += [Field(name, n) for name in ("q_d", "qd_d", "qdd_d", "q", "qd", "tau", "e", "s")]
    fields += [Field("V"), Field("sigma"), Field("m")]
    return Component(
        model_identifier=model_id,
        description=f"{TITLES[law]} for {robot.name}",
        variables=v,
        fields=fields,
        model_source=model_c,
        extra_sources={f"{robot_id}_dynamics.c": dynamics_c, f"{robot_id}_dynamics.h": header},
        source=robot.source,
    )
