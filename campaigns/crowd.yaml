# Among people: the three worlds' crowd variants, whose pedestrians walk by the social force model and
# react to the robot (docs/worlds.md, People). DWB sees people in its scans only, as nav2's does; TEB
# also gets those its lasers see as tracked obstacles (position, velocity and radius, with seeded tracker
# errors) and predicts them along its band, as teb_local_planner's dynamic obstacles; teb-scan is TEB
# without them.
# The social metrics are in docs/metrics.md, Among people. Run with
# `lpbench run campaigns/crowd.yaml --out crowd`.
name: crowd
description: DWB and TEB, with and without tracked people, in the three crowd variants
base_seed: 2026
trials: 10
scenarios:
  - {label: A-crowd, world: playground, variant: crowd, task: main}
  - {label: B-crowd, world: office, variant: crowd, task: main}
  - {label: C-crowd, world: warehouse, variant: crowd, task: main}
planners:
  dwb: {plugin: dwb}
  teb: {plugin: teb}
  teb-scan: {plugin: teb, params: {include_dynamic_obstacles: false}}
settings:
  timeout: 300
  track_people: true
