"""ltlmon.logic.nnf: negation normal form."""

from hypothesis import given

from ltlmon.logic.nnf import negate, nnf
from ltlmon.logic.semantics import holds
from formulas import assert_nnf
from strategies import formula_with_atoms, lassos



@given(formula_with_atoms(), lassos())
def test_nnf_is_equivalent_and_in_nnf(f, word):
    g = nnf(f)
    assert_nnf(g)
    assert holds(g, *word) == holds(f, *word)
    assert holds(negate(f), *word) != holds(f, *word)
