"""ltlmon.algorithms.reduce: simulation-based reductions."""

from itertools import cycle

import pytest

from hypothesis import example, given, settings
from hypothesis import strategies as st

from ltlmon import Automaton, parse, translate
from ltlmon.algorithms import reduce
from ltlmon.algorithms.reduce import (SIMULATION_ROUNDS, _bisimulation, _quotient, _transient_depth,
                                      backward_reduce, backward_simulation, direct_simulation,
                                      simulation_reduce)
from ltlmon.algorithms.wdba import weak_dba
from ltlmon.automata.automaton import Edge
from ltlmon.automata.guards import Alphabet
from strategies import formulas, lassos


ATOMS = ("p0", "p1")
small_formulas = formulas(ATOMS, max_size=10)
words = st.lists(lassos(ATOMS), min_size=6, max_size=6)


def from_state(aut: Automaton, q: int) -> Automaton:
    return Automaton(aut.alphabet, aut.edges, initial=q, num_sets=aut.num_sets, state_based=aut.state_based)


@settings(max_examples=100)
@given(small_formulas, words)
def test_direct_simulation_implies_language_inclusion(f, ws):
    aut = translate(f, "tgba")
    for relaxed in (True, False):
        sim = direct_simulation(aut, relaxed=relaxed)
        for q in aut.states():
            for r in sim[q]:
                for prefix, loop in ws:
                    if from_state(aut, q).accepts(prefix, loop):
                        assert from_state(aut, r).accepts(prefix, loop)


def test_simulation_reduce_keeps_edges_that_a_transient_simulation_relies_on():
    # Regression: FG p1 once lost its only accepting edge to little-brother pruning
    # justified by a simulation that itself used that edge.
    for kind in ("tgba", "tba", "buchi"):
        aut = translate("FG p1", kind)
        assert aut.accepts([set()], [{"p1"}]) and not aut.accepts([], [{"p1"}, set()])
    aut = translate("G(a -> F b)", "tgba")
    assert simulation_reduce(aut).num_states() == aut.num_states()


def reference_simulation(aut: Automaton, relaxed: bool) -> list[set[int]]:
    """Direct simulation by its definition, letter by letter, as a naive greatest fixpoint."""
    from ltlmon.algorithms.reduce import _relaxed_marks, scc_info

    if relaxed:
        low, high = _relaxed_marks(aut, scc_info(aut)[0])
    else:
        low = high = [[e.marks for e in out] for out in aut.edges]
    letters = range(1 << len(aut.atoms))
    sim = [set(aut.states()) for _ in aut.states()]
    changed = True
    while changed:
        changed = False
        for q in aut.states():
            for r in list(sim[q]):
                ok = all(any(letter in f.guard and not need & ~high[r][j] and f.dst in sim[e.dst]
                             for j, f in enumerate(aut.edges[r]))
                         for e, need in zip(aut.edges[q], low[q]) for letter in letters if letter in e.guard)
                if not ok:
                    sim[q].discard(r)
                    changed = True
    return sim


@settings(max_examples=150, deadline=None)
@given(formulas(("p0", "p1", "p2"), max_size=12))
def test_direct_simulation_is_the_definition(f):
    # On raw tableaux, where simulation has something to find.
    from ltlmon.algorithms.reduce import prune
    from ltlmon.algorithms.tableau import tableau_tgba
    from ltlmon.logic.simplify import simplify

    for merge in (True, False):
        aut = prune(tableau_tgba(simplify(f), merge_successors=merge))
        for relaxed in (True, False):
            assert direct_simulation(aut, relaxed=relaxed) == reference_simulation(aut, relaxed)


def test_scc_numbers_partition_like_networkx_and_follow_edges():
    import networkx as nx

    for text in ("GF a & F(b U c)", "a U (b R (c W d))", "G(a -> X(b U c)) & F G !d", "X X X a"):
        aut = translate(text, "tgba")
        numbers = aut.scc_numbers()
        expected = {frozenset(c) for c in nx.strongly_connected_components(aut.graph())}
        got: dict[int, set[int]] = {}
        for q, c in enumerate(numbers):
            got.setdefault(c, set()).add(q)
        assert {frozenset(c) for c in got.values()} == expected
        assert all(numbers[e.dst] <= numbers[q] for q, out in enumerate(aut.edges) for e in out)


def _unfolded(aut: Automaton, choices: list[bool]) -> Automaton:
    """``aut`` with every state doubled: each edge goes to the original or to the copy
    of its target as ``choices`` say, so each state and its copy are bisimilar."""
    n, edges, pick = aut.num_states(), [], cycle(choices)
    for _ in range(2):
        edges += [[Edge(e.dst + n * next(pick), e.guard, e.marks) for e in out] for out in aut.edges]
    return Automaton(aut.alphabet, edges, initial=aut.initial, num_sets=aut.num_sets,
                     state_based=aut.state_based)


