"""End-of-episode verdicts: finite-trace LTL (LTLf) in monitors, banks, cost models and specs."""

import random
from itertools import product

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from conftest import DATA
from machines import distinguishable
from ltlmon.logic import formula as fm
from ltlmon import parse
from ltlmon.runtime.costs import CostModel, Rule, VectorCostModel
from ltlmon.algorithms.monitor import Verdict, monitor_automaton
from ltlmon.runtime.monitor import EmptyTraceError, Monitor, MonitorBank, NoFiniteOutputError
from ltlmon.logic.semantics import holds_finite
from ltlmon.runtime.spec import SpecError, parse_spec
from strategies import ATOM_POOL, formula_with_atoms, formulas, letters

V, S, U = Verdict.VIOLATED, Verdict.SATISFIED, Verdict.UNDECIDED


def finish_after_each_prefix(f, trace):
    m = Monitor(f, allow_unknown=True)
    out = []
    for x in trace:
        m.step(x)
        out.append(m.finish())
    return out


# -- the reference evaluator ---------------------------------------------------------
@pytest.mark.parametrize("formula, trace, expected", [
    ("X a", [{"a"}], False),                  # strong next: no next position
    ("X a", [set(), {"a"}], True),
    ("!X !a", [set()], True),                 # weak next holds at the last position
    ("!X !a", [set(), set()], False),
    ("X true", [set()], False),
    ("!X true", [set()], True),               # "this is the last position"
    ("F a", [set(), set()], False),
    ("F a", [set(), {"a"}], True),
    ("G a", [{"a"}, {"a"}], True),
    ("G a", [{"a"}, set()], False),
    ("a U b", [{"a"}, {"a"}], False),         # b must occur
    ("a U b", [{"a"}, {"b"}], True),
    ("a W b", [{"a"}, {"a"}], True),
    ("a R b", [{"b"}, {"b"}], True),          # b to the end of the trace
    ("a R b", [{"b"}, set()], False),
    ("a R b", [{"a", "b"}, set()], True),
    ("a M b", [{"b"}, {"b"}], False),         # a must occur
    ("a M b", [{"b"}, {"a", "b"}], True),
    ("G F a", [set(), {"a"}], True),          # the last position counts
    ("G F a", [{"a"}, set()], False),
    ("F G a", [set(), {"a"}], True),
    ("a xor b", [{"a"}], True),
    ("a <-> b", [{"a"}], False),
    ("a -> X b", [set()], True),
    ("true", [set()], True),
    ("false", [set()], False),
])
def test_hand_checked_finite_semantics(formula, trace, expected):
    assert holds_finite(formula, trace) is expected
    assert finish_after_each_prefix(formula, trace)[-1] is (S if expected else V)


def test_empty_trace_has_no_ltlf_verdict():
    with pytest.raises(ValueError, match="non-empty"):
        holds_finite("G a", [])
    m = Monitor("G !a")
    with pytest.raises(EmptyTraceError, match="empty trace"):
        m.finish()
    m.step(set())
    assert m.finish() is S
    m.reset()
    with pytest.raises(EmptyTraceError):
        m.finish()


def test_finish_changes_nothing():
    m = Monitor("(!blue U green) & F yellow")
    m.run([set(), {"green"}])
    before = (m.state, m.verdict)
    assert m.finish() is V and m.finish() is V
    assert (m.state, m.verdict) == before
    assert m.step({"yellow"}) is S and m.finish() is S


def test_ltl3_only_machines_have_no_finite_output():
    machine = monitor_automaton("F goal")
    assert machine.finite is None
    m = Monitor(machine)
    m.step(set())
    with pytest.raises(NoFiniteOutputError, match="finite=True"):
        m.finish()
    with pytest.raises(NoFiniteOutputError):
        MonitorBank([machine, "G a"]).finish()


