import copy
import pickle

import pytest

from ltlmon.logic import formula as fm
from ltlmon import parse


def test_structural_sharing_makes_equal_formulas_identical():
    a, b = fm.Atom("a"), fm.Atom("b")
    assert fm.U(a, fm.G(b)) is fm.U(fm.Atom("a"), fm.G(fm.Atom("b")))
    assert parse("a U G b") is parse("(a) U (G(b))")
    assert hash(parse("F a")) == hash(fm.F(a))
    assert fm.F(a) != fm.G(a)


def test_formulas_are_immutable_and_copy_to_themselves():
    f = parse("G(a -> F b)")
    with pytest.raises(AttributeError):
        f.op = "F"
    assert copy.copy(f) is f and copy.deepcopy(f) is f
    assert pickle.loads(pickle.dumps(f)) is f


def test_and_or_flatten_but_keep_order():
    a, b, c = (fm.Atom(x) for x in "abc")
    assert fm.And(a, fm.And(b, c)) is fm.And(fm.And(a, b), c)
    assert fm.And(a, fm.And(b, c)).children == (a, b, c)
    assert fm.And(b, a) is not fm.And(a, b)
    assert fm.And() is fm.TRUE and fm.Or() is fm.FALSE and fm.And(a) is a


def test_atoms_in_order_of_first_appearance():
    assert parse("G(zeta -> F alpha) & zeta U beta").atoms() == ("zeta", "alpha", "beta")
    assert parse("true U false").atoms() == ()


def test_size_counts_operators_and_atoms():
    assert parse("a").size == 1
    assert parse("a & b & c").size == 5
    assert parse("G(a -> F b)").size == 5
    assert parse("!X a").size == 3


def test_python_operators_build_formulas():
    a, b = fm.Atom("a"), fm.Atom("b")
    assert (a & b) is parse("a & b")
    assert (a | ~b) is parse("a | !b")
    assert (a >> b) is parse("a -> b")


def test_boolean_and_literal_predicates():
    assert parse("!a").is_literal and parse("a").is_literal and not parse("!!a").is_literal
    assert parse("a & (b | !c)").is_boolean and not parse("a & X b").is_boolean


def test_subformulas_post_order_and_distinct():
    f = parse("(a U b) & F(a U b)")
    subs = list(f.subformulas())
    assert subs[-1] is f
    assert len(subs) == len(set(subs)) == 5
    for i, s in enumerate(subs):
        for child in s.children:
            assert subs.index(child) < i


def test_atom_names_must_be_strings():
    with pytest.raises(TypeError):
        fm.Atom(3)
