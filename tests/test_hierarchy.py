"""ltlmon.algorithms.hierarchy: Manna-Pnueli classes."""

import pytest
from hypothesis import given, settings

from ltlmon.algorithms.hierarchy import classify, is_obligation, is_safety, safety_closure
from ltlmon.logic.semantics import holds
from strategies import formula_with_atoms, lassos
from conftest import LITERATURE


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


@pytest.mark.parametrize("text", LITERATURE[::2])
def test_classes_agree_with_spot(text):
    c = classify(text)
    theirs = spot.mp_class(spot.formula(text))
    if c.exact:
        assert c.letter == theirs, text
    else:
        assert theirs in "RPT"  # an upper bound only where recurrence/persistence was not proved
    assert is_obligation(text) == (theirs in "BSGO")
