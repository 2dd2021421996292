# Workflow configuration (validated against config/schema.yaml).
# Benchmarks of the boundary-integral core (issue: BIE core).
benchmarks:
  bie:
    repeats: 5          # timing repeats; the median is reported
    quick: false        # true: only the 4 coarsest resolutions per variant
