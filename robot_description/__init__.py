"""The bundled robot: a MiR100 base with a UR10 arm and an RG6 gripper holding a payload."""
