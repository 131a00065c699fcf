"""Past-time operators (Y Z O H S T): syntax, semantics, and every construction
against the lasso and finite-trace semantics extended with past."""

import itertools
import random

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import ltlmon
from ltlmon import Verdict, holds, holds_finite, parse, translate
from ltlmon.errors import LTLSyntaxError, TranslationError
from strategies import lassos, letters, mixed_formulas, past_formulas

ATOMS = ("p0", "p1", "p2")


# -- syntax -------------------------------------------------------------------------
@pytest.mark.parametrize("text, printed", [
    ("Y a", "Y a"), ("Z a", "Z a"), ("O a", "O a"), ("H a", "H a"), ("a S b", "a S b"), ("a T b", "a T b"),
    ("G(grant -> O req)", "G(grant -> O req)"),
    ("Y[2] a", "Y Y a"), ("O[0..2] a", "a | Y(a | Y a)"), ("H[1..2] a", "Z(a & Z a)"), ("O[2..] a", "Y Y O a"),
    ("!Y a", "!Y a"), ("G Y a", "G Y a"), ("Y O a", "Y O a"), ("a S b S c", "a S (b S c)"),
    ("Yes & Open & Hold & Zone & Sx & Tx", "Yes & Open & Hold & Zone & Sx & Tx"),  # atoms, not operators
    ('"Y" & "S"', '"Y" & "S"'),
])
def test_past_syntax_round_trips(text, printed):
    f = parse(text)
    assert str(f) == printed
    assert parse(str(f)) is f


@pytest.mark.parametrize("text, message", [
    ("S", "'S' is an operator"), ("a & Y", "missing operand"), ("a Y b", "expected a binary operator"),
    ("T a", "unexpected operator 'T'"),
])
def test_past_syntax_errors(text, message):
    with pytest.raises(LTLSyntaxError, match=message):
        parse(text)


def test_past_negation_normal_form():
    assert str(ltlmon.nnf(parse("!(Y a | O b | (a S b))"))) == "Z !a & H !b & (!a T !b)"


# -- semantics ------------------------------------------------------------------------
@pytest.mark.parametrize("formula, trace, expected", [
    ("Y a", [{"a"}], False),                     # no position before the first
    ("Z a", [set()], True),
    ("X Y a", [{"a"}, set()], True),
    ("X Z a", [set(), set()], False),
    ("X O a", [{"a"}, set()], True),
    ("X H a", [{"a"}, set()], False),
    ("X X (a S b)", [{"b"}, {"a"}, {"a"}], True),
    ("X X (a S b)", [{"b"}, set(), {"a"}], False),
    ("X X (a S b)", [set(), set(), {"b"}], True),   # b now
    ("X (a T b)", [set(), {"b"}], False),
    ("X (a T b)", [{"b"}, {"b"}], True),
    ("X (a T b)", [set(), {"a", "b"}], True),       # a at the position since which b held
    ("G(grant -> O req)", [{"req"}, set(), {"grant"}], True),
    ("G(grant -> O req)", [set(), {"grant"}, {"req"}], False),
    ("G(a -> !Y O[0..2] a)", [{"a"}, set(), set(), set(), {"a"}], True),   # 3 quiet steps between
    ("G(a -> !Y O[0..2] a)", [{"a"}, set(), set(), {"a"}], False),
    ("O(F a)", [set(), {"a"}], True),               # the finite judge takes future under past too
])
def test_hand_checked_past_semantics(formula, trace, expected):
    assert holds_finite(formula, trace) is expected


def test_lasso_semantics_unrolls_until_past_values_repeat():
    # Y[3] a after the prefix {a}: true at position 3 only
    assert holds("F(b & Y[3] a)", [{"a"}], [set(), set(), {"b"}])
    assert not holds("F(b & Y[3] a)", [{"a"}], [set(), {"b"}])
    assert holds("G F (a S b)", [], [{"b"}, {"a"}])
    assert not holds("F G Y a", [], [{"a"}, set()])
    with pytest.raises(ValueError, match="future operator inside"):
        holds("O F a", [], [{"a"}])


@settings(max_examples=80, deadline=None)
@given(past_formulas(ATOMS, 6), st.lists(letters(ATOMS), min_size=1, max_size=6))
def test_lasso_and_finite_judges_agree_on_pure_past_at_every_position(f, trace):
    # a pure-past formula at position i of a lasso depends on the letters up to i only
    for i in range(len(trace)):
        shifted = fm_x(f, i)
        assert holds(shifted, trace, [set()]) == holds_finite(shifted, trace)


def fm_x(f, i):
    for _ in range(i):
        f = ltlmon.logic.formula.X(f)
    return f


