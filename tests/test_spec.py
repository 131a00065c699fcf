"""Spec files: loading, validation and error messages."""

from pathlib import Path

import pytest

from ltlmon.runtime.spec import SpecError, load_spec, parse_spec

ROOT = Path(__file__).resolve().parents[1]

GOOD = '''
name = "demo"
[propositions]
collision = "touching another vehicle"
goal = "inside the goal"

[[rules]]
name = "no-collision"
formula = "G !collision"
weight = 2.0
limit = 0.02

[[rules]]
name = "reach"
formula = "F goal"
weight = 0
pending = 0.01
on_violation = "stay"
'''


def test_example_specs_load():
    zones = load_spec(ROOT / "specs" / "zones.toml")
    assert zones.name == "zones"
    assert [r.formula for r in zones.rules] == ["(!blue U green) & F yellow", "G !wall"]
    assert set(zones.atoms) >= {"green", "yellow", "blue", "wall"}
    driving = load_spec(ROOT / "specs" / "driving.toml")
    assert {"no-collision", "no-weaving", "return-right"} <= {r.name for r in driving.rules}
    assert driving.rule("no-weaving").formula == "G(lane_change -> X G[0..9] !lane_change)"


def test_fields_defaults_and_lookup():
    spec = parse_spec(GOOD, "demo.toml")
    nc, reach = spec.rules
    assert (nc.weight, nc.limit, nc.on_violation, nc.pending) == (2.0, 0.02, "reset", 0.0)
    assert (reach.weight, reach.pending, reach.on_violation) == (0.0, 0.01, "stay")
    assert spec.propositions["goal"] == "inside the goal"
    assert spec.rule("reach") is reach
    with pytest.raises(KeyError, match="no rule named 'nope'"):
        spec.rule("nope")


def error(text):
    with pytest.raises(SpecError) as info:
        parse_spec(text, "bad.toml")
    return info.value


def test_toml_syntax_error_names_file_and_line():
    err = error('name = "x"\n[[rules]\nformula = "G a"\n')
    assert err.file == "bad.toml" and err.line == 2 and "invalid TOML" in err.message


def test_formula_syntax_error_names_rule_line_and_column():
    err = error('[[rules]]\nname = "r1"\nformula = "G(a -> (b"\n')
    assert err.rule == "r1" and err.line == 3
    assert "formula column 10" in err.message and "missing ')'" in err.message
    assert str(err).startswith("bad.toml:3: rule 'r1':")


def test_undeclared_proposition_is_an_error_with_a_suggestion():
    err = error('[propositions]\ncollision = "c"\n[[rules]]\nname = "r"\nformula = "G !colision"\n')
    assert err.line == 5 and err.rule == "r"
    assert "'colision' is not declared" in err.message and "did you mean 'collision'" in err.message
    assert "formula column 4" in err.message


def test_without_propositions_the_formulas_define_them():
    spec = parse_spec('[[rules]]\nname = "r"\nformula = "G(a -> F b)"\n')
    assert spec.atoms == ("a", "b")


@pytest.mark.parametrize("body, line, words", [
    ('[[rules]]\nname = "r"\nformula = "G a"\nweigth = 1\n', 4, "unknown key 'weigth'"),
    ('[[rules]]\nname = "r"\nformula = "G a"\nweight = -1\n', 4, "'weight' must be a finite non-negative"),
    ('[[rules]]\nname = "r"\nformula = "G a"\nlimit = "low"\n', 4, "'limit' must be a number"),
    ('[[rules]]\nname = "r"\nformula = "G a"\nweight = nan\n', 4, "finite non-negative"),
    ('[[rules]]\nname = "r"\nformula = "G a"\nweight = true\n', 4, "must be a number"),
    ('[[rules]]\nname = "r"\nformula = "G a"\non_violation = "ignore"\n', 4, "'on_violation' must be one of"),
    ('[[rules]]\nname = "r"\n', 1, "missing required field 'formula'"),
    ('[[rules]]\nformula = "G a"\n', 1, "missing required field 'name'"),
    ('[[rules]]\nname = "r"\nformula = ""\n', 3, "'formula' must be a non-empty string"),
    ('[[rules]]\nname = "r"\nformula = "G a"\n[[rules]]\nname = "r"\nformula = "F a"\n', 4,
     "duplicate rule name (first defined at line 1)"),
    ('name = "x"\n', None, "no rules"),
    ('nmae = "x"\n[[rules]]\nname = "r"\nformula = "G a"\n', 1, "unknown key 'nmae' in top level (did you mean 'name'?)"),
    ('rules = 3\n', 1, "'rules' must be an array of tables"),
    ('propositions = 3\n[[rules]]\nname = "r"\nformula = "G a"\n', 1, "[propositions] must be a table"),
])
def test_validation_errors(body, line, words):
    err = error(body)
    assert words in err.message
    assert err.line == line


def test_missing_file_is_a_spec_error(tmp_path):
    with pytest.raises(SpecError, match="cannot read the spec"):
        load_spec(tmp_path / "absent.toml")


# -- spec files ---------------------------------------------------------------------------
def test_spec_at_end():
    spec = parse_spec('[[rules]]\nname = "r"\nformula = "F goal"\nat_end = "charge"\n'
                      '[[rules]]\nname = "s"\nformula = "G a"\n')
    assert [r.at_end for r in spec.rules] == ["charge", "ignore"]


@pytest.mark.parametrize("value, words", [
    ('"sometimes"', "'at_end' must be one of 'ignore', 'charge', not 'sometimes'"),
    ("true", "'at_end' must be one of 'ignore', 'charge', not True"),
    ('"Charge"', "not 'Charge'"),
])
def test_spec_at_end_errors(value, words):
    with pytest.raises(SpecError) as info:
        parse_spec(f'[[rules]]\nname = "r"\nformula = "G a"\nat_end = {value}\n', "bad.toml")
    assert words in info.value.message and info.value.line == 4 and info.value.rule == "r"
    assert str(info.value).startswith("bad.toml:4: rule 'r':")


def test_spec_at_end_typo_is_named():
    with pytest.raises(SpecError, match="unknown key 'at_ends' .*did you mean 'at_end'"):
        parse_spec('[[rules]]\nname = "r"\nformula = "G a"\nat_ends = "charge"\n')
