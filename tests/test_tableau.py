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
