"""ltlmon.algorithms.powerset: subset construction and letter splitting."""

from hypothesis import given

from ltlmon import translate
from ltlmon.automata.guards import FALSE, Alphabet
from ltlmon.algorithms.powerset import split_letters, subset_construction
from strategies import formulas


ATOMS = ("p0", "p1")
small_formulas = formulas(ATOMS, max_size=10)


@given(small_formulas)
def test_subset_construction_is_complete_and_deterministic(f):
    aut = translate(f, "tgba")
    sub = subset_construction(aut)
    full = aut.alphabet.full
    for row in sub.delta:
        union = FALSE
        for guard, _ in row:
            assert not union & guard
            union |= guard
        assert union == full


def test_split_letters_partitions_the_alphabet():
    alpha = Alphabet(["a", "b"])
    a, b = alpha.literal("a"), alpha.literal("b")
    parts = split_letters([a, b], alpha.full)
    assert len(parts) == 4 and {p for p, _ in parts} == {a & b, a & ~b, ~a & b & alpha.full, alpha.full & ~(a | b)}
    assert {m for p, m in parts if p == a & b} == {(0, 1)}
