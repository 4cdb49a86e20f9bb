# Scenario (e): the paper's two-link arm (from modelgen) as the slave of a delayed teleoperator.
# Two 1-DOF operators (Eq. 60, sine forces) move two 1-DOF masters (Eq. 56); master j's position x_m
# (in m, read as the desired angle of joint j in rad), velocity and acceleration go through delay channels
# (T = 0.1 s) to the Slotine-Li adaptive controller (Eqs. 13-14) of the arm, which drives the arm's plant FMU.
# Unilateral: no force is reflected to the masters (tau_m = 0), so the master side is the closed-form
# solution of (M_m + M_h) x'' + (B_m + B_h) x' + (K_m + K_h) x = F_h*(t); the backward directions carry the
# arm's q, qd and tracking error e = q - q_d back to the operator side (visual feedback, delayed by T).
# The arm carries a payload (forearm mass M2 = 2 kg) that the controller's initial estimate theta_hat0 does
# not know (theta_hat0 = theta* of the unloaded arm, M2 = 1 kg); the controller's own copy of M2 is set to
# the true 2 kg only so that its output V = (s'Ds + theta~'Gamma theta~)/2 (Eq. 15) uses the true theta.
# Claim (Slotine-Li theorem): the arm tracks the delayed master motion, q(t) - x_m(t - T) -> 0, V decreases.
# 9 FMUs.  Build them first: `modelgen generate-teleop --fmi 2` and
# `modelgen generate examples/robots/planar2.yaml` (or `make cosim`).
name: teleop_e_two_link_slave
description: >-
  The paper's two-link arm (from modelgen) as the Slotine-Li slave of a delayed two-channel teleoperator. Claim:
  V(T) - V(0) = -integral of s'K_D s (Eq. 15).
step: 0.001
stop_time: 10.0
components:
  operator1:   {fmu: ../../generated/teleop/fmi2/teleop_operator_sine.fmu,
                parameters: {amplitude: 40.0, frequency: 0.3}}
  operator2:   {fmu: ../../generated/teleop/fmi2/teleop_operator_sine.fmu,
                parameters: {amplitude: 30.0, frequency: 0.5}}
  master1:     {fmu: ../../generated/teleop/fmi2/teleop_master.fmu}
  master2:     {fmu: ../../generated/teleop/fmi2/teleop_master.fmu}
  # the generated channel carries 2 signals per direction: one channel per derivative order, signal j = joint j;
  # the strict variant (no declared feedthrough, delay >= step) so that e -> channel_a -> controller is no loop
  channel_x:   {fmu: ../../generated/teleop/fmi2/channel_delay_strict.fmu, parameters: {delay: 0.1}}
  channel_v:   {fmu: ../../generated/teleop/fmi2/channel_delay_strict.fmu, parameters: {delay: 0.1}}
  channel_a:   {fmu: ../../generated/teleop/fmi2/channel_delay_strict.fmu, parameters: {delay: 0.1}}
  controller:
    fmu: ../../generated/planar2/fmi2/planar2_slotine_li.fmu
    parameters: {M2: 2.0, "KD[1]": 20.0, "KD[2]": 20.0,
                 "Gamma[1]": 0.05, "Gamma[2]": 0.05, "Gamma[3]": 0.05, "Gamma[4]": 0.05, "Gamma[5]": 0.05,
                 "Gamma[6]": 0.05, "Gamma[7]": 0.05, "Gamma[8]": 0.05, "Gamma[9]": 0.05,
                 "theta_hat0[1]": 0.25, "theta_hat0[2]": 1.0, "theta_hat0[3]": 0.25, "theta_hat0[4]": 0.5,
                 "theta_hat0[5]": 0.083333, "theta_hat0[6]": 0.083333, "theta_hat0[7]": 4.905,
                 "theta_hat0[8]": 9.81, "theta_hat0[9]": 4.905}
  arm:
    fmu: ../../generated/planar2/fmi2/planar2_plant.fmu
    parameters: {M2: 2.0, "q0[1]": 0.3, "q0[2]": -0.2}
connections:
  # operator <-> master (Eqs. 56, 60)
  - ["operator1.F_h", "master1.F_h"]
  - ["master1.x_m", "operator1.x_m"]
  - ["master1.v_m", "operator1.v_m"]
  - ["master1.a_m", "operator1.a_m"]
  - ["operator2.F_h", "master2.F_h"]
  - ["master2.x_m", "operator2.x_m"]
  - ["master2.v_m", "operator2.v_m"]
  - ["master2.a_m", "operator2.a_m"]
  # forward: master -> channel -> controller (q_d, qd_d, qdd_d of joint j)
  - ["master1.x_m", "channel_x.fwd_in[1]"]
  - ["master2.x_m", "channel_x.fwd_in[2]"]
  - ["master1.v_m", "channel_v.fwd_in[1]"]
  - ["master2.v_m", "channel_v.fwd_in[2]"]
  - ["master1.a_m", "channel_a.fwd_in[1]"]
  - ["master2.a_m", "channel_a.fwd_in[2]"]
  - ["channel_x.fwd_out[1]", "controller.q_d[1]"]
  - ["channel_x.fwd_out[2]", "controller.q_d[2]"]
  - ["channel_v.fwd_out[1]", "controller.qd_d[1]"]
  - ["channel_v.fwd_out[2]", "controller.qd_d[2]"]
  - ["channel_a.fwd_out[1]", "controller.qdd_d[1]"]
  - ["channel_a.fwd_out[2]", "controller.qdd_d[2]"]
  # slave loop: arm -> controller -> arm
  - ["arm.q[1]", "controller.q[1]"]
  - ["arm.q[2]", "controller.q[2]"]
  - ["arm.qd[1]", "controller.qd[1]"]
  - ["arm.qd[2]", "controller.qd[2]"]
  - ["controller.tau[1]", "arm.tau[1]"]
  - ["controller.tau[2]", "arm.tau[2]"]
  # backward: the arm's state and tracking error, delayed, at the operator side
  - ["arm.q[1]", "channel_x.bwd_in[1]"]
  - ["arm.q[2]", "channel_x.bwd_in[2]"]
  - ["arm.qd[1]", "channel_v.bwd_in[1]"]
  - ["arm.qd[2]", "channel_v.bwd_in[2]"]
  - ["controller.e[1]", "channel_a.bwd_in[1]"]
  - ["controller.e[2]", "channel_a.bwd_in[2]"]
record: ["channel_x.bwd_out[1]", "channel_x.bwd_out[2]", "channel_v.bwd_out[1]", "channel_v.bwd_out[2]",
         "channel_a.bwd_out[1]", "channel_a.bwd_out[2]", "controller.s[1]", "controller.s[2]", "controller.V",
         "controller.theta_hat[1]", "controller.theta_hat[2]", "controller.theta_hat[3]",
         "controller.theta_hat[4]", "controller.theta_hat[5]", "controller.theta_hat[6]",
         "controller.theta_hat[7]", "controller.theta_hat[8]", "controller.theta_hat[9]", "arm.tau_applied[1]"]
