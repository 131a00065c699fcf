"""ltlmon.runtime.costs: from verdicts to per-rule costs (docs/costs.md)."""

import random
from itertools import product

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

from ltlmon.algorithms.monitor import Verdict
from ltlmon.logic.semantics import holds_finite
from ltlmon.runtime.costs import CostModel, Rule, VectorCostModel
from ltlmon.runtime.monitor import LetterError, EmptyTraceError

V, S, U = Verdict.VIOLATED, Verdict.SATISFIED, Verdict.UNDECIDED


def test_paper_rules_costs_step_by_step():
    rules = [
        Rule("no-collision", "G !collision", weight=2.0),
        Rule("zones", "(!blue U green) & F yellow", weight=1.0),
        Rule("lights", "G(intersection -> F green)", weight=0.5, pending=0.0),
        Rule("collision-once", "G !collision", on_violation="stay"),
    ]
    model = CostModel(rules)
    trace = [
        {"blue"},                     # zones violated (blue before green); restarts
        {"collision", "green"},       # collision rules violated; zones: green seen
        {"yellow"},                   # zones satisfied
        {"collision"},                # no-collision again; collision-once stays violated, no cost
        {"intersection"},             # liveness: never decided, never costs
    ]
    expected = [
        (1.0, {"zones"}),
        (3.0, {"no-collision", "collision-once"}),
        (0.0, set()),
        (2.0, {"no-collision"}),
        (0.0, set()),
    ]
    for letter, (total, violated) in zip(trace, expected):
        step = model.step(letter)
        assert step.total == total
        assert set(step.violations) == violated
        assert sum(step.costs.values()) == total
    assert step.verdicts["zones"] is S and step.verdicts["collision-once"] is V
    assert step.verdicts["lights"] is U
    assert step.states["no-collision"] == 0  # restarted after the violation at step 4
    model.reset()
    assert model.step(set()).total == 0.0


def test_pending_cost_while_a_goal_is_open():
    model = CostModel([Rule("reach", "F goal", weight=0.0, pending=0.25)])
    assert [model.step(x).total for x in [set(), set(), {"goal"}, set()]] == [0.25, 0.25, 0.0, 0.0]


def test_vector_costs_per_environment():
    rules = [Rule("safe", "G !hit", weight=1.0), Rule("stay", "G !hit", on_violation="stay", weight=3.0)]
    vec = VectorCostModel(rules, num_envs=2)
    costs, events, verdicts, states = vec.step(vec.encode([{"hit"}, set()]))
    assert costs.tolist() == [[1.0, 3.0], [0.0, 0.0]]
    assert events.tolist() == [[True, True], [False, False]]
    costs, events, _, states = vec.step(vec.encode([{"hit"}, {"hit"}]))
    assert costs.tolist() == [[1.0, 0.0], [1.0, 3.0]]
    vec.reset(np.array([True, False]))
    costs, _, _, _ = vec.step(vec.encode([{"hit"}, {"hit"}]))
    assert costs.tolist() == [[1.0, 3.0], [1.0, 0.0]]


@pytest.mark.parametrize("kwargs, words", [
    (dict(weight=-1.0), "weight must be a non-negative number"),
    (dict(pending=float("nan")), "pending must be a non-negative number"),
    (dict(on_violation="explode"), "on_violation must be one of"),
])
def test_rule_validation(kwargs, words):
    with pytest.raises(ValueError, match=words):
        Rule("r", "G !a", **kwargs)


def test_cost_model_rejects_duplicate_names_and_mapping_gaps():
    with pytest.raises(ValueError, match="duplicate rule names"):
        CostModel([Rule("r", "G a"), Rule("r", "F b")])
    model = CostModel([Rule("r", "G !a"), Rule("s", "F b")])
    with pytest.raises(LetterError, match="missing atoms"):
        model.step({"a": False})
    assert CostModel([Rule("r", "G !a")], missing_as_false=True, propositions=["other"]).step(
        {"other": True}).total == 0.0


@pytest.mark.parametrize("letter, words", [
    ({"colision"}, "unknown atom 'colision' (did you mean 'collision'?)"),
    ({"colision": True, "collision": False}, "unknown atom 'colision' (did you mean 'collision'?)"),
    ({"wal": True}, "unknown atom 'wal' (did you mean 'wall'?)"),  # with missing_as_false too
])
def test_an_unknown_atom_is_an_error_not_false(letter, words):
    for missing_as_false in (False, True):
        model = CostModel([Rule("r", "G !collision")], missing_as_false=missing_as_false, propositions=["wall"])
        with pytest.raises(LetterError) as info:
            model.step(letter)
        assert words in str(info.value)
    # declared propositions that no rule reads are known, and ignored
    model = CostModel([Rule("r", "G !collision")], missing_as_false=True, propositions=["wall"])
    assert model.step({"wall"}).total == model.step({"wall": True}).total == 0.0


