# Collision avoidance (issue 23, docs/obstacles.md): a UR5 stands next to a wall (the
# half-space y < -0.1 m) and its forearm shell is pushed obliquely into it, down-and-in at 45
# degrees (a fixed world direction, a slow ramp). The braking-aware damper rows stop the
# forearm before the safety distance (2 cm) and it slides along the wall: the push's
# component along the wall is kept. Self-collision of the arm's capsules is checked too.
name: ur5_wall
description: "UR5 forearm pushed into a wall at 45 degrees (ramp 0.1 m/s): it stops short and slides up"
robot: ../configs/robot_ur5_capsules.yaml
initial_q: [0, -1.2, 1.5, -0.3, 1.57, 0]
dt: 0.001
duration: 2.0
inputs:
  - {shell: forearm, type: ramp, frame: world, direction: [0, -1, 1], speed: 0.1, duration: 2.0}
obstacles:
  - {type: plane, name: wall, normal: [0, 1, 0], offset: -0.1}
controller:
  damping: 0.1
methods:
  - {name: qp, label: "QP, the wall and self-collision as hard rows", controller: {solver: qp}}
  - {name: dls, label: "damped least squares scaled into the rows", controller: {solver: dls}}
psi: {shell: forearm, definition: direction}
