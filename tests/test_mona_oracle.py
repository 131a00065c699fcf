"""MONA (through ltlf2dfa) as an external oracle for finite-trace LTL: its DFAs must
accept exactly the non-empty traces on which ltlmon's reference judge
:func:`ltlmon.holds_finite` says a formula holds.  Test-time only, skipped without
the ``mona`` binary (Debian package ``mona``) and ltlf2dfa (``pip install ltlf2dfa``)."""

import itertools
import random

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from ltlmon import holds_finite, parse
from ltlmon.logic import formula as fm
from mona_oracle import (
    MonaError,
    MonaTimeout,
    atom_renaming,
    mona_available,
    mona_dfa,
    run_mona,
    to_ltlf2dfa,
)
from strategies import formula_with_atoms, seeded_formula

pytestmark = pytest.mark.skipif(not mona_available(),
                                reason="needs MONA (apt-get install mona) and ltlf2dfa (pip install ltlf2dfa)")

HAND = ["X a", "!X !a", "F a", "G a", "a U b", "a W b", "a R b", "a M b", "G F a", "F G a", "a xor b",
        "a <-> b", "true", "false", "G(req -> F[0..3] ack)", "X[3] a",
        # beyond the brief: chains whose associativity ltlf2dfa reads differently from
        # ltlmon (left-nested ->), weak next as "last", bounded G/F, nested weak operators
        "a -> b -> c", "a <-> b <-> c", "a U b U c", "a R b R c", "X true", "!X true", "F[2..4] a",
        "G[1..2] a", "(a U b) W c", "a M (b W !a)", "G(a -> X !a)", "F(a & !X true)", "(a xor b) U X b"]


def letters(atoms):
    return [frozenset(c) for n in range(len(atoms) + 1) for c in itertools.combinations(atoms, n)]


def all_traces(atoms, max_len):
    alphabet = letters(atoms)
    for n in range(1, max_len + 1):
        yield from itertools.product(alphabet, repeat=n)


def disagreements(f, traces):
    dfa = mona_dfa(f)
    return [list(t) for t in traces if dfa.accepts(t) != holds_finite(f, t)]


def check(f, traces):
    bad = disagreements(f, traces)
    if bad:
        pytest.fail(f"MONA and holds_finite disagree on {f} (ltlf2dfa: {to_ltlf2dfa(f)}) for "
                    f"{len(bad)} traces, e.g. {[sorted(x) for x in bad[0]]}")


@pytest.mark.parametrize("text", HAND)
def test_hand_formulas_agree_on_every_short_trace(text):
    f = parse(text)
    atoms = f.atoms()
    max_len = {0: 6, 1: 6, 2: 5}.get(len(atoms), 4)  # 4**5 = 1024, 8**4 = 4096 traces of the longest length
    check(f, all_traces(atoms, max_len))


@pytest.mark.parametrize("f, g", [("X a", "!X !a"), ("a U b", "a W b"), ("a M b", "a R b"),
                                  ("G F a", "F a"), ("a xor b", "a <-> b"), ("X[3] a", "X[2] a"),
                                  ("G(req -> F[0..3] ack)", "G(req -> F[0..2] ack)"),
                                  ("a -> b -> c", "(a -> b) -> c")])
def test_the_comparison_has_teeth(f, g):
    # MONA's DFA for f, judged against g's semantics, must be caught on some trace.
    f, g = parse(f), parse(g)
    dfa = mona_dfa(f)
    atoms = tuple(dict.fromkeys(f.atoms() + g.atoms()))
    assert any(dfa.accepts(t) != holds_finite(g, t) for t in all_traces(atoms, 4))


def test_gf_and_fg_coincide_on_finite_traces():
    # both say "the last position has a": MONA gives the same automaton
    gf, fg = mona_dfa("G F a"), mona_dfa("F G a")
    assert gf.num_states == fg.num_states and gf.minimal_size() == fg.minimal_size() == 2
    assert all(gf.accepts(t) == fg.accepts(t) for t in all_traces(("a",), 6))


@settings(max_examples=50)
@given(formula_with_atoms(), st.randoms(use_true_random=False))
def test_random_formulas_agree(f, rnd):
    atoms = f.atoms()
    traces = list(all_traces(atoms, 2))
    traces += [[rnd.choice(letters(atoms)) for _ in range(rnd.randint(3, 7))] for _ in range(150)]
    check(f, traces)


def test_random_formulas_from_a_fixed_seed_agree():
    # the same check on formulas drawn without hypothesis, reproducible by seed alone
    rnd = random.Random(2026)
    atoms = ("p0", "p1", "p2")
    ops1 = (fm.Not, fm.X, fm.F, fm.G)
    ops2 = (fm.And, fm.Or, fm.Xor, fm.Implies, fm.Equiv, fm.U, fm.R, fm.W, fm.M)

    for _ in range(30):
        f = seeded_formula(rnd, atoms, ops1, ops2, depth=4, unary_share=0.4)
        check(f, all_traces(f.atoms(), 3))


# -- how MONA's DFA reads a trace -----------------------------------------------------

@pytest.mark.parametrize("text", ["a", "X a", "G a", "a U b", "true", "G(req -> F[0..3] ack)"])
def test_state_zero_reads_a_dummy_letter(text):
    dfa = mona_dfa(text)
    assert dfa.initial == 0
    assert {target for _, target in dfa.transitions[0]} == {dfa.start}
    assert all(set(label) <= {"X"} for label, _ in dfa.transitions[0])
    # state 0 is never re-entered here, so MONA's minimal automaton is its dummy
    # state plus the minimal DFA over traces (which is what our minimiser computes)
    assert 0 not in dfa.reachable_states()
    assert dfa.num_states == dfa.minimal_size() + 1 == len(dfa.reachable_states()) + 1


