# Scenario (c), Design II for unparametrizable variations (Eqs. 102-108, Theorem 7): the controller's
# parametrization theta(t) = Y_0(t) theta_0 uses its own frequencies (omega_M 2 pi, omega_B pi, omega_K 3 pi),
# which are not the environment's, so Delta_theta, Delta_psi != 0; sigma-modification with
# M_1 = 1200 (> |theta_0| of the environment, 1171) and M_2 = 0.1 (> |psi_0| = M1 = 0.03).
# Claim: all signals and estimates bounded; the mean errors shrink as K_D grows (Eqs. 111-112).
# Measured (tests/test_scenario_c.py), mean squares over the second half [5, 10] s (Eq. 67):
#   K_D =  25: e^2 3.8e-7 m^2, (v_s - v_m)^2 4.4e-5 m^2/s^2   (sigma_theta > 0 1.6 % of the time,
#   K_D = 100: e^2 8.9e-8,     (v_s - v_m)^2 1.0e-5             |theta_hat0| <= 1225; sigma_psi > 0
#   K_D = 400: e^2 9.2e-9,     (v_s - v_m)^2 1.1e-6             36-71 % of the time)
# (ratio 400/25: 0.024 and 0.024); halving the macro step changes the mean squares by < 0.3 %.
# Gamma_theta[1..2] = 10 (not the default 1e3): with a single-frequency operator the regressor columns
# vd and x_s are nearly collinear and the mass estimate absorbs part of the stiffness mismatch; with 1e3 it
# drifts to 7.5 kg within 7 s, where the explicit acceleration loop gain (M_e/M_h)(theta_hat_1/M_s) reaches
# 1 and the co-simulation diverges (a limit of the explicit coupling, not of the law).  With 10 it stays
# within [2.05, 2.17] kg.
# Build the FMUs first: `modelgen generate-teleop --fmi 2` (writes generated/teleop/*.fmu).
# Operator (sine, Eq. 60) -> master with the force design (Eq. 72, F_h = F_e exactly) -> slave controller
# -> slave (Eq. 57) -> smooth time-varying environment (Eq. 83: M_e = M0 + M1 sin(omega_M t), ...).
# Environment mass M0 = 0.05 kg: the accelerations couple master, slave controller and environment through
# the slave FMU's one-step-held a_s; that explicit loop has the per-step gain (M_e/M_h)(theta_hat_1/M_s),
# at most about 0.3 here (M_e <= 0.08 kg, theta_hat_1 <= 2.6 kg), well below 1 (see README, scenario (a)).
name: teleop_c_unparam
step: 0.001
stop_time: 10.0
components:
  operator:     {fmu: ../../generated/teleop/teleop_operator_sine.fmu,
                 parameters: {amplitude: 5.0, frequency: 0.5}}
  master:       {fmu: ../../generated/teleop/teleop_master_force_design.fmu}
  controller:   {fmu: ../../generated/teleop/teleop_unparam_tv_slave.fmu,
                 parameters: {KD: 100.0, M1_bound: 1200.0, M2_bound: 0.1,
                              "Gamma_theta[1]": 10.0, "Gamma_theta[2]": 10.0,
                              "theta0_init[1]": 2.05, "theta0_init[2]": 0.02, "theta0_init[3]": 25.0,
                              "theta0_init[4]": 5.0, "theta0_init[5]": 1000.0, "theta0_init[6]": 300.0,
                              psi0_init: 0.02}}
  slave:        {fmu: ../../generated/teleop/teleop_slave.fmu}
  # the TRUE environment differs from the controller's model (M1 0.02, omega_M 2 pi, B1 5, omega_B pi,
  # K0 1000, K1 300, omega_K 3 pi): bounded disturbances Delta_theta, Delta_M (Eqs. 88-89, 102-103)
  environment:  {fmu: ../../generated/teleop/teleop_environment_smooth.fmu,
                 parameters: {M0: 0.05, M1: 0.03, omega_M: 3.0, B1: 8.0, omega_B: 5.0,
                              K0: 1100.0, K1: 400.0, omega_K: 11.0}}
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
record: ["operator.F_h", "controller.e", "controller.s", "controller.V", "controller.sigma_theta",
         "controller.sigma_psi", "controller.psi_hat0", "controller.theta_hat0[1]", "controller.theta_hat0[2]",
         "controller.theta_hat0[3]", "controller.theta_hat0[4]", "controller.theta_hat0[5]",
         "controller.theta_hat0[6]"]
