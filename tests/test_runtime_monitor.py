"""ltlmon.runtime.monitor: running monitors, one (Monitor) or many at once (MonitorBank)."""

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

from ltlmon.algorithms.monitor import Verdict, monitor_automaton
from ltlmon.logic.semantics import holds_finite
from ltlmon.runtime.bank import MonitorBank
from ltlmon.runtime.monitor import LetterError, Monitor, EmptyTraceError, NoFiniteOutputError

V, S, U = Verdict.VIOLATED, Verdict.SATISFIED, Verdict.UNDECIDED
PAPER_RULES = ["G !collision", "(!blue U green) & F yellow", "G(intersection -> F green)"]


def test_monitor_state_verdict_reset_and_run():
    m = Monitor("G !collision")
    assert m.state == 0 and m.verdict is U and m.num_states == 2
    assert m.run([set(), {"collision"}, set()]) == [U, V, V]
    assert m.verdict is V and m.state != 0
    m.reset()
    assert m.state == 0 and m.verdict is U
    assert "G !collision" in repr(m)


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


def test_empty_trace_has_no_ltlf_verdict():
    with pytest.raises(ValueError, match="non-empty"):
        holds_finite("G a", [])
    m = Monitor("G !a")
    with pytest.raises(EmptyTraceError, match="empty trace"):
        m.finish()
    m.step(set())
    assert m.finish() is S
    m.reset()
    with pytest.raises(EmptyTraceError):
        m.finish()


def test_finish_changes_nothing():
    m = Monitor("(!blue U green) & F yellow")
    m.run([set(), {"green"}])
    before = (m.state, m.verdict)
    assert m.finish() is V and m.finish() is V
    assert (m.state, m.verdict) == before
    assert m.step({"yellow"}) is S and m.finish() is S


def test_ltl3_only_machines_have_no_finite_output():
    machine = monitor_automaton("F goal")
    assert machine.finite is None
    m = Monitor(machine)
    m.step(set())
    with pytest.raises(NoFiniteOutputError, match="finite=True"):
        m.finish()
    with pytest.raises(NoFiniteOutputError):
        MonitorBank([machine, "G a"]).finish()


# -- MonitorBank ---------------------------------------------------------------------------
BANK_RULES = ["G !collision", "(!blue U green) & F yellow", "G(intersection -> F green)", "F goal",
              "X X blue"]


@settings(max_examples=30)
@given(st.lists(st.tuples(st.integers(0, 63), st.integers(0, 63), st.integers(0, 3)),
                min_size=1, max_size=20))
def test_bank_finish_matches_single_monitors(steps):
    envs = 2
    bank = MonitorBank(BANK_RULES, num_envs=envs)
    singles = [[Monitor(r, allow_unknown=True) for r in BANK_RULES] for _ in range(envs)]
    for x0, x1, action in steps:
        batch = np.array([x0, x1])
        bank.step(batch)
        for e in range(envs):
            names = {a for i, a in enumerate(bank.atoms) if batch[e] >> i & 1}
            for mon in singles[e]:
                mon.step(names)
        mask = np.array([action & 1, action & 2], dtype=bool)
        codes = bank.finish(mask)
        assert codes.dtype == np.int8
        for e in range(envs):
            expected = [{S: 1, V: 2}[m.finish()] if mask[e] else 0 for m in singles[e]]
            assert codes[e].tolist() == expected
        assert (bank.finish() > 0).all()
        if action == 3:  # end both episodes
            bank.reset(np.array([True, False]))
            for m in singles[0]:
                m.reset()
            with pytest.raises(EmptyTraceError, match=r"\(0, 0\)"):
                bank.finish()
            assert bank.finish(np.array([False, True]))[0].tolist() == [0] * len(BANK_RULES)
            bank.step(np.zeros(envs, dtype=np.int64))
            for e in range(envs):
                for m in singles[e]:
                    m.step(set())


def test_bank_restart_empties_the_trace():
    bank = MonitorBank(["G !a", "F a"], num_envs=2)
    bank.step(np.array([1, 0]))
    assert bank.finish().tolist() == [[2, 1], [1, 2]]
    bank.restart(np.array([[True, False], [False, False]]))
    with pytest.raises(EmptyTraceError, match=r"\(0, 0\)"):
        bank.finish()
    assert bank.finish(np.array([False, True])).tolist() == [[0, 0], [1, 2]]


def test_public_state_operations_of_monitor_and_bank():
    m = Monitor("(!blue U green) & F yellow")
    assert m.trace_is_empty and m.has_finite_output
    snap = m.snapshot()
    m.step({"green"})
    assert not m.trace_is_empty
    later = m.snapshot()
    m.restore(snap)
    assert m.state == 0 and m.trace_is_empty
    m.restore(later)
    assert m.finish() is V and not Monitor(monitor_automaton("F goal")).has_finite_output
    bank = MonitorBank(["F a", "G b"], num_envs=2)
    assert bank.empty_traces.all() and (bank.finite_codes() == 0).all()
    bank.step(np.array([1, 2]))
    assert not bank.empty_traces.any()
    assert bank.finite_codes().tolist() == bank.finish().tolist()
    assert bank.finite_codes(np.array([False, True])).tolist() == [[0, 0], bank.finish()[1].tolist()]


@pytest.mark.parametrize("formula, pending, released", [
    ("G(a -> F b)", {"a": True, "b": False}, {"a": False, "b": True}),
    ("G((a & b) -> F(c | d))", dict(a=True, b=True, c=False, d=False), dict(a=False, b=False, c=True, d=False)),
])
def test_copies_of_a_monitor_step_apart(formula, pending, released):
    """A copy (deepcopy, as the shield copies an env, or pickle) keeps the state and the tries
    it has learned, and steps on its own: its step is bound to the copy, not the original."""
    import copy
    import pickle

    m = Monitor(formula)
    m.step(pending)
    assert m.state != 0
    for twin in (copy.deepcopy(m), pickle.loads(pickle.dumps(m))):
        assert twin.state == m.state and twin.step.__self__ is twin
        twin.step(released)
        assert twin.state == 0 and m.state != 0
