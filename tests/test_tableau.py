"""The tableau's shortcuts (ltlmon/algorithms/tableau.py) change no automaton.

* A product of two normalised term lists over disjoint obligations is not
  normalised again: it must already be normal.
* The merged-successor variant is not built where no two terms of a state with
  the same postponed set share a letter: there it must be the separate variant
  with its edges in another order.
"""

from collections import Counter

import pytest

from ltlmon.algorithms.tableau import Tableau, _tableau, tableau_variants
from ltlmon.automata.guards import Alphabet
from ltlmon.logic.parser import parse
from ltlmon.logic.semantics import holds
from ltlmon.logic.simplify import simplify

from conftest import LITERATURE


def _nnf(text: str):
    f = parse(text)
    return simplify(f), Alphabet(f.atoms())


def _edges_by_name(aut) -> dict[str, Counter]:
    """Each state's edges as (guard, target name, marks), keyed by the state's name."""
    names = aut.state_names
    return {names[q]: Counter((e.guard, names[e.dst], e.marks) for e in out) for q, out in enumerate(aut.edges)}


@pytest.mark.parametrize("left, right", [
    ("GF a", "GF b"), ("a U b", "G(c -> F d)"), ("FG a", "X(b R c)"), ("G(a -> X b)", "c W d"),
    ("GF a & GF b", "GF c"),
])
def test_a_product_over_disjoint_obligations_is_already_normalised(left, right):
    f = parse(f"({left}) & ({right})")
    tab = Tableau(Alphabet(f.atoms()))
    a, b = (tab.terms(simplify(parse(x))) for x in (left, right))
    product = tab._product(a, b)
    assert product and tab._normalise(product) == product


def test_without_shared_letters_the_merged_tableau_is_the_separate_one_reordered():
    checked = 0
    for text in LITERATURE:
        g, alphabet = _nnf(text)
        separate, shared = _tableau(g, alphabet, False, None)
        if shared:
            continue
        merged, _ = _tableau(g, alphabet, True, None)
        assert _edges_by_name(merged) == _edges_by_name(separate), text
        assert len(tableau_variants(g, alphabet)) == 1
        checked += 1
    assert checked > 100      # most literature formulas have no shared letters


def test_both_variants_are_kept_where_they_differ():
    g, alphabet = _nnf("GF p0 -> GF p1")
    merged, separate = tableau_variants(g, alphabet)
    assert _tableau(g, alphabet, False, None)[1]
    assert _edges_by_name(merged) != _edges_by_name(separate)
    g, alphabet = _nnf("((p1 U p2) U p3) U p4")
    assert len(tableau_variants(g, alphabet)) == 1


def test_a_merged_variant_larger_than_the_caller_keeps_is_not_explored_to_the_end():
    """``G((p0 & F p1) -> (!p2 U (p1 | (!p2 & p3 & X(!p2 U p4)))))``: 6 separate states, 7
    merged; with ``kept_up_to`` below both the merged exploration stops at the separate
    size (nothing the pipeline keeps is lost: it drops a variant larger than both)."""
    g, alphabet = _nnf("G((p0 & F p1) -> (!p2 U (p1 | (!p2 & p3 & X(!p2 U p4)))))")
    merged, separate = tableau_variants(g, alphabet)
    assert (merged.num_states(), separate.num_states()) == (7, 6)
    (only,) = tableau_variants(g, alphabet, kept_up_to=4)
    assert _edges_by_name(only) == _edges_by_name(separate)
    assert [_edges_by_name(v) for v in tableau_variants(g, alphabet, kept_up_to=7)] == \
        [_edges_by_name(merged), _edges_by_name(separate)]


