"""ltlmon.automata.moore: the one type of deterministic machines with an output."""

import ltlmon
from ltlmon.algorithms.powerset import subset_construction
from ltlmon.algorithms.wdba import weak_dba
from ltlmon.automata.guards import Alphabet
from ltlmon.automata.moore import MooreMachine


def test_a_moore_machine_steps_runs_and_tabulates():
    alpha = Alphabet(["a"])
    a, na = alpha.literal("a"), alpha.literal("a", False)
    m = MooreMachine(alpha, [[(na, 0), (a, 1)], [(alpha.full, 1)]], ["wait", "done"])
    assert m.num_states() == 2 and m.num_edges() == 3 and m.initial == 0 and m.atoms == ("a",)
    assert m.successor(0, 1) == 1 and m.successor(0, 0) == 0
    assert m.run([0, 0, 1, 0]) == ["wait", "wait", "done", "done"]
    assert m.table() == [[0, 1], [1, 1]]


def test_subsets_weak_dbas_and_monitors_are_moore_machines():
    aut = ltlmon.translate("a U b", "tgba")
    sub = subset_construction(aut)
    assert isinstance(sub, MooreMachine) and sub.outputs[0] == frozenset({aut.initial})
    wdba = weak_dba(aut)
    assert isinstance(wdba, MooreMachine) and wdba.accepting is wdba.outputs
    mon = ltlmon.monitor_automaton("a U b")
    assert isinstance(mon, MooreMachine) and mon.verdicts is mon.outputs
    assert mon.run([1, 2]) == [ltlmon.Verdict.UNDECIDED, ltlmon.Verdict.SATISFIED]
