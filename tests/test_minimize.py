"""ltlmon.algorithms.minimize: Moore minimisation."""

from ltlmon.algorithms.minimize import minimize_moore
from ltlmon.automata.guards import Alphabet


def test_moore_minimisation_merges_equivalent_states():
    # states 1 and 2 both loop to themselves and emit "x": one class
    alpha = Alphabet(["a"])
    a, full = alpha.literal("a"), alpha.full
    delta = [[(~a, 1), (a, 2)], [(full, 1)], [(full, 2)], [(full, 3)]]
    classes = minimize_moore(delta, ["start", "x", "x", "y"])
    assert classes[1] == classes[2] and len(set(classes)) == 3
