# Universal Robots UR5 (tests/data/urdf: the ros-industrial description from
# example-robot-data, meshes not shipped) with collision capsules around its kinematic chain
# (docs/obstacles.md: the URDF's collision meshes are not here, so `source: capsules`).
# The URDF is read from the repository's tests/data: this file (and scenarios/ur5_wall.yaml)
# works in a checkout, not from an installed wheel.
# URDF files carry no acceleration limits: 10 rad/s^2 for every joint. Units: m, rad, s.
name: ur5_capsules
urdf: ../tests/data/urdf/ur5_robot.urdf
default_acceleration_limit: 10.0
shells:
  - {name: forearm, link: forearm_link, dofs: [tx, ty, rz]}
  - {name: upper_arm, link: upper_arm_link, dofs: [tx, ty, rz]}
collision:
  source: capsules
  radius: 0.05
  safety_distance: 0.02
  influence_distance: 0.15
  self_collision:
    # pairs whose capsules are always within 3 cm of each other (300 random poses): the
    # wrist's short links, and the shoulder against the base; an SRDF would disable them
    exclude:
      - [base_link, upper_arm_link]
      - [forearm_link, wrist_2_link]
      - [forearm_link, wrist_3_link]
      - [wrist_1_link, wrist_3_link]
      - [wrist_1_link, ee_link]
      - [wrist_1_link, tool0]
