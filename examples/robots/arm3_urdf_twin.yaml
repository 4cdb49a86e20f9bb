# The 3-DOF arm of arm3_dh.urdf written with Spong standard DH rows,
# A_i = Rz(q_i + theta)·Tz(d)·Tx(a)·Rx(alpha).  tests/test_urdf.py checks that
# both files describe the same robot (link poses, inertias, joint axes and,
# when modelgen.dynamics is available, D(q), C(q, qd)·qd and phi(q)).
#
# How the numbers were obtained (numpy, independently of modelgen.urdf):
# * frame 0 sits at the waist joint origin of the URDF, z0 along the waist
#   axis, x0 along the common normal to the shoulder axis (so theta_1 = 0 and
#   the base needs no rotation);
# * frames 1 and 2 follow Spong's rules (z_i along joint i+1, x_i along the
#   common normal; d = 0 for the parallel shoulder/elbow axes); frame 3 has
#   z3 parallel to z2 and x3 pointing at the URDF tool-centre point;
# * joint zero angles and directions are those of the URDF (theta offsets);
# * the link inertials are the URDF ones, with the elbow housing merged into
#   the upper arm and the tool into the forearm, re-expressed in the DH link
#   frames (com = R^T (c - o), I = R^T I R), printed to 15 significant digits.
name: arm3_twin
description: 3-DOF spatial arm, DH twin of examples/robots/arm3_dh.urdf
regressor: standard
gravity: [0, 0, -9.81]
base:
  xyz: [0.1, -0.05, 0.22]
  rpy: [0, 0, 0]
joints:
  - name: waist
    type: revolute
    dh: {a: 0.0577368815956475, alpha: pi/2, d: 0.15, theta: 0}
    link:
      name: turret
      mass: 4.2
      com: [-0.0457901716099307, -0.07, -0.0189017491390922]
      inertia: {ixx: 0.0477196160899322, iyy: 0.0315289508811382, izz: 0.0457514330289296, ixy: -0.00494299197167452, ixz: -0.00327827623879368, iyz: -0.00153449387484459}
  - name: shoulder
    type: revolute
    dh: {a: 0.400499687890016, alpha: 0, d: 0, theta: -0.200041604278057}
    link:
      name: upper_arm
      mass: 3.9
      com: [-0.159569892911483, -0.00793880064236229, -0.0548650726463109]
      inertia: {ixx: 0.0189845030959208, iyy: 0.117662275481427, izz: 0.113413221422652, ixy: -0.0115299506365423, ixz: 0.0183217616658825, iyz: 0.00178102634281556}
  - name: elbow
    type: revolute
    dh: {a: 0.375618791639677, alpha: 0, d: 0, theta: 0.0883165831607852}
    link:
      name: forearm
      mass: 2.5
      com: [-0.18117031834374, 0.00235696330146111, -0.0635967055361019]
      inertia: {ixx: 0.00597869769947064, iyy: 0.0466508522057745, izz: 0.0454171893249491, ixy: -0.00459417672348403, ixz: 0.00283053718656065, iyz: 0.000446176603950531}
