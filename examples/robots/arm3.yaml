# A generic 3-DOF spatial arm for testing the derivation (not a real product).
# Standard DH rows (Spong: A = Rz(theta)·Tz(d)·Tx(a)·Rx(alpha), link frame at
# the distal end) with nonzero twists, link offsets a and d, and joint-angle
# offsets theta; the elbow twist alpha2 = pi/12 is deliberately skewed so that
# no two joint axes are parallel.  The inertia tensors (about the centre of
# mass, in the DH link frame) are rotated principal tensors with nonzero
# products of inertia; all are positive definite and obey the triangle
# inequality.  Illustrative values.
name: arm3
description: Generic 3-DOF spatial arm with skewed axes and full inertia tensors
regressor: standard
gravity: [0, 0, -g]
parameters:
  g:     {value: 9.81, unit: m/s^2, description: gravitational acceleration}
  L2:    {value: 0.40, unit: m,     description: upper-arm length (a2)}
  L3:    {value: 0.32, unit: m,     description: forearm length (a3)}
  mass1: {value: 3.2,  unit: kg,    description: mass of the column}
  mass2: {value: 2.6,  unit: kg,    description: mass of the upper arm}
  mass3: {value: 1.4,  unit: kg,    description: mass of the forearm}
joints:
  - name: waist
    type: revolute
    dh: {a: 0.05, alpha: pi/2, d: 0.35, theta: 0.1}
    limits: {lower: -2.9, upper: 2.9}
    link:
      name: column
      mass: mass1
      # frame 1 sits on top of the column; y1 is the direction of z0
      com: [-0.02, -0.14, 0.012]
      inertia: {ixx: 0.0582092, iyy: 0.0226111, izz: 0.0571798, ixy: -0.0081339, ixz: -0.0013873, iyz: -0.0054193}
  - name: shoulder
    type: revolute
    dh: {a: L2, alpha: pi/12, d: 0.06, theta: -0.3}
    limits: {lower: -2.0, upper: 2.0}
    link:
      name: upper_arm
      mass: mass2
      com: [-0.5*L2, 0.012, -0.025]
      inertia: {ixx: 0.0071674, iyy: 0.0541738, izz: 0.0516588, ixy: -0.0058117, ixz: -0.0046178, iyz: 2.86e-05}
  - name: elbow
    type: revolute
    dh: {a: L3, alpha: -pi/2, d: -0.03, theta: 0.25}
    limits: {lower: -2.5, upper: 2.5}
    link:
      name: forearm
      mass: mass3
      com: [-0.45*L3, 0.015, 0.02]
      inertia: {ixx: 0.0047556, iyy: 0.0245204, izz: 0.022724, ixy: -0.0030827, ixz: 0.0049942, iyz: 0.0006575}
