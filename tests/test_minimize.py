"""ltlmon.algorithms.minimize: Moore minimisation."""

from ltlmon.algorithms.minimize import minimize_moore


def test_moore_minimisation_merges_equivalent_states():
    # states 1 and 2 both loop to themselves and emit "x": one class
    full = 0b11
    delta = [[(0b01, 1), (0b10, 2)], [(full, 1)], [(full, 2)], [(full, 3)]]
    classes = minimize_moore(delta, ["start", "x", "x", "y"])
    assert classes[1] == classes[2] and len(set(classes)) == 3
