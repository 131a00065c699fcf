"""ltlmon's past-time operators against two outside tools.

* MONA, through ltlf2dfa's PPLTL (pure-past LTL on finite traces) encoding
  (:func:`mona_oracle.mona_ppltl_dfa`): a PPLTL formula ``f`` holds on a trace when it
  holds at the trace's *last* position, which in ltlmon (where a formula holds when it
  holds at position 0) is ``F(f & !X true)`` (:func:`mona_oracle.at_last_position`).
  ltlmon's minimal DFA of that formula must have as many states as MONA's (up to the
  empty trace, as in tests/test_mona_dfa.py) and the same verdicts; so must
  :func:`ltlmon.holds_finite` and ltlmon's runtime monitor.  Skipped without MONA and
  ltlf2dfa.

* reelay's discrete-time monitors (``reelay.discrete_timed_monitor``, boolean
  semantics, ``condense=False``: one output per event): for a pure-past formula its
  output on event ``i`` is the formula's value at position ``i``, which in ltlmon is
  the LTLf verdict (``Monitor.finish()``) of ``F(f & !X true)`` on the first ``i + 1``
  events.  Covers reelay's ``pre``, ``once``, ``historically``, ``since``, Boolean
  operators, and its discrete bounds ``once[a:b]``, ``historically[a:b]``,
  ``since[a:b]``, ``once[a:]``, ``historically[a:]``.  Skipped without reelay.

Notes on reelay 25.0.0 found while writing these (its syntax is in reelay's docs/rye.md;
the rest was tried out):

* no ``true``/``false`` literals, no ``<->``/``xor`` (``{p} xor {q}`` prints "syntax
  error" on stderr and *silently monitors the prefix* ``{p}``), and a unary operator
  applied to a unary operator needs parentheses (``not pre{p}``, ``pre pre {p}`` are
  syntax errors, and a process that had met them segfaulted later).  :func:`to_reelay` parenthesises
  everything and writes only ``not and or -> pre once historically since``;
  :func:`reelay_monitor` fails a test on anything reelay prints while parsing.
* ``once[0:0]{p}`` monitors like the unbounded ``once{p}`` (an upper bound of 0 reads
  as "no upper bound"), so no bound here has an upper end of 0.
* a key missing from an event keeps its previous value; every event here has every atom.
"""

from __future__ import annotations

import contextlib
import importlib.util
import itertools
import os
import random
import tempfile

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import ltlmon
from ltlmon import Verdict, holds_finite, parse, translate
from ltlmon.logic import formula as fm
from mona_oracle import at_last_position, is_pure_past, mona_available, mona_ppltl_dfa, to_ppltl
from strategies import past_formulas, seeded_formula

needs_mona = pytest.mark.skipif(not mona_available(),
                                reason="needs MONA (apt-get install mona) and ltlf2dfa (pip install ltlf2dfa)")
needs_reelay = pytest.mark.skipif(importlib.util.find_spec("reelay") is None, reason="needs reelay (pip install reelay)")

ATOMS = ("p0", "p1", "p2")

#: pure-past formulas, every operator alone and nested, bounded sugar included
HAND = [
    "a", "true", "false", "!a", "Y a", "Z a", "O a", "H a", "a S b", "a T b",
    "Y Y a", "Z Z a", "Y Z a", "Z Y a", "Y true", "Z false", "O Y a", "H Z a", "Y O a", "Z H a",
    "H(a -> O b)", "H(a -> Y b)", "H(a -> Z b)", "O(a & Y H !b)", "H(a -> (b S c))",
    "a S (b T c)", "(a S b) T c", "(a S b) S c", "a T (b T c)", "Y(a S b) & Z !a", "(a S b) T Y c",
    "!(a S b) <-> (!a T !b)", "(a xor Y a) S b", "O a -> H b", "H(Y a -> b)",
    "Y[3] a", "O[0..3] a", "O[2..4] a", "O[3..] a", "H[0..3] a", "H[1..3] a", "H[2..] a",
    "H(req -> O[1..3] ack)", "H(a -> H[1..2] !a)", "(a S b) & O[0..2] b",
]


def letters(atoms):
    return [frozenset(c) for n in range(len(atoms) + 1) for c in itertools.combinations(atoms, n)]


