"""The master and slave FMUs of the 1-DOF teleoperator: ``teleop_master`` (Eq. 56), ``teleop_slave`` (Eq. 57).

M ẍ + B ẋ + K x = τ ± F_ext, integrated by RK4 with the inputs held over a communication step.
``feedthrough=True`` (``_ft``) makes the acceleration an output of the current state under the
current inputs, so the inertial couplings operator ↔ master and slave ↔ environment become algebraic
loops the co-simulation master solves (docs/teleoperator-fmus.md, "Inertial couplings").
"""

from __future__ import annotations

from .component import Component, ComponentBuilder

DEFAULT_SOLVER_STEP = 1e-3


def _body(side: str, feedthrough: bool = False) -> Component:
    m = side == "master"
    if not isinstance(feedthrough, bool):
        raise ValueError(f"feedthrough must be True or False, got {feedthrough!r}")
    s = "m" if m else "s"
    tau, ext = f"tau_{s}", "F_h" if m else "F_e"
    equation = (
        "M_m x_m'' + B_m x_m' + K_m x_m = tau_m + F_h   (Eq. 56)"
        if m
        else "M_s x_s'' + B_s x_s' + K_s x_s = tau_s - F_e   (Eq. 57)"
    )
    suffix = "_ft" if feedthrough else ""
    b = ComponentBuilder(
        f"teleop_{side}{suffix}",
        f"{side.capitalize()} robot of the 1-DOF teleoperator: {equation}"
        + (" (acceleration output with direct feedthrough)" if feedthrough else ""),
        "models/teleop/body.c.j2",
        f"{side}_component(feedthrough={feedthrough})",
    )
    b.parameter(f"M_{s}", 1.0 if m else 2.0, "kg", f"{side} mass M_{s} > 0", member="M")
    b.parameter(f"B_{s}", 2.0 if m else 5.0, "", f"{side} damping B_{s} >= 0 in N.s/m", member="B")
    b.parameter(f"K_{s}", 0.0, "", f"{side} stiffness K_{s} >= 0 in N/m", member="K")
    b.parameter("x0", 0.0, "m", f"initial position x_{s}(0)")
    b.parameter("v0", 0.0, "m/s", f"initial velocity v_{s}(0)")
    b.parameter("solver_step", DEFAULT_SOLVER_STEP, "s", "largest RK4 step inside a communication step")
    b.input(tau, "N", f"control force tau_{s}", member="tau")
    b.input(
        ext,
        "N",
        "force of the operator on the master F_h" if m else "force of the slave on the environment F_e",
        member="force",
    )
    b.output(f"x_{s}", "m", f"{side} position x_{s}", member="pos")
    b.output(f"v_{s}", "m/s", f"{side} velocity v_{s}", member="vel")
    b.output(
        f"a_{s}",
        "m/s2",
        f"{side} acceleration of the current state under the current inputs (direct feedthrough)"
        if feedthrough
        else f"{side} acceleration of the end state with the input held over the last step",
        depends_on=(tau, ext) if feedthrough else (),
        member="acc",
    )
    b.member("x", "x", 2, "position, velocity")
    context = {
        "equation": equation,
        "sign": "+" if m else "-",
        "tau": tau,
        "ext": ext,
        "s": s,
        "feedthrough": feedthrough,
    }
    return b.build(context, runtime=("rt_ode",), outputs_follow_inputs=feedthrough)


def master_component(feedthrough: bool = False) -> Component:
    """The master FMU ``teleop_master`` (Eq. 56): inputs ``tau_m``, ``F_h``; outputs ``x_m``, ``v_m``, ``a_m``.
    ``feedthrough=True``: ``teleop_master_ft``, whose a_m follows the inputs (module doc)."""
    return _body("master", feedthrough)


def slave_component(feedthrough: bool = False) -> Component:
    """The slave FMU ``teleop_slave`` (Eq. 57): inputs ``tau_s``, ``F_e``; outputs ``x_s``, ``v_s``, ``a_s``.
    ``feedthrough=True``: ``teleop_slave_ft``, whose a_s follows the inputs (module doc)."""
    return _body("slave", feedthrough)
