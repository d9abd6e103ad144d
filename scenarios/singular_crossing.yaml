# Passing through a singular configuration: link 3 parallel to link 1 (theta2 = pi), where no
# joint can move the link-3 shell point along the shell frame's y. The person starts 0.15 rad
# before it and pushes along [1, 0.3, 0] (mostly u_d, a little along the singular direction),
# so the arm sweeps through theta2 = pi twice per period. No tick lands exactly on the
# singularity, so the undamped pseudo-inverse never raises (no fallback): it commands the huge
# near-singular velocities that only the joint limits stop. The damped methods stay sane.
name: singular_crossing
description: "link-3 shell pushed along [1, 0.3, 0] through theta2 = pi (link 3 parallel to link 1)"
robot: ../configs/robot_5dof.yaml
initial_q: [0, pi - 0.15, 0, pi/2, 0]
dt: 0.001
duration: 2.0
inputs:
  - {shell: link3, direction: [1, 0.3, 0], amplitude: 0.1, frequency: 1.0}
controller:
  damping: 0.1
methods:
  - {name: pseudo_inverse, label: "pseudo-inverse (eqs. 7-8), undamped", controller: {solver: pseudo_inverse}}
  - {name: dls, label: "damped least squares (eq. 9)", controller: {solver: dls}}
  - {name: variable_damping_svd, label: "variably damped SVD (eqs. 19, 29)", controller: {solver: variable_damping_svd}}
  - {name: sdls, label: "selectively damped least squares", controller: {solver: sdls}}
  - {name: qp, label: "QP (daqp)", controller: {solver: qp}}
psi: {shell: link3}