@settings(max_examples=100, deadline=None)
@given(small_formulas, st.lists(st.booleans(), min_size=1, max_size=8), words)
def test_a_deterministic_automaton_s_bisimulation_is_its_mutual_direct_simulation(f, choices, ws):
    """simulation_reduce's fast path for deterministic automata (_bisimulation) gives
    the classes the simulation preorder would, and the reduction keeps the language."""
    aut = _unfolded(weak_dba(translate(f, "tgba")).to_automaton(), choices)
    assert aut.is_deterministic()
    sim = direct_simulation(aut, relaxed=False)
    mutual = [{r for r in sim[q] if q in sim[r]} for q in aut.states()]
    assert _bisimulation(aut) == mutual
    reduced = simulation_reduce(aut)
    assert reduced.num_states() <= aut.num_states() // 2
    for prefix, loop in ws:
        assert reduced.accepts(prefix, loop) == aut.accepts(prefix, loop)


def test_the_simulation_gives_up_beyond_its_budget_with_the_identity():
    """Above the budget (or SIMULATION_ROUNDS rounds) the refinement stops with the identity,
    a simulation too: the long chains of bounded operators take a round per step."""
    identity = [{q} for q in range(123)]
    aut = translate("X[60] a & F b", "tgba")               # 123 states, a round per step
    full = direct_simulation(aut, relaxed=False)
    assert aut.num_states() == 123 and any(len(s) > 1 for s in full)
    assert direct_simulation(aut, relaxed=False, budget=10) == identity
    assert direct_simulation(aut, relaxed=False, budget=10 ** 9) == identity      # too many rounds
    short = translate("X[10] a & F b", "tgba")
    assert direct_simulation(short, relaxed=False, budget=10 ** 9) == direct_simulation(short, relaxed=False)


def test_large_tableaux_with_many_equivalent_states_are_reduced_as_spot_s():
    """kv-psi (Spot's genltl) at n = 6: 640 tableau states above SIMULATION_SMALL, reduced
    to Spot's 319 by the signature refinement (skipped above 256 states before)."""
    text = ("(!d U (d & X((a | b) & X((a | b) & X((a | b) & X((a | b) & X((a | b) & X((a | b) & XGc)))))))) & "
            "F(c & ((Xa & G(d -> Xa)) | (Xb & G(d -> Xb))) & ((XXa & G(d -> XXa)) | (XXb & G(d -> XXb))) & "
            "((XXXa & G(d -> XXXa)) | (XXXb & G(d -> XXXb))) & ((XXXXa & G(d -> XXXXa)) | (XXXXb & G(d -> XXXXb))) & "
            "((XXXXXa & G(d -> XXXXXa)) | (XXXXXb & G(d -> XXXXXb))) & ((XXXXXXa & G(d -> XXXXXXa)) | "
            "(XXXXXXb & G(d -> XXXXXXb))) & XXXXXXXc) & G(!(a & b) & !(a & c) & !(a & d) & !(b & c) & !(b & d) & "
            "!(c & d))")
    assert translate(text, "tgba").num_states() == 319


@pytest.mark.parametrize("text", ["X[30] a & F b", "G(a -> F[0..30] b)"])
def test_past_its_rounds_the_class_refinement_hands_over_to_the_pair_refinement(text):
    """Counter chains take a round of the class refinement per step; beyond
    SIMULATION_ROUNDS the pair refinement finishes from the classes' relation: the same
    relation as the definition's."""
    aut = translate(text, "tgba")
    for relaxed in (False, True):
        assert direct_simulation(aut, relaxed=relaxed) == reference_simulation(aut, relaxed)



def _moore_classes(aut: Automaton) -> list[set[int]]:
    """Moore's refinement in full rounds, every state's signature taken again each
    round: the reference for _bisimulation, which looks again only at the states
    whose successors changed class."""
    n = aut.num_states()
    block, count = [0] * n, 1
    while True:
        keys: dict[tuple, int] = {}
        refined = []
        for q, out in enumerate(aut.edges):
            letters: dict[tuple[int, int], object] = {}
            for e in out:
                if e.guard:
                    key = (block[e.dst], e.marks)
                    letters[key] = e.guard.node if key not in letters else letters[key] | e.guard.node
            refined.append(keys.setdefault((block[q], frozenset(letters.items())), len(keys)))
        block = refined
        if len(keys) == count:
            break
        count = len(keys)
    return [{r for r in range(n) if block[r] == block[q]} for q in range(n)]


@pytest.mark.parametrize("text", ["G(req -> F[0..40] ack)", "G(a -> G[1..30] !b)", "X[25] a & G(b -> X c)",
                                  "G(a -> !Y O[0..30] a)"])
@pytest.mark.parametrize("choices", [[True], [False, True, True]])
def test_the_bisimulation_of_long_counter_chains_is_moore_s(text, choices):
    """Counter chains split one state a round, so _bisimulation's rounds look again
    only at the states whose successors changed class, and the largest part of a
    split keeps its block (the past window's states all lead back to its start);
    doubled states must still come out bisimilar.  The quotient's once-per-class
    representatives are those of the pairwise search."""
    aut = _unfolded(weak_dba(translate(text, "tgba")).to_automaton(), choices)
    assert aut.is_deterministic()
    classes = _bisimulation(aut)
    assert classes == _moore_classes(aut)
    assert len({frozenset(c) for c in classes}) <= aut.num_states() // 2
    assert _quotient(aut, classes, equivalence=True).edges == _quotient(aut, classes).edges


