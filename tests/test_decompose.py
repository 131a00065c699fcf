"""DOT/JSON export, Graphviz pictures, reach-avoid decomposition, Manna-Pnueli classes."""

import shutil

import pytest
from hypothesis import given, settings

from ltlmon import translate
from ltlmon.algorithms.hierarchy import classify, is_obligation, is_safety, safety_closure
from ltlmon.algorithms.decompose import reach_avoid
from ltlmon.io.json_format import JSONFormatError, from_json, to_json
from ltlmon.io.dot import render, to_dot
from ltlmon.algorithms.monitor import monitor_automaton
from ltlmon.logic.semantics import holds
from strategies import formula_with_atoms, lassos

from conftest import DATA


@pytest.mark.parametrize("kind", ["buchi", "tba", "tgba", "ldba"])
def test_json_round_trip_of_automata(kind):
    for text in ["G(a -> F b)", "GF a & GF b", "(!blue U green) & F yellow", "G(p0 -> F(p1 & X F p2))"]:
        aut = translate(text, kind)
        back = from_json(to_json(aut))
        assert back.edges == aut.edges and back.num_sets == aut.num_sets
        assert back.state_based == aut.state_based and back.atoms == aut.atoms and back.initial == aut.initial


def test_json_round_trip_of_monitors_and_epsilon():
    m = monitor_automaton("(!blue U green) & F yellow")
    back = from_json(to_json(m))
    assert back.delta == m.delta and back.verdicts == m.verdicts
    eps = translate("G(p0 -> F(p1 & X F p2))", "ldba", jumps="epsilon")
    assert from_json(to_json(eps)).epsilon == eps.epsilon


@pytest.mark.parametrize("bad, words", [
    ("{", "invalid JSON at line 1"),
    ('{"format": "other"}', "not an ltlmon-automaton"),
    ('{"format": "ltlmon-automaton", "version": 1, "kind": "automaton", "atoms": [], "states": '
     '[{"id": 1, "edges": []}]}', "state ids must be"),
    ('{"format": "ltlmon-automaton", "version": 1, "kind": "automaton", "atoms": ["a"], "initial": 0, '
     '"states": [{"id": 0, "edges": []}]}', "malformed"),
])
def test_json_errors(bad, words):
    with pytest.raises(JSONFormatError, match=words):
        from_json(bad)


def test_dot_shows_initial_arrow_accepting_states_guards_and_verdicts():
    dot = to_dot(translate("G(a -> F b)"))
    assert "init -> 0;" in dot and "doublecircle" in dot and 'label="!a | b"' in dot
    tgba = to_dot(translate("GF a & GF b", "tgba"))
    assert "{0,1}" in tgba and "penwidth=2" in tgba
    mon = to_dot(monitor_automaton("G !collision"))
    assert "violated" in mon and "#f4a6a6" in mon and "undecided" in mon
    eps = to_dot(translate("G(p0 -> F(p1 & X F p2))", "ldba", jumps="epsilon"))
    assert "style=dashed" in eps


@pytest.mark.skipif(shutil.which("dot") is None, reason="Graphviz's dot is not installed")
def test_real_dot_renders_svg_and_png():
    dot = to_dot(translate("(!blue U green) & F yellow"))
    svg = render(dot, "svg")
    assert svg.startswith(b"<?xml") and b"<svg" in svg and b"green" in svg
    assert render(to_dot(monitor_automaton("a U b")), "png").startswith(b"\x89PNG\r\n")
    with pytest.raises(ValueError, match="unknown picture format"):
        render(dot, "gif")


def test_decomposition_exact_sequences():
    seqs = reach_avoid("(!blue U green) & F yellow")
    first = seqs[0]
    assert first.describe() == [
        "     1. reach green & yellow, avoid blue & !green   [0 -> 1]",
        "loop 2. reach true, avoid false   [1 -> 1] (accepting)",
    ]
    assert len(first.prefix) == 1 and len(first.loop) == 1
    lines = [s.describe() for s in reach_avoid("GF a & GF b")]
    assert ["loop 1. reach a & b, avoid false   [0 -> 0] (accepting)"] in lines
    (safe,) = reach_avoid("G !collision")
    assert safe.describe() == ["loop 1. reach !collision, avoid collision   [0 -> 0] (accepting)"]
    assert reach_avoid("false") == []


@settings(max_examples=150)
@given(formula_with_atoms(max_size=12))
def test_following_a_sequence_satisfies_the_formula(f):
    for seq in reach_avoid(f, max_sequences=5):
        prefix, loop = seq.witness()
        assert holds(f, prefix, loop), (str(f), seq.describe())


def test_decomposition_input_errors():
    with pytest.raises(ValueError, match="one acceptance set"):
        reach_avoid(translate("GF a & GF b", "tgba"))
    with pytest.raises(ValueError, match="out of range"):
        reach_avoid("F a", state=7)


@pytest.mark.parametrize("text, name, letter", [
    ("G !collision", "safety", "S"), ("F goal", "guarantee", "G"), ("G a | F b", "obligation", "O"),
    ("G(a -> F b)", "recurrence", "R"), ("F G a", "persistence", "P"), ("GF a -> GF b", "reactivity", "T"),
    ("X a", "safety", "B"), ("true", "safety", "B"),
])
def test_manna_pnueli_classes(text, name, letter):
    c = classify(text)
    assert (c.name, c.letter) == (name, letter)


@settings(max_examples=40)
@given(formula_with_atoms(max_size=10), lassos())
def test_safety_closure_contains_the_language(f, word):
    if holds(f, *word):
        assert safety_closure(f).accepts(*word)
    if is_safety(f):
        assert safety_closure(f).accepts(*word) == holds(f, *word)


spot = pytest.importorskip("spot", reason="Spot (pip install spottl) is the external oracle for these tests")
LITERATURE = [line.strip() for line in (DATA / "literature.ltl").read_text().splitlines() if line.strip()]


@pytest.mark.parametrize("text", LITERATURE[::2])
def test_classes_agree_with_spot(text):
    c = classify(text)
    theirs = spot.mp_class(spot.formula(text))
    if c.exact:
        assert c.letter == theirs, text
    else:
        assert theirs in "RPT"  # an upper bound only where recurrence/persistence was not proved
    assert is_obligation(text) == (theirs in "BSGO")
