"""ltlmon/errors.py: one tree, one base for errors with a position."""

import pytest

import ltlmon
from ltlmon.algorithms.powerset import subset_construction
from ltlmon.errors import PositionedError


def test_every_error_is_an_ltl_error():
    for name in ("PositionedError", "LTLSyntaxError", "HOASyntaxError", "SpecError", "TranslationError",
                 "TooLarge", "JSONFormatError", "RenderError", "LetterError", "EmptyTraceError",
                 "NoFiniteOutputError"):
        assert issubclass(getattr(ltlmon, name), ltlmon.LTLError), name


def test_formula_hoa_and_spec_errors_share_the_positioned_base():
    with pytest.raises(PositionedError) as formula:
        ltlmon.parse("G(a -> (b | c)")
    assert isinstance(formula.value, ltlmon.LTLSyntaxError)
    assert (formula.value.line, formula.value.column) == (1, 15) and "^" in formula.value.snippet
    with pytest.raises(PositionedError) as hoa:
        ltlmon.read_hoa("HOA: v1\nStates: x\n")
    assert isinstance(hoa.value, ltlmon.HOASyntaxError) and hoa.value.line == 2 and hoa.value.snippet
    with pytest.raises(PositionedError) as spec:
        ltlmon.parse_spec('[[rules]]\nname = "r"\nformula = "G a"\nweight = -1\n', "bad.toml")
    err = spec.value
    assert isinstance(err, ltlmon.SpecError) and err.source == err.file == "bad.toml" and err.line == 4
    assert str(err).startswith("bad.toml:4: rule 'r':")
    for e in (formula.value, hoa.value, err):
        assert e.message and isinstance(e, ValueError)


def test_the_subset_construction_budget_is_part_of_the_tree():
    aut = ltlmon.translate("F(a & X X X b)", "tgba")
    with pytest.raises(ltlmon.TooLarge) as info:
        subset_construction(aut, limit=1)
    assert isinstance(info.value, ltlmon.TranslationError)
