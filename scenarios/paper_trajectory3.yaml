# Trajectory 3 of Table 3 (paper section 6.2): D = 100 mm, f = 3 Hz on the link-3 shell.
# Initial configuration derived in docs/reproduction.md: link 3 parallel to (and pointing
# the same way as) link 1, link 5 parallel to u_d; u_d = +x of the shell frame.
name: paper_trajectory3
description: "Table 3, trajectory 3: D = 0.1 m, f = 3 Hz, link-3 shell pushed along u_d (link 5)"
robot: ../configs/robot_5dof.yaml
initial_q: [0, pi, 0, pi/2, 0]
dt: 0.001
duration: 2.0
inputs:
  - {shell: link3, direction: [1, 0, 0], amplitude: 0.1, frequency: 3}
controller:
  damping: 0.1      # lambda^2 = 0.1 (paper section 6.2)
  limiter: clip
methods:
  - {name: dls, label: "damped least squares (eq. 9)", controller: {solver: dls}}
  - {name: jacobian_transpose, label: "Jacobian transpose (eqs. 10-13)", controller: {solver: jacobian_transpose}}
  - {name: variable_damping_svd, label: "variably damped SVD (eqs. 19, 29)", controller: {solver: variable_damping_svd}}
  - {name: sns, label: "SNS (Flacco et al. 2015)", controller: {solver: sns}}
  - {name: qp_least_squares, label: "QP, least squares", controller: {solver: qp, objective: least_squares}}
  - {name: qp, label: "QP, direction-keeping (default)", controller: {solver: qp}}
psi: {shell: link3, definition: line}
