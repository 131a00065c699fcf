"""ltlmon.automata.guards: alphabets and guards as truth tables."""

import pytest
from hypothesis import given
from hypothesis import strategies as st

from ltlmon.automata.guards import Alphabet


def cover(alpha, cubes):
    union = 0
    for cube in cubes:
        term = alpha.full
        for i, positive in cube:
            term &= alpha.literal(alpha.atoms[i], positive)
        union |= term
    return union


@given(st.integers(0, 6).flatmap(lambda n: st.tuples(st.just(n), st.integers(0, (1 << (1 << n)) - 1))))
def test_cube_cover_is_exact_and_irredundant(args):
    n, guard = args
    alpha = Alphabet([f"x{i}" for i in range(n)])
    cubes = alpha.cubes(guard)
    assert cover(alpha, cubes) == guard
    for i in range(len(cubes)):
        assert cover(alpha, cubes[:i] + cubes[i + 1:]) != guard


def test_literals_letters_and_text():
    alpha = Alphabet(["a", "b", "c"])
    a, b, c = (alpha.literal(x) for x in "abc")
    assert alpha.letter({"a", "c"}) == 0b101
    assert alpha.letter({"a": True, "b": False, "other": True}) == 0b001
    assert alpha.letter_atoms(0b110) == {"b", "c"}
    assert (a >> alpha.letter({"a"})) & 1 and not (a >> alpha.letter({"b"})) & 1
    assert alpha.to_text(a & ~b) == "a & !b"
    assert alpha.to_text((a & ~b) | c) in ("c | (a & !b)", "(a & !b) | c")
    assert alpha.to_text(alpha.full) == "true" and alpha.to_text(0) == "false"
    assert alpha.to_text(a | c, style="hoa") in ("0 | 2", "2 | 0")
    assert Alphabet(["X1", "p"]).to_text(Alphabet(["X1", "p"]).literal("X1")) == '"X1"'


def test_duplicate_atoms_are_rejected():
    with pytest.raises(ValueError, match="duplicate"):
        Alphabet(["a", "a"])
