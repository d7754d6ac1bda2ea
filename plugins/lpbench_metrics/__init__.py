"""The bundled lpbench metrics: the six of the benchmark paper (section II, A-F) and the ones lpbench adds.

Every metric reads one finished trial's :class:`~lpbench_core.trace.Trace` and returns named floats
(NaN where undefined); ``docs/metrics.md`` lists them with formulas, units and which direction is better.
"""
