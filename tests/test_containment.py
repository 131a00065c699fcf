"""Containment-based simplification (ltlmon/algorithms/containment.py)."""

import pytest

from ltlmon import parse, translate
from ltlmon.algorithms.containment import drop_nested_redundant_operands, drop_redundant_operands, included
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


@pytest.mark.parametrize("text, expected", [
    # F over |, G over &: the operands are compared under the F (G) they distribute over
    ("F(G p0 | GF(!p1 | (p0 & X p1)))", "GF(!p1 | (p0 & X p1))"),   # F G p0 ⊆ F GF(...)
    ("F(a | (a & X b))", "F a"), ("G(F a & F(a | b))", "G F a"), ("F(G a | G b)", "F(G a | G b)"),
    ("F(a & X b | b)", "F b"),   # F(a & X b) ⊆ F b, though a & X b does not imply b
])
def test_under_f_or_g_the_operands_are_compared_under_it(text, expected):
    got, _ = _simplified(text)
    assert simplify(got) == simplify(parse(expected)), str(got)


@pytest.mark.parametrize("text", ["F(G p0 | GF(!p1 | (p0 & X p1)))", "F(a & X b | b)", "G(F a & F(a | b))"])
def test_dropping_under_f_or_g_keeps_the_language_on_every_short_lasso(text):
    got, alphabet = _simplified(text)
    letters = [{a for i, a in enumerate(alphabet.atoms) if x >> i & 1} for x in range(1 << len(alphabet.atoms))]
    for prefix in [[], *([x] for x in letters)]:
        for loop in [*([x] for x in letters), *([x, y] for x in letters for y in letters)]:
            assert holds(got, prefix, loop) == holds(text, prefix, loop), (str(got), prefix, loop)


def test_the_sejk_pattern_s_redundant_fg_costs_no_state():
    """Spot's sejk-patterns n = 2: Spot 3 states; 4 while G p0 stayed beside GF(...)."""
    assert translate("FG(Gp0 | F!p1 | GF(p0 & Xp1))", "tgba").num_states() == 1


def test_formulas_too_large_are_left_alone():
    big = " & ".join(f"G(a{i} -> F b{i})" for i in range(7))     # 7 operands: above MAX_OPERANDS
    f = simplify(parse(big))
    assert drop_redundant_operands(f, Alphabet(f.atoms())) is f


def test_a_junction_below_the_top_drops_what_another_operand_implies():
    """``X !p1`` implies the ``U`` beside it (next, ``!p1 | p3`` holds), inside an ``X``
    under the ``G``: dropped, and the language stays on every short lasso."""
    f = simplify(parse("G((p0 & p1 & !p2 & Xp2) -> X(X!p1 | (p2 U (!p2 U (p2 U (!p1 | p3))))))"))
    alphabet = Alphabet(f.atoms())
    got = drop_nested_redundant_operands(f, alphabet)
    assert got == simplify(parse("G(!p0 | !p1 | p2 | X(!p2 | (p2 U (!p2 U (p2 U (!p1 | p3))))))")), str(got)
    letters = [{a for i, a in enumerate(alphabet.atoms) if x >> i & 1} for x in range(1 << len(alphabet.atoms))]
    for prefix in [[], *([x] for x in letters)]:
        for loop in [*([x] for x in letters), *([x, y] for x in letters[::3] for y in letters[::5])]:
            assert holds(got, prefix, loop) == holds(f, prefix, loop), (prefix, loop)


def test_the_nested_drop_brings_the_automata_to_spot_s_size():
    text = "G((p0 & p1 & !p2 & Xp2) -> X(X!p1 | (p2 U (!p2 U (p2 U (!p1 | p3))))))"
    assert [translate(text, t).num_states() for t in ("tgba", "tba", "buchi")] == [5, 5, 5]   # were 6, 5, 7



@pytest.mark.parametrize("small, large, expected", [
    ("p & X p", "!p & X !p", False), ("X !p", "q U (!q U (q U (!p | r)))", True), ("G !p", "X !p U q", True),
    ("p U q", "q", False),
])
def test_the_first_letters_filter_needs_each_first_letter_of_the_smaller_side(small, large, expected):
    from ltlmon.algorithms.containment import _Inclusion

    f, g = simplify(parse(small)), simplify(parse(large))
    alphabet = Alphabet(tuple(sorted(set(f.atoms()) | set(g.atoms()))))
    assert _Inclusion(alphabet).first_letters_within(f, g) is expected