@settings(max_examples=40)
@given(st.lists(letters(("p0",)), min_size=1, max_size=8), st.integers(0, 3), st.integers(0, 3))
def test_bounded_operators_are_strong_nested_next(trace, i, span):
    j = i + span
    n = len(trace)
    has = [("p0" in x) for x in trace]
    assert holds_finite(f"X[{i}] p0", trace) == (i < n and has[i])
    assert holds_finite(f"F[{i}..{j}] p0", trace) == any(has[k] for k in range(i, min(j, n - 1) + 1))
    # G[i..j] needs every position up to j to exist; the weak reading is !F[i..j] !p0
    assert holds_finite(f"G[{i}..{j}] p0", trace) == (j < n and all(has[i:j + 1]))
    assert holds_finite(f"!F[{i}..{j}] !p0", trace) == all(has[i:j + 1])
    for text in (f"X[{i}] p0", f"F[{i}..{j}] p0", f"G[{i}..{j}] p0", f"!F[{i}..{j}] !p0"):
        assert finish_after_each_prefix(text, trace)[-1] is (S if holds_finite(text, trace) else V)


# -- Monitor.finish against the reference ----------------------------------------------
BOUNDED = ("X[{}] ({})", "F[{}..{}] ({})", "G[{}..{}] ({})", "F[{}..] ({})", "G[{}..] ({})")


@st.composite
def formulas_with_bounds(draw):
    """A random formula, possibly under a bounded operator, with random formulas inside."""
    f = draw(formula_with_atoms(max_size=10))
    for _ in range(draw(st.integers(0, 2))):
        shape = draw(st.sampled_from(BOUNDED))
        i, span = draw(st.integers(0, 3)), draw(st.integers(0, 3))
        g = draw(formulas(ATOM_POOL[:2], max_size=5))
        inner = f"({f}) {draw(st.sampled_from(['&', '|', 'U', 'R']))} ({g})"
        bounds = (i,) if shape.count("{}") == 2 else (i, i + span)
        f = parse(shape.format(*bounds, inner) if draw(st.booleans()) else shape.format(*bounds, f))
    return f


@settings(max_examples=150)
@given(formula_with_atoms(max_size=15), st.lists(letters(), min_size=1, max_size=7))
def test_finish_matches_finite_semantics(f, trace):
    got = finish_after_each_prefix(f, trace)
    assert got == [S if holds_finite(f, trace[:i + 1]) else V for i in range(len(trace))]


@settings(max_examples=100)
@given(formulas_with_bounds(), st.lists(letters(), min_size=1, max_size=8))
def test_finish_matches_finite_semantics_with_bounded_operators(f, trace):
    got = finish_after_each_prefix(f, trace)
    assert got == [S if holds_finite(f, trace[:i + 1]) else V for i in range(len(trace))], str(f)


# -- the combined machine ----------------------------------------------------------------
def outputs(m, q):
    return m.verdicts[q], m.finite[q]


@settings(max_examples=80)
@given(formula_with_atoms(max_size=12))
def test_combined_machine_is_minimal_for_the_pair_output(f):
    m = monitor_automaton(f, finite=True)
    n = m.num_states()
    for p in range(n):
        for q in range(p + 1, n):
            assert distinguishable(m, p, q, outputs)
    # State 0's LTLf output is free when no non-empty trace returns to it (the
    # empty trace has no verdict): the other value must not allow a smaller machine.
    if all(t != 0 for row in m.delta for _, t in row):
        flipped = lambda m, q: (m.verdicts[q], m.finite[q] != (q == 0))  # noqa: E731
        assert all(distinguishable(m, 0, q, flipped) for q in range(1, n))


@settings(max_examples=60)
@given(formula_with_atoms(max_size=12), st.lists(st.integers(0, 15), max_size=10))
def test_combined_machine_keeps_the_ltl3_verdicts(f, word):
    plain, both = monitor_automaton(f), monitor_automaton(f, finite=True)
    word = [x % plain.alphabet.num_letters for x in word]
    assert plain.finite is None and both.run(word) == plain.run(word)
    assert both.num_states() >= plain.num_states()
    # what pure LTL3 users see (sizes, HOA) is the LTL3 machine
    reduced = both.ltl3()
    assert reduced.finite is None and reduced.num_states() == plain.num_states()
    assert reduced.run(word) == plain.run(word)
    assert both.to_hoa().count("State:") == plain.to_hoa().count("State:")


