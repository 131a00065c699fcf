"""Loading a trained model without executing anything from the file.

stable-baselines3 stores part of a model in ``model.zip`` as cloudpickled
objects (the policy class, the schedules, the spaces, our rules and
multipliers), and ``PPOLagrangian.load`` unpickles them: a crafted
``model.zip`` in a shared run directory runs code on ``eval`` or
``--resume``.  :func:`load_model` never unpickles.  It rebuilds the model from
the run's JSON (``config.json``, ``settings.json``), loads the network and
optimiser weights with ``torch.load(weights_only=True)`` (tensors only), and
reads the step count and the multipliers' state from the ``ltlmon.json``
member that :meth:`ltlmon_rl.algos.PPOLagrangian.save` adds to the zip.
SB3's own loader stays available behind ``unsafe=True`` (``--unsafe-load``),
with a warning, for models from elsewhere.
"""

from __future__ import annotations

import io
import json
import warnings
import zipfile
from pathlib import Path
from typing import Any

#: the zip member with what the safe loader needs beside the weights (plain JSON)
STATE_MEMBER = "ltlmon.json"


class UnsafeModelError(ValueError):
    """The model cannot be loaded without unpickling (an older or foreign ``model.zip``)."""


def model_state(model: Any) -> dict[str, Any]:
    """The JSON part of a saved model: step count, rule names and the multipliers' state."""
    return {"format": 1, "num_timesteps": int(model.num_timesteps), "rules": list(model.rule_names),
            "lagrange": model.lagrange.state_dict()}


def write_state(model: Any, path: str | Path) -> None:
    """Append :func:`model_state` to the zip SB3 has just written at ``path``."""
    with zipfile.ZipFile(path, "a") as archive:
        archive.writestr(STATE_MEMBER, json.dumps(model_state(model)))


def load_model(path: str | Path, env: Any, config: Any, *, settings: Any = None, unsafe: bool = False):
    """The :class:`~ltlmon_rl.algos.PPOLagrangian` saved at ``path``, on ``env``.

    ``config`` (a :class:`ltlmon_rl.training.RunConfig`) and ``settings`` (the
    run's effective :class:`~ltlmon_rl.training.Settings`; default: recomputed
    from the config) rebuild the architecture; the file provides only tensors
    and JSON.  ``unsafe=True`` uses SB3's unpickling loader instead."""
    from .algos import PPOLagrangian
    from .training import _algorithm

    path = Path(path)
    if unsafe:
        warnings.warn(f"loading {path} with stable-baselines3's loader, which unpickles objects from the file "
                      "and so runs any code a crafted file contains; only do this for files you trust",
                      stacklevel=2)
        return PPOLagrangian.load(path, env=env)
    import torch

    with zipfile.ZipFile(path) as archive:
        members = set(archive.namelist())
        if STATE_MEMBER not in members:
            raise UnsafeModelError(f"{path} has no {STATE_MEMBER} (saved before safe loading, or not by ltlmon-rl); "
                                   "it can only be loaded by unpickling: pass --unsafe-load if you trust it")
        state = json.loads(archive.read(STATE_MEMBER))

        def tensors(member: str) -> dict:
            return torch.load(io.BytesIO(archive.read(member)), map_location="cpu", weights_only=True)

        model = _algorithm(config, settings if settings is not None else config.settings(), env)
        if list(model.rule_names) != state["rules"]:
            raise ValueError(f"{path} was trained on rules {state['rules']}, the run's spec has "
                             f"{list(model.rule_names)}")
        model.policy.load_state_dict(tensors("policy.pth"))
        model.policy.optimizer.load_state_dict(tensors("policy.optimizer.pth"))
        if "policy.cost_optimizer.pth" in members:
            model.policy.cost_optimizer.load_state_dict(tensors("policy.cost_optimizer.pth"))
    model.num_timesteps = int(state["num_timesteps"])
    model.lagrange.load_state_dict(state["lagrange"])
    return model
