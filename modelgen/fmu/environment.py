"""The environment FMU ``teleop_environment_<kind>[_contact]`` of the 1-DOF teleoperator (Eqs. 61, 73–75, 83).

F_e = M_e ẍ_s + B_e ẋ_s + K_e (x_s − x_wall) from the slave's state (direct feedthrough), with
constant, jumping (Eqs. 73–75) or smoothly varying (Eq. 83) coefficients, optionally a unilateral
wall (``contact``).  Details: docs/teleoperator-fmus.md.
"""

from __future__ import annotations

import math

from .component import Component, ComponentBuilder
from .operator import count

ENVIRONMENTS = ("constant", "jumping", "smooth")


def environment_component(kind: str = "constant", jumps: int = 2, contact: bool = False) -> Component:
    """The environment FMU ``teleop_environment_<kind>`` (``_contact`` appended with ``contact=True``).

    ``jumps`` (≥ 1) is the number of switching times of ``kind="jumping"`` (jumps + 1 parameter values).
    """
    if kind not in ENVIRONMENTS:
        raise ValueError(f"environment kind must be one of {', '.join(ENVIRONMENTS)}, got {kind!r}")
    if not isinstance(contact, bool):
        raise ValueError(f"contact must be True or False, got {contact!r}")
    J = count("jumps", jumps, 1) if kind == "jumping" else 0
    text = {
        "constant": "constant M_e, B_e, K_e",
        "jumping": f"jumping B_e, K_e ({J} switching times, Eqs. 73-75)",
        "smooth": "smoothly time-varying M_e, B_e, K_e (Eq. 83)",
    }[kind]
    force_text = "M_e a_s + " + ("(dM_e + B_e) v_s" if kind == "smooth" else "B_e v_s") + " + K_e (x_s - x_wall)"
    args = [repr(kind)] + ([f"jumps={J}"] if kind == "jumping" else []) + (["contact=True"] if contact else [])
    b = ComponentBuilder(
        f"teleop_environment_{kind}" + ("_contact" if contact else ""),
        f"Slave environment of the 1-DOF teleoperator (Eq. 61): {text}" + (", unilateral wall" if contact else ""),
        "models/teleop/environment.c.j2",
        f"environment_component({', '.join(args)})",
    )
    b.parameter("M0", 0.5, "kg", "environment mass" + (" M_e" if kind != "smooth" else " offset M0"))
    if kind == "constant":
        b.parameter("B0", 20.0, "", "environment damping B_e >= 0 in N.s/m")
        b.parameter("K0", 1000.0, "", "environment stiffness K_e >= 0 in N/m")
    elif kind == "jumping":
        b.parameters("t_k", [float(k + 1) for k in range(J)], "s", lambda k: f"switching time {k + 1}")
        b.parameters(
            "B_k", [10.0 * (i + 1) for i in range(J + 1)], "", lambda i: f"damping B_{i + 1} >= 0 in N.s/m (Eq. 73)"
        )
        b.parameters(
            "K_k", [500.0 * (i + 1) for i in range(J + 1)], "", lambda i: f"stiffness K_{i + 1} >= 0 in N/m (Eq. 74)"
        )
    else:
        b.parameter("M1", 0.2, "kg", "amplitude M1 of M_e (|M1| <= M0)")
        b.parameter("omega_M", 2.0 * math.pi, "rad/s", "angular frequency of M_e")
        b.parameter("B0", 20.0, "", "offset of B_e in N.s/m")
        b.parameter("B1", 5.0, "", "amplitude of B_e in N.s/m (|B1| <= B0)")
        b.parameter("omega_B", math.pi, "rad/s", "angular frequency of B_e")
        b.parameter("K0", 1000.0, "", "offset of K_e in N/m")
        b.parameter("K1", 300.0, "", "amplitude of K_e in N/m (|K1| <= K0)")
        b.parameter("omega_K", 3.0 * math.pi, "rad/s", "angular frequency of K_e")
    b.parameter("x_wall", 0.0, "m", "rest position of the environment (wall)")
    b.input("x_s", "m", "slave position")
    b.input("v_s", "m/s", "slave velocity")
    b.input("a_s", "m/s2", "slave acceleration")
    b.output(
        "F_e",
        "N",
        f"force on the environment {force_text}" + (", zero out of contact" if contact else ""),
        depends_on=("x_s", "v_s", "a_s"),
    )
    b.output("M_e", "kg", "current environment mass")
    b.output("dM_e", "", "current rate of the environment mass in kg/s")
    b.output("B_e", "", "current environment damping in N.s/m")
    b.output("K_e", "", "current environment stiffness in N/m")
    if kind == "jumping":
        b.output("active", "1", "index i of the active parameter set (f_i(t) = 1)")
    if contact:
        b.output("in_contact", "1", "1 while x_s > x_wall, else 0", depends_on=("x_s",))
    context = {"kind": kind, "kind_text": text, "contact": contact, "n_jumps": J, "force_text": force_text}
    return b.build(context, stop_time=float(J + 1) if kind == "jumping" else 2.0)
