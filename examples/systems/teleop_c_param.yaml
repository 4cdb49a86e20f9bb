# Scenario (c), Design I for parametrizable variations (Eqs. 95-101, Theorem 6), no disturbance: the
# environment is exactly theta(t) = Y_0(t) theta_0 with the controller's frequencies, theta_0 =
# [M_s + M0, M1, B_s + B0, B1, K_s + K0, K1] = [2.05, 0.02, 25, 5, 1000, 300] unknown (estimates start at half),
# psi_0 = M1 = 0.02.  theta0_ref / psi0_ref are the true values, used for V of Eq. (99) only.
# Claim: V non-increasing (dV/dt = -(B + K_D) s^2), all signals bounded, e and v_s - v_m -> 0.
# Measured (tests/test_scenario_c.py): V(0) = 5.4e-3 -> V(20 s) = 3.8e-5, its 1 s window maxima never
# rise; max |v_s - v_m| 3.7e-3 on [0, 1) s -> 1.2e-4 on [18, 20] s, max |e| 5.2e-4 -> 1.2e-5 m; mean squares
# over [10, 20] s: e^2 4.2e-11 m^2, (v_s - v_m)^2 4.0e-9 m^2/s^2 (Design II with the disturbance: 1e-7, 1e-5).
# Convergence is slow because a single-frequency operator excites the 7 parameters poorly; the gains of
# B and K are raised over the defaults for that reason.  Halving the macro step: v_s changes by 5e-5 m/s.
# Build the FMUs first: `modelgen generate-teleop --fmi 2` (writes generated/teleop/*.fmu).
# Operator (sine, Eq. 60) -> master with the force design (Eq. 72, F_h = F_e exactly) -> slave controller
# -> slave (Eq. 57) -> smooth time-varying environment (Eq. 83: M_e = M0 + M1 sin(omega_M t), ...).
# Environment mass M0 = 0.05 kg: the accelerations couple master, slave controller and environment through
# the slave FMU's one-step-held a_s; that explicit loop has the per-step gain (M_e/M_h)(theta_hat_1/M_s),
# at most about 0.3 here (M_e <= 0.08 kg, theta_hat_1 <= 2.6 kg), well below 1 (see README, scenario (a)).
name: teleop_c_param
step: 0.001
stop_time: 20.0
components:
  operator:     {fmu: ../../generated/teleop/teleop_operator_sine.fmu,
                 parameters: {amplitude: 5.0, frequency: 0.5}}
  master:       {fmu: ../../generated/teleop/teleop_master_force_design.fmu}
  controller:   {fmu: ../../generated/teleop/teleop_param_tv_slave.fmu,
                 parameters: {KD: 100.0,
                              "Gamma_theta[1]": 10000.0, "Gamma_theta[2]": 10000.0, "Gamma_theta[3]": 100000.0,
                              "Gamma_theta[4]": 100000.0, "Gamma_theta[5]": 30000000.0, "Gamma_theta[6]": 30000000.0,
                              "theta0_init[1]": 1.025, "theta0_init[2]": 0.01, psi0_init: 0.01,
                              "theta0_ref[1]": 2.05, "theta0_ref[2]": 0.02, psi0_ref: 0.02}}
  slave:        {fmu: ../../generated/teleop/teleop_slave.fmu}
  environment:  {fmu: ../../generated/teleop/teleop_environment_smooth.fmu, parameters: {M0: 0.05, M1: 0.02}}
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
