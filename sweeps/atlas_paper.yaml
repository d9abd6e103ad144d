# The intuitiveness atlas of the paper's robot (docs/sweeps.md): psi of every strategy over
# the workspace (joint-2 and joint-3 angles) and the push direction on the link-3 shell's
# plane, for trajectory 1 of Table 3 (D = 0.1 m, f = 1 Hz) cut to 0.5 s: the hand's first
# stroke out (0-0.25 s) and back (0.25-0.5 s).
# 7 x 3 x 12 x 5 = 1260 cells (1008 without SNS); also the throughput
# benchmark's sweep (benchmarks/sweep.py). Regenerate the docs' figures with `make atlas`.
name: atlas_paper
description: "psi over joint-2 angle x joint-3 angle x push direction, per strategy"
scenario: ../scenarios/paper_trajectory1.yaml
set:
  duration: 0.5
axes:
  pose:
    grid:
      joint2: {linear: [pi/2, 3*pi/2], n: 7}
      joint3: [0, pi/4, pi/2]
  push: {linear: [0, 360], n: 12, endpoint: false}
  # "sns?" (quoted: YAML) is optional: skipped until SNS is registered (issue 10)
  method: [dls, jacobian_transpose, variable_damping_svd, "sns?", qp]
