# Scenario (b): 1-DOF teleoperation without delay, jumping environment (Eqs. 73-75: B_e, K_e switch at 3 s and
# 6 s between the materials B = 10/40/20 N.s/m, K = 500/2000/1000 N/m), per-interval adaptive slave (Eqs. 76-81,
# known switching times) and the force design (Eq. 72) on the master.
# Claim (Theorem 3): F_h = F_e, the controller's active interval is the environment's, and the tracking error
# falls again after each jump.
# Build the FMUs first: `make teleop-fmus` (= `modelgen generate-teleop --fmi 2` -> generated/teleop/*.fmu).
name: teleop_b_jumping
step: 0.001
stop_time: 9.0
components:
  operator:     {fmu: ../../generated/teleop/teleop_operator_sine.fmu,
                 parameters: {amplitude: 5.0, frequency: 0.5}}
  master:       {fmu: ../../generated/teleop/teleop_master_force_design.fmu}
  controller:   {fmu: ../../generated/teleop/teleop_jumping_slave.fmu,
                 parameters: {"t_k[1]": 3.0, "t_k[2]": 6.0, M_ref: 2.05,
                              "B_ref[1]": 15.0, "B_ref[2]": 45.0, "B_ref[3]": 25.0,
                              "K_ref[1]": 500.0, "K_ref[2]": 2000.0, "K_ref[3]": 1000.0}}
  slave:        {fmu: ../../generated/teleop/teleop_slave.fmu}
  # M0 = 0.05 kg: the accelerations couple master, slave controller and environment through the
  # slave FMU's one-step-held a_s; that explicit loop has the per-step gain (M_e/M_h)(theta_hat_1/M_s)
  # and must stay below 1 (the default M0 = 0.5 kg gives 1.04 and a spurious oscillation in the first 20 ms).
  environment:  {fmu: ../../generated/teleop/teleop_environment_jumping.fmu,
                 parameters: {M0: 0.05, "t_k[1]": 3.0, "t_k[2]": 6.0, "B_k[1]": 10.0, "B_k[2]": 40.0,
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