@settings(max_examples=40)
@given(st.lists(st.frozensets(st.sampled_from(["hit", "goal", "blue", "green"])), min_size=1, max_size=25))
def test_vector_and_single_cost_models_agree(trace):
    rules = [Rule("safe", "G !hit", weight=2.0), Rule("once", "G !hit", on_violation="stay"),
             Rule("zones", "!blue U green", weight=0.5), Rule("goal", "F goal", pending=0.1)]
    single = CostModel(rules)
    vec = VectorCostModel(rules, num_envs=1)
    for letter in trace:
        step = single.step(letter)
        costs, events, verdicts, states = vec.step(vec.encode([letter]))
        assert [step.costs[r.name] for r in rules] == pytest.approx(costs[0].tolist())
        assert [r.name in step.violations for r in rules] == events[0].tolist()
        assert [step.states[r.name] for r in rules] == states[0].tolist()


def test_cost_model_snapshot_restores_monitors_and_stay_violated_flags():
    model = CostModel([Rule("until", "!blue U green"), Rule("stay", "G !wall", on_violation="stay")])
    model.step({"blue": False, "green": False, "wall": True})     # "stay" is now violated for good
    saved = model.snapshot()
    first = [model.step_raw(letter) for letter in ({"blue": True, "green": False, "wall": False},
                                                    {"blue": False, "green": True, "wall": False})]
    twin = CostModel(model.rules)
    twin.restore(saved)
    again = [twin.step_raw(letter) for letter in ({"blue": True, "green": False, "wall": False},
                                                   {"blue": False, "green": True, "wall": False})]
    assert again == first
    assert first[0][1] == {"until": 1.0, "stay": 0.0}      # blue before green; wall not charged twice
    model.restore(saved)
    assert model.snapshot() == saved


def test_restart_monitors_keeps_a_stay_rule_charged_once_per_episode():
    # the memoryless baseline: every step judged alone, "stay" still means once per episode
    rules = [Rule("never-b", "G !b", weight=2.0, on_violation="stay"), Rule("b-resets", "G !b", weight=1.0)]
    single, vector = CostModel(rules), VectorCostModel(rules, num_envs=1)
    trace = [{"b"}, set(), {"b"}, {"b"}]
    single_costs, vector_costs = [], []
    for letter in trace:
        single.restart_monitors()
        vector.restart_monitors()
        single_costs.append(list(single.step(letter).costs.values()))
        vector_costs.append(vector.step(vector.encode([letter]))[0][0].tolist())
    assert single_costs == vector_costs == [[2.0, 1.0], [0.0, 0.0], [0.0, 1.0], [0.0, 1.0]]
    single.reset()
    vector.reset()
    assert list(single.step({"b"}).costs.values()) == [2.0, 1.0]  # a new episode charges again
    assert vector.step(vector.encode([{"b"}]))[0][0].tolist() == [2.0, 1.0]


# -- costs at the end of an episode -----------------------------------------------------
def test_rule_at_end_validation_and_machines():
    with pytest.raises(ValueError, match="at_end must be one of"):
        Rule("r", "F a", at_end="always")
    assert Rule("r", "G F a").monitor().num_states() == 1   # "ignore": the LTL3 machine, as before
    assert Rule("r", "G F a", at_end="charge").monitor().num_states() == 2
    model = CostModel([Rule("r", "G F a"), Rule("s", "G F a", at_end="charge")])
    assert model.num_states == {"r": 1, "s": 2}


def test_end_costs_step_by_step():
    rules = [
        Rule("reach", "F goal", weight=2.0, at_end="charge"),
        Rule("respond", "G(ask -> X reply)", weight=0.5, at_end="charge"),
        Rule("reach-ignored", "F goal", weight=7.0),
        Rule("safe", "G !hit", weight=1.0, at_end="charge"),
        Rule("safe-stay", "G !hit", weight=3.0, on_violation="stay", at_end="charge"),
    ]
    model = CostModel(rules)
    with pytest.raises(EmptyTraceError, match="'reach': finish\\(\\) before any step"):
        model.finish()
    model.step({"ask"})
    end = model.finish()
    # goal never reached; the request at the last step has no reply (strong next)
    assert end.costs == {"reach": 2.0, "respond": 0.5, "reach-ignored": 0.0, "safe": 0.0, "safe-stay": 0.0}
    assert end.total == 2.5 and end.violations == ("reach", "respond")
    assert end.verdicts == {"reach": V, "respond": V, "safe": S, "safe-stay": S}  # "ignore" rules: no LTLf
    assert model.finish() == end  # finish changes nothing
    model.step({"reply", "goal", "hit"})  # hit: charged now, so not again at the end
    end = model.finish()
    assert end.total == 0.0 and end.violations == ()
    # "safe" restarted on the last step: its trace since the restart is empty, no verdict
    assert "safe" not in end.verdicts and end.verdicts["safe-stay"] is V
    model.step(set())
    assert model.finish().verdicts["safe"] is S and model.finish().total == 0.0
    model.reset()
    model.step({"hit"})
    model.step(set())
    assert model.finish().total == 2.0  # only "reach": the hit was charged during the episode


