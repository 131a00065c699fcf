"""ltlmon.automata.automaton: the automaton type and its queries."""

import pytest

from ltlmon import Automaton, Edge, translate
from ltlmon.automata.guards import Alphabet


def test_accepts_takes_sets_and_mappings_and_ignores_foreign_atoms():
    aut = translate("a U b")
    assert aut.accepts([{"a"}, {"a", "zzz"}], [{"b"}])
    assert aut.accepts([{"a": True, "b": False}], [{"b": True}])
    assert not aut.accepts([], [{"a"}])
    with pytest.raises(ValueError):
        aut.accepts([{"a"}], [])


def test_hand_built_automaton_queries():
    alpha = Alphabet(["a"])
    a, na = alpha.literal("a"), alpha.literal("a", False)
    aut = Automaton(alpha, [[Edge(0, a, 1), Edge(1, na, 0)], [Edge(1, alpha.full, 0)]], num_sets=1)
    assert aut.is_deterministic() and aut.is_complete()
    assert aut.accepts([], [{"a"}]) and not aut.accepts([set()], [{"a"}])
    partial = Automaton(alpha, [[Edge(0, a, 1), Edge(0, alpha.full, 0)]], num_sets=1)
    assert partial.is_complete() and not partial.is_deterministic()
    only_a = Automaton(alpha, [[Edge(0, a, 1)]], num_sets=1)
    assert not only_a.is_complete() and only_a.is_deterministic()
    assert only_a.accepts([], [{"a"}]) and not only_a.accepts([{"a"}], [set()])
    with pytest.raises(ValueError):
        Automaton(alpha, [], num_sets=1)


def test_a_loop_of_epsilon_jumps_alone_is_no_accepting_run():
    """An infinite run reads infinitely many letters: a cycle of ε-jumps (found by the
    reviewer of the networkx-free lasso product; the old code had it too) accepts nothing."""
    jumps_only = Automaton(Alphabet(("a",)), [[]], num_sets=0, epsilon=[[0]])
    assert not jumps_only.accepts_letters([], [0]) and jumps_only.is_empty()
    # with a letter loop beside the jump loop, the word a^ω is accepted
    alpha = Alphabet(("a",))
    both = Automaton(alpha, [[Edge(0, alpha.full, 0)]], num_sets=0, epsilon=[[0]])
    assert both.accepts_letters([], [1]) and not both.is_empty()


def test_lazy_state_names_render_when_read_and_survive_a_subset_and_a_pickle():
    import pickle

    from ltlmon.automata.automaton import LazyNames, pick_names

    rendered = []

    def render(item):
        rendered.append(item)
        return f"<{item}>"

    names = LazyNames(["a", "b", "c"], render)
    assert rendered == [] and len(names) == 3
    assert names[1] == "<b>" and names[1] == "<b>" and rendered == ["b"]     # rendered once
    subset = pick_names(names, [2, 0])
    assert isinstance(subset, LazyNames) and rendered == ["b"]
    assert list(subset) == ["<c>", "<a>"] and names[0:2] == ["<a>", "<b>"]
    assert pickle.loads(pickle.dumps(names)) == ["<a>", "<b>", "<c>"] == names and names != ["<a>"]
    assert pick_names(["x", "y"], [1]) == ["y"] and pick_names(None, [0]) is None


def test_a_tableau_names_its_states_by_their_formulas_on_demand():
    from ltlmon.algorithms.tableau import tableau_tgba
    from ltlmon.automata.automaton import LazyNames
    from ltlmon.logic.parser import as_formula

    aut = tableau_tgba(as_formula("a U (b & X G c)"))
    assert isinstance(aut.state_names, LazyNames)
    texts = list(aut.state_names)
    assert texts[0] == "a U (b & XG c)" and "G c" in texts and len(set(texts)) == aut.num_states()
