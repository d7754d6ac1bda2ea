"""lpbench's OMPL global planner: sampling-based paths for the robot's footprint on the known map."""
