"""What a saved :class:`~ltlmon_rl.algos.PPOLagrangian` keeps beside its weights, as plain JSON: the
zip member :data:`STATE_MEMBER` (step count, rule names, the multipliers' state) that lets
:func:`ltlmon_rl.runs.model_io.load_model` fill a freshly built model without unpickling anything."""

from __future__ import annotations

import json
import zipfile
from pathlib import Path
from typing import Any

#: the zip member with what the safe loader needs beside the weights (plain JSON)
STATE_MEMBER = "ltlmon.json"


def model_state(model: Any) -> dict[str, Any]:
    """The JSON part of a saved model: step count, rule names and the multipliers' state."""
    return {"format": 1, "num_timesteps": int(model.num_timesteps), "rules": list(model.rule_names),
            "lagrange": model.lagrange.state_dict()}


def write_state(model: Any, path: str | Path) -> None:
    """Append :func:`model_state` to the zip SB3 has just written at ``path``."""
    with zipfile.ZipFile(path, "a") as archive:
        archive.writestr(STATE_MEMBER, json.dumps(model_state(model)))
