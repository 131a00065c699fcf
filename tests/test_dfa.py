"""The ``dfa`` target: minimal complete DFAs of LTLf formulas, exact on finite traces."""

import itertools
import json
import shutil
import subprocess
import sys

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import ltlmon
from ltlmon import DFA, EmptyTraceError, holds_finite, parse, translate
from machines import distinguishable
from strategies import formula_with_atoms, letters

LETTERS = [frozenset(), frozenset({"a"}), frozenset({"b"}), frozenset({"a", "b"})]


def accepting(m, q):
    return m.accepting[q]


def all_traces(max_len: int):
    for n in range(1, max_len + 1):
        yield from (list(t) for t in itertools.product(LETTERS, repeat=n))


@pytest.mark.parametrize("text", [
    "X a", "!X !a", "F a", "G a", "a U b", "a W b", "a R b", "a M b", "G F a", "F G a", "a xor b",
    "G(a -> F[0..3] b)", "G(a -> G[1..3] !b)", "X[3] a", "G(a -> X[2] b)", "(a U b) & F !a", "true", "false",
])
def test_dfa_is_exact_on_every_short_trace(text):
    dfa = translate(text, "dfa")
    assert isinstance(dfa, DFA)
    for trace in all_traces(5):
        assert dfa.accepts(trace) == holds_finite(text, trace), trace


@settings(max_examples=150, deadline=None)
@given(st.data())
def test_dfa_agrees_with_the_semantics_on_random_formulas(data):
    f = data.draw(formula_with_atoms())
    dfa = translate(f, "dfa")
    for _ in range(8):
        trace = data.draw(st.lists(letters(), min_size=1, max_size=7))
        assert dfa.accepts(trace) == holds_finite(f, trace)


@settings(max_examples=60, deadline=None)
@given(formula_with_atoms(max_size=10))
def test_dfa_is_minimal(f):
    dfa = translate(f, "dfa")
    n = dfa.num_states()
    # every pair of states is told apart by some (maybe empty) continuation, except
    # through the initial state, whose own acceptance only speaks for the empty trace
    for p, q in itertools.combinations(range(n), 2):
        assert distinguishable(dfa, p, q, accepting), (str(f), p, q)


def test_dfa_and_monitor_finish_agree_after_every_prefix():
    text = "G(req -> F[0..4] ack) & (!grant U req)"
    dfa = translate(text, "dfa")
    m = ltlmon.monitor(text)
    trace = [{"grant"}, {"req"}, set(), set(), {"ack"}, {"req"}, set(), set(), set(), set(), set()]
    for i, x in enumerate(trace, 1):
        m.step(x)
        assert dfa.accepts(trace[:i]) == (m.finish() == ltlmon.Verdict.SATISFIED)


def test_empty_trace_has_no_verdict():
    with pytest.raises(EmptyTraceError):
        translate("F a", "dfa").accepts([])


def test_letters_as_sets_mappings_and_bitmasks():
    dfa = translate("a U b", "dfa")  # atoms a (bit 0), b (bit 1)
    assert dfa.accepts([{"a"}, {"b"}]) and dfa.accepts([{"a": True}, {"b": True, "a": False}])
    assert dfa.accepts([1, 2]) and not dfa.accepts([1, 1])
    with pytest.raises(TypeError):
        dfa.accepts(["a"])


def test_bounded_rules_are_linear():
    for n in (10, 100):
        assert translate(f"G(req -> F[0..{n}] ack)", "dfa").num_states() == n + 2
        assert translate(f"G(a -> G[1..{n}] !b)", "dfa").num_states() == n + 2
        assert translate(f"X[{n}] a", "dfa").num_states() == n + 3


def test_hoa_marks_accepting_states_as_spot_writes_finite_automata():
    dfa = translate("a U b", "dfa")
    hoa = dfa.to_str("hoa")
    assert "Acceptance: 1 Inf(0)" in hoa and "state-acc deterministic complete" in hoa
    marked = [int(line.split()[1]) for line in hoa.splitlines() if line.startswith("State:") and "{0}" in line]
    assert marked == [q for q, a in enumerate(dfa.accepting) if a]
    assert "(finite traces)" in hoa


def test_json_round_trip_and_dot():
    dfa = translate("G(a -> X b)", "dfa")
    back = ltlmon.from_json(dfa.to_str("json"))
    assert isinstance(back, DFA) and back.accepting == dfa.accepting and back.delta == dfa.delta
    assert json.loads(dfa.to_str("json"))["kind"] == "dfa"
    dot = dfa.to_str("dot")
    assert dot.count("doublecircle") == sum(dfa.accepting)


def test_cli_compile_info_and_draw(tmp_path):
    def run(*args):
        return subprocess.run([sys.executable, "-m", "ltlmon", *args], capture_output=True, text=True)

    out = run("compile", "--type", "dfa", "G(req -> F[0..5] ack)")
    assert out.returncode == 0 and "States: 7" in out.stdout
    info = run("info", "G(req -> F[0..5] ack)")
    assert "dfa:          7 states, 1 accepting" in info.stdout
    if shutil.which("dot"):
        pic = tmp_path / "d.svg"
        assert run("draw", "--type", "dfa", "a U b", "-o", str(pic)).returncode == 0
        assert pic.read_bytes().startswith(b"<?xml")
