import pytest
from hypothesis import given

from ltlmon.logic import formula as fm
from ltlmon import parse
from ltlmon.logic.nnf import nnf
from ltlmon.logic.semantics import holds
from ltlmon.logic.simplify import simplify
from formulas import assert_nnf
from strategies import formula_with_atoms, lassos



@pytest.mark.parametrize("text, expected", [
    # constants
    ("X true", "true"), ("X false", "false"), ("F true", "true"), ("G false", "false"),
    ("a U false", "false"), ("a U true", "true"), ("false U a", "a"), ("true U a", "F a"),
    ("a R true", "true"), ("a R false", "false"), ("true R a", "a"), ("false R a", "G a"),
    ("a W false", "G a"), ("a W true", "true"), ("false W a", "a"), ("true W a", "true"),
    ("a M true", "F a"), ("a M false", "false"), ("true M a", "a"), ("false M a", "false"),
    ("a & true", "a"), ("a & false", "false"), ("a | true", "true"), ("a | false", "a"),
    ("!true", "false"), ("!!a", "a"),
    # idempotence
    ("a & a", "a"), ("a | a", "a"), ("F F a", "F a"), ("G G a", "G a"),
    ("a U a", "a"), ("a R a", "a"), ("a W a", "a"), ("a M a", "a"),
    # Boolean
    ("a & !a", "false"), ("a | !a", "true"), ("a & (a | b)", "a"), ("a | (a & b)", "a"),
    ("(a U b) & (!a R !b)", "false"),
    # temporal
    ("F(a U b)", "F b"), ("G(a R b)", "G b"), ("G(a W b)", "G(a | b)"), ("F(a M b)", "F(a & b)"),
    ("F G F a", "G F a"), ("G F G a", "F G a"), ("X G F a", "G F a"), ("F(b & G F a)", "F b & G F a"), ("G(b | F G a)", "G b | F G a"),
    ("a U F b", "F b"), ("a R G b", "G b"), ("a U (a | b)", "a | b"),
    ("X a & X b", "X(a & b)"), ("X a | X b", "X(a | b)"),
    ("G a & G b", "G(a & b)"), ("F a | F b", "F(a | b)"),
    ("F G a & F G b", "F G(a & b)"), ("G F a | G F b", "G F(a | b)"),
    ("F G a & c & F G b & F G d", "c & F G(a & b & d)"), ("G F a | c | G F b", "c | G F(a | b)"),
    ("F G a | F G b", "F(G a | G b)"), ("F G a | G F b", "F(G a | G F b)"), ("G F a | F b", "F(b | G F a)"), ("G F a & G F b", "G F a & G F b"),
    ("F G(a | G c) & F G b", "F(G a | G c) & F G b"), ("F G(a & G F b) & F G c", "G F b & F G(a & c)"),
    ("X a U X b", "X(a U b)"), ("X a R X b", "X(a R b)"),
    ("F a & G F a", "G F a"), ("b & (a U b)", "b"), ("b | (a U b)", "a U b"),
    ("G a & a", "G a"), ("G a | a", "a"),
    ("G a | (a U b)", "a W b"), ("(a M b) | G b", "a R b"), ("(a W b) & F b", "a U b"),
    ("(a R b) & F a", "a M b"),
    ("a U (b | G a)", "a W b"), ("a U G a", "G a"), ("a W (G a | b | c)", "a W (b | c)"),
    ("a R (b & F a)", "a M b"), ("a M (F a & b)", "a M b"), ("a R F a", "F a"),
    ("G !a | F(a & F b)", "!a W (a & F b)"), ("G a | F(!a & b)", "G a | F(!a & b)"),
    ("F(a | F b)", "F(a | b)"), ("F(a | G b)", "F(a | G b)"), ("F X G a", "F G a"),
    ("F G(a | G b)", "F(G a | G b)"), ("F G X a", "F G a"),
    ("G(a & F b)", "G a & G F b"), ("G(a & G b)", "G(a & b)"), ("G X F a", "G F a"),
    ("G F(a & F b)", "G F a & G F b"), ("G F X a", "G F a"),
    ("G(a & X F(b & X F c))", "G a & G F b & G F c"),
    ("a & ((a & b) | c)", "a & (b | c)"), ("a | ((a | b) & c)", "a | (b & c)"),
    ("G a W b", "G a | b"), ("F G a W b", "b | F G a"), ("F a M b", "F a & b"), ("G F a M b", "b & G F a"),
    ("G F(a | G F b)", "G F(a | b)"), ("G F(a | F G b)", "G F(a | G b)"), ("F G(a & G F b)", "G F b & F G a"),
    ("F G(a & F G b)", "F G(a & b)"),
    # Spot's rules for X beside suspendable operands and inside GF / FG (issue 38)
    ("G F(a | X b)", "G F(a | b)"), ("G F(a -> X X X a)", "true"), ("F G(a & X b)", "F G(a & b)"),
    ("G F a U X X b", "X X(G F a U b)"), ("X b U G F a", "G F a"), ("X b W F G a", "X(b W F G a)"),
    ("G F a U G X X b", "X X(G F a U G b)"), ("G(G F a U G b)", "G F a U G b"),
    ("F(F G a R F b)", "F G a R F b"),
    ("G F a2 U G(G F a1 U G(G F a0 U X X b))", "X X(G F a2 U (G F a1 U G(G F a0 U b)))"),
    # negation normal form
    ("!(a U b)", "!a R !b"), ("!(a W b)", "!a M !b"), ("!F a", "G !a"), ("!X a", "X !a"),
    ("a -> b", "!a | b"), ("!(a -> b)", "a & !b"),
])
def test_rule(text, expected):
    assert canonical(simplify(text)) is canonical(parse(expected)), str(simplify(text))