def test_with_a_budget_a_long_chain_of_transient_states_gets_the_identity_at_once(monkeypatch):
    """The refinement takes a round per state of a transient counter chain, so with a
    budget a chain longer than SIMULATION_ROUNDS gets the identity without any round;
    shorter ones (kv-psi's 7-9, rv-counter's 5-6) still get the relation."""
    long, short = translate("X[30] a", "tgba"), translate("X[10] a & F b", "tgba")
    assert _transient_depth(long) == 31 > SIMULATION_ROUNDS >= _transient_depth(short) == 11
    with monkeypatch.context() as m:
        m.setattr(reduce, "_signature_simulation", None)     # not called: no round at all
        assert direct_simulation(long, relaxed=True, budget=10 ** 9) == [{q} for q in long.states()]
    assert any(len(s) > 1 for s in direct_simulation(short, relaxed=True, budget=10 ** 9))


def test_a_kept_simulation_is_handed_out_as_a_copy():
    """direct_simulation keeps its last relations for the same edges: a caller that
    changes the sets it got changes nothing for the next caller."""
    aut = translate("G(a -> F b) & G(c -> X d)", "tgba")
    first = direct_simulation(aut, relaxed=False)
    expected = [set(s) for s in first]
    for s in first:
        s.clear()
    again = Automaton(aut.alphabet, [list(out) for out in aut.edges], initial=aut.initial,
                      num_sets=aut.num_sets, state_based=aut.state_based)
    assert direct_simulation(again, relaxed=False) == expected


def reference_backward_simulation(aut: Automaton) -> list[set[int]]:
    """Backward simulation by its definition, letter by letter, as a naive greatest
    fixpoint: ``r`` in ``sim[q]`` when ``q`` is not initial or ``r`` is, and every edge
    into ``q`` is matched on each of its letters by an edge into ``r`` with at least its
    marks from a state that backward-simulates its source."""
    letters = range(1 << len(aut.atoms))
    into: list[list[tuple[int, Edge]]] = [[] for _ in aut.states()]
    for p, out in enumerate(aut.edges):
        for e in out:
            into[e.dst].append((p, e))
    sim = [{r for r in aut.states() if q != aut.initial or r == aut.initial} for q in aut.states()]
    changed = True
    while changed:
        changed = False
        for q in aut.states():
            for r in list(sim[q]):
                ok = all(any(letter in f.guard and not e.marks & ~f.marks and s in sim[p] for s, f in into[r])
                         for p, e in into[q] for letter in letters if letter in e.guard)
                if not ok:
                    sim[q].discard(r)
                    changed = True
    return sim


def _raw_tableaux(f) -> list[Automaton]:
    """Both tableau variants of ``f``, pruned, unreduced: where simulations find most."""
    from ltlmon.algorithms.reduce import prune
    from ltlmon.algorithms.tableau import tableau_tgba
    from ltlmon.logic.simplify import simplify

    return [prune(tableau_tgba(simplify(f), merge_successors=merge)) for merge in (True, False)]


@settings(max_examples=150, deadline=None)
@given(formulas(("p0", "p1", "p2"), max_size=12))
def test_backward_simulation_is_the_definition(f):
    for aut in _raw_tableaux(f):
        assert backward_simulation(aut) == reference_backward_simulation(aut)


@settings(max_examples=150, deadline=None)
@given(formulas(("p0", "p1", "p2"), max_size=12), st.lists(lassos(("p0", "p1", "p2")), min_size=6, max_size=6))
def test_backward_reduce_keeps_the_language(f, ws):
    """The quotient adds no word (its product with the negation's tableau is empty:
    exact) and loses none of the sampled lassos (against the formula's semantics)."""
    from ltlmon.algorithms.product import product
    from ltlmon.algorithms.tableau import tableau_tgba
    from ltlmon.logic.nnf import negate
    from ltlmon.logic.semantics import holds
    from ltlmon.logic.simplify import simplify

    negation = tableau_tgba(negate(simplify(f)), merge_successors=False)
    for aut in _raw_tableaux(f):
        reduced = backward_reduce(aut)
        assert reduced.num_states() <= aut.num_states()
        if reduced.num_states() == 1 and not reduced.edges[0]:
            continue                # the empty language: nothing to intersect
        reduced = Automaton(negation.alphabet, reduced.edges, initial=reduced.initial,
                            num_sets=reduced.num_sets) if reduced.alphabet != negation.alphabet else reduced
        assert product(reduced, negation).is_empty(), str(f)
        for prefix, loop in ws:
            assert reduced.accepts(prefix, loop) == holds(f, prefix, loop), (str(f), prefix, loop)


