# The paper's two-link arm (planar2.yaml) carrying a payload that is picked up
# at t = 1 s and released at t = 3 s: the mass and inertia of link 2 jump
# (piecewise-constant theta*(t), Eqs. 8, 73-75).  A second variant of the
# time variation, a slowly oscillating payload (sine), is in planar2_sine.yaml.
name: planar2_payload
description: Two-link arm of the paper with a payload that jumps on link 2
regressor: lumped
gravity: [0, -g, 0]
parameters:
  M1:  {value: 1.0,  unit: kg}
  M2:  {value: 1.0,  unit: kg, varies: {kind: steps, times: [1.0, 3.0], values: [1.0, 2.5, 1.0]}}
  l1:  {value: 1.0,  unit: m}
  l2:  {value: 1.0,  unit: m}
  lc1: {value: 0.5,  unit: m}
  lc2: {value: 0.5,  unit: m}
  I1:  {value: 0.083333, unit: kg*m^2}
  I2:  {value: 0.083333, unit: kg*m^2, varies: {kind: steps, times: [1.0, 3.0], values: [0.083333, 0.2, 0.083333]}}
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
