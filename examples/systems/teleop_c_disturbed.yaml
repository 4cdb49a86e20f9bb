# Scenario (c), Design II for time-varying parameters with unknown disturbances (Eq. 90, Theorem 5):
# smooth time-varying environment, the controller knows only a nominal model theta_0(t), M_0(t).
# Claim: all signals bounded; the mean errors shrink as K_D grows (Eqs. 92-94, approximate weak
# transparency in the mean with the force design, Definitions 4-5); without disturbance e, de -> 0.
# Measured (tests/test_scenario_c.py), mean squares over the second half [5, 10] s (Eq. 67):
#   K_D =  25: e^2 8.6e-7 m^2, (v_s - v_m)^2 9.2e-5 m^2/s^2
#   K_D = 100: e^2 1.6e-7,     (v_s - v_m)^2 1.8e-5
#   K_D = 400: e^2 1.4e-8,     (v_s - v_m)^2 1.6e-6      (ratio 400/25: 0.016 and 0.017)
# |F_h - F_e| < 4e-14 (force design); max |v_m| = 0.03 m/s.  Halving the macro step changes the mean
# squares by 0.2 % and v_s by 7e-5 -> 2.4e-5 m/s against h/4 (first order, no spurious oscillation).
# With the environment equal to the nominal model the errors fall to the co-simulation floor, which is
# O(h): mean square (v_s - v_m)^2 2.1e-10 at h = 1 ms, 5.3e-11 at 0.5 ms (K_D = 100).
# Build the FMUs first: `modelgen generate-teleop --fmi 2` (writes generated/teleop/*.fmu).
# Operator (sine, Eq. 60) -> master with the force design (Eq. 72, F_h = F_e exactly) -> slave controller
# -> slave (Eq. 57) -> smooth time-varying environment (Eq. 83: M_e = M0 + M1 sin(omega_M t), ...).
# Environment mass M0 = 0.05 kg: the accelerations couple master, slave controller and environment through
# the slave FMU's one-step-held a_s; that explicit loop has the per-step gain (M_e/M_h)(theta_hat_1/M_s),
# at most about 0.3 here (M_e <= 0.08 kg, theta_hat_1 <= 2.6 kg), well below 1 (see README, scenario (a)).
name: teleop_c_disturbed
step: 0.001
stop_time: 10.0
components:
  operator:     {fmu: ../../generated/teleop/teleop_operator_sine.fmu,
                 parameters: {amplitude: 5.0, frequency: 0.5}}
  master:       {fmu: ../../generated/teleop/teleop_master_force_design.fmu}
  controller:   {fmu: ../../generated/teleop/teleop_disturbed_tv_slave.fmu,
                 parameters: {KD: 100.0, M0: 0.05, M1: 0.02}}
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
record: ["operator.F_h", "controller.e", "controller.s", "controller.V", "environment.M_e", "environment.B_e",
         "environment.K_e"]
