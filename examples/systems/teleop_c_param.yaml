# Scenario (c), Design I for parametrizable variations (Eqs. 95-101, Theorem 6), no disturbance: the
# environment (the smooth-environment FMU's defaults) is exactly theta(t) = Y_0(t) theta_0 with the controller's
# frequencies, theta_0 = [M_s + M0, M1, B_s + B0, B1, K_s + K0, K1] = [2.5, 0.2, 25, 5, 1000, 300] unknown
# (estimates start at half, the defaults), psi_0 = M1 = 0.2.  theta0_ref / psi0_ref are the true values (the
# controller's defaults), used for V of Eq. (99) only.
# Claim: V non-increasing (dV/dt = -(B + K_D) s^2), all signals bounded, e and v_s - v_m -> 0.
# The accelerations couple master, slave controller, slave and environment (a_m -> tau_s -> a_s -> F_e -> a_m):
# teleop_slave_ft outputs the acceleration of the current state under the current inputs (direct feedthrough)
# and the master solves that algebraic loop at every communication point (Newton, loop_iterations; at most 5
# updates per step measured), so the environment has its realistic mass (M0 = 0.5 kg, the FMU default and the
# controllers' nominal value; the explicit coupling of teleop_slave, per-step gain (M_e/M_h)(theta_hat_1/M_s),
# forced 0.05 kg).
# Measured (tests/test_scenario_c.py): V(0) = 5.4e-3 -> V(20 s) = 2.7e-5, its 1 s window maxima never
# rise; max |v_s - v_m| 3.8e-3 on [0, 1) s -> 1.3e-4 on [18, 20] s, max |e| 5.2e-4 -> 1.3e-5 m; mean squares
# over [10, 20] s: e^2 5.0e-11 m^2, (v_s - v_m)^2 4.6e-9 m^2/s^2 (Design II with the disturbance: 1e-7, 1e-5)
# (with the explicit coupling and M0 = 0.05 kg, M1 = 0.02 kg: V 5.4e-3 -> 3.8e-5, 4.2e-11, 4.0e-9).
# Convergence is slow because a single-frequency operator excites the 7 parameters poorly; the gains are
# raised over the defaults for that reason.  Wall time 1.0 s for the 20 s (0.14 s with the explicit coupling).
# Build the FMUs first: `modelgen generate-teleop --fmi 2` (writes generated/teleop/*.fmu).
# Operator (sine, Eq. 60) -> master with the force design (Eq. 72, F_h = F_e) -> slave controller
# -> slave (Eq. 57) -> smooth time-varying environment (Eq. 83: M_e = M0 + M1 sin(omega_M t), ...).
name: teleop_c_param
description: >-
  Design I for parametrizable variations (Eqs. 95-101, Theorem 6). Claims: F_h = F_e; V(T) - V(0) = -integral of
  (B(t) + K_D) s^2 (Eq. 99); estimates bounded by V(0). Masters: the coupling is an algebraic loop
  (loop_iterations): cosim solves it at every communication point; masters that do not solve loops (FMPy's
  simulate_ssp, libcosim) diverge on it.
step: 0.001
stop_time: 20.0
loop_iterations: 10
components:
  operator:     {fmu: ../../generated/teleop/fmi2/teleop_operator_sine.fmu,
                 parameters: {amplitude: 5.0, frequency: 0.5}}
  master:       {fmu: ../../generated/teleop/fmi2/teleop_master_force_design.fmu}
  controller:   {fmu: ../../generated/teleop/fmi2/teleop_param_tv_slave.fmu,
                 parameters: {KD: 100.0,
                              "Gamma_theta[1]": 10000.0, "Gamma_theta[2]": 10000.0, "Gamma_theta[3]": 100000.0,
                              "Gamma_theta[4]": 100000.0, "Gamma_theta[5]": 30000000.0, "Gamma_theta[6]": 30000000.0}}
  slave:        {fmu: ../../generated/teleop/fmi2/teleop_slave_ft.fmu}
  environment:  {fmu: ../../generated/teleop/fmi2/teleop_environment_smooth.fmu}
connections:
  - ["operator.F_h_star", "master.F_h_star"]
  - ["environment.F_e", "master.F_e"]
  - ["master.x_m", "operator.x_m"]
  - ["master.v_m", "operator.v_m"]
  - ["master.a_m", "operator.a_m"]
  - ["master.x_m", "controller.x_m"]
  - ["master.v_m", "controller.v_m"]
  - ["master.a_m", "controller.a_m"]
  - ["slave.x_s", "controller.x_s"]
  - ["slave.v_s", "controller.v_s"]
  - ["controller.tau_s", "slave.tau_s"]
  - ["slave.x_s", "environment.x_s"]
  - ["slave.v_s", "environment.v_s"]
  - ["slave.a_s", "environment.a_s"]
  - ["environment.F_e", "slave.F_e"]
record: ["operator.F_h", "controller.e", "controller.s", "controller.V", "controller.psi_hat0",
         "controller.theta_hat0[1]", "controller.theta_hat0[2]", "controller.theta_hat0[3]",
         "controller.theta_hat0[4]", "controller.theta_hat0[5]", "controller.theta_hat0[6]"]
