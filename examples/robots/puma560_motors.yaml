# Unimation PUMA 560 with its DC servo motors and gear trains.
#
# Identical to puma560.yaml (see there for the kinematic and inertial data,
# their source, and the two deviations from Corke's table) plus an actuator
# per joint (permanent-magnet DC motor, Eqs. 45 and 50; q = r·theta_m):
#
#   From Corke's Robotics Toolbox (mdl_puma560.m / Puma560.py; Corke and
#   Armstrong-Helouvry, ICRA 1994):
#     Jm  armature (rotor) inertia, kg·m², referred to the motor shaft
#     Bm  viscous friction, N·m·s/rad, measured at the motor (Corke's B)
#     r   = 1/|G| with Corke's gear ratio G (62.6111, 107.815, 53.7063,
#         76.0364, 71.923, 76.686).  Corke's G is negative for joints 1 and 3,
#         which only encodes the motor's sense of rotation; our model needs
#         r > 0, so the sign is dropped (it does not affect the reflected
#         inertia Jm/r² or damping).
#   ASSUMPTIONS (not in Corke's model file, which has no electrical data):
#     Km = Kb  torque / back-emf constant, N·m/A = V·s/rad (equal in SI units
#              for an ideal PM DC motor): 0.228 for the large motors of joints
#              1-3 and 0.0718 for the small wrist motors 4-6, plausible values
#              of the order of those reported for the PUMA's motors, not
#              verified against a datasheet;
#     R        armature resistance, ohm: 2.1 (joints 1-3) and 6.7 (joints 4-6),
#              likewise plausible assumptions.
#   Coulomb friction (Corke's Tc) is not modelled.
name: puma560_motors
description: PUMA 560 with DC motors and gears, standard DH, Armstrong-Khatib-Burdick 1986 inertials as tabulated by Corke
regressor: standard
gravity: [0, 0, -9.81]
joints:
  - name: waist
    type: revolute
    actuator: {Jm: 200.0e-6, Bm: 1.48e-3, Kb: 0.228, Km: 0.228, R: 2.1, r: 1/62.6111}
    dh: {a: 0, alpha: pi/2, d: 0, theta: 0}
    limits: {lower: -2.792527, upper: 2.792527}   # -160..160 deg (Corke, from Wang & Chen 1991)
    link:
      name: link1
      mass: 0.001          # not given by Armstrong (Corke: 0); has no effect, see header
      com: [0, 0, 0]
      inertia: {ixx: 0.2, iyy: 0.35, izz: 0.2, ixy: 0, ixz: 0, iyz: 0}
  - name: shoulder
    type: revolute
    actuator: {Jm: 200.0e-6, Bm: 0.817e-3, Kb: 0.228, Km: 0.228, R: 2.1, r: 1/107.815}
    dh: {a: 0.4318, alpha: 0, d: 0, theta: 0}
    limits: {lower: -0.785398, upper: 3.926991}   # -45..225 deg
    link:
      name: link2
      mass: 17.4
      com: [-0.3638, 0.006, 0.2275]
      inertia: {ixx: 0.13, iyy: 0.524, izz: 0.539, ixy: 0, ixz: 0, iyz: 0}
  - name: elbow
    type: revolute
    actuator: {Jm: 200.0e-6, Bm: 1.38e-3, Kb: 0.228, Km: 0.228, R: 2.1, r: 1/53.7063}
    dh: {a: 0.0203, alpha: -pi/2, d: 0.15005, theta: 0}
    limits: {lower: -3.926991, upper: 0.785398}   # -225..45 deg
    link:
      name: link3
      mass: 4.8
      com: [-0.0203, -0.0141, 0.070]
      inertia: {ixx: 0.066, iyy: 0.086, izz: 0.020, ixy: 0, ixz: 0, iyz: 0}   # Corke izz 0.0125, see header
  - name: wrist_roll
    type: revolute
    actuator: {Jm: 33.0e-6, Bm: 71.2e-6, Kb: 0.0718, Km: 0.0718, R: 6.7, r: 1/76.0364}
    dh: {a: 0, alpha: pi/2, d: 0.4318, theta: 0}
    limits: {lower: -1.919862, upper: 2.967060}   # -110..170 deg
    link:
      name: link4
      mass: 0.82
      com: [0, 0.019, 0]
      inertia: {ixx: 1.8e-3, iyy: 1.3e-3, izz: 1.8e-3, ixy: 0, ixz: 0, iyz: 0}
  - name: wrist_pitch
    type: revolute
    actuator: {Jm: 33.0e-6, Bm: 82.6e-6, Kb: 0.0718, Km: 0.0718, R: 6.7, r: 1/71.923}
    dh: {a: 0, alpha: -pi/2, d: 0, theta: 0}
    limits: {lower: -1.745329, upper: 1.745329}   # -100..100 deg
    link:
      name: link5
      mass: 0.34
      com: [0, 0, 0]
      inertia: {ixx: 0.3e-3, iyy: 0.4e-3, izz: 0.3e-3, ixy: 0, ixz: 0, iyz: 0}
  - name: flange
    type: revolute
    actuator: {Jm: 33.0e-6, Bm: 36.7e-6, Kb: 0.0718, Km: 0.0718, R: 6.7, r: 1/76.686}
    dh: {a: 0, alpha: 0, d: 0, theta: 0}
    limits: {lower: -4.642576, upper: 4.642576}   # -266..266 deg
    link:
      name: link6
      mass: 0.09
      com: [0, 0, 0.032]
      inertia: {ixx: 0.15e-3, iyy: 0.15e-3, izz: 0.04e-3, ixy: 0, ixz: 0, iyz: 0}
