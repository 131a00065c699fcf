"""Networks that read the monitor state as a state, not as a few more inputs.

With ``observe_automaton`` the monitors' one-hot states are appended to the
environment's (normalised) observation; an MLP then sees them as a handful of
0/1 entries among dozens of others, and the probes of ``results/`` found
policies that ignore them.  :class:`AutomatonStateExtractor` is an SB3
features extractor that separates the two parts (the layout of
:class:`~ltlmon_rl.algos.env_chain.StateLayout`) and gives the monitor
state a learned role of its own:

* ``"embed"``: each rule's state picks a learned vector (an embedding table of
  ``embed_dim`` entries per state, initialised at the scale of a normalised
  input) that is concatenated to the environment's features;
* ``"film"``: the environment's features go through one layer whose units each
  rule's state scales and shifts (feature-wise linear modulation, Perez et al.,
  AAAI 2018): ``h = tanh(W x + b) * (1 + sum_k G_k[q_k]) + sum_k B_k[q_k]``, so
  that every monitor state can switch units on and off.  ``G`` and ``B`` start
  at 0: at initialisation the network is the same for every state.

``"onehot"`` (the default of every method) is SB3's flatten: the one-hot as is.
"""

from __future__ import annotations

from collections.abc import Sequence

import torch as th
from gymnasium import spaces
from stable_baselines3.common.torch_layers import BaseFeaturesExtractor
from torch import nn

AUTOMATON_FEATURES = ("onehot", "embed", "film")


class AutomatonStateExtractor(BaseFeaturesExtractor):
    """Features of a flat observation ``[env part (env_size), one-hot block per rule
    (sizes)]``; ``mode`` ``"embed"`` or ``"film"`` (module docstring)."""

    def __init__(self, observation_space: spaces.Box, env_size: int, sizes: Sequence[int], mode: str = "film",
                 embed_dim: int = 16, film_dim: int = 64):
        if mode not in ("embed", "film"):
            raise ValueError(f"unknown automaton_features {mode!r}; expected one of {', '.join(AUTOMATON_FEATURES)}")
        total = int(observation_space.shape[0])
        if env_size + sum(sizes) != total:
            raise ValueError(f"an observation of {total} entries cannot hold {env_size} environment entries "
                             f"and monitor blocks of {list(sizes)}")
        features = env_size + embed_dim * len(sizes) if mode == "embed" else film_dim
        super().__init__(observation_space, features)
        self.mode, self.env_size, self.sizes = mode, int(env_size), tuple(int(n) for n in sizes)
        if mode == "embed":
            self.tables = nn.ModuleList(nn.Linear(n, embed_dim, bias=False) for n in self.sizes)
        else:
            self.layer = nn.Linear(env_size, film_dim)
            self.scale = nn.ModuleList(nn.Linear(n, film_dim, bias=False) for n in self.sizes)
            self.shift = nn.ModuleList(nn.Linear(n, film_dim, bias=False) for n in self.sizes)
        self.init_tables()

    def init_tables(self) -> None:
        """The state tables' own initialisation: N(0, 1) embeddings, like a normalised input
        (Linear's default is ~1/sqrt(n)), and FiLM gates at 0.  An SB3 policy re-initialises
        every Linear of its extractor orthogonally while it builds, so it calls this after
        (:class:`~ltlmon_rl.algos.ppo_lagrangian.CostAwarePolicy`); in place, which keeps
        its optimiser's parameters."""
        with th.no_grad():
            if self.mode == "embed":
                for table in self.tables:
                    nn.init.normal_(table.weight)
            else:
                for table in (*self.scale, *self.shift):
                    nn.init.zeros_(table.weight)

    def _blocks(self, obs: th.Tensor) -> list[th.Tensor]:
        blocks, start = [], self.env_size
        for n in self.sizes:
            blocks.append(obs[:, start:start + n])
            start += n
        return blocks

    def forward(self, obs: th.Tensor) -> th.Tensor:
        obs = obs.flatten(start_dim=1).float()
        env, blocks = obs[:, :self.env_size], self._blocks(obs)
        if self.mode == "embed":    # a one-hot times a table is a lookup (and soft inputs still work)
            return th.cat([env] + [table(b) for table, b in zip(self.tables, blocks)], dim=1)
        hidden = th.tanh(self.layer(env))
        scale = sum(s(b) for s, b in zip(self.scale, blocks))
        shift = sum(s(b) for s, b in zip(self.shift, blocks))
        return hidden * (1.0 + scale) + shift


def extractor_kwargs(mode: str, env_size: int, sizes: Sequence[int]) -> dict:
    """The ``policy_kwargs`` entries that make an SB3 policy use :class:`AutomatonStateExtractor`
    (none for ``"onehot"``)."""
    if mode not in AUTOMATON_FEATURES:
        raise ValueError(f"unknown automaton_features {mode!r}; expected one of {', '.join(AUTOMATON_FEATURES)}")
    if mode == "onehot":
        return {}
    return {"features_extractor_class": AutomatonStateExtractor,
            "features_extractor_kwargs": {"env_size": int(env_size), "sizes": tuple(int(n) for n in sizes),
                                          "mode": mode}}