@pytest.mark.parametrize("text, ltl3, combined", [
    ("G !collision", 2, 2),
    ("F goal", 2, 2),
    ("(!blue U green) & F yellow", 5, 5),
    ("G(lane_change -> X G[0..9] !lane_change)", 12, 12),
    ("G F a", 1, 2),           # LTL3 never decides; LTLf: was a the last letter?
    ("G(a -> F b)", 1, 2),     # LTLf: is a request pending?
    ("!X true", 1, 3),         # LTL3 violated at once; LTLf: exactly one letter read?
])
def test_state_counts(text, ltl3, combined):
    assert monitor_automaton(text).num_states() == ltl3
    assert monitor_automaton(text, finite=True).num_states() == combined
    assert Monitor(text).num_states == combined


# -- MonitorBank ---------------------------------------------------------------------------
BANK_RULES = ["G !collision", "(!blue U green) & F yellow", "G(intersection -> F green)", "F goal",
              "X X blue"]


@settings(max_examples=30)
@given(st.lists(st.tuples(st.integers(0, 63), st.integers(0, 63), st.integers(0, 3)),
                min_size=1, max_size=20))
def test_bank_finish_matches_single_monitors(steps):
    envs = 2
    bank = MonitorBank(BANK_RULES, num_envs=envs)
    singles = [[Monitor(r, allow_unknown=True) for r in BANK_RULES] for _ in range(envs)]
    for x0, x1, action in steps:
        batch = np.array([x0, x1])
        bank.step(batch)
        for e in range(envs):
            names = {a for i, a in enumerate(bank.atoms) if batch[e] >> i & 1}
            for mon in singles[e]:
                mon.step(names)
        mask = np.array([action & 1, action & 2], dtype=bool)
        codes = bank.finish(mask)
        assert codes.dtype == np.int8
        for e in range(envs):
            expected = [{S: 1, V: 2}[m.finish()] if mask[e] else 0 for m in singles[e]]
            assert codes[e].tolist() == expected
        assert (bank.finish() > 0).all()
        if action == 3:  # end both episodes
            bank.reset(np.array([True, False]))
            for m in singles[0]:
                m.reset()
            with pytest.raises(EmptyTraceError, match=r"\(0, 0\)"):
                bank.finish()
            assert bank.finish(np.array([False, True]))[0].tolist() == [0] * len(BANK_RULES)
            bank.step(np.zeros(envs, dtype=np.int64))
            for e in range(envs):
                for m in singles[e]:
                    m.step(set())


def test_bank_restart_empties_the_trace():
    bank = MonitorBank(["G !a", "F a"], num_envs=2)
    bank.step(np.array([1, 0]))
    assert bank.finish().tolist() == [[2, 1], [1, 2]]
    bank.restart(np.array([[True, False], [False, False]]))
    with pytest.raises(EmptyTraceError, match=r"\(0, 0\)"):
        bank.finish()
    assert bank.finish(np.array([False, True])).tolist() == [[0, 0], [1, 2]]


# -- costs at the end of an episode -----------------------------------------------------
def test_rule_at_end_validation_and_machines():
    with pytest.raises(ValueError, match="at_end must be one of"):
        Rule("r", "F a", at_end="always")
    assert Rule("r", "G F a").monitor().num_states() == 1   # "ignore": the LTL3 machine, as before
    assert Rule("r", "G F a", at_end="charge").monitor().num_states() == 2
    model = CostModel([Rule("r", "G F a"), Rule("s", "G F a", at_end="charge")])
    assert model.num_states == {"r": 1, "s": 2}


