# Scenario (a): 1-DOF teleoperation without delay, unknown constant environment (M_e = 0.5 kg, B_e = 20 N.s/m,
# K_e = 1000 N/m, the FMU defaults), adaptive slave (Eq. 70) and the force design (Eq. 72) on the master.
# Claim (Theorem-3 style asymptotic weak transparency, Definition 3): F_h = F_e, and v_s - v_m -> 0 as the
# adaptation converges.
# The accelerations couple master, slave controller, slave and environment (a_m -> tau_s -> a_s -> F_e -> a_m):
# teleop_slave_ft outputs the acceleration of the current state under the current inputs (direct feedthrough)
# and the master solves that algebraic loop at every communication point (Newton, loop_iterations); the
# explicit coupling of teleop_slave (a_s held one step) is unstable with this environment mass (loop gain
# (M_e/M_h)(theta_hat_1/M_s) = 1.04, tests/test_scenario_a.py).
# Build the FMUs first: `make teleop-fmus` (= `modelgen generate-teleop --fmi 2` -> generated/teleop/*.fmu).
name: teleop_a_adaptive
description: >-
  1-DOF teleoperation without delay, unknown constant environment, adaptive slave (Eq. 70) and the force design
  (Eq. 72). Claims: F_h = F_e; V(T) - V(0) = -integral of (K_D + B) s^2; estimates bounded by V(0). Masters: the
  coupling is an algebraic loop (loop_iterations): cosim solves it at every communication point; masters that do
  not solve loops (FMPy's simulate_ssp, libcosim) diverge on it.
step: 0.001
stop_time: 10.0
loop_iterations: 10
components:
  operator:     {fmu: ../../generated/teleop/fmi2/teleop_operator_sine.fmu,
                 parameters: {amplitude: 5.0, frequency: 0.5}}
  master:       {fmu: ../../generated/teleop/fmi2/teleop_master_force_design.fmu}
  controller:   {fmu: ../../generated/teleop/fmi2/teleop_adaptive_slave.fmu}
  slave:        {fmu: ../../generated/teleop/fmi2/teleop_slave_ft.fmu}
  environment:  {fmu: ../../generated/teleop/fmi2/teleop_environment_constant.fmu}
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
record: ["operator.F_h", "controller.e", "controller.s", "controller.V", "controller.theta_hat[1]",
         "controller.theta_hat[2]", "controller.theta_hat[3]"]