def test_reset_rule_violated_then_restarted_costs_nothing_at_the_end():
    model = CostModel([Rule("zones", "!blue U green", at_end="charge")])
    assert model.step({"blue"}).total == 1.0       # violated, monitor restarted
    model.step(set())                             # the trace since the restart violates too...
    end = model.finish()
    assert end.verdicts["zones"] is V and end.total == 0.0  # ...but the episode was charged already
    model.reset()
    model.step(set())
    assert model.finish().total == 1.0


def test_snapshot_keeps_the_charged_flags():
    model = CostModel([Rule("reach", "!wall U goal", at_end="charge")])
    model.step({"wall"})
    saved = model.snapshot()
    twin = CostModel(model.rules)
    assert twin.step(set()).total == 0.0 and twin.finish().total == 1.0
    twin.restore(saved)
    assert twin.finish().total == 0.0 and twin.snapshot() == saved


EPISODE_RULES = [Rule("safe", "G !hit", weight=2.0, at_end="charge"),
                 Rule("once", "G !hit", on_violation="stay", at_end="charge"),
                 Rule("zones", "!blue U green", weight=0.5, at_end="charge"),
                 Rule("goal", "F goal", pending=0.1, at_end="charge"),
                 Rule("next", "G(blue -> X green)", weight=0.25, at_end="charge"),
                 Rule("plain", "F goal")]


@settings(max_examples=40)
@given(st.lists(st.tuples(st.frozensets(st.sampled_from(["hit", "goal", "blue", "green"])), st.booleans(),
                          st.booleans()), min_size=1, max_size=25))
def test_vector_and_single_end_costs_agree(episode):
    single = CostModel(EPISODE_RULES)
    other = CostModel(EPISODE_RULES)  # env 1 runs the trace with one extra empty letter first
    vec = VectorCostModel(EPISODE_RULES, num_envs=2)
    other.step(set())
    vec.step(vec.encode([set(), set()]))
    vec.reset(np.array([True, False]))
    for letter, ends, both in episode:
        single.step(letter)
        other.step(letter)
        vec.step(vec.encode([letter, letter]))
        if ends:
            mask = np.array([True, both])
            costs, charged, verdicts = vec.finish(mask)
            for e, model in enumerate((single, other)):
                if not mask[e]:
                    assert not costs[e].any() and not verdicts[e].any()
                    continue
                end = model.finish()
                assert costs[e].tolist() == pytest.approx([end.costs[r.name] for r in EPISODE_RULES])
                assert [r.name in end.violations for r in EPISODE_RULES] == charged[e].tolist()
                assert verdicts[e].tolist() == [{S: 1, V: 2}.get(end.verdicts.get(r.name), 0)
                                                for r in EPISODE_RULES]
            single.reset()
            vec.reset(np.array([True, False]))
            with pytest.raises(EmptyTraceError, match=r"envs \[0\]"):
                vec.finish()


def test_end_cost_is_charged_exactly_when_ltlf_violated_and_nothing_charged():
    texts = ["G(p0 -> X p1)", "p0 U p1", "F p0 & G !p1", "X X p0"]
    rules = [Rule(f"r{i}", text, at_end="charge", on_violation=policy)
             for i, (text, policy) in enumerate(product(texts, ["reset", "stay"]))]
    model = CostModel(rules)
    rng = random.Random(5)
    for _ in range(60):
        model.reset()
        trace = [frozenset(a for a in ("p0", "p1") if rng.random() < 0.5) for _ in range(rng.randint(1, 5))]
        charged = set()
        for x in trace:
            charged.update(model.step(x).violations)
        end = model.finish()
        for r in rules:
            expect = r.name not in charged and not holds_finite(r.formula, trace)
            assert end.costs[r.name] == (1.0 if expect else 0.0), (r, trace)
