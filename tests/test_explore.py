"""ltlmon.automata.explore: the shared work-list of the constructions."""

import pytest

from ltlmon.automata.explore import Exploration
from ltlmon.errors import TooLarge


def test_states_are_numbered_and_visited_in_order_of_discovery():
    states = Exploration(["a"])
    seen = []
    for i, key in states:
        seen.append((i, key))
        if key == "a":
            assert states.number("b") == 1 and states.number("c") == 2 and states.number("a") == 0
        if key == "b":
            assert states.number("d") == 3
    assert seen == [(0, "a"), (1, "b"), (2, "c"), (3, "d")]
    assert states.keys == ["a", "b", "c", "d"] and states.index["c"] == 2 and len(states) == 4


def test_a_state_budget_raises_the_chosen_error():
    states = Exploration([0], limit=2)
    assert states.number(1) == 1 and states.number(0) == 0
    with pytest.raises(TooLarge, match="more than 2 states"):
        states.number(2)
    custom = Exploration([0], limit=1, too_many=lambda n: ValueError(f"over {n}"))
    with pytest.raises(ValueError, match="over 1"):
        custom.number(5)