def test_backward_reduce_merges_states_with_the_same_past():
    """0 -a-> 1 and 0 -a-> 2, then 1 -b-> 3 and 2 -c-> 3, with 3 accepting anything:
    1 and 2 are entered on the same letters from the same state, so they merge
    (their futures differ: direct simulation keeps them apart); the language stays
    a & X(b | c)."""
    alphabet = Alphabet(("a", "b", "c"))
    a, b, c = (alphabet.literal(x) for x in "abc")
    true = a | ~a
    aut = Automaton(alphabet, [[Edge(1, a, 0), Edge(2, a, 0)], [Edge(3, b, 0)], [Edge(3, c, 0)],
                               [Edge(3, true, 1)]])
    sim = direct_simulation(aut, relaxed=False)
    assert 2 not in sim[1] and 1 not in sim[2]
    reduced = backward_reduce(aut)
    assert reduced.num_states() == 3
    for prefix, loop, accepted in [([{"a"}, {"b"}], [set()], True), ([{"a"}, {"c"}], [set()], True),
                                   ([{"a"}], [set()], False), ([{"b"}, {"b"}], [set()], False)]:
        assert reduced.accepts(prefix, loop) == aut.accepts(prefix, loop) == accepted


def _brothers_automaton(marks_from_1: int) -> Automaton:
    """0 -a-> 1 and 0 -(a | b)-> 2, then 1 -c-> 3 (with ``marks_from_1``) and 2 -c-> 3,
    with 3 looping on every letter in the acceptance set."""
    alphabet = Alphabet(("a", "b", "c"))
    a, b, c = (alphabet.literal(x) for x in "abc")
    return Automaton(alphabet, [[Edge(1, a, 0), Edge(2, a | b, 0)], [Edge(3, c, marks_from_1)], [Edge(3, c, 0)],
                                [Edge(3, a | ~a, 1)]])


def test_backward_reduce_prunes_edges_a_strictly_backward_simulating_state_also_has():
    """0 -a-> 1 and 0 -(a | b)-> 2, then 1 -c-> 3 and 2 -c-> 3, with 3 accepting anything:
    2 strictly backward-simulates 1 (every prefix into 1 also leads into 2, not
    conversely), so 1 -c-> 3 is a little brother of 2 -c-> 3; without it 1 has an empty
    language and goes.  Neither pair of states has the same past, so nothing merges:
    the pruning alone takes 4 states to 3, and the language (a | b) & Xc stays."""
    aut = _brothers_automaton(marks_from_1=0)
    sim = backward_simulation(aut)
    assert 2 in sim[1] and 1 not in sim[2]
    reduced = backward_reduce(aut)
    assert reduced.num_states() == 3
    for prefix, loop, accepted in [([{"a"}, {"c"}], [set()], True), ([{"b"}, {"c"}], [set()], True),
                                   ([{"a"}, set()], [set()], False), ([{"c"}, {"c"}], [set()], False)]:
        assert reduced.accepts(prefix, loop) == aut.accepts(prefix, loop) == accepted


def test_backward_pruning_needs_the_marks_of_the_pruned_edge():
    """As above, but 1 -c-> 3 carries a mark that 2 -c-> 3 lacks: a prefix through 1
    is not matched step by step, marks included, by the one through 2, so the edge stays."""
    aut = _brothers_automaton(marks_from_1=1)
    sim = backward_simulation(aut)
    assert 2 in sim[1] and 1 not in sim[2]
    assert reduce._prune_backward_little_brothers(aut, sim) is aut


@settings(max_examples=150, deadline=None)
@given(formulas(("p0", "p1", "p2"), max_size=12), st.lists(lassos(("p0", "p1", "p2")), min_size=6, max_size=6))
def test_backward_pruning_keeps_the_language(f, ws):
    """The pruned raw tableau adds no word (its product with the negation's tableau is
    empty) and loses none of the sampled lassos."""
    from ltlmon.algorithms.product import product
    from ltlmon.algorithms.tableau import tableau_tgba
    from ltlmon.logic.nnf import negate
    from ltlmon.logic.semantics import holds
    from ltlmon.logic.simplify import simplify

    negation = tableau_tgba(negate(simplify(f)), merge_successors=False)
    for aut in _raw_tableaux(f):
        pruned = reduce._prune_backward_little_brothers(aut, backward_simulation(aut))
        if pruned.alphabet != negation.alphabet:
            pruned = Automaton(negation.alphabet, pruned.edges, initial=pruned.initial, num_sets=pruned.num_sets)
        assert product(pruned, negation).is_empty(), str(f)
        for prefix, loop in ws:
            assert pruned.accepts(prefix, loop) == holds(f, prefix, loop), (str(f), prefix, loop)


DAC_55 = "G(p0 -> ((p1 -> (!p2 U (!p2 & p3 & !p4 & X((!p2 & !p4) U p5)))) U (p2 | G(p1 -> (p3 & !p4 & X(!p4 U p5))))))"


