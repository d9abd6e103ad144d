# A 7-DOF URDF robot with two shells, to test that any serial robot can be driven.
name: iiwa7_like
urdf: iiwa7.urdf
# URDF files carry no acceleration limits.
default_acceleration_limit: 10.0
joints:
  - {name: joint_a7, acceleration_limit: 20.0}
shells:
  - name: upper_arm
    link: link3          # extends along its z axis to joint_a4
    dofs: [tx, ty, rz]
  - name: forearm
    link: link5          # extends along its z axis to joint_a6
    dofs: [tx, ty, rz]
