"""The monitor runtime (single and batched) and the logic-to-cost layer."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from ltlmon.runtime.costs import CostModel, Rule, VectorCostModel
from ltlmon.algorithms.monitor import Verdict, monitor_automaton
from ltlmon.runtime.monitor import LetterError, Monitor, MonitorBank

V, S, U = Verdict.VIOLATED, Verdict.SATISFIED, Verdict.UNDECIDED
PAPER_RULES = ["G !collision", "(!blue U green) & F yellow", "G(intersection -> F green)"]


def test_letters_as_sets_mappings_and_bitmasks_agree():
    m = Monitor("(!blue U green) & F yellow")
    assert m.atoms == ("blue", "green", "yellow")
    bit = {a: 1 << i for i, a in enumerate(m.atoms)}
    for letter in [set(), {"green"}, {"blue", "yellow"}]:
        results = []
        for form in (letter, {a: a in letter for a in m.atoms}, sum(bit[a] for a in letter)):
            m.reset()
            results.append((m.step(form), m.state))
        assert len(set(results)) == 1


def test_monitor_state_verdict_reset_and_run():
    m = Monitor("G !collision")
    assert m.state == 0 and m.verdict is U and m.num_states == 2
    assert m.run([set(), {"collision"}, set()]) == [U, V, V]
    assert m.verdict is V and m.state != 0
    m.reset()
    assert m.state == 0 and m.verdict is U
    assert "G !collision" in repr(m)


@pytest.mark.parametrize("bad, words", [
    ({"colision"}, "unknown atom 'colision'"),
    ({"collision": True, "speed": False}, "unknown atoms ['speed']"),
    ({}, "missing atoms ['collision']"),
    (2, "out of range"),
    (-1, "out of range"),
    (True, "cannot be a bool"),
    ("collision", "not the string"),
    (3.5, "cannot read 3.5"),
])
def test_bad_letters_are_clear_errors(bad, words):
    m = Monitor("G !collision")
    with pytest.raises(LetterError, match=words.replace("[", r"\[").replace("]", r"\]")):
        m.step(bad)


def test_missing_atoms_can_be_false_and_unknown_atoms_ignored():
    m = Monitor("G !collision", allow_unknown=True, missing_as_false=True)
    assert m.step({"speed": True}) is U
    assert m.step({"collision", "speed"}) is V


def test_monitor_accepts_a_prebuilt_machine():
    machine = monitor_automaton("F goal")
    assert Monitor(machine).run([set(), {"goal"}]) == [U, S]


@settings(max_examples=30)
@given(st.lists(st.integers(0, (1 << 5) - 1), min_size=1, max_size=30), st.integers(1, 4))
def test_bank_matches_single_monitors(letters, envs):
    bank = MonitorBank(PAPER_RULES + ["F goal"], num_envs=envs)
    assert bank.atoms == ("collision", "blue", "green", "yellow", "intersection", "goal")
    singles = [[Monitor(r, allow_unknown=True) for r in PAPER_RULES + ["F goal"]] for _ in range(envs)]
    rng = np.random.default_rng(len(letters))
    for _ in letters:
        batch = rng.integers(0, 1 << len(bank.atoms), size=envs)
        codes = bank.step(batch)
        for e in range(envs):
            names = {a for i, a in enumerate(bank.atoms) if batch[e] >> i & 1}
            for k, mon in enumerate(singles[e]):
                verdict = mon.step(names)
                assert ["undecided", "satisfied", "violated"][codes[e, k]] == verdict
                assert bank.states[e, k] == mon.state


def test_bank_reset_mask_and_shape_errors():
    bank = MonitorBank(["G !a"], num_envs=3)
    bank.step(np.array([1, 1, 0]))
    assert bank.verdicts[:, 0].tolist() == [2, 2, 0]
    bank.reset(np.array([True, False, False]))
    assert bank.verdicts[:, 0].tolist() == [0, 2, 0]
    with pytest.raises(LetterError, match="expected 3 letters"):
        bank.step(np.array([0, 1]))
    with pytest.raises(LetterError, match="must lie in"):
        bank.step(np.array([0, 2, 0]))
    assert bank.encode([{"a"}, set(), {"a"}]).tolist() == [1, 0, 1]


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
    assert CostModel([Rule("r", "G !a")], missing_as_false=True).step({"other": True}).total == 0.0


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