@pytest.mark.parametrize("text, suspended", [
    ("(FG a | GF b) & ((FG c & GF d) | FG e | GF f)", True), ("GF a & F(b & X c)", True),
    ("F a & F b", False), ("FG a | GF b", False), ("F(a & X F b) & GF c", False),
])
def test_a_transient_eventual_state_gets_an_unmarked_loop_and_keeps_its_language(text, suspended):
    """The loop of _suspend_eventual_states on the initial state where the tableau makes it
    transient (``suspended``; the others loop already), on every letter, without marks; the
    raw tableau still agrees with the semantics on lassos with a prefix of at most one letter
    and a loop of one or two."""
    g, alphabet = _nnf(text)
    aut, _ = _tableau(g, alphabet, False, None)
    loops = [e for e in aut.edges[aut.initial] if e.dst == aut.initial]
    assert any(e.guard == alphabet.full and e.marks == 0 for e in loops) == suspended
    atoms = alphabet.atoms
    letters = range(1 << len(atoms))
    words = [(p, l) for p in [(), *((x,) for x in letters)]
             for l in [*((x,) for x in letters), *((x, y) for x in letters for y in letters)]]
    for prefix, loop in words[:: max(1, len(words) // 400)]:
        expected = holds(text, [{atoms[i] for i in range(len(atoms)) if x >> i & 1} for x in prefix],
                         [{atoms[i] for i in range(len(atoms)) if x >> i & 1} for x in loop])
        assert aut.accepts_letters(prefix, loop) == expected, (prefix, loop)


def test_the_loop_lets_simulation_merge_the_waiting_states():
    """ms-phi-s with n = 3 (Spot's genltl): 7 states and 31 edges, as Spot's TGBA (9 states before)."""
    from ltlmon import translate

    aut = translate("(FGa3 | GFb3) & ((FGa2 & GFb2) | ((FGa1 | GFb1) & FGa0 & GFb0))", "tgba")
    assert (aut.num_states(), aut.num_edges()) == (7, 31)


@pytest.mark.parametrize("text, states", [
    ("GF(a1 & X(a2 & X a3))", 3),                       # an attempt in progress starts no other
    ("GF(a1 & X(a2 & X(a3 & X(a4 & X a5))))", 5),
    ("GF(a <-> X X X a)", 7),                           # gf-equiv-xn, n = 3: 2n + 1 (3^n before)
    ("GF(a <-> X X X X X a)", 11),
    ("F(b1 & F(b2 & F(b3 & F b4))) & GF(a1 & X(a2 & X(a3 & X a4)))", 8),   # ms-example, n = 4: 2n
    ("F(b1 & F(b2 & F(b3 & F(b4 & F(b5 & F b6))))) & GF(a1 & X(a2 & X(a3 & X(a4 & X(a5 & X a6)))))", 12),
])
def test_a_fulfilled_suspendable_formula_waits_behind_the_rest_of_its_attempt(text, states):
    """Spot's sizes (genltl's gf-equiv-xn and ms-example): the suspendable conjunct is deferred
    into the X chain of the attempt that fulfilled it, and the states of an attempt in progress
    postpone its eventualities, so that the reductions drop the attempts beside other obligations."""
    from ltlmon import translate

    assert translate(text, "tgba").num_states() == states


@pytest.mark.parametrize("text", ["GF(a1 & X(a2 & X a3))", "GF(a <-> X X a) & G(b -> X X c)",
                                  "F(b & F c) & GF(a & X !a)", "G(a -> X X b) & GF(c & X c)",
                                  "X(a & GF(b & X b)) | GF(c & X(d U b))", "(GF(a & X b) U c) & G F(b & X X a)"])
def test_deferred_suspendable_formulas_keep_the_language(text):
    """The deferral on every short lasso: the automaton of each type accepts exactly the
    lassos that satisfy the formula (prefix up to two letters, loop up to two)."""
    from ltlmon import translate

    atoms = sorted(parse(text).atoms())
    letters = list(range(1 << len(atoms)))
    words = [(p, l) for p in [(), *((x,) for x in letters), *((x, y) for x in letters for y in letters)]
             for l in [*((x,) for x in letters), *((x, y) for x in letters for y in letters)]]
    for kind in ("tgba", "tba", "buchi"):
        aut = translate(text, kind)
        index = [aut.atoms.index(a) for a in atoms]
        for prefix, loop in words[:: max(1, len(words) // 300)]:
            as_sets = [[{atoms[i] for i in range(len(atoms)) if x >> i & 1} for x in w] for w in (prefix, loop)]
            mine = [[sum(1 << index[i] for i in range(len(atoms)) if x >> i & 1) for x in w] for w in (prefix, loop)]
            assert aut.accepts_letters(*mine) == holds(text, *as_sets), (kind, prefix, loop)
