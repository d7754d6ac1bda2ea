# DWB's reliability beyond the paper's seeds and tasks: every office task, mapped and with obstacles
# missing from the map, the office with the arm moving, and the unmapped variants of the other worlds'
# tasks, with base seed 7 (sii2023 uses 2023). Each row should reach the goal in at least 9 of 10.
# Run with `lpbench run campaigns/dwb_reliability.yaml --out dwb_reliability --workers 2`.
name: dwb_reliability
description: DWB on every office task and the unmapped variants, other seeds than sii2023's
base_seed: 7
trials: 10
scenarios:
  - {label: office-main, world: office, variant: static, task: main}
  - {label: office-main-u, world: office, variant: unmapped, task: main}
  - {label: office-main-arm, world: office, variant: arm_moving, task: main}
  - {label: office-mail, world: office, variant: static, task: mail_run}
  - {label: office-mail-u, world: office, variant: unmapped, task: mail_run}
  - {label: playground-main-u, world: playground, variant: unmapped, task: main}
  - {label: playground-south-u, world: playground, variant: unmapped, task: south}
  - {label: warehouse-main-u, world: warehouse, variant: unmapped, task: main}
  - {label: warehouse-restock-u, world: warehouse, variant: unmapped, task: restock}
planners:
  dwb: {plugin: dwb}
settings:
  timeout: 300
