"""ltlmon.logic.printer: printing in Spot's syntax, and parsing back."""

import pytest
from hypothesis import given

from ltlmon import parse
from ltlmon.logic import formula as fm
from strategies import formulas


@given(formulas(max_size=25))
def test_printing_round_trips(f):
    assert parse(str(f)) is f


@pytest.mark.parametrize("name", ["X1", "Fa", "U", "xor", "true", "FALSE", "a b", 'q"', "\\", "", "1x", "G"])
def test_atoms_that_need_quotes_round_trip(name):
    f = fm.And(fm.Atom(name), fm.F(fm.Atom(name)))
    assert parse(str(f)) is f
