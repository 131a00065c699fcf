import pytest

from ltlmon.logic.semantics import holds

E = frozenset()
A = {"a"}
B = {"b"}
AB = {"a", "b"}


@pytest.mark.parametrize("formula, prefix, loop, expected", [
    ("a", [A], [E], True),
    ("a", [], [E], False),
    ("X a", [E], [A], True),
    ("X X a", [E, E], [A, E], True),
    ("X X a", [E], [A, E], False),
    ("F a", [E, E, E], [E, A], True),
    ("F a", [A], [E], True),
    ("G a", [A, A], [A], True),
    ("G a", [A], [A, E], False),
    ("GF a", [], [E, E, A], True),
    ("GF a", [A, A], [E], False),
    ("FG a", [E], [A], True),
    ("FG a", [], [A, E], False),
    ("a U b", [A, A], [B], True),
    ("a U b", [A, A], [A], False),
    ("a U b", [E], [B], False),
    ("a W b", [A, A], [A], True),
    ("a W b", [A, E], [B], False),
    ("a R b", [B, B], [B], True),
    ("a R b", [B, AB], [E], True),
    ("a R b", [B, A], [E], False),
    ("a M b", [B, B], [B], False),
    ("a M b", [B, AB], [E], True),
    ("a -> b", [E], [E], True),
    ("a <-> b", [AB], [E], True),
    ("a xor b", [AB], [E], False),
    ("true", [], [E], True),
    ("false", [], [A], False),
    ("G(a -> F b)", [A], [E, B], True),
    ("G(a -> F b)", [], [A, E], False),
    ("(!b U a) & F b", [E, A], [B], True),
])
def test_lasso_semantics_by_hand(formula, prefix, loop, expected):
    assert holds(formula, prefix, loop) is expected


def test_letters_may_be_mappings():
    assert holds("a & !b", [{"a": True, "b": False}], [{}])


def test_the_loop_must_not_be_empty():
    with pytest.raises(ValueError):
        holds("a", [A], [])


def test_a_string_is_not_a_letter():
    with pytest.raises(TypeError):
        holds("a", ["a"], [E])
