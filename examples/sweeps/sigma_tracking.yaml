# Example sweep (2): tracking error of the two-link arm under the sigma-modification law (robust_sigma, Eqs. 16-19)
# over the damping gain K_D (both joints alike: controller.KD[1]+controller.KD[2]) and the bounding-signal gain k0
# (m = k0 ||qd + v||, Eq. 17).  System: examples/systems/planar2_robust_sigma.yaml (the estimates start at twice
# the arm's parameters, so the switching sigma is active).
# Run: `cosim sweep examples/sweeps/sigma_tracking.yaml`; writes generated/sweeps/sigma_tracking/.
# Needs the planar2 FMUs: `modelgen generate examples/robots/planar2.yaml`.
sweep:
  description: tracking error vs K_D and k0 for the two-link arm under the sigma-modification law
  system: ../systems/planar2_robust_sigma.yaml
  stop_time: 5.0
  design: grid
  params:
    controller.KD[1]+controller.KD[2]: log:1:100:5
    controller.k0: 0,0.1,0.5,1,2
  metrics: [max_tracking_error, max_tracking_error_last, final_V, max_abs_value]
  plot: [max_tracking_error_last]
  csv: true
  workers: 2
