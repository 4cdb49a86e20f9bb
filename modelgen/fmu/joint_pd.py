"""The independent-joint PD controller on motor angles of a DC-motor-driven robot: ``<robot>_pd_motor`` (Eq. 47).

    V_ak = K_pk (θ_dk − θ_mk) − K_dk θ̇_mk                                                   (Eq. 47)

Inputs ``theta_d[k]`` (the motor-angle set point θ_d = q_d / r), ``theta_m[k]``, ``thetad_m[k]`` (the motor
angle and velocity, outputs of ``<robot>_plant_voltage``); outputs ``V_a[k]`` and the error ``e[k]`` =
θ_dk − θ_mk (the ERRATA's convention for Eq. 49).  Each joint closes the SISO loop of Eq. (45),
J_eff θ̈_m + B_eff θ̇_m = K̄ V_a − r d̄, with characteristic polynomial Ω(s) = J_eff s² + (B_eff + K̄ K_d) s + K̄ K_p
(Eq. 48).

The default gains place the roots of Ω at −ω_n (double, critically damped, ω_n = ``DEFAULT_BANDWIDTH``) for the
robot at q = 0: K_p = J_eff ω_n² / K̄, K_d = max(0, 2 J_eff ω_n − B_eff) / K̄ with J_eff = J_m + r² d_kk(0),
B_eff = B_m + K_b K_m / R, K̄ = K_m / R.
"""

from __future__ import annotations

import numpy as np

from ..evaluation.linearize import MOTOR_KEYS, motors
from ..evaluation.numeric import NumericModel, numeric
from .component import Component, ComponentBuilder
from .robot_models import RobotModels

#: ω_n [rad/s] of the default gains (both roots of Eq. 48 at −ω_n at q = 0)
DEFAULT_BANDWIDTH = 20.0


def default_gains(
    models: RobotModels, bandwidth: float = DEFAULT_BANDWIDTH, num: NumericModel | None = None
) -> tuple[np.ndarray, np.ndarray]:
    """(K_p, K_d) per joint placing both roots of Ω_k(s) (Eq. 48) at −``bandwidth`` for the robot at q = 0
    (``num``: the robot's numeric model, if built already)."""
    num = num if num is not None else numeric(models.model)
    d = np.diag(num.D(np.zeros(models.robot.dof)))
    kp, kd = [], []
    for k, m in enumerate(motors(models.model, num)):
        Jm, Bm, Kb, Km, R, r = (m[key] for key in MOTOR_KEYS)
        J_eff, B_eff, K_bar = Jm + r**2 * d[k], Bm + Kb * Km / R, Km / R
        kp.append(J_eff * bandwidth**2 / K_bar)
        kd.append(max(0.0, 2.0 * J_eff * bandwidth - B_eff) / K_bar)
    return np.array(kp), np.array(kd)


def joint_pd_component(models: RobotModels, num: NumericModel | None = None) -> Component:
    """The :class:`Component` ``<robot>_pd_motor`` of a robot with a DC motor on every joint (``num``: its numeric
    model, if built already)."""
    robot = models.robot
    if not robot.has_actuators:
        raise ValueError(f"{robot.name}: the motor-angle PD needs a DC motor (actuator) on every joint")
    n = robot.dof
    b = ComponentBuilder(
        f"{robot.name}_pd_motor",
        f"Independent-joint PD control on the motor angles of {robot.name} (Eq. 47)",
        "models/manipulator/pd_motor.c.j2",
        robot.provenance,
        "independent-joint PD control on motor angles (Eq. 47)",
    )
    kp, kd = default_gains(models, num=num)
    joint = [j.name for j in robot.coordinates]
    b.parameters("Kp", kp.tolist(), "V/rad", lambda k: f"proportional gain K_p of joint {joint[k]} (Eq. 47)")
    b.parameters("Kd", kd.tolist(), "V.s/rad", lambda k: f"derivative gain K_d of joint {joint[k]} (Eq. 47)")
    for label, unit, text in (
        ("theta_d", "rad", "motor-angle set point theta_d = q_d / r"),
        ("theta_m", "rad", "motor angle"),
        ("thetad_m", "rad/s", "motor velocity"),
    ):
        for k in range(n):
            b.input(f"{label}[{k + 1}]", unit, f"{text}, joint {robot.coordinates[k].name}")
    inputs = b.inputs
    for k in range(n):
        b.output(f"V_a[{k + 1}]", "V", f"armature voltage, joint {robot.coordinates[k].name}", depends_on=inputs)
    for k in range(n):
        deps = (f"theta_d[{k + 1}]", f"theta_m[{k + 1}]")
        b.output(f"e[{k + 1}]", "rad", f"error theta_d - theta_m, joint {robot.coordinates[k].name}", depends_on=deps)
    return b.build({"n": n}, precision_generic=True)
