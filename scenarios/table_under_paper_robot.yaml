# Collision avoidance (issue 23, docs/obstacles.md): a table top reaches under the wrist of
# the paper's robot and the link-5 shell is pushed down towards it (a slow ramp along -x of its
# frame). Without the table the wrist goes through it; with it the braking-aware damper
# rows slow link 5 down before the safety distance and it slides along the table top.
# Self-collision between the links is checked too (5 cm capsules around each DH link).
name: table_under_paper_robot
description: "link-5 shell pushed down (ramp 0.1 m/s along -x of its frame) onto a table top under the wrist"
robot: ../configs/robot_5dof.yaml
initial_q: [0, pi, 0, pi/2, 0]
dt: 0.001
duration: 2.0
inputs:
  - {shell: link5, type: ramp, direction: [-1, 0, 0], speed: 0.1, duration: 2.0}
obstacles:
  - {type: box, name: table, position: [-0.3, 0, 0.455], size: [0.4, 1.0, 0.05], ignore_links: [link1]}
controller:
  damping: 0.1
  safety_distance: 0.02
  influence_distance: 0.15
methods:
  - {name: qp, label: "QP, table and self-collision as hard rows", controller: {solver: qp}}
  - {name: dls, label: "damped least squares scaled into the rows", controller: {solver: dls}}
  - {name: sns, label: "SNS, then scaled into the rows", controller: {solver: sns}}
psi: {shell: link5, definition: direction}
