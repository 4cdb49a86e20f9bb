# BROKEN: time-varying parameter a1 is the DH length a of joint 1
name: dh2
gravity: [0, 0, -9.81]
parameters:
  a1: {value: 0.5, unit: m, varies: {kind: sine, amplitude: 0.1, omega: 2.0}}
  a2: {value: 0.4, unit: m}
  m1: {value: 2.0, unit: kg}
  m2: {value: 1.5, unit: kg}
joints:
  - name: j1
    type: revolute
    dh: {a: a1, alpha: 0, d: 0, theta: 0}
    link:
      mass: m1
      com: [-0.25, 0, 0]
      inertia: [0.01, 0.05, 0.05, 0, 0, 0]
  - name: j2
    type: revolute
    dh: {a: a2, alpha: 0, d: 0, theta: 0}
    link:
      mass: m2
      com: [-0.2, 0, 0]
      inertia: [0.01, 0.03, 0.03, 0, 0, 0]
