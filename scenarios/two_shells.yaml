# Whole-body guidance: both shells pushed at once in different directions (the case the QP
# exists for). Link 3 along u_d as in Table 3 trajectory 1; link 5 sideways (its shell frame's
# y) at a different frequency, half a second later. The closed forms sum per-shell solutions
# (eq. 27), the QP weighs all four task terms in one problem.
name: two_shells
description: "link-3 shell along u_d (0.1 m, 1 Hz) and link-5 shell along its y (0.05 m, 0.7 Hz, from t = 0.5 s)"
robot: ../configs/robot_5dof.yaml
initial_q: [0, pi, 0, pi/2, 0]
dt: 0.001
duration: 2.0
inputs:
  - {shell: link3, direction: [1, 0, 0], amplitude: 0.1, frequency: 1.0}
  - {shell: link5, direction: [0, 1, 0], amplitude: 0.05, frequency: 0.7, start: 0.5}
controller:
  damping: 0.1
methods:
  - {name: dls, label: "damped least squares, summed (eq. 27)", controller: {solver: dls}}
  - {name: jacobian_transpose, label: "Jacobian transpose, summed", controller: {solver: jacobian_transpose}}
  - {name: variable_damping_svd, label: "variably damped SVD, summed", controller: {solver: variable_damping_svd}}
  - {name: sns, label: "SNS, link 3 before link 5", controller: {solver: sns}}
  - {name: qp_least_squares, label: "QP, least squares", controller: {solver: qp, objective: least_squares}}
  - {name: qp, label: "QP, direction-keeping, both shells in one problem", controller: {solver: qp}}
  - name: qp_link5_first
    label: "QP, link-5 shell weighted 10x"
    controller:
      solver: qp
      weights: {link5: {translation: 10.0, rotation: 10.0}}
psi: {shell: link3}
