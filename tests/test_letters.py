"""ltlmon.runtime.letters: letters as sets, mappings and bitmasks, and their errors."""

import re

import pytest

from ltlmon.algorithms.monitor import Verdict
from ltlmon.runtime.monitor import LetterError, Monitor


V, S, U = Verdict.VIOLATED, Verdict.SATISFIED, Verdict.UNDECIDED


def test_letters_as_sets_mappings_and_bitmasks_agree():
    m = Monitor("(!blue U green) & F yellow")
    assert m.atoms == ("blue", "green", "yellow")
    bit = {a: 1 << i for i, a in enumerate(m.atoms)}
    for letter in [set(), {"green"}, {"blue", "yellow"}]:
        results = []
        for form in (letter, {a: a in letter for a in m.atoms}, sum(bit[a] for a in letter)):
            m.reset()
            results.append((m.step(form), m.state))
        assert len(set(results)) == 1


@pytest.mark.parametrize("bad, words", [
    ({"colision"}, "unknown atom 'colision' (did you mean 'collision'?)"),
    ({"collision": True, "speed": False}, "unknown atom 'speed'; the atoms are ['collision']"),
    ({"collision": True, "speed": False, "lane": True}, "unknown atoms ['lane', 'speed']"),
    ([["collision"]], "an atom is a name (a string)"),
    ({}, "missing atoms ['collision']"),
    (2, "out of range"),
    (-1, "out of range"),
    (True, "cannot be a bool"),
    ("collision", "not the string"),
    (3.5, "cannot read 3.5"),
])
def test_bad_letters_are_clear_errors(bad, words):
    m = Monitor("G !collision")
    with pytest.raises(LetterError, match=re.escape(words)):
        m.step(bad)


def test_missing_atoms_can_be_false_and_unknown_atoms_ignored():
    m = Monitor("G !collision", allow_unknown=True, missing_as_false=True)
    assert m.step({"speed": True}) is U
    assert m.step({"collision", "speed"}) is V
