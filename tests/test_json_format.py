"""ltlmon.io.json_format: JSON export and import of automata and monitors."""

import pytest

from ltlmon import translate
from ltlmon.io.json_format import JSONFormatError, from_json, to_json
from ltlmon.algorithms.monitor import monitor_automaton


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
