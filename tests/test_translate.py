import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from ltlmon import TranslationError, parse, translate
from ltlmon.automata.guards import MAX_ATOMS
from ltlmon.logic.semantics import holds
from strategies import ATOM_POOL, formula_with_atoms, lassos


TYPES = ["buchi", "tba", "tgba"]


@pytest.mark.parametrize("kind", TYPES)
@settings(max_examples=300)
@given(f=formula_with_atoms(), words=st.lists(lassos(), min_size=10, max_size=10))
def test_automaton_accepts_exactly_the_satisfying_lassos(kind, f, words):
    aut = translate(f, kind)
    for prefix, loop in words:
        assert aut.accepts(prefix, loop) == holds(f, prefix, loop), (str(f), prefix, loop)


@pytest.mark.parametrize("kind", TYPES)
@given(f=formula_with_atoms())
def test_emptiness_matches_unsatisfiability_of_simple_witnesses(kind, f):
    aut = translate(f, kind)
    if aut.is_empty():
        # every lasso word of length <= 2 over the atoms must then be rejected
        letters = [frozenset(), frozenset(ATOM_POOL[:1]), frozenset(ATOM_POOL)]
        for x in letters:
            for y in letters:
                assert not holds(f, [x], [y])


def test_buchi_is_state_based_and_tgba_transition_based():
    ba = translate("GF a & GF b", "buchi")
    tba = translate("GF a & GF b", "tba")
    tgba = translate("GF a & GF b", "tgba")
    assert ba.state_based and ba.num_sets == 1
    assert not tba.state_based and tba.num_sets == 1 and tba.num_states() == 2
    assert not tgba.state_based and tgba.num_sets == 2
    assert tgba.num_states() == 1
    for q in ba.states():
        marks = {e.marks for e in ba.edges[q]}
        assert len(marks) == 1  # all outgoing edges of a state agree


@pytest.mark.parametrize("text, states", [
    ("G !collision", 1), ("F a", 2), ("GF a", 2), ("FG a", 2), ("a U b", 2), ("G(a -> F b)", 2),
    ("true", 1), ("false", 1),
])
def test_small_buchi_sizes(text, states):
    assert translate(text).num_states() == states


def test_queries_on_known_automata():
    safety = translate("G !collision")
    assert safety.is_deterministic() and not safety.is_empty()
    assert safety.atoms == ("collision",)
    assert safety.num_states() == 1 and safety.num_edges() == 1
    assert translate("false").is_empty() and translate("a & !a").is_empty()
    assert not translate("F a").is_empty()
    assert not translate("FG a").is_deterministic()


def test_atoms_survive_simplification():
    aut = translate("G(a | !a) & b")
    assert aut.atoms == ("a", "b")
    assert aut.accepts([{"b"}], [set()]) and not aut.accepts([set()], [{"a", "b"}])


def test_unknown_type_and_too_many_atoms_are_clear_errors():
    assert translate("GF a", "tba").num_states() == 1
    with pytest.raises(ValueError, match="unknown automaton type 'dra'"):
        translate("a", "dra")
    big = "G(" + " | ".join(f"p{i}" for i in range(MAX_ATOMS + 1)) + ")"
    with pytest.raises(TranslationError, match=f"{MAX_ATOMS + 1} atomic propositions"):
        translate(big)


def test_translate_accepts_formula_objects_and_keeps_the_formula_as_name():
    f = parse("G(a -> X b)")
    aut = translate(f, "tgba")
    assert aut.name == "G(a -> X b)"
    assert "G(a -> X b)" in repr(parse("G(a -> X b)")) and "states" in repr(aut)


def test_deep_nesting_is_a_translation_error_not_a_traceback():
    from ltlmon.logic import formula as fm

    f = fm.Atom("b")
    for _ in range(5000):
        f = fm.U(fm.Atom("a"), f)
    with pytest.raises(TranslationError, match="nested too deeply"):
        translate(f)


@pytest.mark.parametrize("text, states", [("GF(a <-> X a)", 2), ("GF(a & X(b U c))", 2),
                                          ("GF((p1 & X !p1) | (!p1 & X p1) | (p0 & X !p0) | (!p0 & X p0))", 4),
                                          ("GF(a <-> X X a)", 4)])
def test_gf_of_a_guarantee_gets_the_deterministic_automaton_of_its_wdba(text, states):
    """GF φ, φ a syntactic guarantee: the minimal WDBA of F φ with the edges into its
    accepting sink marked and sent where the start goes, or, where smaller, the automaton
    that keeps the younger attempts on a mark (``GF(a <-> XX a)``: the last two letters,
    4 states, not 5): Spot's gf-guarantee sizes."""
    aut = translate(text, "tgba")
    assert aut.is_deterministic() and aut.num_states() == states
    assert translate(text, "tba").num_states() == states


def test_nested_alternating_junctions_simplify_in_linear_time():
    """eil-gsi (genltl) at n = 16, alternating & and | 16 deep: 34 states (the simplifier
    rebuilt the nested junctions 2^n times before its junctions were memoised)."""
    inner = "b"
    for i in range(1, 17):
        inner = f"(({inner} & {'X' * i}a) | {'X' * i}b)"
    assert translate(f"{inner} -> {'X' * 16}c", "tgba").num_states() == 34


def test_a_raw_larger_tableau_variant_above_simulation_small_is_not_reduced(monkeypatch):
    """Above SIMULATION_SMALL states the raw-larger tableau variant is dropped, not given
    the budgeted simulations (which cost 0.7 s on Declare-10's 301 states against 201,
    for an automaton that lost): ((p1 R p2) R p3) R p4's variants have 8 and 4 states."""
    from ltlmon.algorithms import pipeline
    from ltlmon.automata.guards import Alphabet

    f = parse("((p1 R p2) R p3) R p4")
    alphabet = Alphabet(f.atoms())
    g = pipeline.simplified(f, alphabet)
    assert sorted(a.num_states() for a in pipeline._tgbas(g, alphabet)) == [4, 8]
    monkeypatch.setattr(pipeline, "SIMULATION_SMALL", 4)
    assert [a.num_states() for a in pipeline._tgbas(g, alphabet)] == [4]


def test_translations_pause_the_garbage_collector_and_restore_it():
    """The public entry points run with the cyclic collector off (ltlmon.algorithms.collector)
    and leave it as they found it, on or off, also when the translation fails."""
    import gc

    from ltlmon.algorithms import pipeline
    from ltlmon.errors import LTLError

    seen = []
    inner = pipeline._translate

    def spy(*args, **kwargs):
        seen.append(gc.isenabled())
        return inner(*args, **kwargs)

    pipeline._translate = spy
    try:
        assert gc.isenabled()
        translate("a U b", "tba")
        assert seen == [False] and gc.isenabled()
        gc.disable()
        translate("G F a", "tgba")
        assert not gc.isenabled()
    finally:
        gc.enable()
        pipeline._translate = inner
    with pytest.raises(LTLError):
        translate("a U (", "tba")
    assert gc.isenabled()
