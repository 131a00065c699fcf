"""ltlmon.automata.guards: alphabets and guards as BDDs."""

import gc
import pickle
import random

import pytest
from hypothesis import given
from hypothesis import strategies as st

from ltlmon.automata.guards import BACKEND, FALSE, TABLE_ATOMS, TRUE, Alphabet, decision_diagram
from ltlmon.errors import TranslationError

tables = st.integers(0, 6).flatmap(lambda n: st.tuples(st.just(n), st.integers(0, (1 << (1 << n)) - 1)))


def cover(alpha, cubes):
    union = FALSE
    for cube in cubes:
        term = alpha.full
        for i, positive in cube:
            term &= alpha.literal(alpha.atoms[i], positive)
        union |= term
    return union


@given(tables)
def test_cube_cover_is_exact_and_irredundant(args):
    n, table = args
    alpha = Alphabet([f"x{i}" for i in range(n)])
    guard = alpha.from_table(table)
    cubes = alpha.cubes(guard)
    assert cover(alpha, cubes) == guard
    for i in range(len(cubes)):
        assert cover(alpha, cubes[:i] + cubes[i + 1:]) != guard


@given(tables)
def test_tables_letters_and_operations_agree(args):
    n, table = args
    alpha = Alphabet([f"x{i}" for i in range(n)])
    guard = alpha.from_table(table)
    assert alpha.table(guard) == table
    assert [v for v in range(alpha.num_letters) if v in guard] == [v for v in range(1 << n) if table >> v & 1]
    assert alpha.table(~guard) == table ^ ((1 << (1 << n)) - 1)
    other = alpha.from_table(table // 3)
    assert alpha.table(guard & other) == table & (table // 3)
    assert alpha.table(guard | other) == table | (table // 3)
    assert bool(guard) == (table != 0) and guard.implies(guard | other)
    if table:
        assert guard.some_letter() == (table & -table).bit_length() - 1  # the least letter
    assert pickle.loads(pickle.dumps(guard)) == guard


def test_literals_letters_and_text():
    alpha = Alphabet(["a", "b", "c"])
    a, b, c = (alpha.literal(x) for x in "abc")
    assert alpha.letter({"a", "c"}) == 0b101
    assert alpha.letter({"a": True, "b": False, "other": True}) == 0b001
    assert alpha.letter_atoms(0b110) == {"b", "c"}
    assert alpha.letter({"a"}) in a and alpha.letter({"b"}) not in a
    assert alpha.to_text(a & ~b) == "a & !b"
    assert alpha.to_text((a & ~b) | c) in ("c | (a & !b)", "(a & !b) | c")
    assert alpha.to_text(alpha.full) == "true" and alpha.to_text(FALSE) == "false"
    assert alpha.to_text(a | c, style="hoa") in ("0 | 2", "2 | 0")
    assert Alphabet(["X1", "p"]).to_text(Alphabet(["X1", "p"]).literal("X1")) == '"X1"'
    assert alpha.letter_guard(0b011) == a & b & ~c and alpha.cube([(0, True), (2, False)]) == a & ~c
    assert (a | c).cofactor(0, False) == c and (a & b).cofactor(1, True) == a


def test_many_atoms_cost_nothing_per_letter():
    alpha = Alphabet([f"p{i}" for i in range(100)])
    every = TRUE
    for i in range(0, 100, 2):
        every &= alpha.var(i) | alpha.var(i + 1)
    cubes = alpha.cubes((alpha.var(0) & alpha.var(99)) | alpha.var(50))
    assert {frozenset(c) for c in cubes} == {frozenset({(50, True)}), frozenset({(0, True), (99, True)})}
    letter = sum(1 << i for i in range(0, 100, 2))
    assert letter in every and (letter >> 2) not in every  # p0 and p1 both false in the second
    assert alpha.to_text(alpha.var(99) & ~alpha.var(70)) == "!p70 & p99"
    with pytest.raises(TranslationError, match="dense letter table"):
        alpha.table(every)
    assert TABLE_ATOMS < 100


def test_duplicate_atoms_are_rejected():
    with pytest.raises(ValueError, match="duplicate"):
        Alphabet(["a", "a"])


def _dd_functions_left_to_the_cyclic_collector(work) -> int:
    """How many dd BDD nodes ``work()`` leaves in reference cycles (freed only by gc)."""
    gc.collect()
    enabled, debug = gc.isenabled(), gc.get_debug()
    gc.disable()
    gc.set_debug(gc.DEBUG_SAVEALL)
    try:
        work()
        gc.collect()
        return sum(type(o).__module__ == "dd.cudd" for o in gc.garbage)
    finally:
        gc.set_debug(debug)
        gc.garbage.clear()
        if enabled:
            gc.enable()


def test_bdd_nodes_are_freed_by_reference_counting_never_by_the_cyclic_collector():
    # The cyclic collector can run inside dd.cudd between a CUDD operation and its
    # Cudd_Ref of the result; a node it dereferences there stays counted dead while
    # referenced, and CUDD aborts in its next garbage collection.  So no recursion
    # over nodes may leave them in a cycle (a closure that calls itself is one).
    from ltlmon import translate
    from ltlmon.algorithms.decompose import reach_avoid

    def work():
        rng = random.Random(0)
        for _ in range(50):
            n = rng.randint(1, 5)
            alpha = Alphabet([f"x{i}" for i in range(n)])
            guard = alpha.from_table(rng.getrandbits(1 << n))
            alpha.table(guard)
            pickle.loads(pickle.dumps(guard))
            decision_diagram([(guard, 1), (~guard, 0)])
        for text in ("G(a -> F b)", "(!blue W green) & G !wall", "F(a & X(!a U b)) | G c"):
            for kind in ("tgba", "ldba", "monitor"):
                translate(text, kind)
            reach_avoid(text)

    assert _dd_functions_left_to_the_cyclic_collector(work) == 0


@pytest.mark.skipif(BACKEND != "dd.cudd", reason="CUDD's own consistency check")
def test_the_bdd_manager_stays_consistent_over_many_tables():
    # before the fix, CUDD's check failed ("wrong number of dead nodes") within a
    # few hundred of these on this machine, and the suite aborted now and then
    from ltlmon.automata.guards import _bdd
    rng = random.Random(0)
    for _ in range(3000):
        n = rng.randint(1, 5)
        Alphabet([f"x{i}" for i in range(n)]).from_table(rng.getrandbits(1 << n))
    _bdd.assert_consistent()
