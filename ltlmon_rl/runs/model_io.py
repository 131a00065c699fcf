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

A save is complete when its zip is in place: :func:`ltlmon_rl.runs.checkpoints.save_run`
writes the zip, its ``ltlmon.json`` and (for a normalised run) its statistics
(:data:`ltlmon_rl.runs.normalization.MEMBER`) under a temporary name and renames it into
place (:mod:`ltlmon_rl.runs.atomic`).  :func:`check_saved` tells a readable, complete
save from a truncated or cut-off one, with the reason, for ``--resume``.
"""

from __future__ import annotations

import io
import json
import warnings
import zipfile
from pathlib import Path
from typing import Any

import torch
from stable_baselines3.common.save_util import recursive_getattr

from ..algos import PPOLagrangian, SACLagrangian
from ..registry import METHODS
from ..algos.state import STATE_MEMBER, model_state, write_state  # noqa: F401  (model_state, write_state: re-exported)
from .atomic import read_json
from .build import build_algorithm
from .normalization import FILE, MEMBER as STATS_MEMBER, read_stats



class UnsafeModelError(ValueError):
    """The model cannot be loaded without unpickling (an older or foreign ``model.zip``)."""


class IncompleteSave(ValueError):
    """A saved model that cannot be read, or lacks a part (the message says which and why)."""


def _broken(path: Path, error: BaseException) -> IncompleteSave:
    return IncompleteSave(f"{path}: not a readable zip file, truncated or damaged ({type(error).__name__}: "
                          f"{str(error).splitlines()[0] if str(error) else 'no detail'})")


def saved_steps(path: str | Path) -> int:
    """The step count of a saved model, read from the JSON part SB3 writes (nothing
    unpickled); :class:`IncompleteSave` for a file that is no readable model zip."""
    path = Path(path)
    try:
        with zipfile.ZipFile(path) as archive:
            return int(json.loads(archive.read("data"))["num_timesteps"])
    except (zipfile.BadZipFile, zipfile.LargeZipFile, OSError, EOFError) as error:
        raise _broken(path, error) from None
    except KeyError as error:
        raise IncompleteSave(f"{path}: no {error.args[0]!r} in its data (not a stable-baselines3 model)") from None
    except (ValueError, TypeError) as error:      # JSON, or a step count that is no number
        raise IncompleteSave(f"{path}: its data member is damaged ({error})") from None


def check_saved(path: str | Path, needs_state: bool = True, needs_stats: bool = False) -> int:
    """The step count of the save at ``path`` if it is readable and complete: every member's
    checksum right, its :data:`STATE_MEMBER` there (unless ``needs_state`` is false: a model
    loaded by unpickling), and with ``needs_stats`` its normalisation statistics (the zip's
    member, or the file beside it for an older save).  Else :class:`IncompleteSave`."""
    path = Path(path)
    steps = saved_steps(path)
    try:
        with zipfile.ZipFile(path) as archive:
            bad = archive.testzip()
            members = set(archive.namelist())
            state = archive.read(STATE_MEMBER) if bad is None and STATE_MEMBER in members else None
    except (zipfile.BadZipFile, OSError, EOFError) as error:
        raise _broken(path, error) from None
    if bad is not None:
        raise IncompleteSave(f"{path}: its member {bad} is damaged (bad checksum)")
    if needs_state and STATE_MEMBER not in members:
        raise IncompleteSave(f"{path}: no {STATE_MEMBER} (a save cut off before it was complete, or one from "
                             "before safe loading, which only --unsafe-load reads)")
    if needs_state:
        try:
            parsed = json.loads(state)
        except ValueError as error:
            raise IncompleteSave(f"{path}: its {STATE_MEMBER} is damaged ({error})") from None
        missing = [k for k in ("num_timesteps", "rules", "lagrange") if not isinstance(parsed, dict) or k not in parsed]
        if missing:
            raise IncompleteSave(f"{path}: its {STATE_MEMBER} has no {missing[0]!r}")
    if needs_stats and STATS_MEMBER not in members and not stats_beside(path).exists():
        raise IncompleteSave(f"{path}: no normalisation statistics (neither its {STATS_MEMBER} member nor "
                             f"{stats_beside(path).name} beside it)")
    return steps


def stats_beside(model: str | Path) -> Path:
    """Where older saves keep the normalisation statistics of ``model``: ``normalize.json``
    beside ``model.zip``, ``normalize_<N>_steps.json`` beside ``model_<N>_steps.zip``."""
    model = Path(model)
    if model.name == "model.zip":
        return model.with_name(FILE)
    return model.with_name(model.name.replace("model_", "normalize_", 1).replace(".zip", ".json"))


def saved_stats(model: str | Path) -> tuple[dict[str, Any], str] | None:
    """The normalisation statistics saved with ``model`` and where they were read: the zip's
    member, else (a save from before it) the file beside it; None when there are none.
    Damaged statistics are a :class:`ltlmon_rl.runs.atomic.DamagedFile` naming the file and key."""
    model = Path(model)
    try:
        with zipfile.ZipFile(model) as archive:
            raw = archive.read(STATS_MEMBER) if STATS_MEMBER in archive.namelist() else None
    except FileNotFoundError:
        raw = None
    except (zipfile.BadZipFile, OSError, EOFError) as error:
        raise _broken(model, error) from None
    if raw is not None:
        where = f"{model}:{STATS_MEMBER}"
        try:
            data = json.loads(raw)
        except ValueError as error:
            raise IncompleteSave(f"{where}: not valid JSON ({error})") from None
        return read_stats(data, where), where
    beside = stats_beside(model)
    if not beside.exists():
        return None
    return read_stats(read_json(beside, "the normalisation statistics"), beside), str(beside)


def write_stats_member(path: str | Path, stats: dict[str, Any]) -> None:
    """Append the normalisation statistics ``stats`` to the zip at ``path`` (before it is renamed
    into place: the model and its statistics are one file)."""
    with zipfile.ZipFile(path, "a") as archive:
        archive.writestr(STATS_MEMBER, json.dumps(stats))


def load_model(path: str | Path, env: Any, config: Any, *, settings: Any = None, unsafe: bool = False):
    """The :class:`~ltlmon_rl.algos.PPOLagrangian` saved at ``path``, on ``env``.

    ``config`` (a :class:`ltlmon_rl.runs.config.RunConfig`) and ``settings`` (the
    run's effective :class:`~ltlmon_rl.runs.config.Settings`; default: recomputed
    from the config) rebuild the architecture; the file provides only tensors
    and JSON.  ``unsafe=True`` uses SB3's unpickling loader instead."""
    path = Path(path)
    if unsafe:
        warnings.warn(f"loading {path} with stable-baselines3's loader, which unpickles objects from the file "
                      "and so runs any code a crafted file contains; only do this for files you trust",
                      stacklevel=2)
        try:
            return (SACLagrangian if METHODS[config.method].algorithm == "sac" else PPOLagrangian).load(path, env=env)
        except ModuleNotFoundError as error:
            # pickled under a module name of ltlmon or ltlmon_rl that no longer exists (the flat
            # layout before the layers): refused, as a model without its JSON state is refused
            # by the safe loader; there is no alias of the old names to unpickle it with
            if not (error.name or "").startswith(("ltlmon.", "ltlmon_rl.")):
                raise
            raise UnsafeModelError(f"{path} pickles objects under {error.name}, a module name of an older ltlmon-rl "
                                   "(saved before safe loading); this version cannot load it, even by "
                                   "unpickling: train the run again") from None
    return fill_model(build_algorithm(config, settings if settings is not None else config.settings(), env), path,
                      config)


