"""ltlmon.logic.syntactic: syntactic classes of formulas."""

from hypothesis import given

from ltlmon.logic import formula as fm
from ltlmon.logic.nnf import nnf
from ltlmon.logic.semantics import holds
from ltlmon.logic.syntactic import is_eventual, is_universal
from strategies import formula_with_atoms, lassos


@given(formula_with_atoms(), lassos())
def test_eventual_and_universal_classes(f, word):
    prefix, loop = word
    g = nnf(f)
    # e is eventual: e ≡ F e, so its value cannot depend on a finite prefix being dropped.
    if is_eventual(g):
        assert holds(g, prefix, loop) == holds(fm.F(g), prefix, loop)
    if is_universal(g):
        assert holds(g, prefix, loop) == holds(fm.G(g), prefix, loop)
