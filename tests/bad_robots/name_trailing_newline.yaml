# BROKEN: the robot name ends with a newline (it becomes file and C names)
# The two-link planar manipulator of the paper (Fig. 2, Eqs. 10-11),
# from Spong and Vidyasagar.  Joint angles are measured from the horizontal
# x axis (q2 relative to link 1), gravity acts along -y.
name: "planar2\n"
description: Two-link planar arm of the paper (Fig. 2, Eq. 10)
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
    planar: {length: l1}
    link:
      name: upper_arm
      mass: M1
      com: [lc1, 0, 0]
      # slender rod along x: no inertia about its own axis
      inertia: {ixx: 0, iyy: I1, izz: I1, ixy: 0, ixz: 0, iyz: 0}
  - name: elbow
    type: revolute
    planar: {length: l2}
    link:
      name: forearm
      mass: M2
      com: [lc2, 0, 0]
      inertia: {ixx: 0, iyy: I2, izz: I2, ixy: 0, ixz: 0, iyz: 0}