def test_end_costs_step_by_step():
    rules = [
        Rule("reach", "F goal", weight=2.0, at_end="charge"),
        Rule("respond", "G(ask -> X reply)", weight=0.5, at_end="charge"),
        Rule("reach-ignored", "F goal", weight=7.0),
        Rule("safe", "G !hit", weight=1.0, at_end="charge"),
        Rule("safe-stay", "G !hit", weight=3.0, on_violation="stay", at_end="charge"),
    ]
    model = CostModel(rules)
    with pytest.raises(EmptyTraceError, match="'reach': finish\\(\\) before any step"):
        model.finish()
    model.step({"ask"})
    end = model.finish()
    # goal never reached; the request at the last step has no reply (strong next)
    assert end.costs == {"reach": 2.0, "respond": 0.5, "reach-ignored": 0.0, "safe": 0.0, "safe-stay": 0.0}
    assert end.total == 2.5 and end.violations == ("reach", "respond")
    assert end.verdicts == {"reach": V, "respond": V, "safe": S, "safe-stay": S}  # "ignore" rules: no LTLf
    assert model.finish() == end  # finish changes nothing
    model.step({"reply", "goal", "hit"})  # hit: charged now, so not again at the end
    end = model.finish()
    assert end.total == 0.0 and end.violations == ()
    # "safe" restarted on the last step: its trace since the restart is empty, no verdict
    assert "safe" not in end.verdicts and end.verdicts["safe-stay"] is V
    model.step(set())
    assert model.finish().verdicts["safe"] is S and model.finish().total == 0.0
    model.reset()
    model.step({"hit"})
    model.step(set())
    assert model.finish().total == 2.0  # only "reach": the hit was charged during the episode


def test_reset_rule_violated_then_restarted_costs_nothing_at_the_end():
    model = CostModel([Rule("zones", "!blue U green", at_end="charge")])
    assert model.step({"blue"}).total == 1.0       # violated, monitor restarted
    model.step(set())                             # the trace since the restart violates too...
    end = model.finish()
    assert end.verdicts["zones"] is V and end.total == 0.0  # ...but the episode was charged already
    model.reset()
    model.step(set())
    assert model.finish().total == 1.0


def test_snapshot_keeps_the_charged_flags():
    model = CostModel([Rule("reach", "!wall U goal", at_end="charge")])
    model.step({"wall"})
    saved = model.snapshot()
    twin = CostModel(model.rules)
    assert twin.step(set()).total == 0.0 and twin.finish().total == 1.0
    twin.restore(saved)
    assert twin.finish().total == 0.0 and twin.snapshot() == saved


EPISODE_RULES = [Rule("safe", "G !hit", weight=2.0, at_end="charge"),
                 Rule("once", "G !hit", on_violation="stay", at_end="charge"),
                 Rule("zones", "!blue U green", weight=0.5, at_end="charge"),
                 Rule("goal", "F goal", pending=0.1, at_end="charge"),
                 Rule("next", "G(blue -> X green)", weight=0.25, at_end="charge"),
                 Rule("plain", "F goal")]


@settings(max_examples=40)
@given(st.lists(st.tuples(st.frozensets(st.sampled_from(["hit", "goal", "blue", "green"])), st.booleans(),
                          st.booleans()), min_size=1, max_size=25))
def test_vector_and_single_end_costs_agree(episode):
    single = CostModel(EPISODE_RULES)
    other = CostModel(EPISODE_RULES)  # env 1 runs the trace with one extra empty letter first
    vec = VectorCostModel(EPISODE_RULES, num_envs=2)
    other.step(set())
    vec.step(vec.encode([set(), set()]))
    vec.reset(np.array([True, False]))
    for letter, ends, both in episode:
        single.step(letter)
        other.step(letter)
        vec.step(vec.encode([letter, letter]))
        if ends:
            mask = np.array([True, both])
            costs, charged, verdicts = vec.finish(mask)
            for e, model in enumerate((single, other)):
                if not mask[e]:
                    assert not costs[e].any() and not verdicts[e].any()
                    continue
                end = model.finish()
                assert costs[e].tolist() == pytest.approx([end.costs[r.name] for r in EPISODE_RULES])
                assert [r.name in end.violations for r in EPISODE_RULES] == charged[e].tolist()
                assert verdicts[e].tolist() == [{S: 1, V: 2}.get(end.verdicts.get(r.name), 0)
                                                for r in EPISODE_RULES]
            single.reset()
            vec.reset(np.array([True, False]))
            with pytest.raises(EmptyTraceError, match=r"envs \[0\]"):
                vec.finish()


