# The paper's Table I (SII 2023, "Benchmarking local motion planners for navigation of mobile
# manipulators"): seven scenarios x DWB and TEB x 10 trials. Rows as in the paper: A playground,
# B office, C warehouse; a prime marks obstacles missing from the map; B'' moves the arm while the
# base drives. Run with `lpbench run campaigns/sii2023.yaml --out sii2023`.
name: sii2023
description: The paper's seven scenarios, DWB and TEB, 10 trials each
base_seed: 2023
trials: 10
scenarios:
  - {label: A, world: playground, variant: static, task: main}
  - {label: A', world: playground, variant: unmapped, task: main}
  - {label: B, world: office, variant: static, task: main}
  - {label: B', world: office, variant: unmapped, task: main}
  - {label: B'', world: office, variant: arm_moving, task: main}
  - {label: C, world: warehouse, variant: static, task: main}
  - {label: C', world: warehouse, variant: unmapped, task: main}
planners:
  dwb: {plugin: dwb}
  teb: {plugin: teb}
settings:
  timeout: 300
