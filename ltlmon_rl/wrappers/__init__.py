"""Cost wrappers: LTL monitors around gymnasium environments.

:mod:`.wrapper` (:class:`LTLCostWrapper`, one env), :mod:`.vec_wrapper`
(:class:`VecLTLCostWrapper`, a stable-baselines3 VecEnv; imports stable-baselines3),
:mod:`.gym_vector` (:class:`LTLCostVectorWrapper`, a gymnasium vector env),
:mod:`.labelers` (propositions from states) and :mod:`.shield` (action filters).
Only the gymnasium ones are imported here.
"""

from .gym_vector import LTLCostVectorWrapper
from .labelers import FunctionLabeler, Labeler, SelfLabeler, make_labeler
from .wrapper import LTLCostWrapper

__all__ = ["FunctionLabeler", "LTLCostVectorWrapper", "LTLCostWrapper", "Labeler", "SelfLabeler", "make_labeler"]
