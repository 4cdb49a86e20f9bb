# Unimation PUMA 560, standard (Spong/Paul) DH parameters and the dynamic
# parameters of
#   B. Armstrong, O. Khatib, J. Burdick, "The explicit dynamic model and
#   inertial parameters of the PUMA 560 arm", Proc. IEEE ICRA 1986, pp. 510-518,
# as converted to standard DH link frames and tabulated by P. Corke in the
# Robotics Toolbox (mdl_puma560.m, RTB for MATLAB v10; Puma560.py in RTB-Python),
# see also P. Corke, B. Armstrong-Helouvry, "A search for consensus among model
# parameters reported for the PUMA 560 robot", Proc. IEEE ICRA 1994, 1608-1613.
#
# Frames: A_i = Rz(theta_i)·Tz(d_i)·Tx(a_i)·Rx(alpha_i), link frame i at the
# distal end of link i (frame 0 = frame 1 origin at the shoulder; Corke's
# mdl_puma560 has d1 = 0, the newer RTB-Python model adds a 0.672 m pedestal,
# which does not change the joint torques).  Centres of mass r_i and inertia
# tensors about the centre of mass are in DH link frame i (Corke's I vector
# [Ixx Iyy Izz Ixy Iyz Ixz]; all products are zero in this data set).
# Units: m, kg, kg·m².
#
# Deviations from Corke's table, needed because the loader insists on a
# physically valid rigid body (positive mass; principal moments obeying the
# triangle inequality I1 + I2 >= I3):
#   * link 1: Armstrong gives no mass and only the moment about the joint-1
#     axis (Corke: m1 = 0, I = [0 0.35 0]; the joint-1 axis z0 is y1 of link
#     frame 1).  We use m1 = 0.001 kg and Ixx = Izz = 0.2.  Neither changes any
#     joint torque: the centre of mass is on the fixed joint-1 axis and the
#     angular velocity of link 1 is always along y1, so only Iyy = 0.35 enters.
#   * link 3: Corke's [0.066, 0.086, 0.0125] violates the triangle inequality
#     (0.066 + 0.0125 < 0.086; the same numbers, axes permuted, are in
#     Armstrong's table).  We raise Izz from 0.0125 to 0.020, the smallest change of
#     that entry that makes the tensor physical.  This DOES change the dynamics
#     slightly (by 0.0075 kg·m² about z3) relative to Corke's model.
# Motor data (rotor inertia, gear ratios, friction) are in puma560_motors.yaml.
name: puma560
description: PUMA 560, standard DH, Armstrong-Khatib-Burdick 1986 inertials as tabulated by Corke
regressor: standard
gravity: [0, 0, -9.81]
joints:
  - name: waist
    type: revolute
    dh: {a: 0, alpha: pi/2, d: 0, theta: 0}
    limits: {lower: -2.792527, upper: 2.792527}   # -160..160 deg (Corke, from Wang & Chen 1991)
    link:
      name: link1
      mass: 0.001          # not given by Armstrong (Corke: 0); has no effect, see header
      com: [0, 0, 0]
      inertia: {ixx: 0.2, iyy: 0.35, izz: 0.2, ixy: 0, ixz: 0, iyz: 0}
  - name: shoulder
    type: revolute
    dh: {a: 0.4318, alpha: 0, d: 0, theta: 0}
    limits: {lower: -0.785398, upper: 3.926991}   # -45..225 deg
    link:
      name: link2
      mass: 17.4
      com: [-0.3638, 0.006, 0.2275]
      inertia: {ixx: 0.13, iyy: 0.524, izz: 0.539, ixy: 0, ixz: 0, iyz: 0}
  - name: elbow
    type: revolute
    dh: {a: 0.0203, alpha: -pi/2, d: 0.15005, theta: 0}
    limits: {lower: -3.926991, upper: 0.785398}   # -225..45 deg
    link:
      name: link3
      mass: 4.8
      com: [-0.0203, -0.0141, 0.070]
      inertia: {ixx: 0.066, iyy: 0.086, izz: 0.020, ixy: 0, ixz: 0, iyz: 0}   # Corke izz 0.0125, see header
  - name: wrist_roll
    type: revolute
    dh: {a: 0, alpha: pi/2, d: 0.4318, theta: 0}
    limits: {lower: -1.919862, upper: 2.967060}   # -110..170 deg
    link:
      name: link4
      mass: 0.82
      com: [0, 0.019, 0]
      inertia: {ixx: 1.8e-3, iyy: 1.3e-3, izz: 1.8e-3, ixy: 0, ixz: 0, iyz: 0}
  - name: wrist_pitch
    type: revolute
    dh: {a: 0, alpha: -pi/2, d: 0, theta: 0}
    limits: {lower: -1.745329, upper: 1.745329}   # -100..100 deg
    link:
      name: link5
      mass: 0.34
      com: [0, 0, 0]
      inertia: {ixx: 0.3e-3, iyy: 0.4e-3, izz: 0.3e-3, ixy: 0, ixz: 0, iyz: 0}
  - name: flange
    type: revolute
    dh: {a: 0, alpha: 0, d: 0, theta: 0}
    limits: {lower: -4.642576, upper: 4.642576}   # -266..266 deg
    link:
      name: link6
      mass: 0.09
      com: [0, 0, 0.032]
      inertia: {ixx: 0.15e-3, iyy: 0.15e-3, izz: 0.04e-3, ixy: 0, ixz: 0, iyz: 0}