@settings(max_examples=200, deadline=None)
@given(formulas(("p0", "p1", "p2"), max_size=14))
@example(parse(DAC_55))
def test_backward_pruning_on_the_pairs_it_needs_is_the_pruning_with_the_whole_relation(f):
    """Where no two states can have the same past, backward_reduce computes the relation
    only on the pairs the pruning needs: the result is the whole relation's (on the raw
    tableaux and after direct simulation, where dac-patterns 55 prunes)."""
    raw = _raw_tableaux(f)
    for aut in raw + [reduce.cleanup_acceptance(simulation_reduce(reduce.cleanup_acceptance(a))) for a in raw]:
        entries = reduce._entry_letters(aut)
        others = [entries[q] for q in aut.states() if q != aut.initial]
        if len(set(others)) != len(others):
            continue
        whole = reduce._prune_backward_little_brothers(aut, backward_simulation(aut))
        expected = aut if whole is aut else reduce.prune(whole)
        assert reduce.same_automaton(reduce._prune_backward_brothers_locally(aut, entries), expected), str(f)


def _ab_automaton(rows: list[list[tuple[int, str, int]]]) -> Automaton:
    """An automaton over a, b, c from rows of (target, atom, marks)."""
    alphabet = Alphabet(("a", "b", "c"))
    return Automaton(alphabet, [[Edge(t, alphabet.literal(x), m) for t, x, m in row] for row in rows])


@pytest.mark.parametrize("rows, pair, word", [
    # 0 and 1 have the same entries (a from 0), but only 0 is entered by the empty
    # prefix: merged, b would be read first
    ([[(0, "a", 0), (1, "a", 0)], [(2, "b", 0)], [(2, "b", 1)]], (1, 0), ([{"b"}], [{"b"}])),
    # 1 and 2 are entered on a from 0, only 1 by a marked edge: merged, (a c)^ω would
    # be accepted
    ([[(1, "a", 1), (2, "a", 0)], [(0, "b", 0)], [(0, "c", 0)]], (2, 1), ([], [{"a"}, {"c"}])),
])
def test_backward_reduce_keeps_the_initial_state_and_the_marks_apart(rows, pair, word):
    aut = _ab_automaton(rows)
    q, r = pair
    sim = backward_simulation(aut)
    assert r in sim[q] and q not in sim[r]          # r backward-simulates q, not conversely
    reduced = backward_reduce(aut)
    assert reduced.num_states() == aut.num_states()
    assert not aut.accepts(*word) and not reduced.accepts(*word)


def test_backward_reduce_leaves_deterministic_automata_as_they_are():
    """A prefix has one run in a deterministic automaton: only q backward-simulates q."""
    aut = weak_dba(translate("G(a -> X b) & F c", "tgba")).to_automaton()
    assert aut.is_deterministic()
    assert backward_simulation(aut) == [{q} for q in aut.states()]
    assert backward_reduce(aut) is aut


@pytest.mark.parametrize("text, states", [
    # Spot's genltl: sejk-f (n = 2) and kr-n (n = 1) and the dac pattern 44: Spot's
    # sizes (direct simulation alone left 11, 10 and 12)
    ("GFa2 U G(GFa1 U G(GFa0 U XXb))", 10),
    ("c & X(a1 | b1 | d) & G((a1 | b1) -> X(c & X(a1 | b1 | d | Gc))) & (!d U (d & X((a1 | b1) & XGc))) & "
     "F(c & X(!c & (((a1 & F(d & Fa1)) | (b1 & F(d & Fb1))) U c))) & G((c | d) -> !(a1 | b1)) & G(c -> !d) & "
     "G(a1 -> !b1)", 9),
    ("G((p0 & Fp1) -> (((p2 & X(!p1 U p3)) -> X(!p1 U (p3 & Fp4))) U p1))", 10),
    # the dac pattern 55: Spot's 6 with the pruning of backward little brothers, 7 without
    ("G(p0 -> ((p1 -> (!p2 U (!p2 & p3 & !p4 & X((!p2 & !p4) U p5)))) U (p2 | G(p1 -> (p3 & !p4 & X(!p4 U p5))))))", 6),
])
def test_backward_simulation_brings_tgbas_to_spot_s_size(text, states):
    assert translate(text, "tgba").num_states() == states


def _same_lassos(a: Automaton, b: Automaton, length: int = 2) -> None:
    """``a`` and ``b`` agree on every lasso with a prefix and a loop of up to ``length`` letters."""
    letters = range(1 << len(a.atoms))
    short = [[]] + [[x] for x in letters] + ([[x, y] for x in letters for y in letters] if length > 1 else [])
    for prefix in short[: 1 + len(letters)]:
        for loop in short[1:]:
            assert a.accepts_letters(prefix, loop) == b.accepts_letters(prefix, loop), (prefix, loop)


def test_each_scc_gets_the_first_set_numbers_for_the_sets_it_needs():
    """Two SCCs, each needing one set, but not the same one: one set for both."""
    alphabet = Alphabet(("a", "b", "c"))
    a, b, c = (alphabet.literal(x) for x in "abc")
    # 0: loops on a (set 0 only) and b (every set); 1: loops on b (set 1 only) and c (every set)
    aut = Automaton(alphabet, [[Edge(0, a, 0b01), Edge(0, b, 0b11), Edge(1, c, 0)],
                               [Edge(1, b, 0b10), Edge(1, c, 0b11)]], num_sets=2)
    fewer = reduce.scc_acceptance_sets(aut)
    assert fewer.num_sets == 1 and reduce.cleanup_acceptance(aut).num_sets == 2
    _same_lassos(fewer, aut)


