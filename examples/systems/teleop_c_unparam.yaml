# Scenario (c), Design II for unparametrizable variations (Eqs. 102-108, Theorem 7): the controller's
# parametrization theta(t) = Y_0(t) theta_0 uses its own frequencies (omega_M 2 pi, omega_B pi, omega_K 3 pi),
# which are not the environment's, so Delta_theta, Delta_psi != 0; sigma-modification with
# M_1 = 1200 (> |theta_0| of the environment, 1171) and M_2 = 0.4 (> |psi_0| = M1 = 0.3, twice the nominal 0.2).
# The estimates start at the nominal theta_0 = [2.5, 0.2, 25, 5, 1000, 300], psi_0 = 0.2.
# Claim: all signals and estimates bounded; the mean errors shrink as K_D grows (Eqs. 111-112).
# The accelerations couple master, slave controller, slave and environment (a_m -> tau_s -> a_s -> F_e -> a_m):
# teleop_slave_ft outputs the acceleration of the current state under the current inputs (direct feedthrough)
# and the master solves that algebraic loop at every communication point (Newton, loop_iterations; at most 5
# updates per step measured), so the environment has its realistic mass (M0 = 0.5 kg, the FMU default and the
# controllers' nominal value; the explicit coupling of teleop_slave, per-step gain (M_e/M_h)(theta_hat_1/M_s),
# forced 0.05 kg).
# Gamma_theta[1..2] are the defaults 1e3 again: the explicit coupling needed 10 (with 1e3 the mass estimate drifted
# to 7.5 kg within 7 s, where its loop gain reached 1 and the co-simulation diverged).  With the solved loop the
# drift is harmless to the co-simulation but real: with a single-frequency operator the regressor columns vd and
# x_s are nearly collinear and the mass estimate (true 2.5 kg) absorbs part of the stiffness mismatch; it rises
# to 9.0 / 6.2 / 4.0 kg within 10 s for K_D = 25 / 100 / 400 (still rising, slower, at 60 s: 15.6 / 9.7 kg;
# sigma_theta acts on |theta_hat0| ~ 1100, so it hardly restrains it), and converges in the step at first order
# (h vs h/4: 1.0e-2 kg, h/2 vs h/4: 3.5e-3 kg), i.e. it belongs to the law.
# Measured (tests/test_scenario_c.py), mean squares over the second half [5, 10] s (Eq. 67):
#   K_D =  25: e^2 1.3e-7 m^2, (v_s - v_m)^2 1.3e-5 m^2/s^2   (sigma_theta > 0 1.7 % of the time,
#   K_D = 100: e^2 4.9e-8,     (v_s - v_m)^2 5.3e-6             |theta_hat0| <= 1225; sigma_psi > 0
#   K_D = 400: e^2 7.5e-9,     (v_s - v_m)^2 8.2e-7             14-33 % of the time)
# (ratio 400/25: 0.059 and 0.062; with Gamma_theta[1..2] = 10 instead: 3.9e-7/4.4e-5, 8.9e-8/1.0e-5,
# 9.2e-9/1.1e-6, ratio 0.024: the drifting mass estimate lowers the errors at small K_D); the mean squares at
# h = 1 ms are within 1.4 % of those at 0.25 ms.  |F_h - F_e| <= 1.2e-9 N (loop_tolerance 1e-10).
# Wall time 0.65 s for the 10 s (0.07 s with the explicit coupling), about 7.1 loop evaluations per step.
# Build the FMUs first: `modelgen generate-teleop --fmi 2` (writes generated/teleop/*.fmu).
# Operator (sine, Eq. 60) -> master with the force design (Eq. 72, F_h = F_e) -> slave controller
# -> slave (Eq. 57) -> smooth time-varying environment (Eq. 83: M_e = M0 + M1 sin(omega_M t), ...).
name: teleop_c_unparam
description: >-
  Design II for unparametrizable variations (Eqs. 102-108, Theorem 7) with switching sigma-modification. Claims:
  F_h = F_e; sigma_theta, sigma_psi zero inside their balls (Eqs. 107-108). Masters: the coupling is an
  algebraic loop (loop_iterations): cosim solves it at every communication point; masters that do not solve
  loops (FMPy's simulate_ssp, libcosim) diverge on it.
step: 0.001
stop_time: 10.0
loop_iterations: 10
components:
  operator:     {fmu: ../../generated/teleop/fmi2/teleop_operator_sine.fmu,
                 parameters: {amplitude: 5.0, frequency: 0.5}}
  master:       {fmu: ../../generated/teleop/fmi2/teleop_master_force_design.fmu}
  controller:   {fmu: ../../generated/teleop/fmi2/teleop_unparam_tv_slave.fmu,
                 parameters: {KD: 100.0, M1_bound: 1200.0, M2_bound: 0.4,
                              "theta0_init[1]": 2.5, "theta0_init[2]": 0.2, "theta0_init[3]": 25.0,
                              "theta0_init[4]": 5.0, "theta0_init[5]": 1000.0, "theta0_init[6]": 300.0,
                              psi0_init: 0.2}}
  slave:        {fmu: ../../generated/teleop/fmi2/teleop_slave_ft.fmu}
  # the TRUE environment differs from the controller's model (M0 0.5, M1 0.2, omega_M 2 pi, B0 20, B1 5,
  # omega_B pi, K0 1000, K1 300, omega_K 3 pi): bounded disturbances Delta_theta, Delta_M (Eqs. 88-89, 102-103)
  environment:  {fmu: ../../generated/teleop/fmi2/teleop_environment_smooth.fmu,
                 parameters: {M0: 0.5, M1: 0.3, omega_M: 3.0, B1: 8.0, omega_B: 5.0,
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
