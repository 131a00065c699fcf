"""LTL3 monitors: verdicts, earliest detection, minimality."""

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from conftest import LITERATURE
from machines import distinguishable
from ltlmon import parse
from ltlmon.algorithms.monitor import Verdict, monitor_automaton
from ltlmon.logic.semantics import holds
from strategies import formula_with_atoms, letters

V, S, U = Verdict.VIOLATED, Verdict.SATISFIED, Verdict.UNDECIDED


def verdicts(formula, trace):
    m = monitor_automaton(formula)
    return m.run([m.alphabet.letter(x) for x in trace])


@pytest.mark.parametrize("formula, trace, expected", [
    ("G !collision", [set(), set(), {"collision"}, set()], [U, U, V, V]),
    ("F goal", [set(), {"goal"}, set()], [U, S, S]),
    ("(!blue U green) & F yellow", [set(), {"green"}, {"blue"}, {"yellow"}], [U, U, U, S]),
    ("(!blue U green) & F yellow", [set(), {"blue"}], [U, V]),
    ("(!blue U green) & F yellow", [{"yellow"}, {"green"}], [U, S]),
    ("(!blue U green) & F yellow", [{"green", "yellow"}], [S]),
    ("G(intersection -> F green)", [{"intersection"}, set(), {"green"}], [U, U, U]),
    ("X X a", [set(), set(), {"a"}], [U, U, S]),
    ("X X a", [{"a"}, {"a"}, set()], [U, U, V]),
    ("a U b", [{"a"}, set()], [U, V]),
    ("true", [set()], [S]),
    ("false", [set()], [V]),
    # earliest detection: G(a -> X b) & G(b -> X !b) is violated on reading a then b... at a, b together
    ("G(a -> X b) & G(b -> X !b)", [{"a", "b"}], [V]),
])
def test_hand_checked_verdicts(formula, trace, expected):
    assert verdicts(formula, trace) == expected


def witnesses(f, prefix):
    """Which of "some extension satisfies f" / "some extension violates f"
    short lasso extensions of ``prefix`` can show."""
    from itertools import product
    alphabet = [frozenset(), frozenset({"p0"}), frozenset({"p1"}), frozenset({"p0", "p1"})]
    sat = unsat = False
    for k in range(0, 3):
        for mid in product(alphabet, repeat=k):
            for loop_len in (1, 2):
                for loop in product(alphabet, repeat=loop_len):
                    if holds(f, list(prefix) + list(mid), list(loop)):
                        sat = True
                    else:
                        unsat = True
    return sat, unsat


@settings(max_examples=60)
@given(formula_with_atoms(max_size=8).filter(lambda f: set(f.atoms()) <= {"p0", "p1"}),
       st.lists(letters(("p0", "p1")), min_size=1, max_size=4))
def test_verdicts_agree_with_witness_extensions(f, prefix):
    verdict = verdicts(f, prefix)[-1]
    sat, unsat = witnesses(f, prefix)
    # A satisfying extension rules out "violated", a violating one "satisfied".
    if sat:
        assert verdict is not V
    if unsat:
        assert verdict is not S


@settings(max_examples=80)
@given(formula_with_atoms(max_size=12))
def test_monitor_is_minimal_and_complete(f):
    m = monitor_automaton(f)
    full = m.alphabet.full
    for row in m.delta:
        union = m.alphabet.empty
        for guard, _ in row:
            assert not union & guard
            union |= guard
        assert union == full
    for p in range(m.num_states()):
        for q in range(p + 1, m.num_states()):
            assert distinguishable(m, p, q)


def test_final_verdicts_are_absorbing():
    m = monitor_automaton("(!blue U green) & F yellow")
    for q, v in enumerate(m.verdicts):
        if v.final:
            assert all(m.verdicts[t] == v for _, t in m.delta[q])
    assert Verdict.VIOLATED == "violated" and str(Verdict.SATISFIED) == "satisfied"


spot = pytest.importorskip("spot", reason="Spot (pip install spottl) is the external oracle for these tests")

RANDOM = [str(f) for f in spot.randltl(3, 150, seed=11, tree_size=(2, 14), simplify=0)]


def letter_formula(letter, atoms):
    return " & ".join(a if a in letter else f"!{a}" for a in atoms) or "true"


def spot_verdict(text, prefix, atoms):
    """LTL3 by Spot: f is violated after u iff f & u·Σ^ω is unsatisfiable."""
    nested = "true"
    for letter in reversed(prefix):
        nested = f"({letter_formula(letter, atoms)}) & X({nested})"
    f = spot.formula(text)
    word = spot.formula(nested)
    if spot.translate(spot.formula.And([f, word])).is_empty():
        return V
    if spot.translate(spot.formula.And([spot.formula.Not(f), word])).is_empty():
        return S
    return U


@pytest.mark.parametrize("text", LITERATURE[::3] + RANDOM)
def test_verdicts_match_spot(text):
    import random
    m = monitor_automaton(text)
    atoms = m.atoms
    rng = random.Random(text)
    for _ in range(4):
        prefix = [frozenset(a for a in atoms if rng.random() < 0.5) for _ in range(rng.randint(1, 5))]
        ours = m.run([m.alphabet.letter(x) for x in prefix])
        for i in range(len(prefix)):
            assert ours[i] == spot_verdict(text, prefix[: i + 1], atoms), (text, prefix[: i + 1])


SAFETY = [t for t in LITERATURE if spot.mp_class(spot.formula(t)) == "S"]


@pytest.mark.parametrize("text", SAFETY)
def test_safety_monitor_size_equals_spot_without_the_violation_sink(text):
    m = monitor_automaton(text)
    ours = sum(1 for v in m.verdicts if v is not V) or 1
    assert ours == spot.translate(text, "monitor", "det").num_states()
    # and the monitor HOA (Spot's convention) recognises the same safety language
    assert spot.are_equivalent(spot.automaton(m.to_hoa()), spot.translate(text, "monitor", "det"))


@pytest.mark.parametrize("text", SAFETY[::3])
def test_spot_monitors_read_from_hoa_work_as_ltlmon_monitors(text):
    from ltlmon.io.hoa_reader import read_hoa
    from ltlmon.algorithms.monitor import monitor_from_automaton

    spot_monitor = read_hoa(spot.translate(text, "monitor", "det").to_str("hoa"))
    theirs = monitor_from_automaton(spot_monitor)
    ours = monitor_automaton(text)
    assert theirs.num_states() == ours.num_states()  # both minimal, same verdicts (safety formula)
    import random
    rng = random.Random(text)
    for _ in range(5):
        trace = [frozenset(a for a in ours.atoms if rng.random() < 0.5) for _ in range(6)]
        mine = ours.run([ours.alphabet.letter(x) for x in trace])
        other = theirs.run([theirs.alphabet.letter(x) for x in trace])
        assert mine == other, (text, trace)
