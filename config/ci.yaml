# Reduced configuration for CI (tests/test_pipeline.py): the same DAG with 12 states
# and a coarser mesh, end to end in a few minutes on 2 cores.  Merged over config.yaml.
steady:
  order: 16
  mesh_tol: 1.0e-8
  tol: 1.0e-8
  max_panels: 200
  bo_step: 40

chains:
  - {delta: 0.85, bo: [250, 304, 350, 400]}
  - {delta: 0.93, bo: [250, 304, 350, 400]}
  - {delta: 1.05, bo: [250, 304, 350, 400]}

fig1:
  enabled: false
  delta: 0.97
  bo: 490
  t_end: null

fig2: {delta: 0.93, bo: [250, 304, 350, 400]}
fig3:
  top: {delta: 0.93, bo: 304}
  bottom: {bo: 304, delta: [0.85, 0.93, 1.05]}

fit:
  min_aspect_ratio: 5
  bootstrap: 500
  # |lambda_CI - 0.684| must stay below this, and |lambda_CI - lambda_full| below
  # full_run_tolerance (justification: README, "lambda in CI")
  lambda_tolerance: 0.15
  full_run_tolerance: 0.05

benchmarks:
  bie: {repeats: 1, quick: true}
