"""ltlmon.algorithms.wdba: the minimal weak deterministic Büchi automaton."""

from hypothesis import given, settings
from hypothesis import strategies as st
from strategies import formulas, lassos

from ltlmon import translate
from ltlmon.algorithms.product import intersection_is_empty
from ltlmon.algorithms.wdba import shows_no_obligation, weak_dba
from ltlmon.logic.formula import Not
from ltlmon.logic.semantics import holds
from ltlmon.logic.simplify import simplify
from ltlmon.logic.syntactic import is_syntactic_obligation

ATOMS = ("p0", "p1")
small_formulas = formulas(ATOMS, max_size=10)
words = st.lists(lassos(ATOMS), min_size=6, max_size=6)


@settings(max_examples=150)
@given(small_formulas, words)
def test_weak_dba_of_obligation_formulas_is_deterministic_and_exact(f, ws):
    g = simplify(f)
    if not is_syntactic_obligation(g):
        return
    wdba = weak_dba(translate(f, "tgba"))
    assert wdba.is_weak()
    aut = wdba.to_automaton()
    assert aut.is_deterministic() and aut.is_complete()
    for prefix, loop in ws:
        assert aut.accepts(prefix, loop) == holds(f, prefix, loop)
        assert wdba.to_automaton(complement=True).accepts(prefix, loop) != holds(f, prefix, loop)


def test_wdba_is_minimal_on_known_cases():
    assert weak_dba(translate("F a", "tgba")).num_states() == 2
    assert weak_dba(translate("a U (b & X c)", "tgba")).num_states() == 5  # with the rejecting sink
    assert weak_dba(translate("G a | F b", "tgba")).num_states() == 3


def test_the_shape_of_a_deterministic_automaton_shows_no_obligation():
    # an accepting SCC with a rejecting cycle: GF a's one state, G(a -> F b)'s two
    for f in ("GF a", "G(a -> F b)", "GF a & G b"):
        aut = translate(f, "tgba")
        assert aut.is_deterministic() and shows_no_obligation(aut), f
    # obligations; FG a's automaton is not deterministic (it proves nothing)
    for f in ("a U b", "G a | F b", "G(a -> X b)", "FG a"):
        assert not shows_no_obligation(translate(f, "tgba")), f


@settings(max_examples=200, deadline=None)
@given(formulas(("p0", "p1", "p2"), max_size=12))
def test_no_wdba_is_exact_where_the_shape_shows_no_obligation(f):
    """Where :func:`shows_no_obligation` holds, the products the pipeline would otherwise
    run reject every weak DBA of the subset construction (Landweber's theorem, checked)."""
    tgba = translate(f, "tgba")
    if not shows_no_obligation(tgba):
        return
    wdba = weak_dba(tgba)
    if wdba is None or not wdba.is_weak():
        return
    negation = translate(Not(f), "tgba")
    exact = (intersection_is_empty(tgba, wdba.to_automaton(complement=True))
             and intersection_is_empty(wdba.to_automaton(), negation))
    assert not exact
