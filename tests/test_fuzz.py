"""Time-bounded fuzzing (issue 15): random and mutated input to the parser, the
HOA reader, spec loading and trace checking raises only the documented errors,
and what is accepted is read right (a round trip, or a second code path that
must agree).  Each test runs a bounded number of examples in a few seconds."""

from __future__ import annotations

import io
import json
import sys
from pathlib import Path

from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import ltlmon
from ltlmon.cli import main
from ltlmon.errors import InputError
from ltlmon.runtime.trace import check_trace

ROOT = Path(__file__).resolve().parents[1]
FAST = settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow])
FORMULA_TOKENS = ["a", "b", "c", "!", "X", "F", "G", "U", "R", "W", "M", "&", "|", "->", "<->", "xor", "(", ")",
                  "true", "false", " ", "[2]", "[1..3]", '"q r"', "GF", "~", "\n"]


@FAST
@given(st.lists(st.sampled_from(FORMULA_TOKENS), max_size=12).map("".join) | st.text(max_size=20))
def test_the_parser_raises_only_syntax_errors_and_round_trips(text):
    try:
        f = ltlmon.parse(text)
    except ltlmon.LTLSyntaxError as err:
        assert err.line >= 1 and err.column >= 1 and err.message
        return
    assert ltlmon.parse(str(f)) is f


HOA = ltlmon.translate("(!blue U green) & F yellow").to_str("hoa")
HOA_NOISE = ["States: 1000000", "States: 3", "State: 999", "[t] 500000", "{0}", "[!0 & 1]", "AP: 1 \"x\"", "\ufeff",
             "--END--", "--BODY--", "Inf(0)", "/*", "*/", "\"", "\n", "0", "99999"]


@FAST
@given(data=st.data())
def test_the_hoa_reader_raises_only_hoa_errors_and_round_trips(data):
    text = HOA
    for _ in range(data.draw(st.integers(1, 3))):
        i = data.draw(st.integers(0, len(text)))
        j = data.draw(st.integers(i, min(len(text), i + 8)))
        text = text[:i] + data.draw(st.sampled_from(HOA_NOISE) | st.text(max_size=3)) + text[j:]
    try:
        aut = ltlmon.read_hoa(text)
    except ltlmon.HOASyntaxError as err:
        assert err.line >= 1 and err.column >= 1
        return
    # the header cap: what a text may make the reader allocate grows with the text
    assert aut.num_states() <= len(text) + 1_001
    again = ltlmon.read_hoa(aut.to_str("hoa"))
    assert (again.num_states(), again.num_edges()) == (aut.num_states(), aut.num_edges())


SPEC = """name = "fuzz"
[propositions]
wall = "touching a wall"
green = "in green"

[[rules]]
name = "no-wall"
formula = "G !wall"
weight = 1.0

[[rules]]
name = "reach"
formula = '''F green
  & G !wall'''
at_end = "charge"
"""
SPEC_NOISE = ["[[rules]]", "name = \"no-wall\"", "formula = ", "'''", '"""', "weight = -1", "nan", "=", "[", "]",
              "\ufeff", "walll", "\n", "\"", "on_violation = \"stay\"", "p" * 3, "#"]


@FAST
@given(data=st.data())
def test_spec_loading_raises_only_spec_errors(data, tmp_path_factory):
    text = SPEC
    for _ in range(data.draw(st.integers(1, 3))):
        i = data.draw(st.integers(0, len(text)))
        j = data.draw(st.integers(i, min(len(text), i + 8)))
        text = text[:i] + data.draw(st.sampled_from(SPEC_NOISE) | st.text(max_size=3)) + text[j:]
    raw = text.encode("utf-8", "surrogatepass")
    if data.draw(st.booleans()):
        raw = raw.replace(b"n", b"\xe9", 1)  # not UTF-8
    path = tmp_path_factory.mktemp("spec") / "fuzz.toml"
    path.write_bytes(raw)
    try:
        spec = ltlmon.load_spec(path)
    except ltlmon.SpecError as err:
        assert str(err).startswith(f"{path}:") and err.message
        return
    for rule in spec.rules:
        if spec.propositions:
            assert set(ltlmon.parse(rule.formula).atoms()) <= set(spec.propositions)


ATOMS = ["wall", "green", "blue"]
VALID = st.one_of(
    st.lists(st.sampled_from(ATOMS), max_size=3, unique=True).map(json.dumps),
    st.dictionaries(st.sampled_from(ATOMS), st.booleans()).map(json.dumps),
)
LINES = st.one_of(
    VALID,
    st.sampled_from(['["grene"]', '{"wal": true}', "[1]", "{", "", "  ", "null", '{"wall": 1}', "[[]]", "\ufeff[]"]),
    st.text(max_size=6),
)
RULES = [ltlmon.Rule("no-wall", "G !wall"), ltlmon.Rule("stay", "G(blue -> X !blue)", on_violation="stay"),
         ltlmon.Rule("reach", "!blue U green", at_end="charge", pending=0.5)]


MODEL = ltlmon.CostModel(RULES, missing_as_false=True, propositions=ATOMS)
PLAIN = ltlmon.CostModel(RULES, missing_as_false=True, propositions=ATOMS)


def reference(letters):
    """Violations per rule the plain way: CostModel.step on every letter, then finish()."""
    model = PLAIN
    model.reset()
    counts = {r.name: 0 for r in RULES}
    for letter in letters:
        for name in model.step(letter).violations:
            counts[name] += 1
    if letters:
        for name in model.finish().violations:
            counts[name] += 1
    return counts


@FAST
@given(st.lists(LINES, max_size=25) | st.lists(VALID, max_size=40))
def test_trace_checking_raises_only_input_errors_and_agrees_with_plain_stepping(lines):
    model = MODEL
    model.reset()
    numbered = [(n, line.encode("utf-8", "surrogatepass")) for n, line in enumerate(lines, 1)]
    try:
        report = check_trace(model, numbered, "fuzz.jsonl")
    except InputError as err:
        assert str(err).startswith("fuzz.jsonl:") and err.line >= 1
        return
    letters = []
    for n, line in enumerate(lines, 1):
        text = line[1:] if n == 1 and line.startswith("\ufeff") else line  # a BOM opens the file only
        if text.strip():
            letters.append(json.loads(text))
    assert report.steps == len(letters)
    assert {r.rule.name: r.violations for r in report.rules} == reference(letters)


@settings(max_examples=60, deadline=None)
@given(st.binary(max_size=40))
def test_the_check_command_never_raises_on_any_bytes(trace):
    spec = str(ROOT / "specs" / "zones.toml")
    stdin = io.TextIOWrapper(io.BytesIO(trace), encoding="utf-8")
    old_in, old_out, old_err = sys.stdin, sys.stdout, sys.stderr
    sys.stdin, sys.stdout, sys.stderr = stdin, io.StringIO(), io.StringIO()
    try:
        code = main(["check", spec, "-"])
        err = sys.stderr.getvalue()
    finally:
        sys.stdin, sys.stdout, sys.stderr = old_in, old_out, old_err
    assert code in (0, 1, 2)
    assert (code == 2) == bool(err) and (not err or err.startswith("ltlmon: error: <stdin>:"))
