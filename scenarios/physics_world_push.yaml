# A person pushes the link-3 shell along a fixed world line (not along a direction that turns
# with the link, as Table 3 does), in the physics simulation (docs/physics.md): the shell
# springs, the hand's impedance and the joint servos in MuJoCo, with realistic encoders.
# World -x is the shell's u_d at the start (docs/reproduction.md's pose); then the hand goes
# up by 5 cm, along the link axis, which the shell cannot sense: the person feels the robot.
name: physics_world_push
description: "physics: link-3 shell pushed 12 cm along world -x, then 5 cm up (axial), dls vs QP"
robot: ../configs/robot_5dof.yaml
initial_q: [0, pi, 0, pi/2, 0]
dt: 0.001
duration: 2.0
inputs:   # the kinematic counterpart (and psi's shell); physics.paths replaces it in MuJoCo
  - {shell: link3, direction: [1, 0, 0], amplitude: 0.1, frequency: 0.5}
controller: {damping: 0.1, limiter: clip}
methods:
  - {name: dls, label: "damped least squares (eq. 9)", controller: {solver: dls}}
  - {name: qp, label: "QP (daqp)", controller: {solver: qp}}
psi: {shell: link3, definition: line}
simulation: physics
physics:
  timestep: 0.0005
  hand: {stiffness: 400, damping: 15}            # a relaxed arm (docs/physics.md, sources)
  servo: {kv: 50, force_limit: 150, armature: 0.05}
  encoders: {noise_translation: 2.0e-5, resolution_translation: 1.0e-5,
             noise_rotation: 2.0e-4, resolution_rotation: 1.0e-4, seed: 1}
  paths:
    link3:
      type: waypoints
      points: [[-0.12, -0.1885, 0.48225], [-0.12, -0.1885, 0.53225]]
      times: [1.2, 1.8]
      profile: smooth
