"""ltlmon.algorithms.decompose: reach-avoid decomposition."""

import pytest
from hypothesis import given, settings

from ltlmon import translate
from ltlmon.algorithms.decompose import reach_avoid
from ltlmon.logic.semantics import holds
from strategies import formula_with_atoms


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
