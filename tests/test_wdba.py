"""ltlmon.algorithms.wdba: the minimal weak deterministic Büchi automaton."""

from hypothesis import example, given, settings
from hypothesis import strategies as st
from strategies import formulas, lassos

from ltlmon import parse, translate
from ltlmon.algorithms.product import intersection_is_empty
from ltlmon.algorithms.wdba import obligation_by_shape, weak_dba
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


def test_the_shape_of_a_deterministic_automaton_decides_whether_it_is_an_obligation():
    # an accepting SCC with a rejecting cycle: GF a's one state, G(a -> F b)'s two
    for f in ("GF a", "G(a -> F b)", "GF a & G b"):
        aut = translate(f, "tgba")
        assert aut.is_deterministic() and obligation_by_shape(aut) is False, f
    # weak deterministic automata
    for f in ("a U b", "G(a -> X b)", "F(a & X b) | G c"):
        aut = translate(f, "tgba")
        assert aut.is_deterministic() and obligation_by_shape(aut) is True, f
    # FG a's automaton is not deterministic: its shape proves nothing
    assert obligation_by_shape(translate("FG a", "tgba")) is None


@settings(max_examples=200, deadline=None)
@given(formulas(("p0", "p1", "p2"), max_size=12))
# (random formulas are mostly obligations: a few of each answer for certain)
@example(parse("GF p0"))
@example(parse("G(p0 -> F p1)"))
@example(parse("GF p0 & G(p1 | X p2)"))
@example(parse("p0 U (p1 & X p2)"))
@example(parse("G(p0 -> X p1)"))
@example(parse("F G p0"))
def test_the_wdba_is_exact_exactly_where_the_shape_says_obligation(f):
    """Where :func:`obligation_by_shape` decides, the products the pipeline would otherwise
    run agree: they reject every weak DBA of the subset construction where it says no
    (Landweber's theorem, checked), and accept the WDBA where it says yes."""
    tgba = translate(f, "tgba")
    shape = obligation_by_shape(tgba)
    if shape is None:
        return
    wdba = weak_dba(tgba)
    if wdba is None or not wdba.is_weak():
        assert shape is False
        return
    negation = translate(Not(f), "tgba")
    exact = (intersection_is_empty(tgba, wdba.to_automaton(complement=True))
             and intersection_is_empty(wdba.to_automaton(), negation))
    assert exact == shape
