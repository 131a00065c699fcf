"""Bounded operators X[n], F[a..b], G[a..b] and long chains: parsing, meaning,
automata against Spot, and monitor sizes.

The meaning is checked against definitions written here on positions
(independent of ltlmon's nested-X expansion and of its semantics module).
"""

import random

import pytest

from ltlmon import LTLSyntaxError, holds, holds_finite, monitor_automaton, parse, translate
from ltlmon.algorithms.monitor import Verdict
from ltlmon.logic import formula as fm
from ltlmon.logic.bounded import Windows
from ltlmon.logic.parser import MAX_BOUND

V, U, S = Verdict.VIOLATED, Verdict.UNDECIDED, Verdict.SATISFIED


# -- parsing ------------------------------------------------------------------
def test_long_chains_parse_to_one_flat_junction():
    atoms = [fm.Atom(f"p{i}") for i in range(5000)]
    assert parse(" & ".join(a.name for a in atoms)) is fm.And(*atoms)
    assert parse(" | ".join(a.name for a in atoms)) is fm.Or(*atoms)
    mixed = parse(" | ".join(f"p{i} & p{i + 1}" for i in range(0, 10, 2)))
    assert mixed.op == fm.OR and [k.op for k in mixed.children] == [fm.AND] * 5


@pytest.mark.parametrize("text, expected", [
    ("a & b | c & d", "(a & b) | (c & d)"),
    ("a | b & c | d", "a | (b & c) | d"),
    ("a & (b & c) & d", "a & b & c & d"),
    ("a & b U c & d", "a & (b U c) & d"),
    ("a | b -> c | d", "(a | b) -> (c | d)"),
    ("a & b xor c & d", "(a & b) xor (c & d)"),
])
def test_chains_keep_precedence(text, expected):
    assert parse(text) is parse(expected)


def test_bounds_up_to_the_cap_are_accepted():
    f = parse(f"X[{MAX_BOUND}] a")
    assert MAX_BOUND == 10_000 and f.size == MAX_BOUND + 1


@pytest.mark.parametrize("text, column", [("X[10001] a", 3), ("G(a -> F[0..20000] b)", 13),
                                          ("G[10001..10002] a", 3)])
def test_bounds_above_the_cap_are_a_one_line_error_with_position(text, column):
    with pytest.raises(LTLSyntaxError) as info:
        parse(text)
    err = info.value
    assert err.message.startswith("bound ") and "larger than the supported maximum 10000" in err.message
    assert "\n" not in err.message and (err.line, err.column) == (1, column)


# -- windows: bounded chains read back from their expansion -------------------
@pytest.mark.parametrize("text, window", [
    ("X[7] a", ("X", 7, 7)), ("F[0..5] a", ("F", 0, 5)), ("F[3..9] (a | b)", ("F", 3, 9)),
    ("G[1..4] !b", ("G", 1, 4)), ("a | X a", ("F", 0, 1)), ("X[2] G[0..3] a", ("G", 2, 5)),
])
def test_windows_of_bounded_chains(text, window):
    w = Windows().of(parse(text))
    assert (w.kind, w.lo, w.hi) == window


@pytest.mark.parametrize("text", ["a", "a | X b", "a & X(a | X a)", "F a", "a U X a"])
def test_other_formulas_have_no_window(text):
    assert Windows().of(parse(text)) is None


# -- meaning on lasso words and finite traces ---------------------------------
def _positions(prefix, loop):
    word = list(prefix) + list(loop)

    def at(i):  # the letter at position i of prefix . loop^omega
        if i < len(word):
            return word[i]
        return loop[(i - len(prefix)) % len(loop)]
    return word, at


