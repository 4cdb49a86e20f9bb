# A 7-DOF redundant arm with the kinematics of the KUKA LBR iiwa 14 R820 in
# standard DH form (Spong: A = Rz(theta)·Tz(d)·Tx(a)·Rx(alpha), link frame at
# the distal end):
#   d     = [0.36, 0, 0.42, 0, 0.4, 0, 0.126] m,  a = 0,
#   alpha = [-pi/2, pi/2, pi/2, -pi/2, -pi/2, pi/2, 0].
#
# THE INERTIAL DATA ARE ILLUSTRATIVE, NOT THE MANUFACTURER'S.  Masses are of
# the order of the iiwa 14's links (about 22 kg in total without the base);
# centres of mass are placed along each link in the DH link frame, and the
# inertia tensors about the centre of mass are rotated principal tensors of
# roughly cylindrical links (nonzero products of inertia, positive definite,
# triangle inequality satisfied).  Use this file to test the derivation on a
# 7-DOF chain, not to control a real iiwa.
name: arm7
description: 7-DOF arm with LBR iiwa 14 DH kinematics and illustrative inertials
regressor: standard
gravity: [0, 0, -9.81]
joints:
  - name: a1
    type: revolute
    dh: {a: 0, alpha: -pi/2, d: 0.36, theta: 0}
    limits: {lower: -2.967, upper: 2.967, velocity: 1.483, effort: 320}
    link:
      name: link1
      mass: 4.0
      # frame 1 at the shoulder; the link hangs below it along +y1 (= -z0)
      com: [0.0, 0.12, -0.03]
      inertia: {ixx: 0.0299531, iyy: 0.0112562, izz: 0.0317907, ixy: 0.000938, ixz: 0.0001043, iyz: -0.0020834}
  - name: a2
    type: revolute
    dh: {a: 0, alpha: pi/2, d: 0, theta: 0}
    limits: {lower: -2.094, upper: 2.094, velocity: 1.483, effort: 320}
    link:
      name: link2
      mass: 4.0
      # reaches from the shoulder towards the elbow along +z2
      com: [0.0, -0.03, 0.12]
      inertia: {ixx: 0.0319503, iyy: 0.029885, izz: 0.0121646, ixy: -7.17e-05, ixz: -0.0009926, iyz: -0.0014321}
  - name: a3
    type: revolute
    dh: {a: 0, alpha: pi/2, d: 0.42, theta: 0}
    limits: {lower: -2.967, upper: 2.967, velocity: 1.745, effort: 176}
    link:
      name: link3
      mass: 3.0
      # frame 3 at the elbow; the upper arm lies along -y3 (= -z2)
      com: [0.0, -0.12, 0.03]
      inertia: {ixx: 0.0219651, iyy: 0.0080816, izz: 0.0209533, ixy: -0.0006965, ixz: -3.89e-05, iyz: -0.0007772}
  - name: a4
    type: revolute
    dh: {a: 0, alpha: -pi/2, d: 0, theta: 0}
    limits: {lower: -2.094, upper: 2.094, velocity: 1.309, effort: 176}
    link:
      name: link4
      mass: 2.7
      com: [0.0, 0.03, 0.1]
      inertia: {ixx: 0.0209875, iyy: 0.0199364, izz: 0.0070761, ixy: 2.72e-05, ixz: -0.0004178, iyz: 0.0009066}
  - name: a5
    type: revolute
    dh: {a: 0, alpha: -pi/2, d: 0.4, theta: 0}
    limits: {lower: -2.967, upper: 2.967, velocity: 2.268, effort: 110}
    link:
      name: link5
      mass: 1.7
      # frame 5 at the wrist; the forearm lies along +y5 (= -z4)
      com: [0.0, 0.15, 0.02]
      inertia: {ixx: 0.0129872, iyy: 0.0050303, izz: 0.0119825, ixy: 0.000319, ixz: -1.4e-05, iyz: 0.0003491}
  - name: a6
    type: revolute
    dh: {a: 0, alpha: pi/2, d: 0, theta: 0}
    limits: {lower: -2.094, upper: 2.094, velocity: 2.356, effort: 40}
    link:
      name: link6
      mass: 1.8
      com: [0.0, -0.005, 0.02]
      inertia: {ixx: 0.0039988, iyy: 0.003995, izz: 0.0035062, ixy: 2.5e-06, ixz: -2.47e-05, iyz: 4.96e-05}
  - name: a7
    type: revolute
    dh: {a: 0, alpha: 0, d: 0.126, theta: 0}
    limits: {lower: -3.054, upper: 3.054, velocity: 2.356, effort: 40}
    link:
      name: link7
      mass: 0.3
      com: [0.0, 0.0, -0.03]
      inertia: {ixx: 0.000302, iyy: 0.0003, izz: 0.000498, ixy: 0, ixz: 1.99e-05, iyz: 0}
