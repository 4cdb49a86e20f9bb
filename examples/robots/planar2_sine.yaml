# The paper's two-link arm with a smoothly varying payload mass on link 2,
# M2(t) = 1.5 + 0.5 sin(2t): theta*(t) and dD/dt (Eq. 12) vary smoothly.
name: planar2_sine
description: Two-link arm of the paper with a payload oscillating on link 2 (theta0 + A sin(omega t))
regressor: lumped
gravity: [0, -g, 0]
parameters:
  M1:  {value: 1.0,  unit: kg}
  M2:  {value: 1.0,  unit: kg, varies: {kind: sine, offset: 1.5, amplitude: 0.5, omega: 2.0}}
  l1:  {value: 1.0,  unit: m}
  l2:  {value: 1.0,  unit: m}
  lc1: {value: 0.5,  unit: m}
  lc2: {value: 0.5,  unit: m}
  I1:  {value: 0.083333, unit: kg*m^2}
  I2:  {value: 0.083333, unit: kg*m^2}
  g:   {value: 9.81, unit: m/s^2}
theta: [M1*lc1**2, M2*l1**2, M2*lc2**2, M2*l1*lc2, I1, I2, M1*lc1*g, M2*l1*g, M2*lc2*g]
joints:
  - name: shoulder
    type: revolute
    planar: {length: l1}
    link: {name: upper_arm, mass: M1, com: [lc1, 0, 0], inertia: {ixx: 0, iyy: I1, izz: I1, ixy: 0, ixz: 0, iyz: 0}}
  - name: elbow
    type: revolute
    planar: {length: l2}
    link: {name: forearm, mass: M2, com: [lc2, 0, 0], inertia: {ixx: 0, iyy: I2, izz: I2, ixy: 0, ixz: 0, iyz: 0}}
