# Scenario (c), Design II for time-varying parameters with unknown disturbances (Eq. 90, Theorem 5):
# smooth time-varying environment, the controller knows only a nominal model theta_0(t), M_0(t) (its defaults:
# the slave and smooth-environment FMUs' defaults).
# Claim: all signals bounded; the mean errors shrink as K_D grows (Eqs. 92-94, approximate weak
# transparency in the mean with the force design, Definitions 4-5); without disturbance e, de -> 0.
# The accelerations couple master, slave controller, slave and environment (a_m -> tau_s -> a_s -> F_e -> a_m):
# teleop_slave_ft outputs the acceleration of the current state under the current inputs (direct feedthrough)
# and the master solves that algebraic loop at every communication point (Newton, loop_iterations; at most 5
# updates per step measured), so the environment has its realistic mass (M0 = 0.5 kg, the FMU default and the
# controllers' nominal value; the explicit coupling of teleop_slave, per-step gain (M_e/M_h)(theta_hat_1/M_s),
# forced 0.05 kg).
# Measured (tests/test_scenario_c.py), mean squares over the second half [5, 10] s (Eq. 67):
#   K_D =  25: e^2 8.1e-7 m^2, (v_s - v_m)^2 8.5e-5 m^2/s^2
#   K_D = 100: e^2 1.6e-7,     (v_s - v_m)^2 1.7e-5
#   K_D = 400: e^2 1.4e-8,     (v_s - v_m)^2 1.6e-6      (ratio 400/25: 0.017 and 0.018)
# (with the explicit coupling and M0 = 0.05 kg: 8.6e-7/9.2e-5, 1.6e-7/1.8e-5, 1.4e-8/1.6e-6).
# |F_h - F_e| <= 4e-10 N (loop_tolerance 1e-10); max |v_m| = 0.03 m/s.  At K_D = 400, h = 1 / 0.5 ms against
# h/4: v_s differs by 1.2e-4 -> 3.9e-5 m/s (first order), the mean squares by 0.4 % / 0.1 %.
# With the environment equal to the nominal model the errors fall to the co-simulation floor, which is
# O(h): mean square (v_s - v_m)^2 3.9e-10 at h = 1 ms, 9.6e-11 at 0.5 ms (K_D = 100).
# Wall time 0.69 s for the 10 s (0.07 s with the explicit coupling): about 7.8 loop evaluations per step, the
# Jacobian refreshed at two thirds of the steps (the loop is nonlinear through K_D s |Y|^2).
# Build the FMUs first: `modelgen generate-teleop --fmi 2` (writes generated/teleop/*.fmu).
# Operator (sine, Eq. 60) -> master with the force design (Eq. 72, F_h = F_e) -> slave controller
# -> slave (Eq. 57) -> smooth time-varying environment (Eq. 83: M_e = M0 + M1 sin(omega_M t), ...).
name: teleop_c_disturbed
description: >-
  Design II for time-varying parameters with unknown disturbances (Eq. 90, Theorem 5) on a smooth time-varying
  environment. Claim: F_h = F_e. Masters: the coupling is an algebraic loop (loop_iterations): cosim solves it
  at every communication point; masters that do not solve loops (FMPy's simulate_ssp, libcosim) diverge on it.
step: 0.001
stop_time: 10.0
loop_iterations: 10
components:
  operator:     {fmu: ../../generated/teleop/fmi2/teleop_operator_sine.fmu,
                 parameters: {amplitude: 5.0, frequency: 0.5}}
  master:       {fmu: ../../generated/teleop/fmi2/teleop_master_force_design.fmu}
  controller:   {fmu: ../../generated/teleop/fmi2/teleop_disturbed_tv_slave.fmu,
                 parameters: {KD: 100.0}}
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
record: ["operator.F_h", "controller.e", "controller.s", "controller.V", "environment.M_e", "environment.B_e",
         "environment.K_e"]
