"""nav2's MPPI controller (nav2_mppi_controller) as the bundled local planner ``mppi``."""
