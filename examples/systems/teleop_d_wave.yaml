# Scenario (d), part 2: the bodies and gains of teleop_d_force_reflection.yaml coupled through wave variables
# (channel_wave_strict, T = 0.1 s, b = 50 N.s/m = Kd: matched to the slave controller's damping, so the slave
# side reflects no wave at high frequency).  The master feels tau_m = -F_md; the slave side is the PD law
#   F_s = tau_s = Kd (v_sd - v_s) + Kp x_c,   x_c = integral of (v_sd - v_s)   (Niemeyer-Slotine slave PD)
# Position of the command: `coupler` is a teleop_slave instance used as an integrator, eps x_c'' + x_c' =
# v_sd - v_s with eps = 2e-4 s (Z_c = Kd + Kp/(s (1 + eps s)) is positive real since Kd >= eps Kp).
# Algebraic loop: v_sd = (r u_s - F_s)/b (r = sqrt(2b)) depends on F_s, and F_s on v_sd.  It is solved
# exactly, not lagged and not iterated (with b = Kd the master's fixed-point iteration has factor Kd/b = 1
# and would not converge): slave_ctrl computes F_s = (Kd r u_s - Kd b v_s + Kp b x_c)/(b + Kd) from the
# received wave u_s, i.e. Kv_s = Kd b/(b+Kd) = 25, C1_v = Kd r/(b+Kd) = 5 (on u_s), C1_x = Kp b/(b+Kd) = 250.
# u_s is the channel's output "received forward wave": in the strict variant it depends on no input (it comes
# from the delay line alone, T >= the step, enforced: delay 0 is refused at initialization).
# The test checks F_s = Kd (v_sd - v_s) + Kp x_c with the channel's own v_sd at every point (1.8e-15 N).
#
# Claim: stable and bounded at T = 0.1 s; the channel is passive; the position drifts.
# Analysis (cosim.analysis.wave_variable_loop): |Gamma_m|, |Gamma_s| <= 1; roots of 1 - Gamma_m Gamma_s
#   e^{-2sT}: 0 (neutral, the drift mode), -2.283 +- 7.601j, -3.516 +- 24.90j, ...
# Measured (tests/test_scenario_d.py, h = 1 ms): transient decays at -2.274 1/s, 7.572 rad/s; max x_m
#   22.7 mm, max F_e 5.20 N; at rest by 8 s (x_m varies by 2.4e-10 m over [8, 10] s).
#   Channel energy sum h (v_m F_md - v_sd F_s): min 0 (>= 0 at every point), equal to the wave energy in
#   transit 1/2 sum over the last T of h (u_m^2 + w_s^2) to 1e-16 J, max 0.0259 J, final 0.0111 J = F^2 T/(2b).
#   Stored energy (bodies, wall, coupling spring, channel) <= operator's work + 3.6e-5 J (of 0.083 J; h/2:
#   1.3e-5 J).  Static: F_e = F_h = 3.333 N = F*/(1 + K_h (1/K_e + 1/Kp + T/b)) (3.846 N without delay):
#   x_m = 16.67 mm, x_sd = x_s + x_c = 10.00 mm, x_s = 3.33 mm: drift x_m - x_sd = F T/b = 6.67 mm (the
#   channel acts as a compliance T/b in series).  Step halving: max change of x_m 2.0e-5 m (0.09 %), of F_e
#   0.013 N (0.25 %); eps halved: 2.5e-6 m, 7e-4 N.
# Build the FMUs first: `modelgen generate-teleop --fmi 2`.
name: teleop_d_wave
step: 0.001
stop_time: 10.0
components:
  operator:     {fmu: ../../generated/teleop/teleop_operator_step.fmu,
                 parameters: {amplitude: 5.0, t_start: 0.0, M_h: 0.3, B_h: 10.0, K_h: 100.0}}
  master:       {fmu: ../../generated/teleop/teleop_master.fmu, parameters: {M_m: 1.0, B_m: 2.0, K_m: 0.0}}
  master_ctrl:  {fmu: ../../generated/teleop/teleop_four_channel.fmu,
                 parameters: {Kv_m: 0.0, Kx_m: 0.0, Kv_s: 0.0, Kx_s: 0.0, C1_a: 0.0, C1_v: 0.0, C1_x: 0.0,
                              C2: 1.0, C3: 0.0, C4_a: 0.0, C4_v: 0.0, C4_x: 0.0}}
  channel:      {fmu: ../../generated/teleop/channel_wave_strict.fmu, parameters: {delay: 0.1, b: 50.0}}
  coupler:      {fmu: ../../generated/teleop/teleop_slave.fmu,
                 parameters: {M_s: 0.0002, B_s: 1.0, K_s: 0.0, solver_step: 0.00005}}
  slave_ctrl:   {fmu: ../../generated/teleop/teleop_four_channel.fmu,
                 parameters: {Kv_m: 0.0, Kx_m: 0.0, Kv_s: 25.0, Kx_s: 0.0, C1_a: 0.0, C1_v: 5.0, C1_x: 250.0,
                              C2: 0.0, C3: 0.0, C4_a: 0.0, C4_v: 0.0, C4_x: 0.0}}
  slave:        {fmu: ../../generated/teleop/teleop_slave.fmu, parameters: {M_s: 2.0, B_s: 5.0, K_s: 0.0}}
  environment:  {fmu: ../../generated/teleop/teleop_environment_constant.fmu,
                 parameters: {M0: 0.0, B0: 20.0, K0: 1000.0, x_wall: 0.0}}
connections:
  - ["master.x_m", "operator.x_m"]
  - ["master.v_m", "operator.v_m"]
  - ["master.a_m", "operator.a_m"]
  - ["operator.F_h", "master.F_h"]
  - ["master_ctrl.tau_m", "master.tau_m"]
  - ["channel.F_md[1]", "master_ctrl.F_e"]
  - ["master.v_m", "channel.v_m[1]"]
  - ["slave_ctrl.tau_s", "channel.F_s[1]"]
  - ["channel.v_sd[1]", "coupler.tau_s"]
  - ["slave.v_s", "coupler.F_e"]
  - ["coupler.x_s", "slave_ctrl.x_m"]
  - ["channel.u_s[1]", "slave_ctrl.v_m"]
  - ["slave.v_s", "slave_ctrl.v_s"]
  - ["slave_ctrl.tau_s", "slave.tau_s"]
  - ["slave.x_s", "environment.x_s"]
  - ["slave.v_s", "environment.v_s"]
  - ["slave.a_s", "environment.a_s"]
  - ["environment.F_e", "slave.F_e"]
record: ["operator.F_h_star", "channel.u_m[1]", "channel.u_s[1]", "channel.w_s[1]", "channel.w_m[1]"]
