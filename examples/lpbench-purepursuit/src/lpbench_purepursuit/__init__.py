"""lpbench-purepursuit: a regulated pure-pursuit local planner, registered with lpbench as ``purepursuit``.

See the distribution's README for how it is installed, configured and benchmarked.
"""