def all_traces(atoms, max_len):
    alphabet = letters(atoms)
    for n in range(1, max_len + 1):
        yield from itertools.product(alphabet, repeat=n)


def random_traces(atoms, rng, count=80, max_len=12):
    return [[frozenset(a for a in atoms if rng.random() < 0.5) for _ in range(rng.randint(1, max_len))]
            for _ in range(count)]


def short_and_random_traces(f, rng):
    atoms = f.atoms()
    max_len = {0: 3, 1: 6, 2: 4}.get(len(atoms), 3)
    return list(all_traces(atoms, max_len)) + random_traces(atoms, rng)


def prefix_values(m: ltlmon.Monitor, trace) -> list[bool]:
    """ltlmon's monitor ``m`` of ``F(f & !X true)`` from a fresh start: the LTLf
    verdict after each letter, i.e. ``f``'s value at each position of ``trace``."""
    m.reset()
    out = []
    for letter in trace:
        m.step(letter)
        out.append(m.finish() is Verdict.SATISFIED)
    return out


# -- MONA's PPLTL DFAs --------------------------------------------------------------------

def compare_with_mona(f, rng, traces=None):
    """Sizes (up to the empty trace) and verdicts of ltlmon's DFA, holds_finite and
    ltlmon's monitor, all for F(f & !X true), against MONA's PPLTL DFA for f."""
    g = at_last_position(f)
    theirs = mona_ppltl_dfa(f)
    ours = translate(g, "dfa")
    assert ours.num_states() == theirs.minimal_size_ignoring_empty_trace(), \
        (str(f), to_ppltl(f), ours.num_states(), theirs.minimal_size_ignoring_empty_trace())
    m = ltlmon.monitor(g)
    for trace in traces if traces is not None else short_and_random_traces(f, rng):
        expected = theirs.accepts(trace)
        assert ours.accepts(trace) == expected, ("dfa", str(f), [sorted(x) for x in trace])
        assert holds_finite(g, trace) == expected, ("holds_finite", str(f), [sorted(x) for x in trace])
        # the monitor's LTLf verdict after each prefix: MONA's verdict on that prefix
        values = prefix_values(m, trace)
        assert values == [theirs.accepts(trace[:i + 1]) for i in range(len(trace))], \
            ("monitor", str(f), [sorted(x) for x in trace])


@needs_mona
@pytest.mark.parametrize("text", HAND)
def test_hand_formulas_match_mona(text):
    f = parse(text)
    assert is_pure_past(f)
    compare_with_mona(f, random.Random(text))


@needs_mona
@settings(max_examples=60, deadline=None)
@given(st.integers(1, 3).flatmap(lambda k: past_formulas(ATOMS[:k], max_leaves=5)))
def test_random_past_formulas_match_mona(f):
    compare_with_mona(f, random.Random(str(f)))


@needs_mona
def test_random_past_formulas_from_a_fixed_seed_match_mona():
    # the same without hypothesis, reproducible by the seed alone, deeper formulas
    rnd = random.Random(2412)
    unary = (fm.Not, fm.Y, fm.Z, fm.O, fm.H)
    binary = (fm.And, fm.Or, fm.Xor, fm.Implies, fm.Equiv, fm.S, fm.T)

    for _ in range(25):
        f = seeded_formula(rnd, ATOMS, unary, binary, depth=4, unary_share=0.45)
        compare_with_mona(f, rnd, random_traces(f.atoms(), rnd, count=60))


@needs_mona
@pytest.mark.parametrize("text", ["Z a", "a T b", "H(a -> Z b)", "(a T Z b) S c", "Z Z a T !b"])
def test_ltlf2dfas_own_weak_yesterday_and_past_release_agree_with_the_dualities(text):
    # native=True writes WY and P, the default !Y! and !(!a S !b): the same language
    f = parse(text)
    dual, native = mona_ppltl_dfa(f), mona_ppltl_dfa(f, native=True)
    assert "WY" in to_ppltl(f, native=True) or " P " in to_ppltl(f, native=True)
    assert dual.minimal_size_ignoring_empty_trace() == native.minimal_size_ignoring_empty_trace()
    for trace in all_traces(f.atoms(), 4):
        assert dual.accepts(trace) == native.accepts(trace), (text, trace)


