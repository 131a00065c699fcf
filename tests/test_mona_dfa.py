"""ltlmon's LTLf DFAs against MONA's (tests/mona_oracle.py): the same size up to the
empty trace (so ltlmon's is minimal), and the same verdict on random traces.
Skipped without MONA (Debian package ``mona``) and ltlf2dfa."""

import random

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from ltlmon import parse, translate
from mona_oracle import mona_available, mona_dfa
from strategies import formula_with_atoms, letters

pytestmark = pytest.mark.skipif(not mona_available(),
                                reason="needs MONA (apt-get install mona) and ltlf2dfa (pip install ltlf2dfa)")

DECLARE = [  # LTLf process-mining templates, over activities a, b
    "G(a -> F b)", "(!b U a) | G !b", "G(a -> F b) & ((!b U a) | G !b)", "G(a -> X b)", "G(X b -> a)",
    "G(a -> X(!a U b))", "!(F a & F b)", "F a -> F b", "G(a -> X !b)", "F a & F b", "G !(a & b)",
    "G(a -> F b) & G(b -> F a)", "(G(a -> X(!a U b))) & ((!b U a) | G !b)",
]
PATTERNS = DECLARE + [
    "G(req -> F[0..6] ack)", "G(a -> G[1..6] !b)", "X[6] a", "G(a -> X[4] b)", "F[2..5] a & G[0..3] b",
    "(p0 U p1) & (p2 U p3) & (p4 U p5)", "G(a -> (b U c))", "!F[0..4] !a", "G(a -> !X !b)",
    "(a U b) W c", "a M (b W !a)", "G F a", "F G a", "G(a <-> X b)",
]


def random_traces(atoms, rng, count=60, max_len=10):
    for _ in range(count):
        yield [frozenset(a for a in atoms if rng.random() < 0.5) for _ in range(rng.randint(1, max_len))]


def compare(f):
    ours, theirs = translate(f, "dfa"), mona_dfa(f)
    assert ours.num_states() == theirs.minimal_size_ignoring_empty_trace(), str(f)
    rng = random.Random(str(f))
    for trace in random_traces(f.atoms(), rng):
        assert ours.accepts(trace) == theirs.accepts(trace), (str(f), trace)


@pytest.mark.parametrize("text", PATTERNS)
def test_patterns_match_mona(text):
    compare(parse(text))


@settings(max_examples=60, deadline=None)
@given(formula_with_atoms(max_size=12))
def test_random_formulas_match_mona(f):
    compare(f)


@pytest.mark.parametrize("n", [10, 15])
def test_bounded_response_matches_mona_where_mona_still_answers(n):
    compare(parse(f"G(req -> F[0..{n}] ack)"))


# Conjunctions of three or more operands are built compositionally (each operand's
# minimal DFA, then their product): process models of Declare constraints
MODELS = [
    "G(a -> F b) & ((!c U b) | G !c) & G(c -> X d)",
    "G(a -> F b) & ((!c U b) | G !c) & G(c -> X d) & G(X a -> d) & G(d -> X(!d U a))",
    "(p0 U p1) & (p2 U p3) & (p4 U p5) & F(p0 & p2)",
    "G(a -> X[2] b) & F c & !(F a & F d) & (F b -> F c)",
    "false & G a & F b", "G a & G !a & F b", "true & true & F a",
]


@pytest.mark.parametrize("text", MODELS)
def test_conjunctions_match_mona(text):
    compare(parse(text))
