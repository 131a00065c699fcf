"""Degeneralisation (ltlmon/algorithms/degeneralize.py) in every variant keeps the language."""

import itertools

import pytest

from ltlmon import translate
from ltlmon.algorithms.degeneralize import degeneralize

FORMULAS = ["GF a & GF b", "G(a -> F b) & GF c", "(GF a & GF b) | FG c", "G(a -> F(b & XF c))",
            "G(p0 -> (p1 U (!p1 U (p2 | p3))))"]


@pytest.mark.parametrize("text", FORMULAS)
@pytest.mark.parametrize("state_based, carry, reverse", [
    (True, False, False), (True, False, True), (False, False, False), (False, True, False),
    (False, False, True), (False, True, True)])
def test_every_variant_accepts_the_tgbas_lassos(text, state_based, carry, reverse):
    tgba = translate(text, "tgba")
    ba = degeneralize(tgba, state_based=state_based, carry=carry, reverse=reverse)
    assert ba.num_sets == 1 and ba.state_based == state_based
    letters = range(1 << len(tgba.atoms))
    for prefix in [(), *((x,) for x in letters)]:
        for loop in itertools.chain(((x,) for x in letters), itertools.product(letters, repeat=2)):
            assert ba.accepts_letters(prefix, loop) == tgba.accepts_letters(prefix, loop), (prefix, loop)


def test_descending_order_gives_the_smaller_state_based_automaton_here():
    """The literature formula where waiting for the sets in the other order saves a state
    (4 -> 3, Spot's size): why the pipeline tries both orders for state-based output."""
    assert translate("G(p0 -> (p1 U (!p1 U (p2 | p3))))", "buchi").num_states() == 3


def test_with_carry_the_start_takes_the_level_its_accepting_entries_give():
    """The start's copy is the one a run comes back to after an accepting round (its
    entries from its SCC all carry every set): one copy fewer than starting at level 0
    (6 -> 5 here; the literature's G((p0 -> Fp1) & ... & (p6 -> Fp7)): 34 -> 33, Spot's)."""
    text = "G((a -> F b) & (c -> F d))"
    tgba = translate(text, "tgba")
    ba = degeneralize(tgba, state_based=False, carry=True)
    assert (tgba.num_states(), ba.num_states()) == (4, 5)
    letters = range(1 << len(tgba.atoms))
    for prefix in [(), *((x,) for x in letters)]:
        for loop in itertools.chain(((x,) for x in letters), itertools.product(letters, repeat=2)):
            assert ba.accepts_letters(prefix, loop) == tgba.accepts_letters(prefix, loop), (prefix, loop)
    assert translate("G((p0 -> Fp1) & (p2 -> Fp3) & (p4 -> Fp5) & (p6 -> Fp7))", "tba").num_states() == 33