def _direct(case, prefix, loop):
    """The meaning of each bounded formula, written on positions."""
    name, n = case
    word, at = _positions(prefix, loop)
    every = range(len(word) + 1)  # positions beyond these repeat one of them
    if name == "X":
        return "a" in at(n)
    if name == "F":
        return any("a" in at(k) for k in range(2, n + 3))  # F[2..n+2] a
    if name == "G":
        return all("a" in at(k) for k in range(1, n + 2))  # G[1..n+1] a
    if name == "response":
        return all("req" not in at(i) or any("ack" in at(i + k) for k in range(n + 1)) for i in every)
    if name == "quiet":
        return all("a" not in at(i) or all("b" not in at(i + k) for k in range(1, n + 1)) for i in every)
    if name == "nested":  # F[0..2] G[1..n] a
        return any(all("a" in at(j + k) for k in range(1, n + 1)) for j in range(3))
    raise AssertionError(name)


TEXTS = {"X": "X[{n}] a", "F": "F[2..{m}] a", "G": "G[1..{m}] a", "response": "G(req -> F[0..{n}] ack)",
         "quiet": "G(a -> G[1..{n}] !b)", "nested": "F[0..2] G[1..{n}] a"}
CASES = [(name, n) for name in TEXTS for n in (1, 3, 6)]


def text_of(case):
    name, n = case
    return TEXTS[name].format(n=n, m=n + (2 if name == "F" else 1))


def random_lassos(atoms, count, seed):
    rng = random.Random(seed)
    for _ in range(count):
        letter = lambda: frozenset(a for a in atoms if rng.random() < 0.5)  # noqa: E731
        yield ([letter() for _ in range(rng.randint(0, 8))], [letter() for _ in range(rng.randint(1, 4))])


@pytest.mark.parametrize("case", CASES, ids=text_of)
def test_bounded_formulas_and_their_automata_mean_what_they_say_on_lassos(case):
    text = text_of(case)
    f = parse(text)
    automata = [translate(f, kind) for kind in ("tgba", "buchi")]
    for prefix, loop in random_lassos(f.atoms(), 150, text):
        expected = _direct(case, prefix, loop)
        assert holds(f, prefix, loop) == expected, (text, prefix, loop)
        for aut in automata:
            assert aut.accepts(prefix, loop) == expected, (text, prefix, loop)


def _ltl3(case, trace):
    """The LTL3 verdict after ``trace``, written on positions."""
    name, n = case
    if name == "X":
        return U if len(trace) <= n else (S if "a" in trace[n] else V)
    if name == "response":  # violated once a request's window has passed without ack
        late = any("req" in trace[i] and i + n < len(trace) and
                   not any("ack" in trace[i + k] for k in range(n + 1)) for i in range(len(trace)))
        return V if late else U
    if name == "quiet":
        seen = any("a" in trace[i] and any("b" in trace[j] for j in range(i + 1, min(i + n + 1, len(trace))))
                   for i in range(len(trace)))
        return V if seen else U
    raise AssertionError(name)


@pytest.mark.parametrize("case", [c for c in CASES if c[0] in ("X", "response", "quiet")], ids=text_of)
def test_monitor_verdicts_on_finite_traces(case):
    text = text_of(case)
    m = monitor_automaton(text)
    rng = random.Random(text)
    for _ in range(100):
        trace = [frozenset(a for a in m.atoms if rng.random() < 0.4) for _ in range(rng.randint(1, 12))]
        got = m.run([m.alphabet.letter(x) for x in trace])
        assert got == [_ltl3(case, trace[: i + 1]) for i in range(len(trace))], (text, trace)


@pytest.mark.parametrize("text, direct", [
    ("X[2] a", lambda t: len(t) > 2 and "a" in t[2]),
    ("F[1..3] a", lambda t: any("a" in t[k] for k in range(1, min(4, len(t))))),
    ("G[1..3] a", lambda t: len(t) > 3 and all("a" in t[k] for k in range(1, 4))),
])
def test_finite_trace_semantics_of_bounded_operators(text, direct):
    # LTLf: X is the strong next, so bounded operators need their positions to exist.
    rng = random.Random(text)
    for _ in range(200):
        trace = [frozenset({"a"}) if rng.random() < 0.6 else frozenset() for _ in range(rng.randint(1, 6))]
        assert holds_finite(text, trace) == direct(trace), (text, trace)


