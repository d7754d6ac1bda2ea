"""The pybullet simulator: the MiR100 + UR10 + RG6 robot driven through its wheels in a world of primitives.

Import :mod:`lpbench_pybullet.sim` for the simulator itself; this package imports nothing heavy so the
plugin registry can list it without loading pybullet.
"""