# -- automata ---------------------------------------------------------------------------
@settings(max_examples=120, deadline=None)
@given(mixed_formulas(ATOMS), st.lists(lassos(ATOMS), min_size=4, max_size=4))
def test_omega_automata_are_exact_on_mixed_formulas(f, words):
    for kind in ("buchi", "tba", "tgba"):
        aut = translate(f, kind)
        for prefix, loop in words:
            assert aut.accepts(prefix, loop) == holds(f, prefix, loop), (str(f), kind, prefix, loop)


@settings(max_examples=60, deadline=None)
@given(mixed_formulas(ATOMS), st.lists(lassos(ATOMS), min_size=4, max_size=4))
def test_ldbas_are_exact_and_limit_deterministic_on_mixed_formulas(f, words):
    for jumps in ("letter", "epsilon"):
        aut = translate(f, "ldba", jumps=jumps)
        for prefix, loop in words:
            assert aut.accepts(prefix, loop) == holds(f, prefix, loop), (str(f), jumps, prefix, loop)


@settings(max_examples=120, deadline=None)
@given(mixed_formulas(ATOMS), st.lists(st.lists(letters(ATOMS), min_size=1, max_size=7), min_size=5, max_size=5))
def test_dfa_and_monitor_finish_are_exact_on_mixed_formulas(f, traces):
    dfa = translate(f, "dfa")
    for trace in traces:
        assert dfa.accepts(trace) == holds_finite(f, trace), (str(f), trace)
        m = ltlmon.monitor(f, allow_unknown=True)
        for i, x in enumerate(trace, 1):
            m.step(x)
            assert (m.finish() is Verdict.SATISFIED) == holds_finite(f, trace[:i])


@settings(max_examples=80, deadline=None)
@given(mixed_formulas(ATOMS), st.lists(letters(ATOMS), min_size=1, max_size=5), st.data())
def test_ltl3_verdicts_are_sound_on_mixed_formulas(f, prefix, data):
    m = ltlmon.monitor(f, allow_unknown=True)
    verdict = m.run(prefix)[-1]
    # every extension of a decided prefix agrees with the verdict
    if verdict is not Verdict.UNDECIDED:
        for _ in range(6):
            middle = data.draw(st.lists(letters(ATOMS), max_size=3))
            loop = data.draw(st.lists(letters(ATOMS), min_size=1, max_size=3))
            assert holds(f, prefix + middle, loop) == (verdict is Verdict.SATISFIED), (str(f), prefix)


@pytest.mark.parametrize("text, states", [
    ("G(grant -> O req)", 3),                        # before any req, after one, violated
    ("G(a -> !Y O[0..20] a)", 23),                  # steps since the last a, capped
    ("G(a <-> Y(b xor c))", 3),                     # the last (b xor c), the first position as "false"
    ("G(a -> Y[3] b)", 9),      # the last three b values (before the first: false), the sink
])
def test_monitors_are_minimal(text, states):
    m = ltlmon.monitor_automaton(text)
    assert m.num_states() == states
    from machines import distinguishable
    assert all(distinguishable(m, p, q) for p, q in itertools.combinations(range(states), 2))


def test_future_under_past_is_refused_by_the_translations():
    with pytest.raises(TranslationError, match="future operator inside the past operator"):
        translate("O F a")
    from ltlmon.cli import main
    assert main(["compile", "G(a -> O X b)"]) == 2


def test_bounded_past_window_scales():
    m = ltlmon.monitor_automaton("G(a -> !Y O[0..200] a)")
    assert m.num_states() == 203


def test_past_in_specs_and_cost_models():
    model = ltlmon.CostModel([ltlmon.Rule("no-grant-without-request", "G(grant -> O req)")])
    assert model.step({"grant"}).costs == {"no-grant-without-request": 1.0}
    model.reset()
    assert model.step({"req"}).total == 0 and model.step({"grant"}).total == 0


def test_ltlmon_check_judges_the_recorded_driving_trace():
    import subprocess
    import sys
    from pathlib import Path
    root = Path(__file__).resolve().parent.parent
    out = subprocess.run([sys.executable, "-m", "ltlmon", "check", str(root / "specs" / "driving-past.toml"),
                          str(root / "examples" / "driving-trace.jsonl")], capture_output=True, text=True)
    assert out.returncode == 1, out.stderr  # the racing driver changes lanes back to back
    lines = {line.split()[0]: line.split() for line in out.stdout.splitlines() if line.strip()}
    assert lines["no-quick-relane"][1] == "3" and lines["settle-before-lane-change"][1] == "2"
