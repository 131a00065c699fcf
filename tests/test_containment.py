"""Containment-based simplification (ltlmon/algorithms/containment.py)."""

import pytest

from ltlmon import parse, translate
from ltlmon.algorithms.containment import drop_redundant_operands, included
from ltlmon.automata.guards import Alphabet
from ltlmon.logic.semantics import holds
from ltlmon.logic.simplify import simplify


def _simplified(text: str):
    f = parse(text)
    alphabet = Alphabet(f.atoms())
    return drop_redundant_operands(simplify(f), alphabet), alphabet


@pytest.mark.parametrize("small, large, expected", [
    ("G a", "F a", True), ("F a", "G a", False), ("a U b", "F b", True), ("G F a", "F G a", False),
    ("G(a -> F b)", "(X a U b) | X(!a R (!a | !b))", True), ("F G a", "G F a", True),
])
def test_inclusion_is_decided_on_the_automata(small, large, expected):
    f, g = parse(small), parse(large)
    alphabet = Alphabet(tuple(dict.fromkeys(f.atoms() + g.atoms())))
    assert included(simplify(f), simplify(g), alphabet) is expected


@pytest.mark.parametrize("text, expected", [
    ("G(p0 -> Fp1) & ((Xp0 U p1) | !X(p0 U (p0 & p1)))", "G(!p0 | F p1)"),   # the literature's 6 -> 2
    ("F G a & G F a & F b", "F G a & F b"), ("G a | F a", "F a"), ("(a U b) | F b | c", "F b | c"),
    ("G a & F b", "G a & F b"),
])
def test_an_operand_that_another_makes_redundant_is_dropped(text, expected):
    got, _ = _simplified(text)
    assert simplify(got) == simplify(parse(expected)), str(got)


def test_dropping_keeps_the_language_on_every_short_lasso():
    text = "G(p0 -> Fp1) & ((Xp0 U p1) | !X(p0 U (p0 & p1)))"
    aut = translate(text, "tgba")
    assert aut.num_states() == 2                       # as Spot's; 6 without the containment check
    atoms = aut.atoms
    letters = list(range(1 << len(atoms)))
    names = [{a for i, a in enumerate(atoms) if x >> i & 1} for x in letters]
    for p in [[], *([x] for x in letters), *([x, y] for x in letters for y in letters)]:
        for loop in [*([x] for x in letters), *([x, y] for x in letters for y in letters)]:
            assert aut.accepts_letters(p, loop) == holds(text, [names[x] for x in p], [names[x] for x in loop])


def test_formulas_too_large_are_left_alone():
    big = " & ".join(f"G(a{i} -> F b{i})" for i in range(7))     # 7 operands: above MAX_OPERANDS
    f = simplify(parse(big))
    assert drop_redundant_operands(f, Alphabet(f.atoms())) is f
