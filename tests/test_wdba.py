"""ltlmon.algorithms.wdba: the minimal weak deterministic Büchi automaton."""

from hypothesis import given, settings
from hypothesis import strategies as st

from ltlmon import translate
from ltlmon.logic.semantics import holds
from ltlmon.logic.simplify import simplify
from ltlmon.logic.syntactic import is_syntactic_obligation
from ltlmon.algorithms.wdba import weak_dba
from strategies import formulas, lassos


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
