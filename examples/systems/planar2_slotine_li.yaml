# The paper's two-link arm under Slotine-Li adaptive control (Eqs. 13-14) tracking
# q_d = (0.5 sin t, 0.3 sin 2t), all three parts as FMUs.  Needs `make generate` first.
name: planar2_slotine_li
description: >-
  The paper's two-link arm under Slotine-Li adaptive control (Eqs. 13-15) tracking q_d = (0.5 sin t, 0.3 sin
  2t). Claims: V(T) - V(0) = -integral of s'K_D s (Eq. 15), estimates inside the ball of V(0).
step: 0.001
stop_time: 5.0
algorithm: gauss-seidel
components:
  trajectory:
    fmu: ../../generated/planar2/fmi2/planar2_trajectory_sine.fmu
    parameters: {"amplitude[1]": 0.5, "amplitude[2]": 0.3, "omega[1]": 1.0, "omega[2]": 2.0,
                 "phase[1]": 0.0, "phase[2]": 0.0, "offset[1]": 0.0, "offset[2]": 0.0}
  controller:
    fmu: ../../generated/planar2/fmi2/planar2_slotine_li.fmu
  plant:
    fmu: ../../generated/planar2/fmi2/planar2_plant.fmu
    parameters: {"q0[1]": 0.2, "q0[2]": -0.1}
connections:
  - ["trajectory.q_d[1]", "controller.q_d[1]"]
  - ["trajectory.q_d[2]", "controller.q_d[2]"]
  - ["trajectory.qd_d[1]", "controller.qd_d[1]"]
  - ["trajectory.qd_d[2]", "controller.qd_d[2]"]
  - ["trajectory.qdd_d[1]", "controller.qdd_d[1]"]
  - ["trajectory.qdd_d[2]", "controller.qdd_d[2]"]
  - ["plant.q[1]", "controller.q[1]"]
  - ["plant.q[2]", "controller.q[2]"]
  - ["plant.qd[1]", "controller.qd[1]"]
  - ["plant.qd[2]", "controller.qd[2]"]
  - ["controller.tau[1]", "plant.tau[1]"]
  - ["controller.tau[2]", "plant.tau[2]"]
record: ["controller.e[1]", "controller.e[2]", "controller.s[1]", "controller.s[2]", "controller.V",
         "controller.theta_hat[1]", "controller.theta_hat[2]", "controller.theta_hat[3]", "controller.theta_hat[4]",
         "controller.theta_hat[5]", "controller.theta_hat[6]", "controller.theta_hat[7]", "controller.theta_hat[8]",
         "controller.theta_hat[9]", "controller.theta_star[1]", "controller.theta_star[2]", "controller.theta_star[3]",
         "controller.theta_star[4]", "controller.theta_star[5]", "controller.theta_star[6]", "controller.theta_star[7]",
         "controller.theta_star[8]", "controller.theta_star[9]"]
