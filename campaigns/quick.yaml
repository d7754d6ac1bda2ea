# The built-in default of `lpbench run`: both bundled local planners on the playground, with and
# without obstacles missing from the map, two trials each. A few minutes on a 2-core machine.
name: quick
description: DWB vs TEB on the playground, static and with unmapped obstacles
base_seed: 2023
trials: 2
scenarios:
  - {label: A, world: playground, variant: static, task: main}
  - {label: A', world: playground, variant: unmapped, task: main}
planners:
  dwb: {plugin: dwb}
  teb: {plugin: teb}