# -- sizes: obligations collapse, monitors are minimal -------------------------
@pytest.mark.parametrize("n", [1, 2, 5, 10, 40, 300])
def test_monitor_sizes_of_the_bounded_families_are_minimal(n):
    # Minimal by hand: X[n] a counts n + 1 steps before its verdict; the
    # response and quiet rules need only the earliest pending deadline (or
    # the latest a), so one counter of n values plus "nothing pending".
    # Spot's monitors (below, for small n) agree; each has a violated sink.
    sizes = {f"X[{n}] a": n + 3, f"G(req -> F[0..{n}] ack)": n + 2, f"G(a -> G[1..{n}] !b)": n + 2}
    for text, size in sizes.items():
        m = monitor_automaton(text)
        assert m.num_states() == size, text
        assert m.safety_automaton().num_states() == size - 1


@pytest.mark.parametrize("n", [1, 2, 5, 40, 300])
def test_tgba_sizes_of_the_bounded_families(n):
    # Spot's TGBA sizes at small n (checked against Spot below): n + 2 and n + 1.
    assert translate(f"X[{n}] a", "tgba").num_states() == n + 2
    assert translate(f"G(req -> F[0..{n}] ack)", "tgba").num_states() == n + 1
    assert translate(f"G(a -> G[1..{n}] !b)", "tgba").num_states() == n + 1


def test_overlapping_deadlines_collapse_to_the_earliest():
    one = translate("F[0..3] a", "tgba").num_states()
    assert translate("F[0..3] a & F[0..7] a", "tgba").num_states() == one
    assert translate("G[0..3] a & G[0..7] a", "tgba").num_states() == translate("G[0..7] a", "tgba").num_states()
    assert monitor_automaton("F[0..3] a & F[0..7] a").num_states() == monitor_automaton("F[0..3] a").num_states()


# -- Spot as the oracle, in its own bounded syntax ------------------------------
spot = pytest.importorskip("spot", reason="Spot (pip install spottl) is the external oracle for these tests")

SPOT_TEXTS = [text_of(c) for c in CASES] + [
    "F[2..4] a", "G[1..3] (a | b)", "X[3] (a U b)", "G(a -> F[2..5] b)", "F[0..2] G[1..2] a",
    "G(a -> X[2] b) & F[1..3] c", "(a U b) & G[0..4] !c", "G(req -> F[0..4] ack) & G(a -> G[1..3] !b)",
    "!G(req -> F[0..3] ack)", "F[3..] a", "G[2..] F[0..1] a",
]


@pytest.mark.parametrize("text", SPOT_TEXTS)
def test_our_expansion_is_spots(text):
    assert spot.formula(str(parse(text))) == spot.formula(text)


@pytest.mark.parametrize("kind", ["tgba", "buchi"])
@pytest.mark.parametrize("text", SPOT_TEXTS)
def test_bounded_automata_are_equivalent_to_spot(text, kind):
    aut = spot.automaton(translate(text, kind).to_hoa())
    assert spot.are_equivalent(aut, spot.formula(text)), text


@pytest.mark.parametrize("text", SPOT_TEXTS)
def test_bounded_monitors_are_spots(text):
    ours = monitor_automaton(text).safety_automaton()
    theirs = spot.translate(text, "monitor", "det")
    assert spot.are_equivalent(spot.automaton(ours.to_str("hoa")), theirs), text
    if spot.mp_class(spot.formula(text)) == "S":
        # For safety rules "satisfied" is Spot's accept-all sink, so the minimal
        # machines have the same states (other rules need "satisfied" apart).
        assert ours.num_states() == theirs.num_states(), text


@pytest.mark.parametrize("n", [1, 2, 5, 8])
def test_family_sizes_match_spot_at_small_n(n):
    for text in (f"X[{n}] a", f"G(req -> F[0..{n}] ack)", f"G(a -> G[1..{n}] !b)"):
        assert translate(text, "tgba").num_states() <= spot.translate(text, "TGBA").num_states(), text
        assert (monitor_automaton(text).safety_automaton().num_states()
                == spot.translate(text, "monitor", "det").num_states()), text