def canonical(f):
    """``f`` with the operands of every & and | sorted, to compare modulo commutativity."""
    kids = [canonical(k) for k in f.children]
    if f.op in (fm.AND, fm.OR):
        kids.sort(key=str)
    return fm.rebuild(f, kids) if kids else f


@given(formula_with_atoms(max_size=20), lassos())
def test_simplify_is_sound(f, word):
    g = simplify(f)
    assert_nnf(g)
    assert holds(g, *word) == holds(f, *word), (str(f), str(g))


@given(formula_with_atoms(max_size=20))
def test_simplify_is_idempotent_and_never_grows_nnf(f):
    g = simplify(f)
    assert simplify(g) is g
    assert g.size <= nnf(f).size


@pytest.mark.parametrize("text", ["a U (b | G a)", "a W (b | c | G a)", "a R (b & F a)", "a M (b & c & F a)",
                                  "(a | c) U (b | G(a | c))", "G !a | F(a & F b)",
                                  "G(a | c) | F(!a & !c & F b & GF d)", "FG(a | X b) W c", "GF(a & X b) M c",
                                  "GF(a | GF(b & c))", "FG(a & X GF b)",
                                  "GF(a | X b)", "FG(a & X !b)", "GF a U XX b", "X b M GF a", "GF a R G X b",
                                  "FG a W F X b", "G(GF a U G b)", "F(FG a R F b)", "G(GF a U (b & G c))"])
def test_the_until_with_its_own_globally_rules_agree_with_the_semantics_on_every_short_lasso(text):
    """``a U (b | G a) = a W b``, its duals and ``G x | F(!x & e) = x W (!x & e)``, on every
    lasso over the formula's atoms with a prefix of at most two letters and a loop of one or two."""
    f = parse(text)
    atoms = sorted(f.atoms())
    letters = [{atom for i, atom in enumerate(atoms) if x >> i & 1} for x in range(1 << len(atoms))]
    prefixes = [[]] + [[x] for x in letters] + [[x, y] for x in letters for y in letters]
    loops = [[x] for x in letters] + [[x, y] for x in letters for y in letters]
    g = simplify(f)
    for prefix in prefixes:
        for loop in loops:
            assert holds(g, prefix, loop) == holds(f, prefix, loop), (text, str(g), prefix, loop)