@needs_mona
@pytest.mark.parametrize("text", ["a", "Y a", "Z a", "O a", "H a", "a S b", "a T b"])
def test_hand_examples_of_the_last_position_reading(text):
    # PPLTL reads f at the last position: MONA's DFA for f is ltlmon's F(f & !X true),
    # on every short trace, where ltlmon's f itself (read at position 0) differs for
    # every temporal f
    f = parse(text)
    dfa = mona_ppltl_dfa(f)
    traces = list(all_traces(f.atoms(), 4))
    assert all(dfa.accepts(t) == holds_finite(at_last_position(f), t) for t in traces)
    if f.op != fm.AP:
        assert any(dfa.accepts(t) != holds_finite(f, t) for t in traces)


@needs_mona
def test_hand_examples_spelled_out():
    a, b, none = frozenset({"a"}), frozenset({"b"}), frozenset()
    cases = [  # (formula, trace, holds at the last position)
        ("Y a", [a, none], True), ("Y a", [none, a], False), ("Y a", [a], False), ("Z a", [none], True),
        ("Z a", [none, none], False), ("O a", [a, none, none], True), ("H a", [a, a, none], False),
        ("a S b", [b, a, a], True), ("a S b", [b, none, a], False), ("a T b", [b, b], True),
        ("a T b", [none, a], False), ("a T b", [b, a | b, none], False),
        ("a T b", [none, a | b, b], True), ("a T b", [none, a, b], False),
    ]
    for text, trace, expected in cases:
        f = parse(text)
        assert mona_ppltl_dfa(f).accepts(trace) is expected, (text, trace)
        assert holds_finite(at_last_position(f), trace) is expected, (text, trace)


@needs_mona
@pytest.mark.parametrize("f, g", [("Y a", "Z a"), ("O a", "a"), ("a S b", "a T b"), ("H a", "a"),
                                  ("Y[2] a", "Y a"), ("O[0..2] a", "O[0..3] a"), ("H[1..2] a", "H[0..2] a")])
def test_the_mona_comparison_has_teeth(f, g):
    # MONA's DFA for f, judged against ltlmon's g, is caught on some short trace
    f, g = parse(f), parse(g)
    dfa = mona_ppltl_dfa(f)
    atoms = tuple(dict.fromkeys(f.atoms() + g.atoms()))
    assert any(dfa.accepts(t) != holds_finite(at_last_position(g), t) for t in all_traces(atoms, 5))


def test_to_ppltl_text():
    assert to_ppltl(parse("a T Z b")) == "!((!(ap0)) S (!(!(Y(!(ap1))))))"
    assert to_ppltl(parse("a T Z b"), native=True) == "((ap0) P (WY(ap1)))"
    assert to_ppltl(parse("a xor b")) == "!((ap0) <-> (ap1))"
    with pytest.raises(ValueError):
        to_ppltl(parse("H(a -> X b)"))
    assert not is_pure_past(parse("F(a & !X true)")) and is_pure_past(parse("H(a -> O[1..2] b)"))


# -- reelay -------------------------------------------------------------------------------

def _reelay():
    return pytest.importorskip("reelay")


@contextlib.contextmanager
def _stderr_to(path):
    """File descriptor 2 (where reelay's C++ parser prints) redirected to ``path``."""
    saved = os.dup(2)
    with open(path, "w") as sink:
        os.dup2(sink.fileno(), 2)
        try:
            yield
        finally:
            os.dup2(saved, 2)
            os.close(saved)


def reelay_monitor(pattern: str):
    """reelay's discrete-time Boolean monitor of ``pattern``, one output per event; a
    test failure if reelay prints anything while building it (its parser reports
    syntax errors on stderr and goes on with what it read)."""
    reelay = _reelay()
    with tempfile.TemporaryDirectory() as tmp:
        log = os.path.join(tmp, "stderr")
        with _stderr_to(log):
            m = reelay.discrete_timed_monitor(pattern=pattern, semantics="boolean", condense=False)
        printed = open(log).read()
    if printed:
        pytest.fail(f"reelay could not parse {pattern!r}: {printed.strip()}")
    return m


def reelay_values(m, events) -> list[bool]:
    out = []
    for e in events:
        value = m.update(e)["value"]
        assert type(value) is bool
        out.append(value)
    return out


