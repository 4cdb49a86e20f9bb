# Scenario (b): 1-DOF teleoperation without delay, jumping environment (Eqs. 73-75: B_e, K_e switch at 3 s and
# 6 s between the materials B = 10/40/20 N.s/m, K = 500/2000/1000 N/m), per-interval adaptive slave (Eqs. 76-81,
# known switching times) and the force design (Eq. 72) on the master.
# Claim (Theorem 3): F_h = F_e, the controller's active interval is the environment's, and the tracking error
# falls again after each jump.
# The accelerations couple master, slave controller, slave and environment (a_m -> tau_s -> a_s -> F_e -> a_m):
# teleop_slave_ft outputs the acceleration of the current state under the current inputs (direct feedthrough)
# and the master solves that algebraic loop at every communication point (Newton, loop_iterations), so the
# environment keeps its realistic default mass M_e = M0 = 0.5 kg (the explicit coupling of teleop_slave, with
# the per-step gain (M_e/M_h)(theta_hat_1/M_s) = 1.04 here, needed 0.05 kg); the controller's monitoring
# parameters (V of Eq. 78 only) are the true slave + environment: M_ref = M_s + M0 = 2.5, B_ref = B_s + B_k,
# K_ref = K_s + K_k.
# Measured (tests/test_scenario_b.py): |F_h - F_e| <= 2.5e-11 (loop_tolerance 1e-10); max |v_s - v_m| in the
# first / last 0.5 s of each interval 2.8e-3/1.9e-4, 4.8e-3/2.3e-3, 3.6e-3/4.2e-4 (falls 15x, 2.1x, 8.8x);
# V(t) = V(0) - int (K_D + B(t)) s^2 dt (Eq. 82) to 2.2e-4 of its decrease 0.20 -> 0.078; against a monolithic
# SciPy model over [0, 6.5] s the max relative error is 9.5e-3, 4.7e-3, 2.3e-3 at h = 1, 0.5, 0.25 ms (first
# order).  Wall time 0.41 s for the 9 s (about 4.6 loop evaluations per step; 0.06 s with the explicit coupling).
# Build the FMUs first: `make teleop-fmus` (= `modelgen generate-teleop --fmi 2` -> generated/teleop/*.fmu).
name: teleop_b_jumping
description: >-
  1-DOF teleoperation, jumping environment (Eqs. 73-75), per-interval adaptive slave (Eqs. 76-81) and the force
  design (Eq. 72). Claims: F_h = F_e; the controller's active interval is the environment's; V(T) - V(0) =
  -integral of (K_D + B(t)) s^2 (Eq. 82). Masters: the coupling is an algebraic loop (loop_iterations): cosim
  solves it at every communication point; masters that do not solve loops (FMPy's simulate_ssp, libcosim)
  diverge on it.
step: 0.001
stop_time: 9.0
loop_iterations: 10
components:
  operator:     {fmu: ../../generated/teleop/fmi2/teleop_operator_sine.fmu,
                 parameters: {amplitude: 5.0, frequency: 0.5}}
  master:       {fmu: ../../generated/teleop/fmi2/teleop_master_force_design.fmu}
  controller:   {fmu: ../../generated/teleop/fmi2/teleop_jumping_slave.fmu,
                 parameters: {"t_k[1]": 3.0, "t_k[2]": 6.0, M_ref: 2.5,
                              "B_ref[1]": 15.0, "B_ref[2]": 45.0, "B_ref[3]": 25.0,
                              "K_ref[1]": 500.0, "K_ref[2]": 2000.0, "K_ref[3]": 1000.0}}
  slave:        {fmu: ../../generated/teleop/fmi2/teleop_slave_ft.fmu}
  environment:  {fmu: ../../generated/teleop/fmi2/teleop_environment_jumping.fmu,
                 parameters: {"t_k[1]": 3.0, "t_k[2]": 6.0, "B_k[1]": 10.0, "B_k[2]": 40.0,
                              "B_k[3]": 20.0, "K_k[1]": 500.0, "K_k[2]": 2000.0, "K_k[3]": 1000.0}}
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
record: ["operator.F_h", "controller.e", "controller.s", "controller.V", "controller.active",
         "environment.active", "controller.theta_hat[2]", "controller.theta_hat[3]"]
