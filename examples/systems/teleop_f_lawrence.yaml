# Scenario (f): Lawrence's transparent four-channel teleoperator (Eqs. 58-59 with the ERRATA sign of 59), no
# delay.  Operator (Eq. 60, sine F* = 5 N at 1 Hz; M_h = 0.3 kg, B_h = 10 N.s/m, K_h = 100 N/m) on the master
# (56: M_m = 1 kg, B_m = 2 N.s/m, K_m = 0); slave (57: M_s = 2 kg, B_s = 5 N.s/m, K_s = 0) on a constant
# environment (61: M_e = 0.5 kg, B_e = 20 N.s/m, K_e = 1000 N/m, bilateral contact).  One teleop_four_channel FMU:
#   tau_m = -C_m v_m - C_4 v_s - C_2 F_e,   tau_s = -C_s v_s + C_1 v_m + C_3 F_h,
#   C_m = 20 + 100/s, C_s = 50 + 500/s (PD on the positions), and Lawrence's transparent channels
#   C_1 = Z_s + C_s = 2 s + 55 + 500/s, C_2 = C_3 = 1, C_4 = -(Z_m + C_m) = -(1 s + 22 + 100/s)
#   (modelgen.teleop_laws.lawrence_transparent_gains / cosim.analysis.lawrence_transparent for these bodies).
# C_1 and C_4 use the accelerations a_m, a_s: teleop_master_ft / teleop_slave_ft output the acceleration of the
# current state under the current inputs (direct feedthrough), so the operator, the bodies, the controller and
# the environment form one algebraic loop, solved at every communication point (Newton, loop_iterations;
# linear: one update).  Closed-loop poles (linear analysis): -12.83 +- 5.94j, -18.75 +- 31.99j.
#
# Claim (Definition 1, Eq. 63): transparency.  cosim.analysis.hybrid_matrix gives H = [[0, -1], [1, 0]]
# (ERRATA), i.e. F_h = F_e and v_m = v_s, and Z_t = Z_e whatever Z_e.
# Measured (tests/test_scenario_f.py, h = 1 ms): max |F_h - F_e| = 2.6e-5 N (of max |F_e| = 4.55 N), max
#   |v_s - v_m| = 3.3e-6 m/s (of max |v_m| = 0.031 m/s); both halve with h (the sampling error of the held
#   inputs; the continuous design is exact).  Steady state (fit over the last 2 periods): F_h / v_m =
#   19.986 - 156.015j N.s/m against Z_e(j 2pi) = 20 - 156.013j (9e-5 relative).
# Contrast, the same system with other gains (test overrides, Z_t from cosim.analysis, fit at 1 Hz):
#   C_4 = 0: Z_t = 66.54 - 201.65j (|Z_t/Z_e - 1| = 0.41), measured 66.50 - 201.63j (2.2e-4), max |F_h - F_e|
#   0.61 N, max |v_s - v_m| 7.5e-3 m/s;  C_2 = 0: Z_t = 11.65 - 9.43j (|Z_t/Z_e - 1| = 0.93), measured to 6.8e-4.
# First-order laws (force-sensor filtering): C_2 = C_3 = 1/(1 + 0.01 s) (Tf_2 = Tf_3 = 10 ms) gives
#   H22 = -D (1 - C_3 C_2) != 0 and Z_t != Z_e, the more so at high frequency: |Z_t/Z_e - 1| = 0.050 at 0.2 Hz,
#   0.231 at 2 Hz; measured F_h / v_m agrees with Z_t to 2.5e-3 and 1.3e-2 (O(h): halves with h).
#   (H22 = 5e-5 at 0.2 Hz, but the stiff environment's Z_e = 20 - 795j amplifies it; unfiltered, the fit gives
#   Z_e to 1.2e-6 and 6.4e-4 at these frequencies.)
# Convergence: max difference of x_m, v_m, x_s, v_s over [0, 1] s to the composed equations (SciPy solve_ivp,
#   accelerations solved at each evaluation), relative: 5.7e-3, 2.8e-3, 1.4e-3 at h = 1, 0.5, 0.25 ms (first
#   order; filtered variant 1.27e-2, 6.3e-3, 3.1e-3).
# Build the FMUs first: `modelgen generate-teleop --fmi 2` (-> generated/teleop/*.fmu).
name: teleop_f_lawrence
description: >-
  Lawrence's transparent four-channel teleoperator (Eqs. 58-59, ERRATA), no delay. Claims: Z_t = Z_e at the
  operator's frequency (Eq. 63); F_h = F_e; v_s = v_m. Masters: the coupling is an algebraic loop
  (loop_iterations): cosim solves it at every communication point; masters that do not solve loops (FMPy's
  simulate_ssp, libcosim) diverge on it.
step: 0.001
stop_time: 5.0
loop_iterations: 10
components:
  operator:     {fmu: ../../generated/teleop/fmi2/teleop_operator_sine.fmu,
                 parameters: {amplitude: 5.0, frequency: 1.0, M_h: 0.3, B_h: 10.0, K_h: 100.0}}
  master:       {fmu: ../../generated/teleop/fmi2/teleop_master_ft.fmu, parameters: {M_m: 1.0, B_m: 2.0, K_m: 0.0}}
  controller:   {fmu: ../../generated/teleop/fmi2/teleop_four_channel.fmu,
                 parameters: {Kv_m: 20.0, Kx_m: 100.0, Kv_s: 50.0, Kx_s: 500.0, C1_a: 2.0, C1_v: 55.0, C1_x: 500.0,
                              C2: 1.0, C3: 1.0, C4_a: -1.0, C4_v: -22.0, C4_x: -100.0,
                              Tf_m: 0.0, Tf_s: 0.0, Tf_1: 0.0, Tf_2: 0.0, Tf_3: 0.0, Tf_4: 0.0}}
  slave:        {fmu: ../../generated/teleop/fmi2/teleop_slave_ft.fmu, parameters: {M_s: 2.0, B_s: 5.0, K_s: 0.0}}
  environment:  {fmu: ../../generated/teleop/fmi2/teleop_environment_constant.fmu,
                 parameters: {M0: 0.5, B0: 20.0, K0: 1000.0, x_wall: 0.0}}
connections:
  - ["master.x_m", "operator.x_m"]
  - ["master.v_m", "operator.v_m"]
  - ["master.a_m", "operator.a_m"]
  - ["operator.F_h", "master.F_h"]
  - ["controller.tau_m", "master.tau_m"]
  - ["master.x_m", "controller.x_m"]
  - ["master.v_m", "controller.v_m"]
  - ["master.a_m", "controller.a_m"]
  - ["slave.x_s", "controller.x_s"]
  - ["slave.v_s", "controller.v_s"]
  - ["slave.a_s", "controller.a_s"]
  - ["operator.F_h", "controller.F_h"]
  - ["environment.F_e", "controller.F_e"]
  - ["controller.tau_s", "slave.tau_s"]
  - ["environment.F_e", "slave.F_e"]
  - ["slave.x_s", "environment.x_s"]
  - ["slave.v_s", "environment.v_s"]
  - ["slave.a_s", "environment.a_s"]
record: ["operator.F_h", "operator.F_h_star", "environment.F_e", "controller.tau_m", "controller.tau_s"]
