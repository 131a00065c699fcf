"""``VectorCostModel.step_from`` (counterfactual steps) against the model's own ``step``/``finish``.

Two checks: along random episodes, stepping from the model's actual states gives exactly
what ``step`` (and ``finish`` at the end) gives; and from every state a cost model can be in,
reached by its shortest path from the initial state, one replayed letter gives the costs and
next state of stepping a fresh model along that path and then the letter.
"""

from __future__ import annotations

from collections import deque

import numpy as np
import pytest

from ltlmon import Rule, VectorCostModel

RULES = [
    Rule("stay-until", "!a W b", on_violation="stay"),
    Rule("reset-never", "G !c", weight=2.0, on_violation="reset"),
    Rule("response", "G(a -> F b)", pending=0.1, at_end="charge", on_violation="stay"),
    Rule("reach", "F c", weight=0.5, at_end="charge", on_violation="reset"),
    Rule("next-chain", "G(a -> X X !b)", on_violation="reset"),
]


def test_step_from_actual_states_is_step():
    model = VectorCostModel(RULES, 16)
    rng = np.random.default_rng(1)
    width = 1 << len(model.atoms)
    resets = np.asarray([r.on_violation == "reset" for r in RULES])
    for episode in range(20):
        model.reset()
        charged = np.zeros((model.num_envs, len(RULES)), dtype=bool)  # a reset rule charged this episode
        for t in range(rng.integers(1, 12)):
            letters = rng.integers(0, width, model.num_envs)
            ended = rng.random(model.num_envs) < 0.3
            before = model.bank.states.copy()
            predicted, next_states = model.step_from(before, letters, ended=ended)
            costs, events, _, states = model.step(letters)
            end_costs, _, _ = model.finish(ended)
            assert np.array_equal(next_states, states)
            assert np.allclose(model.step_from(before, letters)[0], costs)
            # an earlier charge of a reset rule in the episode spares its end charge, a
            # history step_from cannot see
            known = ~charged
            assert np.allclose(predicted[known], (costs + end_costs)[known])
            charged |= events & resets


def _shortest_paths(model: VectorCostModel, rule: int) -> dict[int, list[int]]:
    """A shortest letter sequence from the initial state to each state of rule ``rule``
    that its cost model can be in (breadth-first over the model's own steps)."""
    width = 1 << len(model.atoms)
    paths = {0: []}
    queue = deque([0])
    while queue:
        q = queue.popleft()
        states = np.zeros((width, len(model.rules)), dtype=np.int64)
        states[:, rule] = q
        _, nxt = model.step_from(states, np.arange(width))
        for letter, target in enumerate(nxt[:, rule]):
            if int(target) not in paths:
                paths[int(target)] = paths[q] + [letter]
                queue.append(int(target))
    return paths


@pytest.mark.parametrize("rule", range(len(RULES)))
def test_step_from_every_state_matches_replay(rule):
    probe = VectorCostModel(RULES, 1)
    width = 1 << len(probe.atoms)
    paths = _shortest_paths(probe, rule)
    machine = probe.bank.machines[rule]
    violated = {q for q, v in enumerate(machine.verdicts) if str(v) == "violated"}
    # every monitor state, but a reset rule leaves its violated states on the same step
    expected = set(range(machine.num_states())) - (violated if RULES[rule].on_violation == "reset" else set())
    assert set(paths) == expected
    for q, path in paths.items():
        for letter in range(width):
            replay = VectorCostModel(RULES, 1)
            for x in path:
                replay.step(np.asarray([x]))
            assert int(replay.bank.states[0, rule]) == q
            states = replay.bank.states.copy()
            predicted, nxt = replay.step_from(states, np.asarray([letter]), ended=np.asarray([True]))
            costs, _, _, after = replay.step(np.asarray([letter]))
            end_costs, _, _ = replay.finish()
            assert int(nxt[0, rule]) == int(after[0, rule])
            if RULES[rule].on_violation == "reset" and any(
                    replay_charged for replay_charged in _charged_on(path, rule)):
                continue  # an earlier charge of a reset rule: the path step_from does not know
            assert predicted[0, rule] == pytest.approx(costs[0, rule] + end_costs[0, rule])


def _charged_on(path: list[int], rule: int) -> list[bool]:
    model = VectorCostModel(RULES, 1)
    return [bool(model.step(np.asarray([x]))[1][0, rule]) for x in path]


def test_step_from_leaves_the_model_alone():
    model = VectorCostModel(RULES, 3)
    model.step(np.asarray([1, 2, 4]))
    states = model.bank.states.copy()
    model.step_from(np.zeros((5, len(RULES)), dtype=np.int64), np.arange(5), ended=np.ones(5, dtype=bool))
    assert np.array_equal(model.bank.states, states)
