"""Formulas over more atoms than a truth table could hold: guards are BDDs,
monitors over more than TABLE_ATOMS atoms step on decision diagrams."""

import pickle
import random

import pytest
from hypothesis import given, settings

from ltlmon import Monitor, monitor_automaton, read_hoa, translate
from ltlmon.automata.guards import TABLE_ATOMS, Alphabet, decision_diagram
from ltlmon.logic.semantics import holds
from strategies import formula_with_atoms

PAIRS = [(f"x{2 * i}", f"x{2 * i + 1}") for i in range(31)]  # 62 atoms, with req and ack 64
WIDE = "G(req -> F ack) & " + " & ".join(f"G!({a} & {b})" for a, b in PAIRS)
NARROW = "G(req -> F ack) & G!bad"  # WIDE with "some pair both true" as one atom


def narrow(letter: set[str]) -> set[str]:
    """A letter of WIDE as one of NARROW."""
    out = letter & {"req", "ack"}
    if any(a in letter and b in letter for a, b in PAIRS):
        out.add("bad")
    return out


def random_letter(rng: random.Random) -> set[str]:
    atoms = [x for pair in PAIRS for x in pair] + ["req", "ack"]
    return {a for a in atoms if rng.random() < 0.04}


def test_a_64_atom_formula_translates_and_accepts_by_its_semantics():
    rng = random.Random(7)
    for kind in ("tgba", "buchi"):
        aut = translate(WIDE, kind)
        assert len(aut.atoms) == 64 and aut.num_states() <= 3
        for _ in range(60):
            prefix = [random_letter(rng) for _ in range(rng.randrange(3))]
            loop = [random_letter(rng) for _ in range(1 + rng.randrange(3))]
            assert aut.accepts(prefix, loop) == holds(WIDE, prefix, loop) == holds(NARROW, [narrow(x) for x in prefix],
                                                                                   [narrow(x) for x in loop])


def test_a_64_atom_formula_is_equivalent_for_spot():
    spot = pytest.importorskip("spot")
    aut = translate(WIDE, "buchi")
    assert spot.are_equivalent(spot.automaton(aut.to_str("hoa")), spot.translate(WIDE))


def test_a_64_atom_monitor_steps_as_its_narrow_twin():
    wide, small = Monitor(WIDE), Monitor(NARROW)
    assert len(wide.atoms) > TABLE_ATOMS >= len(small.atoms)
    rng = random.Random(3)
    for episode in range(30):
        wide.reset()
        small.reset()
        for _ in range(rng.randrange(1, 8)):
            letter = random_letter(rng)
            assert wide.step(letter) == small.step(narrow(letter))
            assert wide.state == small.state and wide.finish() == small.finish()
        code = wide.encoder.encode(random_letter(rng))
        assert wide.machine.verdicts[wide.advance(code)] == wide.verdict


@settings(max_examples=60)
@given(formula_with_atoms(max_size=12))
def test_decision_diagrams_agree_with_the_guards(f):
    m = monitor_automaton(f, finite=True)
    for q, row in enumerate(m.delta):
        diagram = decision_diagram(row)
        for x in range(m.alphabet.num_letters):
            node = diagram
            while isinstance(node, tuple):
                position, low, high = node
                node = high if x >> position & 1 else low
            assert node == m.successor(q, x)


def test_guards_without_a_small_cover_print_as_a_negated_cover_and_read_back():
    aut = translate(WIDE, "buchi")
    hoa = aut.to_str("hoa")
    assert "!(" in hoa and len(hoa) < 20_000  # the cover of such a guard has 2^31 cubes
    back = read_hoa(hoa)
    assert [[(e.dst, e.guard, e.marks) for e in out] for out in back.edges] == \
           [[(e.dst, e.guard, e.marks) for e in out] for out in aut.edges]
    again = pickle.loads(pickle.dumps(aut))
    assert [[e.guard for e in out] for out in again.edges] == [[e.guard for e in out] for out in aut.edges]


def test_letters_of_wide_alphabets():
    alpha = Alphabet([f"p{i}" for i in range(80)])
    guard = alpha.literal("p79") & ~alpha.literal("p3")
    assert alpha.letter({"p79"}) in guard and alpha.letter({"p79", "p3"}) not in guard
    assert guard.some_letter() == 1 << 79
