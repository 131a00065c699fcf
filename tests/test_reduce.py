"""Building blocks of the translation: products, subset construction,
minimisation, WDBAs and simulation."""

from hypothesis import given, settings
from hypothesis import strategies as st

from ltlmon import Automaton, translate
from ltlmon.automata.guards import Alphabet
from ltlmon.algorithms.minimize import minimize_moore
from ltlmon.algorithms.powerset import split_letters, subset_construction
from ltlmon.algorithms.product import product
from ltlmon.algorithms.reduce import direct_simulation, simulation_reduce
from ltlmon.logic.semantics import holds
from ltlmon.logic.simplify import simplify
from ltlmon.logic.syntactic import is_syntactic_obligation
from ltlmon.algorithms.wdba import weak_dba
from strategies import formulas, lassos

ATOMS = ("p0", "p1")
small_formulas = formulas(ATOMS, max_size=10)
words = st.lists(lassos(ATOMS), min_size=6, max_size=6)


def from_state(aut: Automaton, q: int) -> Automaton:
    return Automaton(aut.alphabet, aut.edges, initial=q, num_sets=aut.num_sets, state_based=aut.state_based)


def with_alphabet(f, alphabet):
    from ltlmon.algorithms.tableau import tableau_tgba
    return tableau_tgba(simplify(f), alphabet)


@given(small_formulas, small_formulas, words)
def test_product_is_intersection(f, g, ws):
    alpha = Alphabet(ATOMS)
    a, b = with_alphabet(f, alpha), with_alphabet(g, alpha)
    p = product(a, b)
    for prefix, loop in ws:
        assert p.accepts(prefix, loop) == (holds(f, prefix, loop) and holds(g, prefix, loop))


@given(small_formulas)
def test_subset_construction_is_complete_and_deterministic(f):
    aut = translate(f, "tgba")
    sub = subset_construction(aut)
    full = aut.alphabet.full
    for row in sub.delta:
        union = 0
        for guard, _ in row:
            assert union & guard == 0
            union |= guard
        assert union == full


def test_split_letters_partitions_the_alphabet():
    alpha = Alphabet(["a", "b"])
    a, b = alpha.literal("a"), alpha.literal("b")
    parts = split_letters([a, b], alpha.full)
    assert sorted(p for p, _ in parts) == sorted([a & b, a & ~b, ~a & b & alpha.full, alpha.full & ~(a | b)])
    assert {m for p, m in parts if p == a & b} == {(0, 1)}


def test_moore_minimisation_merges_equivalent_states():
    # states 1 and 2 both loop to themselves and emit "x": one class
    full = 0b11
    delta = [[(0b01, 1), (0b10, 2)], [(full, 1)], [(full, 2)], [(full, 3)]]
    classes = minimize_moore(delta, ["start", "x", "x", "y"])
    assert classes[1] == classes[2] and len(set(classes)) == 3


@settings(max_examples=150)
@given(small_formulas, words)
def test_weak_dba_of_obligation_formulas_is_deterministic_and_exact(f, ws):
    g = simplify(f)
    if not is_syntactic_obligation(g):
        return
    wdba = weak_dba(translate(f, "tgba"))
    assert wdba.is_weak()
    aut = wdba.to_automaton()
    assert aut.is_deterministic() and aut.is_complete()
    for prefix, loop in ws:
        assert aut.accepts(prefix, loop) == holds(f, prefix, loop)
        assert wdba.to_automaton(complement=True).accepts(prefix, loop) != holds(f, prefix, loop)


def test_wdba_is_minimal_on_known_cases():
    assert weak_dba(translate("F a", "tgba")).num_states() == 2
    assert weak_dba(translate("a U (b & X c)", "tgba")).num_states() == 5  # with the rejecting sink
    assert weak_dba(translate("G a | F b", "tgba")).num_states() == 3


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
