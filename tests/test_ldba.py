"""Limit-deterministic Büchi automata."""

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from conftest import DATA, LITERATURE
from ltlmon import translate
from ltlmon.algorithms.ldba import deterministic_states, is_semi_deterministic, semi_determinize
from ltlmon.logic.semantics import holds
from strategies import formula_with_atoms, lassos

# Its transition-based Büchi automaton is not semi-deterministic.
NOT_SEMI = "G(p0 -> F(p1 & X F p2))"


@pytest.mark.parametrize("jumps", ["letter", "epsilon"])
@settings(max_examples=200)
@given(f=formula_with_atoms(), words=st.lists(lassos(), min_size=8, max_size=8))
def test_ldba_accepts_exactly_the_satisfying_lassos(jumps, f, words):
    aut = translate(f, "ldba", jumps=jumps)
    assert is_semi_deterministic(aut)
    for prefix, loop in words:
        assert aut.accepts(prefix, loop) == holds(f, prefix, loop), (str(f), prefix, loop)


@pytest.mark.parametrize("jumps", ["letter", "epsilon"])
def test_construction_on_a_non_semi_deterministic_automaton(jumps):
    tba = translate(NOT_SEMI, "tba")
    assert not is_semi_deterministic(tba)
    ldba = semi_determinize(tba, jumps=jumps)
    assert ldba.jumps == jumps and is_semi_deterministic(ldba)
    det = ldba.deterministic_part
    assert det and det == frozenset(deterministic_states(ldba)) | det
    for q in ldba.states():
        if q not in det:
            assert all(e.marks == 0 for e in ldba.edges[q])  # acceptance only in the deterministic part
        else:
            assert all(e.dst in det for e in ldba.edges[q])   # the deterministic part is closed
    if jumps == "epsilon":
        assert any(ldba.epsilon)
        # the initial part is deterministic: all nondeterminism is in the ε-jumps
        for q in ldba.states():
            seen = ldba.alphabet.empty
            for e in ldba.edges[q]:
                assert not seen & e.guard
                seen |= e.guard
        assert all(t in det for eps in ldba.epsilon for t in eps)
        assert not ldba.is_deterministic()
    else:
        assert ldba.epsilon is None


def test_semi_deterministic_automata_are_kept():
    tba = translate("FG a | GF b", "tba")
    assert is_semi_deterministic(tba)
    ldba = semi_determinize(tba, jumps="epsilon")
    assert ldba.num_states() == tba.num_states() and ldba.edges == tba.edges and ldba.epsilon is None


def test_epsilon_jumps_in_hoa_use_a_reserved_atom():
    hoa = translate(NOT_SEMI, "ldba", jumps="epsilon").to_hoa()
    assert 'AP: 4 "p0" "p1" "p2" "__epsilon__"' in hoa
    assert "semi-deterministic" in hoa
    assert "[3] " in hoa and "&!3]" in hoa


def test_bad_jump_style_and_input():
    with pytest.raises(ValueError, match="unknown jump style"):
        translate("GF a", "ldba", jumps="teleport")
    with pytest.raises(ValueError, match="transition-based"):
        semi_determinize(translate("GF a & GF b", "buchi"))


@pytest.mark.parametrize("jumps", ["letter", "epsilon"])
def test_generalised_input_is_degeneralised_by_the_breakpoints(jumps):
    tgba = translate("G(p0 -> F(p1 & XFp2)) & GF p3", "tgba")
    assert tgba.num_sets >= 2
    ldba = semi_determinize(tgba, jumps=jumps)
    assert ldba.num_sets == 1 and is_semi_deterministic(ldba)
    accepted = ([], [{"p0", "p3"}, {"p1"}, {"p2"}])
    rejected = [([], [{"p0"}, {"p1"}, {"p2"}]), ([], [{"p0", "p3"}, {"p1"}]), ([{"p3"}], [{"p0"}, {"p2"}])]
    assert ldba.accepts(*accepted) and tgba.accepts(*accepted)
    for word in rejected:
        assert not ldba.accepts(*word) and not tgba.accepts(*word)


