# The paper's two-link planar arm (planar2.yaml, Fig. 2, Eq. 10) driven by permanent-magnet DC motors through
# gear trains (Eqs. 45-50; q = r theta_m).  Illustrative small servo motors, the same on both joints:
#   Jm = 1e-4 kg.m2 rotor inertia, Bm = 1e-4 N.m.s/rad viscous friction, Km = Kb = 0.05 N.m/A = V.s/rad,
#   R = 1 ohm armature resistance, r = 1/50 (a 50:1 gear).
# Reflected to the joints: J = Jm/r^2 = 0.25 kg.m2, Bbar = (Bm + Kb Km/R)/r^2 = 6.5 N.m.s (Eq. 50); on the motor
# side J_eff = Jm + r^2 d_kk(q) is 1.2e-3 kg.m2 at q = 0 for the shoulder, so the links still weigh about 90 %
# of the effective inertia: the coupling that Eq. (49) neglects is visible (the gear sweep of `cosim check`
# shrinks it by lowering r).
name: planar2_motors
description: Two-link planar arm of the paper (Fig. 2, Eq. 10) with DC motors and 50:1 gears (Eqs. 45-50)
regressor: lumped
gravity: [0, -g, 0]
parameters:
  M1:  {value: 1.0,  unit: kg,     description: mass of link 1}
  M2:  {value: 1.0,  unit: kg,     description: mass of link 2}
  l1:  {value: 1.0,  unit: m,      description: length of link 1}
  l2:  {value: 1.0,  unit: m,      description: length of link 2}
  lc1: {value: 0.5,  unit: m,      description: joint 1 to centre of mass of link 1}
  lc2: {value: 0.5,  unit: m,      description: joint 2 to centre of mass of link 2}
  I1:  {value: 0.083333, unit: kg*m^2, description: inertia of link 1 about its centre of mass}
  I2:  {value: 0.083333, unit: kg*m^2, description: inertia of link 2 about its centre of mass}
  g:   {value: 9.81, unit: m/s^2,  description: gravitational acceleration}
# The paper's parameter vector theta* of Eq. (10), in its order.
theta: [M1*lc1**2, M2*l1**2, M2*lc2**2, M2*l1*lc2, I1, I2, M1*lc1*g, M2*l1*g, M2*lc2*g]
joints:
  - name: shoulder
    type: revolute
    actuator: {Jm: 1.0e-4, Bm: 1.0e-4, Kb: 0.05, Km: 0.05, R: 1.0, r: 1/50}
    planar: {length: l1}
    link:
      name: upper_arm
      mass: M1
      com: [lc1, 0, 0]
      # slender rod along x: no inertia about its own axis
      inertia: {ixx: 0, iyy: I1, izz: I1, ixy: 0, ixz: 0, iyz: 0}
  - name: elbow
    type: revolute
    actuator: {Jm: 1.0e-4, Bm: 1.0e-4, Kb: 0.05, Km: 0.05, R: 1.0, r: 1/50}
    planar: {length: l2}
    link:
      name: forearm
      mass: M2
      com: [lc2, 0, 0]
      inertia: {ixx: 0, iyy: I2, izz: I2, ixy: 0, ixz: 0, iyz: 0}
