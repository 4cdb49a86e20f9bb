# A Stanford-like RRP arm (revolute waist, revolute shoulder, prismatic boom),
# standard DH rows (Spong: A = Rz(theta)·Tz(d)·Tx(a)·Rx(alpha), link frame at
# the distal end).  For the prismatic joint q3 adds to d3, so d3 below is the
# boom offset at q3 = 0.  The geometry follows the layout of the Stanford arm
# (Paul 1981; Corke's mdl_stanford) but the inertials are illustrative, not
# measured: full inertia tensors about the centre of mass in the DH link frame,
# positive definite and obeying the triangle inequality.
name: rrp3
description: Stanford-like RRP arm (revolute, revolute, prismatic), illustrative inertials
regressor: standard
gravity: [0, 0, -9.81]
joints:
  - name: waist
    type: revolute
    dh: {a: 0, alpha: -pi/2, d: 0.412, theta: 0}
    limits: {lower: -2.97, upper: 2.97}
    link:
      name: column
      mass: 9.3
      # frame 1 at the shoulder; z0 is -y1, so the column lies along +y1
      com: [0.0, 0.175, -0.011]
      inertia: {ixx: 0.0448487, iyy: 0.0302382, izz: 0.0399131, ixy: 0.0014302, ixz: -0.0001542, iyz: -0.0010126}
  - name: shoulder
    type: revolute
    dh: {a: 0, alpha: pi/2, d: 0.154, theta: 0}
    limits: {lower: -1.75, upper: 1.75}
    link:
      name: shoulder_housing
      mass: 5.0
      com: [0.0, -0.02, 0.06]
      inertia: {ixx: 0.030161, iyy: 0.0343965, izz: 0.0124425, ixy: -0.0011325, ixz: -0.0008382, iyz: -0.0029502}
  - name: boom
    type: prismatic
    dh: {a: 0.02, alpha: 0, d: 0.25, theta: -pi/2}
    limits: {lower: 0.0, upper: 0.6}
    link:
      name: boom
      mass: 4.25
      # the boom's centre of mass trails 0.3 m behind its tip (frame 3)
      com: [0.0, 0.01, -0.3]
      inertia: {ixx: 0.0991343, iyy: 0.0996964, izz: 0.0071693, ixy: -0.0005127, ixz: 0.0089648, iyz: 0.0053088}