spot = pytest.importorskip("spot", reason="Spot (pip install spottl) is the external oracle for these tests")

RANDOM = [str(f) for f in spot.randltl(3, 150, seed=5, tree_size=(3, 15), simplify=0)]


@pytest.mark.parametrize("text", LITERATURE + RANDOM)
def test_spot_confirms_semi_determinism_and_equivalence(text):
    aut = translate(text, "ldba")
    theirs = spot.automaton(aut.to_hoa())
    assert spot.is_semi_deterministic(theirs), text
    if not spot.are_equivalent(theirs, spot.formula(text)):
        word = theirs.exclusive_word(spot.translate(text))
        pytest.fail(f"LDBA for {text!r} is wrong: Spot's counterexample word is {word}")


@pytest.mark.parametrize("text", LITERATURE[::4])
def test_spot_reads_epsilon_hoa_and_jumps_are_the_only_nondeterminism(text):
    aut = translate(text, "ldba", jumps="epsilon")
    theirs = spot.automaton(aut.to_hoa())
    assert theirs.num_states() == aut.num_states()
    # Once ε is a letter of its own, an ε-LDBA whose initial part was built
    # by the subset construction is deterministic apart from the jumps.
    if aut.epsilon is not None:
        assert spot.is_semi_deterministic(theirs)


def without_jumps(aut):
    """The same language without ε: each jump q -> t becomes copies of t's edges
    leaving q (a jump target has no jumps of its own)."""
    from ltlmon.automata.automaton import Automaton, Edge
    if aut.epsilon is None:
        return aut
    edges = []
    for q, out in enumerate(aut.edges):
        row = list(out)
        for t in aut.epsilon[q]:
            assert not aut.epsilon[t]
            row += [Edge(e.dst, e.guard, e.marks) for e in aut.edges[t]]
        edges.append(row)
    return Automaton(aut.alphabet, edges, initial=aut.initial, num_sets=aut.num_sets)


def is_valid_epsilon_ldba(aut):
    """Jump targets and accepting SCCs lie in the deterministic part, which is
    closed, deterministic and jump-free; the initial part is deterministic on
    letters and carries no acceptance."""
    det = aut.deterministic_part
    if aut.epsilon is None:
        return False
    targets = {t for eps in aut.epsilon for t in eps}
    if not targets <= det or not frozenset(deterministic_states(aut)) <= det:
        return False
    for q in aut.states():
        seen = aut.alphabet.empty
        for e in aut.edges[q]:
            if seen & e.guard or (q in det and e.dst not in det) or (q not in det and e.marks):
                return False
            seen |= e.guard
        if q in det and aut.epsilon[q]:
            return False
    return True


def _rows(path):
    import csv
    with open(path) as fh:
        return [r["formula"] for r in csv.DictReader(fh)]


BENCHMARK = _rows(DATA.parent.parent / "benchmarks" / "data" / "ldba-non-sd.csv")


@pytest.mark.parametrize("jumps", ["letter", "epsilon"])
@pytest.mark.parametrize("text", BENCHMARK + LITERATURE[1::3])
def test_spot_confirms_ldba_of_non_semi_deterministic_formulas(text, jumps):
    aut = translate(text, "ldba", jumps=jumps)
    assert is_semi_deterministic(aut), text
    if aut.epsilon is not None:
        assert is_valid_epsilon_ldba(aut), text
    theirs = spot.automaton(without_jumps(aut).to_hoa())
    if aut.epsilon is None:
        assert spot.is_semi_deterministic(theirs), text
    if not spot.are_equivalent(theirs, spot.formula(text)):
        word = theirs.exclusive_word(spot.translate(text))
        pytest.fail(f"{jumps} LDBA for {text!r} is wrong: Spot's counterexample word is {word}")


def test_epsilon_ldba_is_reduced_by_simulation():
    # Built: 16 states (subsets {0}, {1,2}, {2}, {0,1,2}, {0,2}, {2,3} and ten
    # breakpoint states); simulation with the jumps on a letter of their own
    # merges some of them, and the initial part stays deterministic.
    aut = translate(NOT_SEMI, "ldba", jumps="epsilon")
    assert aut.num_states() < 16
    assert is_valid_epsilon_ldba(aut)