def test_false_merges_state_zero_with_the_sink():
    dfa = mona_dfa("false")
    assert (dfa.num_states, dfa.start, dfa.accepting) == (1, 0, frozenset())
    assert not dfa.accepts([]) and not dfa.accepts([set()])


@pytest.mark.parametrize("text, accepted", [("G a", True), ("true", True), ("!X true", True), ("a W b", True),
                                            ("a R b", True), ("!a", True),
                                            ("a", False), ("F a", False), ("X a", False), ("false", False),
                                            ("a U b", False), ("X true", False)])
def test_what_mona_says_about_the_empty_trace(text, accepted):
    # An artifact of ltlf2dfa's encoding ($ empty: ex1 false, all1 true, "0 in A"
    # false); LTLf has no empty trace and holds_finite refuses it.
    dfa = mona_dfa(text)
    assert dfa.accepts([]) is accepted is dfa.accepts_empty
    with pytest.raises(ValueError):
        holds_finite(parse(text), [])


@pytest.mark.parametrize("text, as_mona, no_empty, ignoring", [
    ("a", 3, 3, 3), ("G a", 2, 3, 2), ("F a", 2, 2, 2), ("X a", 4, 4, 4), ("true", 1, 2, 1),
    ("false", 1, 1, 1), ("!X true", 3, 3, 3), ("a W b", 3, 4, 3), ("a U b", 3, 3, 3)])
def test_minimal_sizes(text, as_mona, no_empty, ignoring):
    dfa = mona_dfa(text)
    assert dfa.minimal_size() == as_mona
    assert dfa.minimal_size(empty=False) == no_empty
    assert dfa.minimal_size_ignoring_empty_trace() == ignoring


@pytest.mark.parametrize("n", range(6))
def test_bounded_response_has_n_plus_2_states(n):
    # idle (= initial, up to the empty trace), n deadlines, and the rejecting sink
    dfa = mona_dfa(f"G(req -> F[0..{n}] ack)")
    assert dfa.minimal_size_ignoring_empty_trace() == n + 2
    assert dfa.num_states == n + 3


# -- translation details --------------------------------------------------------------

def test_operators_ltlf2dfa_lacks_are_rewritten():
    assert to_ltlf2dfa(parse("a W b")) == "((ap0 U ap1) | G(ap0))"
    assert to_ltlf2dfa(parse("a M b")) == "(ap1 U (ap0 & ap1))"
    assert to_ltlf2dfa(parse("a xor b")) == "!(ap0 <-> ap1)"
    assert to_ltlf2dfa(parse("a -> b -> c")) == "(ap0 -> (ap1 -> ap2))"
    assert to_ltlf2dfa(parse("X[2] true")) == "X(X(true))"


def test_unsafe_atom_names_are_renamed():
    # ltlf2dfa rejects or misreads all of these as atoms; "ap1"/"ap0" clash with the
    # renaming scheme itself, in swapped order
    names = ["last", "trueval", "False", "X", "U", "in", "ap1", "ap0", "a b", "_"]
    atoms = [fm.Atom(n) for n in names]
    f = fm.And(fm.U(atoms[0], atoms[1]), fm.Or(fm.X(atoms[2]), fm.G(atoms[3])), fm.W(atoms[4], atoms[5]),
               fm.M(atoms[6], atoms[7]), fm.Xor(atoms[8], atoms[9]))
    renaming = atom_renaming(f)
    assert sorted(renaming) == sorted(names) and sorted(renaming.values()) == sorted(f"ap{i}" for i in range(10))
    dfa = mona_dfa(f)
    assert set(dfa.atoms) == set(names)
    rnd = random.Random(1)
    traces = [[frozenset(n for n in names if rnd.random() < 0.6) for _ in range(rnd.randint(1, 4))]
              for _ in range(2000)]
    check(f, traces)
    assert any(dfa.accepts(t) for t in traces) and not all(dfa.accepts(t) for t in traces)


def test_letters_ignore_unknown_atoms_and_take_mappings():
    dfa = mona_dfa("a U b")
    assert dfa.accepts([{"a", "zzz"}, {"b"}])
    assert dfa.accepts([{"a": True, "b": False}, {"b": True}])
    assert not dfa.accepts([{"a": True, "b": False}])
    with pytest.raises(TypeError):
        dfa.accepts(["ab"])


def test_deep_formulas():
    a, b = fm.Atom("a"), fm.Atom("b")
    deep = a
    for _ in range(5000):
        deep = fm.X(deep)
    assert to_ltlf2dfa(deep) == "X(" * 5000 + "ap0" + ")" * 5000  # iterative: no RecursionError
    # 1000 nested -> (ltlf2dfa's parser and to_mona recurse; its program's first-line
    # comment is longer than MONA's token limit): the same as !b | a
    nested = a
    for _ in range(1000):
        nested = fm.Implies(b, nested)
    dfa = mona_dfa(nested)
    for t in all_traces(("a", "b"), 3):
        assert dfa.accepts(t) == holds_finite(fm.Or(fm.Not(b), a), t)


def test_mona_timeout():
    with pytest.raises(MonaTimeout):
        mona_dfa("G(req -> F[0..30] ack)", timeout=0.5)   # MONA needs minutes for n=30


def test_mona_failure():
    with pytest.raises(MonaError, match="not declared"):
        run_mona("var2 A;\n0 in B;\n")
