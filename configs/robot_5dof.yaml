# The 5-DOF robot of the founding paper (Beaudoin, Laliberte, Gosselin).
# Kinematics: Table 1, distal DH convention, frame i -> i+1 = Rz(theta_i) Tz(b_i) Tx(a_i) Rx(alpha_i),
# theta_i = q_i + theta_offset. Limits: Table 2. Units: m, rad, s.
name: paper_5dof
dh:
  - {a: 0.0, b: 0.2905, alpha: pi/2}
  - {a: 0.0, b: 0.1885, alpha: pi/2}
  - {a: 0.0, b: 0.3835, alpha: pi/2}
  - {a: 0.0, b: 0.1745, alpha: pi/2}
  - {a: 0.0, b: 0.1900, alpha: pi/2}
joints:
  - {name: joint1, velocity_limit: 4*pi/3, acceleration_limit: 22}
  - {name: joint2, velocity_limit: 4*pi/3, acceleration_limit: 22}
  - {name: joint3, velocity_limit: 4*pi/3, acceleration_limit: 54}
  - {name: joint4, velocity_limit: 4*pi/3, acceleration_limit: 54}
  - {name: joint5, velocity_limit: 2*pi, acceleration_limit: 60}
# Two 3-DOF shells (paper section 4): two translations perpendicular to the link axis (the
# link's z axis, along which the link extends by b_i) and one rotation about it. The paper does
# not say where on the link a shell sits: we put its reference point at mid-link. Gains, ranges
# and deadbands are shellguide's documented defaults (docs/conventions.md).
shells:
  - name: link3
    link: link3
    point: [0.0, 0.0, 0.19175]
    dofs: [tx, ty, rz]
    reacting_joints: [joint1, joint2, joint3]
  - name: link5
    link: link5
    point: [0.0, 0.0, 0.095]
    dofs: [tx, ty, rz]
    reacting_joints: [joint1, joint2, joint3, joint4, joint5]
