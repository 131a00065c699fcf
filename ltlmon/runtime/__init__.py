"""Layer 5, run time: monitors stepped over letters (:class:`Monitor`, and
many at once with numpy in :class:`MonitorBank`), per-rule costs
(:class:`CostModel`, :class:`VectorCostModel`) and spec files.

The names below are those the former module ``ltlmon.runtime`` had, so that
``from ltlmon.runtime import Monitor`` keeps working; new code imports them
from ``ltlmon``.
"""

from ..errors import EmptyTraceError, LetterError, NoFiniteOutputError
from .letters import Letter, LetterEncoder
from .bank import MonitorBank
from .monitor import VERDICT_CODES, Monitor

__all__ = ["VERDICT_CODES", "EmptyTraceError", "Letter", "LetterEncoder", "LetterError", "Monitor",
           "MonitorBank", "NoFiniteOutputError"]
