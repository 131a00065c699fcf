"""ltlmon.algorithms.reduce: simulation-based reductions."""

from hypothesis import given, settings
from hypothesis import strategies as st

from ltlmon import Automaton, translate
from ltlmon.algorithms.reduce import direct_simulation, simulation_reduce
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
