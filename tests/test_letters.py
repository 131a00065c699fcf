"""ltlmon.runtime.letters: letters as sets, mappings and bitmasks, and their errors."""

import random
import re

import pytest

from ltlmon.algorithms.monitor import Verdict
from ltlmon.runtime.monitor import LetterError, Monitor


V, S, U = Verdict.VIOLATED, Verdict.SATISFIED, Verdict.UNDECIDED


def test_letters_as_sets_mappings_and_bitmasks_agree():
    m = Monitor("(!blue U green) & F yellow")
    assert m.atoms == ("blue", "green", "yellow")
    bit = {a: 1 << i for i, a in enumerate(m.atoms)}
    for letter in [set(), {"green"}, {"blue", "yellow"}]:
        results = []
        for form in (letter, {a: a in letter for a in m.atoms}, sum(bit[a] for a in letter)):
            m.reset()
            results.append((m.step(form), m.state))
        assert len(set(results)) == 1


@pytest.mark.parametrize("bad, words", [
    ({"colision"}, "unknown atom 'colision' (did you mean 'collision'?)"),
    ({"collision": True, "speed": False}, "unknown atom 'speed'; the atoms are ['collision']"),
    ({"collision": True, "speed": False, "lane": True}, "unknown atoms ['lane', 'speed']"),
    ([["collision"]], "an atom is a name (a string)"),
    ({}, "missing atoms ['collision']"),
    (2, "out of range"),
    (-1, "out of range"),
    (True, "cannot be a bool"),
    ("collision", "not the string"),
    (3.5, "cannot read 3.5"),
])
def test_bad_letters_are_clear_errors(bad, words):
    m = Monitor("G !collision")
    with pytest.raises(LetterError, match=re.escape(words)):
        m.step(bad)


def test_missing_atoms_can_be_false_and_unknown_atoms_ignored():
    m = Monitor("G !collision", allow_unknown=True, missing_as_false=True)
    assert m.step({"speed": True}) is U
    assert m.step({"collision", "speed"}) is V


# One formula per way a dense monitor steps a dict: unrolled tries of 1, 2, 3 atoms; a tuple
# key over 4 and 5; no atom at all.
TRIE_FORMULAS = ["G !a", "G(a -> F b)", "(a U b) & G(c -> X !a)", "G((a & b) -> F(c | d))",
                 "F(a & b & c & d & e)", "G true"]
VALUES = [True, False, 0, 1, 0.0, 2.5, None, "", "x", (), [], [1]]  # [] and [1]: unhashable


def _reference(encoder, letter):
    """What the checked path makes of ``letter``: its bitmask, or the error's text."""
    try:
        return encoder.encode(letter)
    except LetterError as error:
        return str(error)


@pytest.mark.parametrize("formula", TRIE_FORMULAS)
@pytest.mark.parametrize("allow_unknown, missing_as_false", [(False, False), (True, False), (True, True),
                                                            (False, True)])
def test_remembered_dict_steps_agree_with_the_checked_path(formula, allow_unknown, missing_as_false):
    """Step a monitor over random dicts (missing atoms, unknown keys, values of many types,
    unhashable ones), with sets and ints between them, and a twin over the encoder's bitmasks:
    the same verdicts and states after every letter, the same errors, whatever the tries have
    learned before."""
    from ltlmon.runtime.letters import LetterEncoder

    rng = random.Random(f"{formula}{allow_unknown}{missing_as_false}")
    m = Monitor(formula, allow_unknown=allow_unknown, missing_as_false=missing_as_false)
    twin = Monitor(formula)
    encoder = LetterEncoder(m.atoms, allow_unknown, missing_as_false)
    keys = [*m.atoms, "zz"]
    for _ in range(3000):
        kind = rng.random()
        if kind < 0.85:   # mostly well-formed bool dicts, so that the tries fill and get read
            letter = {a: rng.random() < 0.5 for a in m.atoms}
            if rng.random() < 0.3:
                letter = {a: rng.choice(VALUES) for a in rng.sample(keys, rng.randrange(len(keys) + 1))}
        elif kind < 0.95:
            letter = {a for a in keys if rng.random() < 0.4}
        else:
            letter = rng.randrange(-1, (1 << len(m.atoms)) + 1)
        expected = _reference(encoder, letter)
        if isinstance(expected, str):
            with pytest.raises(LetterError) as error:
                m.step(letter)
            assert str(error.value) == expected
        else:
            assert m.step(letter) is twin.machine.verdicts[twin.advance(expected)]
        assert m.state == twin.state
        if rng.random() < 0.05:
            m.reset(), twin.reset()
