# The paper's two-link arm under the robust adaptive law with switching sigma and bounding signal (Eqs. 16-19:
# u = Y theta_hat - m^2 s - K_D s, m = k0 ||qd + v||, theta_hat' = -Gamma^-1 (Y's + sigma theta_hat)) tracking
# q_d = (0.5 sin t, 0.3 sin 2t), all three parts as FMUs; the estimates start at twice the arm's parameters
# (||theta_hat(0)|| near M_bound, so the switching sigma acts).  The system of the sweep
# examples/sweeps/sigma_tracking.yaml (K_D and k0).  Needs `make generate` first.
name: planar2_robust_sigma
description: >-
  The paper's two-link arm under the sigma-modification law (Eqs. 16-19) tracking q_d = (0.5 sin t, 0.3 sin 2t),
  the estimates starting at twice the arm's parameters. Claims: the switching sigma is that of Eq. 19 along the
  run; tracking error and estimates bounded (the run is stopped if a value diverges).
step: 0.001
stop_time: 5.0
algorithm: gauss-seidel
components:
  trajectory:
    fmu: ../../generated/planar2/fmi2/planar2_trajectory_sine.fmu
    parameters: {"amplitude[1]": 0.5, "amplitude[2]": 0.3, "omega[1]": 1.0, "omega[2]": 2.0,
                 "phase[1]": 0.0, "phase[2]": 0.0, "offset[1]": 0.0, "offset[2]": 0.0}
  controller:
    fmu: ../../generated/planar2/fmi2/planar2_robust_sigma.fmu
    parameters: {"theta_hat0[1]": 0.5, "theta_hat0[2]": 2.0, "theta_hat0[3]": 0.5, "theta_hat0[4]": 1.0,
                 "theta_hat0[5]": 0.166666, "theta_hat0[6]": 0.166666, "theta_hat0[7]": 9.81,
                 "theta_hat0[8]": 19.62, "theta_hat0[9]": 9.81, sigma0: 0.1, k0: 0.1}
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
         "controller.sigma", "controller.m", "controller.theta_hat[1]", "controller.theta_hat[2]",
         "controller.theta_hat[3]", "controller.theta_hat[4]", "controller.theta_hat[5]", "controller.theta_hat[6]",
         "controller.theta_hat[7]", "controller.theta_hat[8]", "controller.theta_hat[9]"]