def test_an_scc_whose_accepting_cycles_pass_an_edge_with_every_set_needs_that_set_alone():
    """The literature's G(p0 -> (!p1 U (p1 U (!p1 U (p1 U (p1 & p2)))))): every cycle that
    visits the four sets of its U's goes through the start's edges with all of them."""
    tgba = translate("G(p0 -> (!p1 U (p1 U (!p1 U (p1 U (p1 & p2))))))", "tgba")
    assert tgba.num_sets == 1                                                    # was 4
    assert translate("G(p0 -> (!p1 U (p1 U (!p1 U (p1 U (p1 & p2))))))", "buchi").num_states() == 5  # was 6


def test_a_cycle_that_visits_every_set_without_an_edge_that_carries_them_all_keeps_them_apart():
    """GF a & GF b: the loops on a and on b visit both sets, neither carries both."""
    alphabet = Alphabet(("a", "b"))
    a, b = (alphabet.literal(x) for x in "ab")
    aut = Automaton(alphabet, [[Edge(0, a & ~b, 0b01), Edge(0, b & ~a, 0b10), Edge(0, a & b, 0b11),
                                Edge(0, ~a & ~b, 0)]], num_sets=2)
    assert reduce.scc_acceptance_sets(aut) is aut


def test_one_set_for_an_scc_keeps_the_language():
    """Cycles 0 -> 1 -> 0 and 0 -> 2 -> 0 each visit sets 0 and 1, each through the edge
    1 -> 0 or 2 -> 0 that carries both; the self-loops on 1 and 2 visit one set each."""
    alphabet = Alphabet(("a", "b"))
    a, b = (alphabet.literal(x) for x in "ab")
    aut = Automaton(alphabet, [[Edge(1, a, 0), Edge(2, ~a, 0)],
                               [Edge(1, b, 0b01), Edge(0, ~b, 0b11)],
                               [Edge(2, b, 0b10), Edge(0, ~b, 0b11)]], num_sets=2)
    fewer = reduce.scc_acceptance_sets(aut)
    assert fewer.num_sets == 1
    _same_lassos(fewer, aut, length=2)
    assert not fewer.accepts([{"a"}], [{"b"}]) and fewer.accepts([], [{"a"}, set()])


@settings(max_examples=100, deadline=None)
@given(formulas(("p0", "p1", "p2"), max_size=12), st.lists(lassos(("p0", "p1", "p2")), min_size=6, max_size=6))
def test_backward_reduce_of_a_state_based_automaton_keeps_it_state_based_and_its_language(f, ws):
    """Each merged state keeps one set of marks on all its edges; the quotient adds no
    word (empty product with the negation's tableau) and keeps the sampled lassos."""
    from ltlmon.algorithms.degeneralize import degeneralize
    from ltlmon.algorithms.product import product
    from ltlmon.algorithms.reduce import prune
    from ltlmon.algorithms.tableau import tableau_tgba
    from ltlmon.logic.nnf import negate
    from ltlmon.logic.semantics import holds
    from ltlmon.logic.simplify import simplify

    negation = tableau_tgba(negate(simplify(f)), merge_successors=False)
    for aut in _raw_tableaux(f):
        sba = prune(degeneralize(aut, state_based=True))
        reduced = backward_reduce(sba)
        assert reduced.state_based and reduced.num_states() <= sba.num_states()
        assert all(len({e.marks for e in out}) <= 1 for out in reduced.edges)
        if reduced.num_states() == 1 and not reduced.edges[0]:
            continue
        if reduced.alphabet != negation.alphabet:
            reduced = Automaton(negation.alphabet, reduced.edges, initial=reduced.initial,
                                num_sets=reduced.num_sets, state_based=True)
        assert product(reduced, negation).is_empty(), str(f)
        for prefix, loop in ws:
            assert reduced.accepts(prefix, loop) == holds(f, prefix, loop), (str(f), prefix, loop)


def test_backward_reduce_merges_states_of_a_state_based_automaton_with_one_past_and_marks():
    """0 -a-> 1, 0 -a-> 2, 1 -b-> 3, 2 -c-> 3, 3 accepting with a loop: 1 and 2 are
    entered alike and carry the same (no) marks: merged, still state-based; with 2
    accepting instead they stay apart."""
    alphabet = Alphabet(("a", "b", "c"))
    a, b, c = (alphabet.literal(x) for x in "abc")
    true = a | ~a
    for marks_of_2, states in ((0, 3), (1, 4)):
        aut = Automaton(alphabet, [[Edge(1, a, 0), Edge(2, a, 0)], [Edge(3, b, 0)],
                                   [Edge(3, c, marks_of_2)], [Edge(3, true, 1)]], state_based=True)
        reduced = backward_reduce(aut)
        assert reduced.state_based and reduced.num_states() == states
        for prefix, accepted in (([{"a"}, {"b"}], True), ([{"a"}, {"c"}], True), ([{"a"}], False)):
            assert reduced.accepts(prefix, [set()]) == aut.accepts(prefix, [set()]) == accepted


