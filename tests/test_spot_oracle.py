"""Spot (PyPI package ``spottl``) as an external oracle.  Test-time only:
ltlmon itself never imports Spot."""

import pytest

from conftest import DATA
from ltlmon import parse, translate

spot = pytest.importorskip("spot", reason="Spot (pip install spottl) is the external oracle for these tests")

LITERATURE = [line.strip() for line in (DATA / "literature.ltl").read_text().splitlines() if line.strip()]
# Spot's random formulas (its default priorities use every operator), tree size up
# to 15, unsimplified, fixed seeds for reproducibility.
RANDOM = [str(f) for f in spot.randltl(4, 300, seed=2026, tree_size=(1, 15), simplify=0)]
RANDOM += [str(f) for f in spot.randltl(2, 100, seed=7, tree_size=(5, 15), simplify=0)]


def spot_print(text: str) -> str:
    return str(spot.formula(text))


@pytest.mark.parametrize("text", LITERATURE + RANDOM)
def test_our_parse_agrees_with_spot(text):
    ours = parse(text)
    assert spot_print(str(ours)) == spot_print(text), f"{text!r} parsed by ltlmon as {ours}"


def check_equivalent(text: str, kind: str) -> None:
    aut = translate(text, kind)
    theirs = spot.automaton(aut.to_hoa())
    formula = spot.formula(text)
    if not spot.are_equivalent(theirs, formula):
        reference = spot.translate(formula)
        word = theirs.exclusive_word(reference)
        pytest.fail(f"{kind} automaton for {text!r} is wrong: Spot's counterexample word is {word}")
    # The HOA header must tell the truth about the acceptance style (with the
    # trivial acceptance "t" Spot calls every automaton state-based).
    if aut.num_sets:
        assert bool(theirs.prop_state_acc()) == aut.state_based
    if kind == "buchi":
        assert theirs.is_sba()
    if kind != "tgba":
        assert aut.num_sets == 1


@pytest.mark.parametrize("kind", ["buchi", "tba", "tgba"])
@pytest.mark.parametrize("text", LITERATURE)
def test_literature_automata_are_equivalent_to_spot(text, kind):
    check_equivalent(text, kind)


@pytest.mark.parametrize("kind", ["buchi", "tba", "tgba"])
@pytest.mark.parametrize("text", RANDOM)
def test_random_automata_are_equivalent_to_spot(text, kind):
    check_equivalent(text, kind)


@pytest.mark.parametrize("text", LITERATURE[::8])
def test_spot_agrees_on_determinism_claims(text):
    aut = translate(text)
    theirs = spot.automaton(aut.to_hoa())
    assert bool(spot.is_deterministic(theirs)) == aut.is_deterministic()


# Our printer parenthesises every nested binary operator, so precedence is
# only exercised by text written without parentheses.
PRECEDENCE = ["a | b xor c", "a xor b | c", "a xor b & c", "a & b xor c", "a -> b | c xor d & e U f",
              "a U b -> c", "!a & b | c", "a xor b xor c", "a <-> b xor c", "F a U b & c", "a U b W c R d M e",
              "X a xor G b | F c", "a -> b <-> c -> d", "a & b U c | d", "G a | b & X c -> F d xor e"]


@pytest.mark.parametrize("text", PRECEDENCE)
def test_precedence_agrees_with_spot(text):
    assert spot_print(str(parse(text))) == spot_print(text)


def _genltl_cases():
    import spot.gen as gen

    cases = []
    for code in range(gen.LTL_BEGIN, gen.LTL_END):
        name, length = gen.ltl_pattern_name(code), gen.ltl_pattern_max(code)
        ns = range(1, length + 1, 4) if length else range(1, 3)    # list families: every 4th formula
        for n in ns:
            text = str(gen.ltl_pattern(code, *((n,) * gen.ltl_pattern_argc(code))))
            if len(text) < 400:
                cases.append(pytest.param(text, id=f"{name}-{n}"))
    return cases


@pytest.mark.parametrize("kind", ["buchi", "tba", "tgba"])
@pytest.mark.parametrize("text", _genltl_cases())
def test_genltl_families_are_equivalent_to_spot(text, kind):
    """Every LTL pattern of Spot's genltl (the scaling benchmark's families), small n."""
    check_equivalent(text, kind)


# GF φ for random syntactic guarantees φ: the deterministic constructions of pipeline's
# _gf_guarantee_dba, each checked on its own (not only where the pipeline keeps it)
GF_GUARANTEES = [f"GF({f})" for f in spot.randltl(3, 4000, seed=38, tree_size=(3, 12), simplify=0,
                                                     output="ltl")
                 if f.is_syntactic_guarantee() and not f.is_boolean()][:120]


@pytest.mark.parametrize("text", GF_GUARANTEES + ["GF(a <-> X X a)", "GF(a & F b)", "GF((a U b) & X(c U a))"])
def test_the_gf_guarantee_automata_are_equivalent_to_spot(text):
    from ltlmon.algorithms.attempts import ordered_attempts_dba
    from ltlmon.algorithms.pipeline import simplified
    from ltlmon.automata.guards import Alphabet

    f = parse(text)
    alphabet = Alphabet(f.atoms())
    g = simplified(f, alphabet)
    inner = g.children[0].children[0] if g.op == "G" and g.children[0].op == "F" else None
    kept = ordered_attempts_dba(simplified(inner, alphabet), alphabet, 512) if inner is not None else None
    if kept is not None:
        assert kept.is_deterministic()
        assert spot.are_equivalent(spot.automaton(kept.to_hoa()), spot.formula(text)), text
    check_equivalent(text, "tgba")
