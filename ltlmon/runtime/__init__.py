"""Layer 5, run time: monitors stepped over letters (:class:`Monitor`, and
many at once with numpy in :class:`MonitorBank`), per-rule costs
(:class:`CostModel`, :class:`VectorCostModel`) and spec files."""
