"""The hand-written fast path reads exactly what Lark's grammar reads, into the same formulas.

``quick_parse`` must return Lark's formula on every text Lark accepts and ``None`` on every
text Lark refuses (then Lark reports the error); formulas are hash-consed, so "the same
formula" is ``is``.
"""

from __future__ import annotations

import random
from pathlib import Path

import pytest

from ltlmon import LTLSyntaxError, parse
from ltlmon.logic import formula as fm
from ltlmon.logic.lark_parser import lark_parse
from ltlmon.logic.quick_parser import quick_parse

LITERATURE = Path(__file__).parent / "data" / "literature.ltl"


def _lark_or_none(text: str):
    try:
        return lark_parse(text)
    except LTLSyntaxError:
        return None


TRICKY = [
    # contextual lexing: operator letters, constants and atoms
    "GFp", "FGp", "XXa", "X1", "F1 U G2", "Fa", "aUb", "a Ub", "a U b", "a Ua", "Ua U b", "a V b", "aVb",
    "true", "True", "TRUE", "truex", "false", "falsey", "1", "0", "1 U 0", "!0", "10", "1 0", "01",
    "Yes S b", "Y a", "Ya", "Y1", "Z a", "Oa", "O a", "H a", "Ha", "a S b", "a T b", "aSb", "S", "T", "U",
    "xor", "a xor b", "axor b", "a xorb", "a ^ b", "a ⊕ b", '"U" U "x y"', '"a\\"b" & c', '"\\\\"', '""',
    # brackets after unary operators
    "X[2] a", "X [2] a", "X[ 2 ]a", "X[!]a", "X[ ! ]a", "X[\t!\t]a", "X[\n!]a", "X[]a", "X [] a", "F[]a",
    "G[]a", "![]a", "F[2..5]a", "F[2:5]a", "F[2,5]a", "F[2..]a", "G[3..]b", "G[5..2]a", "F[3]a", "X[2..3]a",
    "Y[3]a", "Y[1..2]a", "O[1,2] a", "H[0..3] a", "H[2..] a", "Z[2]a", "F[10001]a", "X[10000]a", "X[10001]a",
    "F[0..0]a", "G[0..1] F[0..1] a", "F [ 1 .. 2 ] a", "F[1 ..2]a", "F[1. .2]a",
    # operators' spellings and chains
    "a && b || c -> d <-> e", "a & b & c", "a | b | c | d", "(a & b) & c", "a & (b & c)", "a /\\ b \\/ c",
    "a ∧ b ∨ c → d ↔ e", "a ⇒ b ⇔ c", "a --> b <--> c", "a => b <=> c", "¬a", "~a", "○a", "◇a", "□a", "<>a",
    "[]a", "<>[]a", "[]<>a", "a -> b -> c", "a xor b xor c", "a U b R c W d M e", "a <- b", "a < b", "a - > b",
    # malformed
    "", " ", "(a", "a)", "(a))", "((a)", "a b", "a &", "& a", "a & & b", "!", "X", "F[", "F[1..", "()",
    "a U", "{a}", "a[*]", "a ## b", "a |-> b", "#", "a\u00a0b", "é", "a\r\nU\tb", "a\n&\nb",
]

# Every spelling of every operator, for the random texts below.
SPELLINGS = {
    fm.NOT: ["!", "~", "¬"], fm.X_OP: ["X", "○", "X[!]"], fm.F_OP: ["F", "<>", "◇"], fm.G_OP: ["G", "[]", "□"],
    fm.AND: ["&", "&&", "/\\", "∧"], fm.OR: ["|", "||", "\\/", "∨"], fm.XOR: ["xor", "^", "⊕"],
    fm.IMPLIES: ["->", "-->", "=>", "→", "⇒"], fm.EQUIV: ["<->", "<-->", "<=>", "↔", "⇔"],
    fm.U_OP: ["U"], fm.R_OP: ["R", "V"], fm.W_OP: ["W"], fm.M_OP: ["M"], fm.S_OP: ["S"], fm.T_OP: ["T"],
    fm.Y_OP: ["Y"], fm.Z_OP: ["Z"], fm.O_OP: ["O"], fm.H_OP: ["H"],
}
ATOMS = ["a", "b", "p0", "X1", "F2", "Yes", "_x.y", '"U"', '"two words"', "truex"]