@pytest.mark.parametrize("jumps", ["letter", "epsilon"])
def test_jumps_along_accepting_edges_only(jumps):
    from ltlmon.algorithms.ldba import _Builder
    tba = translate(NOT_SEMI, "tba")
    every = _Builder(tba, jumps, marked_jumps=False).build()
    accepting = _Builder(tba, jumps, marked_jumps=True).build()
    assert accepting.num_edges() + sum(map(len, accepting.epsilon or [])) < \
        every.num_edges() + sum(map(len, every.epsilon or []))
    for prefix, loop in [([], [{"p0"}, {"p1"}, {"p2"}]), ([{"p0"}], [{"p1"}, set()]), ([], [{"p0", "p1"}, {"p2"}]),
                         ([{"p0"}, {"p1"}], [{"p2"}, {"p0"}]), ([], [set()]), ([{"p0"}], [{"p2"}])]:
        assert accepting.accepts(prefix, loop) == every.accepts(prefix, loop) == tba.accepts(prefix, loop)


@pytest.mark.parametrize("marked", [False, True])
@pytest.mark.parametrize("jumps", ["letter", "epsilon"])
@pytest.mark.parametrize("text", BENCHMARK)
def test_spot_confirms_each_jump_variant(text, jumps, marked):
    # translate keeps the smaller of the two variants: check each one.
    from ltlmon.algorithms.ldba import _Builder, _reduced
    # The generalised TGBAs are semi-determinised too (breakpoints with levels).
    from ltlmon.algorithms.pipeline import _candidates
    from ltlmon.logic.parser import as_formula
    inputs = [translate(text, "tba")] + [a for a in _candidates(as_formula(text), "tgba")[0] if a.num_sets > 1]
    for tgba in inputs:
        built = _Builder(tgba, jumps, marked_jumps=marked).build()
        for aut in (built, _reduced(built, jumps)):
            assert aut.num_sets == 1 and is_semi_deterministic(aut), text
            if aut.epsilon is not None:
                assert is_valid_epsilon_ldba(aut), text
            theirs = spot.automaton(without_jumps(aut).to_hoa())
            # L(LDBA) ⊆ L(f) is cheap; the converse complements the LDBA,
            # which takes Spot seconds beyond some 60 states (the raw
            # construction on 3-set TGBAs): there it is left to the reduced one.
            assert not theirs.intersects(spot.translate(spot.formula_Not(spot.formula(text)))), (text, jumps)
            if aut.num_states() <= 60:
                assert not spot.complement(theirs).intersects(spot.translate(text)), (text, jumps, marked)


def test_breakpoint_states_drop_simulated_states():
    # Breakpoint states keep only the states that nothing else in them
    # simulates (with at least their R status): fewer are reachable.  The
    # language is the same (Spot checks every benchmark formula above; here
    # lasso words).
    from ltlmon.algorithms.ldba import _Builder
    from ltlmon.logic.parser import as_formula
    text = "G((p0 & Fp1) -> (((p2 & X(!p1 U p3)) -> X(!p1 U (p3 & Fp4))) U p1))"
    tba = translate(text, "tba")
    full = _Builder(tba, "letter", prune_simulated=False).build()
    pruned = _Builder(tba, "letter", prune_simulated=True).build()
    assert pruned.num_states() < full.num_states()
    assert is_semi_deterministic(pruned)
    words = [([], [{"p0", "p1"}]), ([{"p0"}], [{"p2"}, {"p3"}, {"p1"}]), ([{"p0", "p2"}], [{"p1", "p3", "p4"}]),
             ([{"p0", "p2"}, {"p1"}], [{"p3"}, set()]), ([{"p0", "p2", "p1"}], [{"p3"}]), ([], [{"p0"}, {"p1"}])]
    for prefix, loop in words:
        assert pruned.accepts(prefix, loop) == full.accepts(prefix, loop) == holds(as_formula(text), prefix, loop)
