"""Implication between LTLf NNF nodes (ltlmon.algorithms.ltlf_nnf), checked
against the finite-trace semantics, and the exploration it keeps small."""

import itertools

import pytest
from hypothesis import given, settings

from ltlmon import parse
from ltlmon.algorithms.ltlf import ltlf_dfa
from ltlmon.algorithms.ltlf_nnf import AND, FALSE, G, LIT, M, N, OR, R, TRUE, U, W, X, F, Nodes
from ltlmon.automata.guards import Alphabet
from ltlmon.logic import formula as fm
from ltlmon.logic.semantics import holds_finite
from strategies import formulas

ATOMS = ("p0", "p1")
TRACES = [list(t) for n in range(1, 5)
          for t in itertools.product([frozenset(), frozenset({"p0"}), frozenset({"p1"}),
                                      frozenset({"p0", "p1"})], repeat=n)]


def as_formula(nodes: Nodes, i: int, atoms=ATOMS) -> fm.Formula:
    """The LTLf formula of node ``i`` (the weak next ``N a`` is ``!X !a``)."""
    kind, *args = nodes.nodes[i]
    back = [as_formula(nodes, a, atoms) for a in args] if kind not in (LIT,) else []
    if kind == TRUE:
        return fm.TRUE
    if kind == FALSE:
        return fm.FALSE
    if kind == LIT:
        bit, positive = args
        atom = fm.Atom(atoms[bit.bit_length() - 1])
        return atom if positive else fm.Not(atom)
    if kind == AND:
        return fm.And(*back)
    if kind == OR:
        return fm.Or(*back)
    if kind == X:
        return fm.X(back[0])
    if kind == N:
        return fm.Not(fm.X(fm.Not(back[0])))
    unary = {F: fm.F, G: fm.G}
    if kind in unary:
        return unary[kind](back[0])
    return {U: fm.U, R: fm.R, W: fm.W, M: fm.M}[kind](back[0], back[1])


def nodes_of(*texts: str, atoms=ATOMS) -> tuple[Nodes, list[int]]:
    nodes = Nodes()
    bit = {a: 1 << i for i, a in enumerate(atoms)}
    return nodes, [nodes.convert(parse(t), bit) for t in texts]


def implied_on_traces(a: fm.Formula, b: fm.Formula) -> bool:
    return all(holds_finite(b, t) for t in TRACES if holds_finite(a, t))


@settings(max_examples=120, deadline=None)
@given(formulas(ATOMS, max_size=10), formulas(ATOMS, max_size=10))
def test_every_implication_found_holds_on_finite_traces(f, g):
    nodes = Nodes()
    bit = {a: 1 << i for i, a in enumerate(ATOMS)}
    nodes.convert(f, bit)
    nodes.convert(g, bit)
    found = 0
    for a, b in itertools.product(range(len(nodes.nodes)), repeat=2):
        if a != b and nodes.implies(a, b):
            found += 1
            fa, fb = as_formula(nodes, a), as_formula(nodes, b)
            assert implied_on_traces(fa, fb), f"{fa} does not imply {fb}"


@pytest.mark.parametrize("a, b, expected", [
    ("F[0..3] p0", "F[0..7] p0", True),        # an earlier deadline implies a later one
    ("F[0..7] p0", "F[0..3] p0", False),
    ("F[2..3] p0", "F[1..5] p0", True),
    ("G[0..7] p0", "G[2..3] p0", True),        # strong G: positions up to 7 exist
    ("G[2..3] p0", "G[0..7] p0", False),
    ("G[0..3] p0", "F[3..9] p0", True),        # the windows meet at 3
    ("G[0..3] p0", "F[4..9] p0", False),
    ("!F[0..5] !p0", "!F[0..2] !p0", True),    # weak G: every existing position
    ("!F[0..2] !p0", "G[0..2] p0", False),     # weak does not give strong
    ("G[0..2] p0", "!F[0..2] !p0", True),
    ("!G[0..2] p0", "!G[0..5] p0", True),      # weak F: the trace may end first
    ("X[3] p0", "F[0..5] p0", True),
    ("X[3] p0", "!X[3] !p0", True),            # strong next implies weak next
    ("!X[3] !p0", "X[3] p0", False),
    ("X[3] (p0 & p1)", "X[3] p0", True),       # bodies compared by implication
    ("F[0..3] (p0 & p1)", "F[0..4] p0", True),
    ("p0 U p1", "F p1", True),
    ("G p0", "p0 W p1", True),
    ("p0 M p1", "p0 R p1", True),
    ("p0 R p1", "p0 M p1", False),
    ("G p0", "!X !p0", True),                  # G p0 holds at the next position, if any
    ("G p0", "X p0", False),
])
def test_implications_decided(a, b, expected):
    nodes, (na, nb) = nodes_of(a, b)
    assert nodes.implies(na, nb) is expected
    if expected:
        assert implied_on_traces(parse(a), parse(b))


def test_chains_thousands_deep_are_compared_on_their_bounds():
    nodes, (a, b) = nodes_of("F[0..3000] p0", "F[0..2999] p0")
    assert nodes.implies(b, a) and not nodes.implies(a, b)


@pytest.mark.parametrize("text, explored", [
    ("G(req -> F[0..30] ack)", 30 + 3),        # n + 1 obligations, a sink, the initial state
    ("G(a -> G[1..30] !b)", 30 + 3),
])
def test_bounded_rules_explore_linearly_many_obligations(text, explored):
    f = parse(text)
    delta, _ = ltlf_dfa(f, Alphabet(f.atoms()))
    assert len(delta) == explored
