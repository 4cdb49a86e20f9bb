# Example sweep (1): transparency and stability of scenario (d), the wave-variable channel, over the delay T and
# the wave impedance b (set in the channel and in the slave's decoder alike: channel.b+tracker.b).
# Run: `cosim sweep examples/sweeps/wave_delay.yaml` (or `make sweep`); writes generated/sweeps/wave_delay/.
# 4 x 4 runs of 2 s (the step response of the operator, 5 N from t = 10 ms): about 10 s on 2 workers.
# Expected: every run "ok" (the wave channel is passive for any T and b: no delay margin); the position drift
# x_m - x_s grows with T/b (the channel's compliance T/b in series: F T / b at rest), the velocity error's
# windowed mean square (Eq. 67) shrinks with b.  Needs the teleoperator FMUs: `make teleop-fmus`.
sweep:
  description: transparency error and stability of teleop_d_wave vs delay T and wave impedance b
  system: ../systems/teleop_d_wave.yaml
  stop_time: 2.0
  design: grid
  params:
    channel.delay: 0.025,0.05,0.1,0.2
    channel.b+tracker.b: log:10:200:4
  metrics: [max_force_error, max_position_error, final_force_error, final_position_error, max_velocity_error,
            velocity_error_ratio, ms_velocity_error_max, ms_velocity_error_last, max_abs_value]
  plot: [max_position_error, ms_velocity_error_max]
  csv: true
  workers: 2
