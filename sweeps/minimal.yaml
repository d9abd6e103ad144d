# The smallest sweep (docs/sweeps.md): two damping values x two methods = 4 cells.
scenario: ../scenarios/paper_trajectory2.yaml   # relative to this file
axes:
  controller.damping: [0.01, 0.1]
  method: [dls, qp]
