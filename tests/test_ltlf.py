"""End-of-episode verdicts: finite-trace LTL (LTLf) in monitors, banks, cost models and specs."""

import random

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from conftest import LITERATURE
from machines import distinguishable
from ltlmon.logic import formula as fm
from ltlmon import parse
from ltlmon.algorithms.monitor import Verdict, monitor_automaton
from ltlmon.runtime.monitor import Monitor
from ltlmon.logic.semantics import holds_finite
from strategies import ATOM_POOL, formula_with_atoms, formulas, letters


V, S, U = Verdict.VIOLATED, Verdict.SATISFIED, Verdict.UNDECIDED


def finish_after_each_prefix(f, trace):
    m = Monitor(f, allow_unknown=True)
    out = []
    for x in trace:
        m.step(x)
        out.append(m.finish())
    return out


# -- the reference evaluator ---------------------------------------------------------
@pytest.mark.parametrize("formula, trace, expected", [
    ("X a", [{"a"}], False),                  # strong next: no next position
    ("X a", [set(), {"a"}], True),
    ("!X !a", [set()], True),                 # weak next holds at the last position
    ("!X !a", [set(), set()], False),
    ("X true", [set()], False),
    ("!X true", [set()], True),               # "this is the last position"
    ("F a", [set(), set()], False),
    ("F a", [set(), {"a"}], True),
    ("G a", [{"a"}, {"a"}], True),
    ("G a", [{"a"}, set()], False),
    ("a U b", [{"a"}, {"a"}], False),         # b must occur
    ("a U b", [{"a"}, {"b"}], True),
    ("a W b", [{"a"}, {"a"}], True),
    ("a R b", [{"b"}, {"b"}], True),          # b to the end of the trace
    ("a R b", [{"b"}, set()], False),
    ("a R b", [{"a", "b"}, set()], True),
    ("a M b", [{"b"}, {"b"}], False),         # a must occur
    ("a M b", [{"b"}, {"a", "b"}], True),
    ("G F a", [set(), {"a"}], True),          # the last position counts
    ("G F a", [{"a"}, set()], False),
    ("F G a", [set(), {"a"}], True),
    ("a xor b", [{"a"}], True),
    ("a <-> b", [{"a"}], False),
    ("a -> X b", [set()], True),
    ("true", [set()], True),
    ("false", [set()], False),
])
def test_hand_checked_finite_semantics(formula, trace, expected):
    assert holds_finite(formula, trace) is expected
    assert finish_after_each_prefix(formula, trace)[-1] is (S if expected else V)


@settings(max_examples=40)
@given(st.lists(letters(("p0",)), min_size=1, max_size=8), st.integers(0, 3), st.integers(0, 3))
def test_bounded_operators_are_strong_nested_next(trace, i, span):
    j = i + span
    n = len(trace)
    has = [("p0" in x) for x in trace]
    assert holds_finite(f"X[{i}] p0", trace) == (i < n and has[i])
    assert holds_finite(f"F[{i}..{j}] p0", trace) == any(has[k] for k in range(i, min(j, n - 1) + 1))
    # G[i..j] needs every position up to j to exist; the weak reading is !F[i..j] !p0
    assert holds_finite(f"G[{i}..{j}] p0", trace) == (j < n and all(has[i:j + 1]))
    assert holds_finite(f"!F[{i}..{j}] !p0", trace) == all(has[i:j + 1])
    for text in (f"X[{i}] p0", f"F[{i}..{j}] p0", f"G[{i}..{j}] p0", f"!F[{i}..{j}] !p0"):
        assert finish_after_each_prefix(text, trace)[-1] is (S if holds_finite(text, trace) else V)


# -- Monitor.finish against the reference ----------------------------------------------
BOUNDED = ("X[{}] ({})", "F[{}..{}] ({})", "G[{}..{}] ({})", "F[{}..] ({})", "G[{}..] ({})")


@st.composite
def formulas_with_bounds(draw):
    """A random formula, possibly under a bounded operator, with random formulas inside."""
    f = draw(formula_with_atoms(max_size=10))
    for _ in range(draw(st.integers(0, 2))):
        shape = draw(st.sampled_from(BOUNDED))
        i, span = draw(st.integers(0, 3)), draw(st.integers(0, 3))
        g = draw(formulas(ATOM_POOL[:2], max_size=5))
        inner = f"({f}) {draw(st.sampled_from(['&', '|', 'U', 'R']))} ({g})"
        bounds = (i,) if shape.count("{}") == 2 else (i, i + span)
        f = parse(shape.format(*bounds, inner) if draw(st.booleans()) else shape.format(*bounds, f))
    return f


@settings(max_examples=150)
@given(formula_with_atoms(max_size=15), st.lists(letters(), min_size=1, max_size=7))
def test_finish_matches_finite_semantics(f, trace):
    got = finish_after_each_prefix(f, trace)
    assert got == [S if holds_finite(f, trace[:i + 1]) else V for i in range(len(trace))]


@settings(max_examples=100)
@given(formulas_with_bounds(), st.lists(letters(), min_size=1, max_size=8))
def test_finish_matches_finite_semantics_with_bounded_operators(f, trace):
    got = finish_after_each_prefix(f, trace)
    assert got == [S if holds_finite(f, trace[:i + 1]) else V for i in range(len(trace))], str(f)


