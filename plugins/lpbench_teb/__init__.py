"""Timed elastic band (TEB) local planner for lpbench: the band of Rösmann et al. optimised with IPOPT."""
