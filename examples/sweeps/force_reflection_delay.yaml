# Example sweep (3): stability of direct force reflection (scenario d, part 1) over the one-way delay T and the
# force-reflection gain K_f (tau_m = -K_f F_e(t - T): feedback.C2), with the analytic delay margin drawn.
# Run: `cosim sweep examples/sweeps/force_reflection_delay.yaml`; writes generated/sweeps/force_reflection_delay/.
# 7 x 5 runs of 4 s at 1 ms.  The heat map of velocity_growth_rate (ln of the growth of max |v_m| from the third
# to the last second, per second: > 0 an unstable loop) carries the curve T*(K_f): the one-way delay margin of
# L(s) e^{-2sT}, L = K_f Z_e C_s / ((Z_m + Z_h)(Z_s + C_s + Z_e)) (cosim.analysis.direct_force_reflection_loop,
# python-control's phase margin / crossover).  Expected: runs left of the curve decay (blue), runs right of it grow
# (red; the fastest reach the bound and are marked diverged); K_f = 0.25 gives T* = 95 ms, K_f = 1 the 11.7 ms of
# the shipped scenario, K_f = 4 0.53 ms.  Close to the curve the co-simulation's zero-order holds shift the
# growth rate by O(h) (the shipped scenario's notes: +0.12 1/s at T = 12 ms).  Needs `make teleop-fmus`.
sweep:
  description: stability of direct force reflection vs one-way delay T and force gain K_f, with the delay margin
  system: ../systems/teleop_d_force_reflection.yaml
  stop_time: 4.0
  design: grid
  params:
    channel.delay: 0.002,0.004,0.008,0.016,0.032,0.064,0.128
    feedback.C2: log:0.25:4:5
  metrics: [velocity_growth_rate, max_force_error, max_position_error, max_velocity_error, max_abs_value]
  plot: [velocity_growth_rate]
  margin: force_reflection
  csv: true
  workers: 2
