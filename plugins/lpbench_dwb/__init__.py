"""nav2's DWB local planner for lpbench: dynamic-window sampling, rollouts and trajectory critics."""
