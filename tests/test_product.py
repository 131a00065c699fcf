"""ltlmon.algorithms.product: synchronous products."""

from hypothesis import given
from hypothesis import strategies as st

from ltlmon.automata.guards import Alphabet
from ltlmon.algorithms.product import intersection_is_empty, product
from ltlmon.logic.semantics import holds
from ltlmon.logic.simplify import simplify
from strategies import formulas, lassos


ATOMS = ("p0", "p1")
small_formulas = formulas(ATOMS, max_size=10)
words = st.lists(lassos(ATOMS), min_size=6, max_size=6)


def with_alphabet(f, alphabet):
    from ltlmon.algorithms.tableau import tableau_tgba
    return tableau_tgba(simplify(f), alphabet)


@given(small_formulas, small_formulas, words)
def test_product_is_intersection(f, g, ws):
    alpha = Alphabet(ATOMS)
    a, b = with_alphabet(f, alpha), with_alphabet(g, alpha)
    p = product(a, b)
    for prefix, loop in ws:
        assert p.accepts(prefix, loop) == (holds(f, prefix, loop) and holds(g, prefix, loop))


@given(small_formulas, small_formulas)
def test_intersection_is_empty_as_the_product(f, g):
    alpha = Alphabet(ATOMS)
    a, b = with_alphabet(f, alpha), with_alphabet(g, alpha)
    assert intersection_is_empty(a, b) == product(a, b).is_empty()
    assert intersection_is_empty(b, a) == product(b, a).is_empty()