def to_reelay(f, tautology_atom: str = "p0") -> str:
    """The pure-past ltlmon formula ``f`` in reelay's Rye syntax, every operand
    parenthesised.  ``Z a = not pre(not a)``, ``a T b = not(not a since not b)``,
    ``a <-> b = (a -> b) and (b -> a)``, xor its negation, and ``true``/``false``
    (reelay has no such literals) ``{t} or not {t}`` and its negation, for the atom
    ``tautology_atom`` (every event must have it)."""
    text: dict = {}
    tautology = f"({{{tautology_atom}}} or not({{{tautology_atom}}}))"
    for node in f.subformulas():
        op = node.op
        k = [text[c] for c in node.children]
        if op == fm.TRUE_OP:
            s = tautology
        elif op == fm.FALSE_OP:
            s = f"not{tautology}"
        elif op == fm.AP:
            s = "{" + node.name + "}"
        elif op == fm.NOT:
            s = f"not({k[0]})"
        elif op == fm.AND:
            s = "(" + " and ".join(f"({x})" for x in k) + ")"
        elif op == fm.OR:
            s = "(" + " or ".join(f"({x})" for x in k) + ")"
        elif op == fm.IMPLIES:
            s = f"(({k[0]}) -> ({k[1]}))"
        elif op in (fm.EQUIV, fm.XOR):
            s = f"((({k[0]}) -> ({k[1]})) and (({k[1]}) -> ({k[0]})))"
            if op == fm.XOR:
                s = f"not{s}"
        elif op == fm.Y_OP:
            s = f"pre({k[0]})"
        elif op == fm.Z_OP:
            s = f"not(pre(not({k[0]})))"
        elif op == fm.O_OP:
            s = f"once({k[0]})"
        elif op == fm.H_OP:
            s = f"historically({k[0]})"
        elif op == fm.S_OP:
            s = f"(({k[0]}) since ({k[1]}))"
        elif op == fm.T_OP:
            s = f"not((not({k[0]})) since (not({k[1]})))"
        else:
            raise ValueError(f"not a pure-past formula: {op!r} in {f}")
        text[node] = s
    return text[f]


def random_events(atoms, rng, length):
    return [{a: rng.random() < 0.5 for a in atoms} for _ in range(length)]


def compare_with_reelay(f, pattern: str, atoms, rng, runs=8, length=60):
    """reelay's output on each event against ltlmon's value of ``f`` at that position
    (its monitor of F(f & !X true), finish() after each step) on random events."""
    ours = ltlmon.Monitor(at_last_position(f), allow_unknown=True)  # events have every atom
    for run in range(runs):
        events = random_events(atoms, rng, length)
        theirs = reelay_values(reelay_monitor(pattern), events)
        mine = prefix_values(ours, events)
        if mine != theirs:
            i = next(i for i, (x, y) in enumerate(zip(mine, theirs)) if x != y)
            pytest.fail(f"ltlmon {f} and reelay {pattern} differ at position {i} of "
                        f"{[sorted(a for a in e if e[a]) for e in events[:i + 1]]}: ltlmon {mine[i]}, reelay {theirs[i]}")
        if run == 0:  # the reference judge agrees with the monitor on a prefix
            for i in range(0, 12):
                assert holds_finite(at_last_position(f), events[:i + 1]) == mine[i]


#: every reelay operator through the translation (unbounded, and Boolean)
REELAY_TRANSLATED = [
    "p", "!p", "p & q", "p | q", "p -> q", "p <-> q", "p xor q", "true", "false",
    "Y p", "Y Y p", "Y !p", "Z p", "Z Z !p", "O p", "H p", "p S q", "p T q",
    "H(p -> O q)", "H(p -> Y q)", "O(p & Y H !q)", "p S (q T r)", "(p S q) T r", "Y(p S q) & Z !p",
    "H(p -> Y[2] q)", "O[0..3] p", "H[1..3] p",  # bounded sugar: Y/Z chains for reelay's pre
]