def _random_formula(rng: random.Random, depth: int) -> fm.Formula:
    if depth == 0 or rng.random() < 0.25:
        choice = rng.random()
        if choice < 0.1:
            return rng.choice([fm.TRUE, fm.FALSE])
        name = rng.choice(ATOMS)
        return fm.Atom(name.strip('"'))
    op = rng.choice(sorted(SPELLINGS))
    if op in (fm.NOT, fm.X_OP, fm.F_OP, fm.G_OP, fm.Y_OP, fm.Z_OP, fm.O_OP, fm.H_OP):
        return fm.Formula(op, (_random_formula(rng, depth - 1),))
    if op in (fm.AND, fm.OR):
        return fm.Formula(op, tuple(_random_formula(rng, depth - 1) for _ in range(rng.randint(2, 3))))
    return fm.Formula(op, (_random_formula(rng, depth - 1), _random_formula(rng, depth - 1)))


def _space(rng: random.Random) -> str:
    return rng.choice(["", " ", " ", "  ", "\t", "\n"])


def _write(f: fm.Formula, rng: random.Random) -> str:
    """``f`` fully parenthesised, in random spellings and spacing (atoms quoted as needed)."""
    if f is fm.TRUE:
        return rng.choice(["true", "1", "TRUE"])
    if f is fm.FALSE:
        return rng.choice(["false", "0", "False"])
    if f.op == fm.AP:
        return f'"{f.name}"' if f.name in ("U", "two words") else f.name
    spell = rng.choice(SPELLINGS[f.op])
    if len(f.children) == 1:
        # a space after a letter operator keeps it apart from an atom that follows
        return f"{spell} ({_space(rng)}{_write(f.children[0], rng)}{_space(rng)})"
    joined = f"{_space(rng)} {spell} {_space(rng)}".join(f"({_write(c, rng)})" for c in f.children)
    return f"({joined})"


def test_the_literature_set_parses_alike():
    texts = [line.strip() for line in LITERATURE.read_text().splitlines() if line.strip()]
    assert len(texts) > 100
    for text in texts:
        f = quick_parse(text)
        assert f is not None, text
        assert f is lark_parse(text), text


@pytest.mark.parametrize("text", TRICKY)
def test_tricky_texts_parse_alike_or_are_left_to_lark(text):
    assert quick_parse(text) is _lark_or_none(text)


def test_random_formulas_in_every_spelling_parse_alike():
    rng = random.Random(20261224)
    for _ in range(1500):
        f = _random_formula(rng, 4)
        text = _write(f, rng)
        got = quick_parse(text)
        assert got is not None, text
        assert got is lark_parse(text), text


FRAGMENTS = ["a", "b", "p1", "X1", "Yes", '"U"', '"a b', "true", "0", "1", "!", "~", "X", "F", "G", "Y", "Z",
             "O", "H", "U", "R", "V", "W", "M", "S", "T", "&", "&&", "|", "||", "xor", "^", "->", "<->", "=>",
             "<>", "[]", "(", ")", "(", ")", "[", "]", "[!]", "2", "10", "..", ":", ",", " ", " ", "\n", "-", "<",
             "/\\", "\\/", "□", "◇", "{", "#"]


def test_random_token_soups_parse_alike_or_are_left_to_lark():
    rng = random.Random(7)
    accepted = 0
    for _ in range(6000):
        text = "".join(rng.choice(FRAGMENTS) for _ in range(rng.randint(1, 9)))
        expected = _lark_or_none(text)
        assert quick_parse(text) is expected, repr(text)
        accepted += expected is not None
    assert accepted > 300    # the soups reach the accepting side too, not only errors


def test_deep_nesting_is_left_to_lark_where_recursion_ends():
    text = "(" * 5000 + "a" + ")" * 5000
    assert quick_parse(text) is None      # the recursion limit, not a crash
    assert lark_parse(text) is fm.Atom("a")


def test_long_prefix_chains_need_no_recursion():
    text = "X !" * 2000 + "a"
    f = quick_parse(text)
    assert f is not None and f is lark_parse(text)


def test_a_step_bound_over_the_size_cap_is_reported_at_its_operator():
    # the operand alone is within the cap (990,988 nodes); X[10000] over it is not
    text = "X[10000] G[0..1000] F[0..329] a"
    refused = quick_parse(text) is None     # (a failure would print a million-node formula)
    assert refused
    with pytest.raises(LTLSyntaxError, match=r"^X\[10000\] has 1000988 nodes") as err:
        parse(text)
    assert err.value.column == 1
