"""ltlmon.logic.nnf: negation normal form."""

from hypothesis import given

from ltlmon.logic import formula as fm
from ltlmon.logic.nnf import negate, nnf
from ltlmon.logic.semantics import holds
from strategies import formula_with_atoms, lassos


NNF_OPS = {fm.TRUE_OP, fm.FALSE_OP, fm.AP, fm.NOT, fm.AND, fm.OR, fm.X_OP, fm.F_OP, fm.G_OP,
           fm.U_OP, fm.R_OP, fm.W_OP, fm.M_OP}


def assert_nnf(f):
    for node in f.subformulas():
        assert node.op in NNF_OPS, node
        if node.op == fm.NOT:
            assert node.children[0].op == fm.AP


@given(formula_with_atoms(), lassos())
def test_nnf_is_equivalent_and_in_nnf(f, word):
    g = nnf(f)
    assert_nnf(g)
    assert holds(g, *word) == holds(f, *word)
    assert holds(negate(f), *word) != holds(f, *word)
