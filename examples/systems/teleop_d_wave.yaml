# Scenario (d), part 2: the bodies and gains of teleop_d_force_reflection.yaml coupled through wave variables
# (channel_wave_strict, T = 0.1 s, b = 50 N.s/m = Kd: matched to the slave controller's damping, so the slave
# side reflects no wave at high frequency).  The master feels tau_m = -F_md; the slave side is the PD law
#   F_s = tau_s = Kd (v_sd - v_s) + Kp x_c,   x_c = integral of (v_sd - v_s)   (Niemeyer-Slotine slave PD)
# with Kd = 50, Kp = 500, in one FMU, teleop_wave_slave_pd: the decoder v_sd = (r u_s - F_s)/b (r = sqrt(2b))
# and the PD law are solved together from the received wave u_s, F_s = (Kd r u_s - Kd b v_s + Kp b x_c)/(b + Kd),
# and x_c' = v_sd - v_s = a - c x_c (a, c > 0 constant with u_s, v_s held) is integrated exactly (exponential).
# No algebraic loop: u_s is the strict channel's output "received forward wave", which depends on no input
# (it comes from the delay line alone, T >= the step, enforced: delay 0 is refused at initialization).  F_s is
# fed back to the channel, whose own v_sd[1] then equals the controller's v_sd (the test checks it: 0 difference;
# F_s = Kd (v_sd - v_s) + Kp x_c with the channel's v_sd to 2.7e-15 N).
#
# Claim: stable and bounded at T = 0.1 s; the channel is passive; the position drifts.
# Analysis (cosim.analysis.wave_variable_loop, Z_c = Kd + Kp/s): |Gamma_m|, |Gamma_s| <= 1; roots of
#   1 - Gamma_m Gamma_s e^{-2sT}: 0 (neutral, the drift mode), -2.285 +- 7.602j, -3.515 +- 24.90j, ...
# Measured (tests/test_scenario_d.py, h = 1 ms): transient decays at -2.279 1/s (-0.29 %), 7.570 rad/s
#   (-0.42 %); max x_m 22.7 mm, max F_e 5.20 N; at rest by 8 s (x_m varies by 2.3e-10 m over [8, 10] s).
#   Channel energy sum h (v_m F_md - v_sd F_s): min 0 (>= 0 at every point), equal to the wave energy in
#   transit 1/2 sum over the last T of h (u_m^2 + w_s^2) to 2e-15 J, max 0.0258 J, final 0.0111 J = F^2 T/(2b).
#   Stored energy (bodies, wall, PD spring, channel) <= operator's work + 3.6e-5 J (of 0.113 J; h/2: 1.3e-5 J).
#   Static: F_e = F_h = 3.332 N, x_m = 16.68 mm, x_sd = x_s + x_c = 9.997 mm, x_s = 3.332 mm, drift
#   x_m - x_sd = 6.68 mm.  Continuous closed form: F = F*/(1 + K_h (1/K_e + 1/Kp + T/b)) = 3.333 N (3.846 N
#   without delay), drift F T/b = 6.67 mm (the channel acts as a compliance T/b in series).  The sampled loop
#   has the PD spring's compliance 1/Kp + delta, delta = (1/phi - 1)/Kp ~ h/(2(b + Kd)) = 5.0e-6 m/N
#   (phi = (1 - e^{-ch})/(ch), c = Kp/(b + Kd): x_c = phi sum h (v_sd - v_s) over the samples the channel holds),
#   which predicts the measured F_e (-3.3e-4 relative) and drift (+0.22 %) to 1e-10; both halve with h.
#   Step halving: max change of x_m 2.2e-5 m (0.10 %), of F_e 0.012 N (0.24 %).
# The operator starts pushing at t = 10 ms (every output is 0 at t = 0, so importers that start their
# connectors at 0, like FMPy's SSP simulator, run it exactly).  Component names are not prefixes of one another
# (FMPy's SSP parameter binding matches names by prefix).
# Build the FMUs first: `modelgen generate-teleop --fmi 2`.
name: teleop_d_wave
description: >-
  The bodies and gains of teleop_d_force_reflection coupled through wave variables (T = 0.1 s, b = Kd). Claims:
  decay at the rightmost non-zero root of 1 - Gamma_m Gamma_s e^(-2sT); channel energy >= 0 and equal to the
  waves in transit; static force and drift of the channel's compliance T/b.
step: 0.001
stop_time: 10.0
components:
  operator:     {fmu: ../../generated/teleop/fmi2/teleop_operator_step.fmu,
                 parameters: {amplitude: 5.0, t_start: 0.01, M_h: 0.3, B_h: 10.0, K_h: 100.0}}
  master:       {fmu: ../../generated/teleop/fmi2/teleop_master.fmu, parameters: {M_m: 1.0, B_m: 2.0, K_m: 0.0}}
  feedback:  {fmu: ../../generated/teleop/fmi2/teleop_four_channel.fmu,
                 parameters: {Kv_m: 0.0, Kx_m: 0.0, Kv_s: 0.0, Kx_s: 0.0, C1_a: 0.0, C1_v: 0.0, C1_x: 0.0,
                              C2: 1.0, C3: 0.0, C4_a: 0.0, C4_v: 0.0, C4_x: 0.0}}
  channel:      {fmu: ../../generated/teleop/fmi2/channel_wave_strict.fmu, parameters: {delay: 0.1, b: 50.0}}
  tracker:   {fmu: ../../generated/teleop/fmi2/teleop_wave_slave_pd.fmu,
                 parameters: {b: 50.0, Kd: 50.0, Kp: 500.0, x_c0: 0.0}}
  slave:        {fmu: ../../generated/teleop/fmi2/teleop_slave.fmu, parameters: {M_s: 2.0, B_s: 5.0, K_s: 0.0}}
  environment:  {fmu: ../../generated/teleop/fmi2/teleop_environment_constant.fmu,
                 parameters: {M0: 0.0, B0: 20.0, K0: 1000.0, x_wall: 0.0}}
connections:
  - ["master.x_m", "operator.x_m"]
  - ["master.v_m", "operator.v_m"]
  - ["master.a_m", "operator.a_m"]
  - ["operator.F_h", "master.F_h"]
  - ["feedback.tau_m", "master.tau_m"]
  - ["channel.F_md[1]", "feedback.F_e"]
  - ["master.v_m", "channel.v_m[1]"]
  - ["channel.u_s[1]", "tracker.u_s"]
  - ["slave.x_s", "tracker.x_s"]
  - ["slave.v_s", "tracker.v_s"]
  - ["tracker.F_s", "channel.F_s[1]"]
  - ["tracker.tau_s", "slave.tau_s"]
  - ["slave.x_s", "environment.x_s"]
  - ["slave.v_s", "environment.v_s"]
  - ["slave.a_s", "environment.a_s"]
  - ["environment.F_e", "slave.F_e"]
record: ["operator.F_h_star", "channel.v_sd[1]", "channel.u_m[1]", "channel.w_s[1]", "channel.w_m[1]", "tracker.v_sd",
         "tracker.x_c", "tracker.x_sd"]
