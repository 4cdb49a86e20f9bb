# A single link turning about a vertical axis: D = J, C = 0, phi = 0 (the scalar case of the robust laws).
name: rotor1
description: One revolute link about a vertical axis (no gravity torque), J = mass lc^2 + I
regressor: lumped
gravity: [0, 0, -g]
parameters:
  mass: {value: 2.0, unit: kg}
  lc:   {value: 0.5, unit: m}
  I:    {value: 0.1, unit: kg*m^2}
  g:    {value: 9.81, unit: m/s^2}
theta: [mass*lc**2, I]
joints:
  - name: axis
    type: revolute
    planar: {length: 1.0}
    link: {name: bar, mass: mass, com: [lc, 0, 0], inertia: {ixx: 0, iyy: I, izz: I, ixy: 0, ixz: 0, iyz: 0}}