ITERATED = ("G(p0 -> (((p1 & X(!p2 U p3)) -> X(!p2 U (p3 & Fp4))) U "
            "(p2 | G((p1 & X(!p2 U p3)) -> X(!p2 U (p3 & Fp4))))))")


def test_iterated_simulations_bring_the_buchi_automata_below_spot_s_here():
    """Direct and backward simulation in turn on the degeneralised automata: TBA 10 -> 8
    (Spot 10), state-based 11 -> 9 (Spot 9); and the TGBA, whose degeneralisation adds
    no state, is that 8-state TBA (10 with two sets)."""
    assert [translate(ITERATED, t).num_states() for t in ("tgba", "tba", "buchi")] == [8, 8, 9]


def test_the_one_set_tgba_keeps_the_language():
    """Exact one way (no word of the negation), sampled the other (lassos whose letters
    set at most two of the five atoms, against the semantics)."""
    from itertools import combinations

    from ltlmon.algorithms.product import product
    from ltlmon.algorithms.tableau import tableau_tgba
    from ltlmon.logic.nnf import negate
    from ltlmon.logic.semantics import holds
    from ltlmon.logic.simplify import simplify

    aut = translate(ITERATED, "tgba")
    assert aut.num_sets == 1
    negation = tableau_tgba(negate(simplify(ITERATED)), aut.alphabet, merge_successors=False)
    assert product(aut, negation).is_empty()
    atoms = aut.atoms
    letters = [set()] + [set(c) for k in (1, 2) for c in combinations(atoms, k)]
    for prefix in [[], *([x] for x in letters)]:
        for loop in [*([x] for x in letters), *([x, y] for x in letters for y in letters[::4])]:
            assert aut.accepts(prefix, loop) == holds(ITERATED, prefix, loop), (prefix, loop)


def test_fewer_sets_after_the_renumbering_let_the_simulations_merge_more():
    """GF(F(p0 & p1) W p1): renumbered to one set, the start and the state that waits
    for F(p0 & p1) merge: 1 state (2 with the renumbering last, as many as the TBA had
    before the renumbering: 1), and the same words on every short lasso."""
    from ltlmon.logic.semantics import holds

    text = "GF(F(p0 & p1) W p1)"
    aut = translate(text, "tgba")
    assert (aut.num_states(), aut.num_sets) == (1, 1)
    letters = [set(), {"p0"}, {"p1"}, {"p0", "p1"}]
    for prefix in [[], *([x] for x in letters)]:
        for loop in [*([x] for x in letters), *([x, y] for x in letters for y in letters)]:
            assert aut.accepts(prefix, loop) == holds(text, prefix, loop), (prefix, loop)


def test_the_pair_checks_have_their_own_budget():
    """kv-psi at n = 8 (Spot's genltl): the 3072-state tableau converges to Spot's 1279 states
    after 13 rounds of few edge terms but many pair checks; with one budget shared by both
    the refinement gave up at round 9 and kept all 3072 (2.40x Spot's)."""
    gen = pytest.importorskip("spot.gen", reason="the formula comes from Spot's genltl")
    text = str(gen.ltl_pattern(gen.LTL_KV_PSI, 8))
    assert translate(text, "tgba").num_states() == 1279


def _transient_marks(aut: Automaton) -> list[int]:
    """The marks of ``aut``'s edges between SCCs, edge by edge."""
    scc_of, _ = reduce.scc_info(aut)
    return [e.marks for q, out in enumerate(aut.edges) for e in out if scc_of[e.dst] != scc_of[q]]


def _chain() -> Automaton:
    """0 -a{0}-> 1 (an accepting loop on b{0}), 0 -!a{0}-> 2 (a loop on b, no mark,
    then into 1 on !b{0}): one transient edge into an accepting SCC from each of 0
    and 2, one into the non-accepting SCC {2}."""
    A = Alphabet(("a", "b"))
    a, b = A.literal("a"), A.literal("b")
    edges = [[Edge(1, a, 1), Edge(2, ~a, 1)], [Edge(1, b, 1)], [Edge(2, b, 0), Edge(1, ~b, 1)]]
    return Automaton(A, edges, num_sets=1)


def test_prune_keeps_the_marks_of_transient_edges_into_accepting_sccs_only():
    from ltlmon.algorithms.reduce import prune
    pruned = prune(_chain())
    assert [[e.marks for e in out] for out in pruned.edges] == [[1, 0], [1], [0, 1]]
    assert prune(pruned) is pruned


def test_transient_marks_cleared_makes_prune_clear_every_transient_edge():
    from ltlmon.algorithms.reduce import prune, transient_marks_cleared
    with transient_marks_cleared():
        cleared = prune(_chain())
    assert [[e.marks for e in out] for out in cleared.edges] == [[0, 0], [1], [0, 0]]
    assert [[e.marks for e in out] for out in prune(_chain()).edges] == [[1, 0], [1], [0, 1]]


