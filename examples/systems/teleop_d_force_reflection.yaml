# Scenario (d), part 1: direct force reflection over a channel with delay T = 0.1 s each way.
# Operator (Eq. 60, step F* = 5 N) -> master (56) -> channel_delay (forward x_m, v_m; backward F_e) -> slave PD
# tau_s = Kd (v_m(t-T) - v_s) + Kp (x_m(t-T) - x_s) -> slave (57) -> stiff wall (61, bilateral contact: the
# constant environment with M_e = 0, so the linear analysis applies); the master feels tau_m = -K_f F_e(t-T).
# Both controllers are teleop_four_channel instances with every gain but these zero.
#
# Claim: stable without delay, unstable at T = 0.1 s, as cosim.analysis.direct_force_reflection_loop predicts.
# Analysis (same impedances): L(s) = K_f Ze Cs / ((Zm + Zh)(Zs + Cs + Ze)), crossover 25.39 rad/s, phase
#   margin 34.2 deg, delay margin 23.5 ms round trip = 11.74 ms one-way << T.  T = 0: poles -6.01 +- 28.44j,
#   -15.0, -19.7.  T = 0.1 s: rightmost root of 1 + L e^{-2sT} (exact, Newton) 3.982 +- 10.114j.
# Measured (tests/test_scenario_d.py, h = 1 ms): T = 0.1 s: oscillation growing at 3.988 1/s, 10.108 rad/s
#   (h/2: 3.985, 10.111; h/4: 3.983, 10.113); x_m reaches 4e6 m at 5 s (linear bodies, nothing saturates),
#   stored energy 4e15 J against an operator work of -1.7e7 J: the delayed loop generates energy.
#   T = 0 (delay overridden): settles at F_e = F*/(K_f + K_h (1/K_e + 1/Kp)) = 3.846 N, x_m = 11.54 mm.
#   Around the margin: T = 11 ms decays (-0.152 1/s, 25.69 rad/s), T = 12 ms grows (+0.217 1/s, 25.33 rad/s;
#   exact root 0.0956 1/s: h/2 gives 0.156, Richardson 0.096, so the co-simulation's ZOH costs O(h)).
#   Step halving at T = 0: max change of x_m 3.7e-5 m (0.3 %), of F_e 0.03 N (0.5 %).
# The operator starts pushing at t = 10 ms (every output is 0 at t = 0, so importers that start their
# connectors at 0, like FMPy's SSP simulator, run it exactly).  Component names are not prefixes of one another
# (FMPy's SSP parameter binding matches names by prefix).
# Build the FMUs first: `modelgen generate-teleop --fmi 2`.
name: teleop_d_force_reflection
description: >-
  Direct force reflection over a channel with delay T = 0.1 s each way, on a stiff wall. Claims: T exceeds the
  delay margin of python-control; the master oscillation grows at the rightmost root of 1 + L e^(-2sT).
step: 0.001
stop_time: 5.0
components:
  operator:     {fmu: ../../generated/teleop/fmi2/teleop_operator_step.fmu,
                 parameters: {amplitude: 5.0, t_start: 0.01, M_h: 0.3, B_h: 10.0, K_h: 100.0}}
  master:       {fmu: ../../generated/teleop/fmi2/teleop_master.fmu, parameters: {M_m: 1.0, B_m: 2.0, K_m: 0.0}}
  # tau_m = -C2 F_e(t - T) with C2 = K_f = 1 (the four-channel law with every other gain zero)
  feedback:  {fmu: ../../generated/teleop/fmi2/teleop_four_channel.fmu,
                 parameters: {Kv_m: 0.0, Kx_m: 0.0, Kv_s: 0.0, Kx_s: 0.0, C1_a: 0.0, C1_v: 0.0, C1_x: 0.0,
                              C2: 1.0, C3: 0.0, C4_a: 0.0, C4_v: 0.0, C4_x: 0.0}}
  # forward: x_m, v_m; backward: F_e (signal 2 unused); T = 0.1 s each way
  channel:      {fmu: ../../generated/teleop/fmi2/channel_delay.fmu, parameters: {delay: 0.1}}
  # tau_s = Kd (v_m(t - T) - v_s) + Kp (x_m(t - T) - x_s): C_s = C_1 = Kd + Kp/s, every other gain zero
  tracker:   {fmu: ../../generated/teleop/fmi2/teleop_four_channel.fmu,
                 parameters: {Kv_m: 0.0, Kx_m: 0.0, Kv_s: 50.0, Kx_s: 500.0, C1_a: 0.0, C1_v: 50.0, C1_x: 500.0,
                              C2: 0.0, C3: 0.0, C4_a: 0.0, C4_v: 0.0, C4_x: 0.0}}
  slave:        {fmu: ../../generated/teleop/fmi2/teleop_slave.fmu, parameters: {M_s: 2.0, B_s: 5.0, K_s: 0.0}}
  # stiff wall in permanent (bilateral) contact: F_e = B_e v_s + K_e x_s
  environment:  {fmu: ../../generated/teleop/fmi2/teleop_environment_constant.fmu,
                 parameters: {M0: 0.0, B0: 20.0, K0: 1000.0, x_wall: 0.0}}
connections:
  - ["master.x_m", "operator.x_m"]
  - ["master.v_m", "operator.v_m"]
  - ["master.a_m", "operator.a_m"]
  - ["operator.F_h", "master.F_h"]
  - ["feedback.tau_m", "master.tau_m"]
  - ["channel.bwd_out[1]", "feedback.F_e"]
  - ["master.x_m", "channel.fwd_in[1]"]
  - ["master.v_m", "channel.fwd_in[2]"]
  - ["environment.F_e", "channel.bwd_in[1]"]
  - ["channel.fwd_out[1]", "tracker.x_m"]
  - ["channel.fwd_out[2]", "tracker.v_m"]
  - ["slave.x_s", "tracker.x_s"]
  - ["slave.v_s", "tracker.v_s"]
  - ["tracker.tau_s", "slave.tau_s"]
  - ["slave.x_s", "environment.x_s"]
  - ["slave.v_s", "environment.v_s"]
  - ["slave.a_s", "environment.a_s"]
  - ["environment.F_e", "slave.F_e"]
record: ["operator.F_h_star"]
