"""Checks on formulas shared by the nnf and simplify tests."""

from ltlmon.logic import formula as fm

NNF_OPS = {fm.TRUE_OP, fm.FALSE_OP, fm.AP, fm.NOT, fm.AND, fm.OR, fm.X_OP, fm.F_OP, fm.G_OP,
           fm.U_OP, fm.R_OP, fm.W_OP, fm.M_OP}


def assert_nnf(f):
    """``f`` is in negation normal form: only NNF operators, negation on atoms only."""
    for node in f.subformulas():
        assert node.op in NNF_OPS, node
        if node.op == fm.NOT:
            assert node.children[0].op == fm.AP