# -- the combined machine ----------------------------------------------------------------
def outputs(m, q):
    return m.verdicts[q], m.finite[q]


@settings(max_examples=80)
@given(formula_with_atoms(max_size=12))
def test_combined_machine_is_minimal_for_the_pair_output(f):
    m = monitor_automaton(f, finite=True)
    n = m.num_states()
    for p in range(n):
        for q in range(p + 1, n):
            assert distinguishable(m, p, q, outputs)
    # State 0's LTLf output is free when no non-empty trace returns to it (the
    # empty trace has no verdict): the other value must not allow a smaller machine.
    if all(t != 0 for row in m.delta for _, t in row):
        flipped = lambda m, q: (m.verdicts[q], m.finite[q] != (q == 0))  # noqa: E731
        assert all(distinguishable(m, 0, q, flipped) for q in range(1, n))


@settings(max_examples=60)
@given(formula_with_atoms(max_size=12), st.lists(st.integers(0, 15), max_size=10))
def test_combined_machine_keeps_the_ltl3_verdicts(f, word):
    plain, both = monitor_automaton(f), monitor_automaton(f, finite=True)
    word = [x % plain.alphabet.num_letters for x in word]
    assert plain.finite is None and both.run(word) == plain.run(word)
    assert both.num_states() >= plain.num_states()
    # what pure LTL3 users see (sizes, HOA) is the LTL3 machine
    reduced = both.ltl3()
    assert reduced.finite is None and reduced.num_states() == plain.num_states()
    assert reduced.run(word) == plain.run(word)
    assert both.to_hoa().count("State:") == plain.to_hoa().count("State:")


@pytest.mark.parametrize("text, ltl3, combined", [
    ("G !collision", 2, 2),
    ("F goal", 2, 2),
    ("(!blue U green) & F yellow", 5, 5),
    ("G(lane_change -> X G[0..9] !lane_change)", 12, 12),
    ("G F a", 1, 2),           # LTL3 never decides; LTLf: was a the last letter?
    ("G(a -> F b)", 1, 2),     # LTLf: is a request pending?
    ("!X true", 1, 3),         # LTL3 violated at once; LTLf: exactly one letter read?
])
def test_state_counts(text, ltl3, combined):
    assert monitor_automaton(text).num_states() == ltl3
    assert monitor_automaton(text, finite=True).num_states() == combined
    assert Monitor(text).num_states == combined


# -- Spot as an external oracle -----------------------------------------------------------
spot = pytest.importorskip("spot", reason="Spot (pip install spottl) is the external oracle for these tests")

_SPOT = {fm.AND: " & ", fm.OR: " | ", fm.XOR: " xor ", fm.IMPLIES: " -> ", fm.EQUIV: " <-> ",
         fm.U_OP: " U ", fm.R_OP: " R ", fm.W_OP: " W ", fm.M_OP: " M "}


def spot_ltlf(f):
    """Spot's LTLf syntax: Spot's X is the weak next there, X[!] the strong one (ours)."""
    if f.op in (fm.TRUE_OP, fm.FALSE_OP, fm.AP):
        return {fm.TRUE_OP: "1", fm.FALSE_OP: "0"}.get(f.op) or str(f)
    if f.op in (fm.NOT, fm.F_OP, fm.G_OP, fm.X_OP):
        return f"{'X[!]' if f.op == fm.X_OP else f.op}({spot_ltlf(f.children[0])})"
    return "(" + _SPOT[f.op].join(f"({spot_ltlf(c)})" for c in f.children) + ")"


ORACLE = [str(f) for f in spot.randltl(3, 120, seed=2027, tree_size=(1, 15), simplify=0)]
ORACLE += LITERATURE[::6]
ORACLE += ["F[1..3] a", "G[0..2] a", "X[2] a", "!F[0..2] !a", "G(a -> X G[0..2] !a)",
           "G((a & X !a) -> X F[0..3] a)", "!X !a", "!X true", "G(a -> F[2..] b)"]


@pytest.mark.parametrize("text", ORACLE)
def test_finish_matches_spot_from_ltlf(text):
    f = parse(text)
    aut = spot.translate(spot.from_ltlf(spot_ltlf(f), "alive"))
    atoms = f.atoms()
    dead = " & ".join(["!alive"] + [f"!{spot.formula.ap(a)}" for a in atoms])
    rng = random.Random(text)
    m = Monitor(f)
    for _ in range(6):
        m.reset()
        trace = []
        for _ in range(rng.randint(1, 6)):
            letter = frozenset(a for a in atoms if rng.random() < 0.5)
            trace.append(letter)
            m.step(letter)
            word = "; ".join(" & ".join(["alive"] + [str(spot.formula.ap(a)) if a in x else
                                                       f"!{spot.formula.ap(a)}" for a in atoms])
                             for x in trace) + f"; cycle{{{dead}}}"
            theirs = aut.intersects(spot.parse_word(word, aut.get_dict()).as_automaton())
            assert (m.finish() is S) == theirs == holds_finite(f, trace), (text, trace)