def test_clear_transient_marks_keeps_the_language_and_the_marks_inside_sccs():
    from ltlmon.algorithms.reduce import clear_transient_marks
    aut = _chain()
    cleared = clear_transient_marks(aut)
    assert [[e.marks for e in out] for out in cleared.edges] == [[0, 0], [1], [0, 0]]
    assert clear_transient_marks(cleared) is cleared
    letters = [frozenset(), frozenset({"a"}), frozenset({"b"}), frozenset({"a", "b"})]
    words = [([first, second], [loop]) for first in letters for second in letters for loop in letters]
    accepted = [w for w in words if aut.accepts(*w)]
    assert 0 < len(accepted) < len(words)
    assert accepted == [w for w in words if cleared.accepts(*w)]


@pytest.mark.parametrize("text", ["G(p0 -> ((p1 -> (!p2 U (!p2 & p3 & X(!p2 U p4)))) U (p2 | G(p1 -> (p3 & XFp4)))))",
                                  "a U (b & GF c)", "F(a & X G b) | G F c", "(a U b) & G F c & F G d"])
@pytest.mark.parametrize("kind", ["tgba", "tba"])
def test_a_translation_has_no_marks_on_edges_between_sccs(text, kind):
    assert not any(_transient_marks(translate(text, kind)))


def test_marks_kept_on_transient_edges_let_the_start_state_simulate_the_one_it_enters():
    """dac-patterns 50 (Dwyer et al.'s response chain, globally after p0, until p2): with
    the marks of the start state's transient edges kept, it simulates the state it enters,
    and one state of the response's wait goes as a little brother: 6 states, as Spot, not 7."""
    text = "G(p0 -> ((p1 -> (!p2 U (!p2 & p3 & X(!p2 U p4)))) U (p2 | G(p1 -> (p3 & XFp4)))))"
    assert translate(text, "tgba").num_states() == 6
    assert translate(text, "tba").num_states() == 6


@settings(max_examples=200)
@given(st.lists(st.integers(0, 63), min_size=1, max_size=80))
def test_edges_by_marks_finds_every_edge_with_at_least_the_marks(marks):
    """The index of a row's marks (little-brother pruning on long rows) gives exactly the
    edges whose marks contain the asked ones, by enumeration of supersets or by a scan."""
    alphabet = Alphabet(("a",))
    a = alphabet.literal("a")
    out = [Edge(0, a, m) for m in marks]
    with_marks = reduce._edges_by_marks(out)
    for m in set(marks):
        assert sorted(with_marks(m)) == [j for j, n in enumerate(marks) if not m & ~n]


@settings(max_examples=60, deadline=None)
@given(st.lists(st.tuples(st.integers(0, 2), st.integers(0, 15), st.integers(1, 15)), min_size=33, max_size=70))
def test_little_brothers_of_long_rows_are_those_of_the_plain_scan(row):
    """Rows of more than MARKS_SCAN edges look only at edges with at least the marks, into
    targets with a common letter: the pruning is the plain scan's."""
    alphabet = Alphabet(("a", "b", "c", "d"))
    literals = [alphabet.literal(x) for x in "abcd"]

    def guard(bits: int):
        g = alphabet.full
        for k, lit in enumerate(literals):
            g = g & (lit if bits >> k & 1 else ~lit)
        return g | (literals[0] & literals[1] if bits % 3 == 0 else alphabet.full & ~alphabet.full)

    true = alphabet.full
    edges = [[Edge(dst, guard(bits), marks) for dst, marks, bits in row],
             [Edge(1, true, 15)], [Edge(1, true, 15), Edge(2, literals[2], 3)]]
    aut = Automaton(alphabet, edges, num_sets=4)
    sim = direct_simulation(aut, relaxed=False)
    indexed = reduce._prune_little_brothers(aut, sim)
    saved = reduce.MARKS_SCAN
    try:
        reduce.MARKS_SCAN = 1 << 30
        scanned = reduce._prune_little_brothers(aut, sim)
    finally:
        reduce.MARKS_SCAN = saved
    assert reduce.same_automaton(indexed, scanned)


@settings(max_examples=100, deadline=None)
@given(formulas(("p0", "p1", "p2"), max_size=14))
def test_signature_terms_joined_per_target_give_the_same_relations(f):
    """The simulation joins a row's terms per target (beyond JOINED_TERMS edges): with
    every row joined, the direct and backward relations are the unjoined ones."""
    for aut in _raw_tableaux(f):
        expected = (direct_simulation(aut, relaxed=False), direct_simulation(aut), backward_simulation(aut))
        saved = reduce.JOINED_TERMS
        try:
            reduce.JOINED_TERMS = 0
            joined = (direct_simulation(aut, relaxed=False), direct_simulation(aut), backward_simulation(aut))
        finally:
            reduce.JOINED_TERMS = saved
        assert joined == expected, str(f)