def fill_model(model: PPOLagrangian, path: str | Path, config: Any = None) -> PPOLagrangian:
    """Fill ``model`` (built for the run: :func:`ltlmon_rl.runs.build.build_algorithm`) with what
    :meth:`PPOLagrangian.save` wrote at ``path``: the network and optimiser weights (tensors
    only), the step count and the multipliers' state (its :data:`STATE_MEMBER`); nothing is
    unpickled.  ``config`` names the run in the error for a network that does not fit."""
    path = Path(path)
    try:
        archive = zipfile.ZipFile(path)
    except FileNotFoundError:
        raise FileNotFoundError(f"{path}: no such file (no trained model: a training that did not finish "
                                "goes on with ltlmon-rl train --resume)") from None
    except (zipfile.BadZipFile, OSError, EOFError) as error:
        raise _broken(path, error) from None
    with archive:
        members = set(archive.namelist())
        if STATE_MEMBER not in members:
            raise UnsafeModelError(f"{path} has no {STATE_MEMBER} (saved before safe loading, or not by ltlmon-rl); "
                                   "it can only be loaded by unpickling: pass --unsafe-load if you trust it")
        try:
            state = json.loads(archive.read(STATE_MEMBER))
            if not isinstance(state, dict):
                raise ValueError("not a JSON object")
            for key in ("rules", "num_timesteps", "lagrange"):
                if key not in state:
                    raise ValueError(f"no {key!r}")
        except (ValueError, zipfile.BadZipFile, OSError, EOFError) as error:
            raise IncompleteSave(f"{path}: its {STATE_MEMBER} is damaged ({error})") from None

        def tensors(member: str) -> dict:
            if member not in members:
                raise IncompleteSave(f"{path}: no {member} (not a model of ltlmon-rl, or a damaged one)")
            try:
                return torch.load(io.BytesIO(archive.read(member)), map_location="cpu", weights_only=True)
            except (zipfile.BadZipFile, OSError, EOFError, RuntimeError) as error:
                raise IncompleteSave(f"{path}: its {member} is damaged ({str(error).splitlines()[0]})") from None

        if list(model.rule_names) != state["rules"]:
            raise ValueError(f"{path} was trained on rules {state['rules']}, the run's spec has "
                             f"{list(model.rule_names)}")
        names, variables = model._get_torch_save_params()
        try:
            # what SB3's save wrote, module by module and optimiser by optimiser (PPO: the policy
            # and its optimisers; SAC: the policy, actor and critic optimisers, the cost critics)
            for name in names:
                recursive_getattr(model, name).load_state_dict(tensors(f"{name}.pth"))
            if variables:       # SAC's entropy temperature: set in place, its optimiser holds it
                saved = tensors("pytorch_variables.pth")
                for name in variables:
                    if saved.get(name) is not None:
                        recursive_getattr(model, name).data.copy_(saved[name])
        except (RuntimeError, ValueError, KeyError) as error:
            if isinstance(error, IncompleteSave):
                raise
            # another method's or environment's network (another observation, another cost head)
            first = next((line.strip() for line in str(error).splitlines() if "size mismatch" in line
                          or "Missing key" in line or "Unexpected key" in line), str(error).splitlines()[0])
            run = ("" if config is None else f" ({config.method} on {config.env}, "
                   f"{'with' if config.observes_automaton() else 'without'} the automaton state)")
            raise ValueError(f"{path}: its network does not fit this run's{run}: "
                             f"saved by another method or run? ({first.rstrip('.')})") from None
    try:
        model.num_timesteps = int(state["num_timesteps"])
        model.lagrange.load_state_dict(state["lagrange"])
    except (TypeError, ValueError, AttributeError) as error:
        raise IncompleteSave(f"{path}: its {STATE_MEMBER} is damaged ({error})") from None
    return model