#: reelay's discrete bounds, against ltlmon's bounded sugar (or its meaning, for since)
REELAY_BOUNDED = [
    ("O[0..3] p", "once[0:3]({p})"), ("O[0..1] p", "once[0:1]({p})"), ("O[1..1] p", "once[1:1]({p})"),
    ("O[2..4] p", "once[2:4]({p})"), ("O[3..] p", "once[3:]({p})"), ("O[0..10] p", "once[:10]({p})"),
    ("H[0..3] p", "historically[0:3]({p})"), ("H[0..1] p", "historically[0:1]({p})"),
    ("H[2..4] p", "historically[2:4]({p})"), ("H[1..1] p", "historically[1:1]({p})"),
    ("H[3..] p", "historically[3:]({p})"),
    # p S[0:b] q: the latest q is at most b steps back and p held since (ltlmon has no bounded S)
    ("(p S q) & O[0..3] q", "({p}) since[0:3] ({q})"), ("(p S q) & O[0..1] q", "({p}) since[0:1] ({q})"),
    ("H(p -> O[0..10] q)", "historically(({p}) -> (once[0:10]({q})))"),
    ("H(p -> H[1..3] !p)", "historically(({p}) -> (historically[1:3](not({p}))))"),
    ("O[1..2] (p S q)", "once[1:2](({p}) since ({q}))"),
]


@needs_reelay
@pytest.mark.parametrize("text", REELAY_TRANSLATED)
def test_reelay_agrees_on_translated_formulas(text):
    f = parse(text)
    compare_with_reelay(f, to_reelay(f, "p"), ("p", "q", "r"), random.Random(text))


@needs_reelay
@pytest.mark.parametrize("text, pattern", REELAY_BOUNDED)
def test_reelay_bounded_operators_agree(text, pattern):
    compare_with_reelay(parse(text), pattern, ("p", "q"), random.Random(pattern), runs=10, length=80)


@needs_reelay
@settings(max_examples=60, deadline=None)
@given(past_formulas(ATOMS, max_leaves=5), st.integers(0, 2**32 - 1))
def test_reelay_agrees_on_random_past_formulas(f, seed):
    compare_with_reelay(f, to_reelay(f, ATOMS[0]), ATOMS, random.Random(seed), runs=4, length=40)


@needs_reelay
@pytest.mark.parametrize("ours, pattern", [
    ("G(p1 -> O p2)", "historically(({p1}) -> (once({p2})))"),
    ("G(p1 -> O[0..10] p2)", "historically(({p1}) -> (once[0:10]({p2})))"),
])
def test_the_benchmark_pairs_agree(ours, pattern):
    # benchmarks/past_stepping.py times these pairs: same value on every prefix (ltlmon's
    # finish() on G(...) is H(...) at the last position)
    rng = random.Random(pattern)
    m = ltlmon.monitor(ours)
    for _ in range(5):
        events = random_events(("p1", "p2"), rng, 300)
        assert prefix_values(m, events) == reelay_values(reelay_monitor(pattern), events)


@needs_reelay
@pytest.mark.parametrize("f, pattern", [
    ("Y p", "not(pre(not({p})))"), ("O[0..2] p", "once[0:3]({p})"), ("H[1..2] p", "historically[0:2]({p})"),
    ("p S q", "not((not({p})) since (not({q})))"), ("O p", "historically({p})"),
])
def test_the_reelay_comparison_has_teeth(f, pattern):
    with pytest.raises(pytest.fail.Exception, match="differ at position"):
        compare_with_reelay(parse(f), pattern, ("p", "q"), random.Random(0), runs=4, length=40)


@needs_reelay
def test_reelay_parse_errors_are_caught():
    with pytest.raises(pytest.fail.Exception, match="could not parse"):
        reelay_monitor("{p} xor {q}")   # reelay would monitor {p} alone


@needs_reelay
def test_condensing_monitor_reports_the_same_changes():
    # reelay's default (condense=True) reports only changes of the value: replay them
    reelay = _reelay()
    f = parse("H(p -> O[0..3] q)")
    rng = random.Random(5)
    events = random_events(("p", "q"), rng, 200)
    m = reelay.discrete_timed_monitor(pattern="historically(({p}) -> (once[0:3]({q})))")
    value, replayed = None, []
    for e in events:
        out = m.update(e)
        if out:
            value = out["value"]
        replayed.append(value)
    assert replayed == prefix_values(ltlmon.monitor(at_last_position(f)), events)