def test_end_cost_is_charged_exactly_when_ltlf_violated_and_nothing_charged():
    texts = ["G(p0 -> X p1)", "p0 U p1", "F p0 & G !p1", "X X p0"]
    rules = [Rule(f"r{i}", text, at_end="charge", on_violation=policy)
             for i, (text, policy) in enumerate(product(texts, ["reset", "stay"]))]
    model = CostModel(rules)
    rng = random.Random(5)
    for _ in range(60):
        model.reset()
        trace = [frozenset(a for a in ("p0", "p1") if rng.random() < 0.5) for _ in range(rng.randint(1, 5))]
        charged = set()
        for x in trace:
            charged.update(model.step(x).violations)
        end = model.finish()
        for r in rules:
            expect = r.name not in charged and not holds_finite(r.formula, trace)
            assert end.costs[r.name] == (1.0 if expect else 0.0), (r, trace)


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


# -- Spot as an external oracle -----------------------------------------------------------
spot = pytest.importorskip("spot", reason="Spot (pip install spottl) is the external oracle for these tests")

_SPOT = {fm.AND: " & ", fm.OR: " | ", fm.XOR: " xor ", fm.IMPLIES: " -> ", fm.EQUIV: " <-> ",
         fm.U_OP: " U ", fm.R_OP: " R ", fm.W_OP: " W ", fm.M_OP: " M "}


def spot_ltlf(f):
    """Spot's LTLf syntax: Spot's X is the weak next there, X[!] the strong one (ours)."""
    if f.op in (fm.TRUE_OP, fm.FALSE_OP, fm.AP):
        return {fm.TRUE_OP: "1", fm.FALSE_OP: "0"}.get(f.op) or str(f)
    if f.op in (fm.NOT, fm.F_OP, fm.G_OP, fm.X_OP):
        return f"{'X[!]' if f.op == fm.X_OP else f.op}({spot_ltlf(f.children[0])})"
    return "(" + _SPOT[f.op].join(f"({spot_ltlf(c)})" for c in f.children) + ")"


LITERATURE = [line.strip() for line in (DATA / "literature.ltl").read_text().splitlines() if line.strip()]
ORACLE = [str(f) for f in spot.randltl(3, 120, seed=2027, tree_size=(1, 15), simplify=0)]
ORACLE += LITERATURE[::6]
ORACLE += ["F[1..3] a", "G[0..2] a", "X[2] a", "!F[0..2] !a", "G(a -> X G[0..2] !a)",
           "G((a & X !a) -> X F[0..3] a)", "!X !a", "!X true", "G(a -> F[2..] b)"]


@pytest.mark.parametrize("text", ORACLE)
def test_finish_matches_spot_from_ltlf(text):
    f = parse(text)
    aut = spot.translate(spot.from_ltlf(spot_ltlf(f), "alive"))
    atoms = f.atoms()
    dead = " & ".join(["!alive"] + [f"!{spot.formula.ap(a)}" for a in atoms])
    rng = random.Random(text)
    m = Monitor(f)
    for _ in range(6):
        m.reset()
        trace = []
        for _ in range(rng.randint(1, 6)):
            letter = frozenset(a for a in atoms if rng.random() < 0.5)
            trace.append(letter)
            m.step(letter)
            word = "; ".join(" & ".join(["alive"] + [str(spot.formula.ap(a)) if a in x else
                                                       f"!{spot.formula.ap(a)}" for a in atoms])
                             for x in trace) + f"; cycle{{{dead}}}"
            theirs = aut.intersects(spot.parse_word(word, aut.get_dict()).as_automaton())
            assert (m.finish() is S) == theirs == holds_finite(f, trace), (text, trace)
