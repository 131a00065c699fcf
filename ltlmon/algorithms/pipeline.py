"""The translation pipeline to ω-automata: formula → simplified NNF → TGBA → (Büchi, LDBA).

:func:`ltlmon.translate` is the front door; it sends ``type="monitor"`` to
:mod:`.monitor` (which itself starts from this pipeline's TGBAs) and every
other type here.
"""

from __future__ import annotations

from ..automata.automaton import Automaton, Edge, remembering_facts
from ..automata.guards import Alphabet
from ..errors import TooLarge, TranslationError
from ..logic import formula as fm
from ..logic.formula import Formula, Not
from ..logic.nnf import negate
from ..logic.parser import as_formula
from ..logic.simplify import simplify
from ..logic.syntactic import is_syntactic_guarantee, is_syntactic_obligation
from .attempts import ordered_attempts_dba
from .collector import collector_paused
from .containment import drop_nested_redundant_operands, drop_redundant_operands
from .degeneralize import degeneralize
from .ldba import semi_determinize_best
from .past import abstract_past, omega_product
from .product import intersection_is_empty
from .reduce import (SIMULATION_SMALL, backward_reduce, cleanup_acceptance, clear_transient_marks, merge_edges, prune,
                     same_automaton, scc_acceptance_sets, simulation_reduce, transient_marks_cleared)
from .tableau import tableau_tgba, tableau_variants
from .wdba import WeakDBA, obligation_by_shape, weak_dba

TYPES = ("buchi", "tba", "tgba", "ldba")


@collector_paused
def omega_automaton(formula: Formula | str, type: str = "buchi", jumps: str = "letter") -> Automaton:
    """The ω-automaton of ``formula`` of ``type`` (one of :data:`TYPES`), built by the
    pipeline of this module; :func:`ltlmon.algorithms.translate.translate` documents the
    types and ``jumps`` and adds ``type="monitor"``."""
    if type not in TYPES:
        raise ValueError(f"unknown automaton type {type!r}; expected one of {', '.join(TYPES)}")
    f = as_formula(formula)
    try:
        with remembering_facts():    # the reductions ask the same automata's SCCs again and again
            aut = _with_past(f, type, jumps) if f.has_past else _translate(f, type, jumps)
            # (the reductions keep marks on edges between SCCs, where they cost nothing)
            return aut if type == "ldba" else clear_transient_marks(aut)
    except RecursionError:
        raise TranslationError(f"formula nested too deeply to translate (size {f.size})") from None


def _with_past(f: Formula, type: str, jumps: str) -> Automaton:
    """A formula with past operators: its future part's automaton in product with
    the observer of its past subformulas (:mod:`.past`), then reduced as the
    pipeline reduces (an LDBA only pruned of unreachable states: the product's)."""
    abstraction = abstract_past(f)
    aut = omega_product(abstraction, _translate(abstraction.future, type, jumps, abstraction.extended))
    if type != "ldba":
        aut = merge_edges(prune(aut))
        aut = reduce_tgba(aut) if type == "tgba" else simulation_reduce(aut)
    aut.name = str(f)
    return aut


def _translate(f: Formula, type: str, jumps: str, alphabet: Alphabet | None = None) -> Automaton:
    if type == "ldba":
        # Any candidate that is already semi-deterministic is kept as it is;
        # the others are semi-determinised; the smallest result wins.
        # The TGBAs with several acceptance sets are semi-determinised too
        # (the breakpoint construction degeneralises them itself).
        # (only those smaller than every TBA: on the benchmark set the others
        # never gave the smallest LDBA).
        # (without backward simulation: its merges make the TGBAs less deterministic, and
        # on the literature set never gave a smaller LDBA: 647 -> 652 states)
        with transient_marks_cleared():
            tbas, tgbas = _candidates(f, "tba", every_variant=True, alphabet=alphabet,
                                      backward=False, any_wdba=True)  # more inputs, smaller LDBAs
            fewest = min(a.num_states() for a in tbas)
            inputs = tbas + [a for a in tgbas if a.num_sets > 1 and a.num_states() < fewest]
            candidates = [semi_determinize_best(_distinct(inputs), jumps=jumps)]
    else:
        candidates, _ = _candidates(f, type, alphabet=alphabet)
    result = _preferred(candidates)
    result.name = str(f)
    return result


def simplified(f: Formula, alphabet: Alphabet) -> Formula:
    """``f`` simplified (:func:`~ltlmon.logic.simplify.simplify`), less the operands that
    another one makes redundant, in the junctions below the top level, then at the top
    level (:mod:`.containment`)."""
    g = simplify(f)
    h = drop_redundant_operands(drop_nested_redundant_operands(g, alphabet), alphabet)
    return g if h is g else simplify(h)


def _distinct(automata: list[Automaton]) -> list[Automaton]:
    """The automata without repetitions (variants often build the same one)."""
    kept: list[Automaton] = []
    for a in automata:
        if not any(same_automaton(a, b) for b in kept):
            kept.append(a)
    return kept


def _candidates(f: Formula, type: str, every_variant: bool = False, alphabet: Alphabet | None = None,
                backward: bool = True, any_wdba: bool = False) -> tuple[list[Automaton], list[Automaton]]:
    """Correct automata of the requested type from the construction variants
    (the minimal WDBA, when there is one, first: preferred on ties), and the
    reduced TGBAs they came from.  ``every_variant``: reduce every degeneralised
    variant, not only those near the fewest states (:data:`DEGENERALIZED_RATIO`).
    ``alphabet``: the atoms of the automata, a superset of ``f``'s (default ``f``'s).
    ``backward``: reduce the TGBAs and the degeneralised automata by backward simulation
    too (:func:`reduce_tgba`, :func:`reduce_degeneralized`).  ``any_wdba``: the WDBA is a
    candidate even with more states than the others (the LDBA's inputs: deterministic, it is
    an LDBA as it is, where the others are semi-determinised); otherwise it is not checked
    where it could not win."""
    alphabet = alphabet or Alphabet(f.atoms())
    g = simplified(f, alphabet)
    tgbas = _tgbas(g, alphabet, backward)
    if type == "tgba":
        candidates = list(tgbas) + _one_set_tgbas(tgbas, backward)
    else:
        # Degeneralisation variants: neither is always smaller either.
        # (either order of the acceptance sets for state-based output: 626 -> 619 states
        # on the literature set; for TBAs it saved 1 state of 587, not worth two more reductions)
        variants = ([dict(state_based=True, reverse=r) for r in (False, True)] if type == "buchi"
                    else [dict(state_based=False, carry=c) for c in (False, True)])
        # (with at most one acceptance set the variants are the same automaton: one is built)
        raws = [None if _is_reduced_tba(a, type)
                else _distinct([prune(degeneralize(a, **v)) for v in variants[:1 if a.num_sets <= 1 else 2]])
                for a in tgbas]
        fewest = min((d.num_states() for ds in raws if ds for d in ds), default=0)
        ratio = float("inf") if every_variant else DEGENERALIZED_RATIO
        candidates = []
        reduced: list[tuple[Automaton, Automaton]] = []   # the variants often build the same automaton
        for a, ds in zip(tgbas, raws):
            if ds is None:
                candidates.append(a)
                continue
            for d in ds:
                if d.num_states() > ratio * fewest:
                    continue
                done = next((r for raw, r in reduced if same_automaton(raw, d)), None)
                if done is None:
                    done = reduce_degeneralized(d, backward)
                    reduced.append((d, done))
                candidates.append(done)
    smallest = min(tgbas, key=_size)
    # For the translation the subset construction also stops at a multiple of
    # the TGBA's size: on the literature set no WDBA that was kept needed more
    # than 18x the TGBA's states in subsets, and 2^n subsets of an n-state
    # safety automaton (((p1 R p2) R ...) R p9) cost seconds for nothing.
    wdba = _checked_wdba(g, smallest, min(WDBA_LIMIT, WDBA_RATIO * smallest.num_states() + 64),
                         fewest=None if any_wdba else min(a.num_states() for a in candidates))
    if wdba is not None:
        candidates.insert(0, _wdba_as(wdba, type))
    # (the attempts' automaton is tried up to a multiple of the TGBA's size: gf-equiv-xn's
    # 2^n windows lose to the tableau's 2n + 1 states from n = 3 on, and cost 0.1 s at n = 7)
    dba = _gf_guarantee_dba(g, alphabet, min(WDBA_LIMIT, ATTEMPTS_RATIO * smallest.num_states() + 16))
    if dba is not None:     # preferred on ties, after the WDBA: it is deterministic
        candidates.insert(1 if wdba is not None else 0,
                          simulation_reduce(prune(degeneralize(dba))) if type == "buchi" else dba)
    return candidates, tgbas


def _one_set_tgbas(tgbas: list[Automaton], backward: bool) -> list[Automaton]:
    """TGBA candidates with one acceptance set: the reduced degeneralisation of each
    TGBA with several sets where degeneralising adds no state.  With one set the
    simulations compare more edges (a TBA is a TGBA): the literature's
    ``G(p0 -> (((p1 & X(!p2 U p3)) -> ...) U (p2 | G(...))))`` has 10 states with two
    sets, 8 with one (Spot 10).  (Where degeneralising adds states, their reduction
    was never smaller on the literature set.)"""
    out = []
    for a in tgbas:
        if a.num_sets > 1:
            try:
                d = degeneralize(a, state_based=False, carry=True, limit=a.num_states())
            except TooLarge:
                continue
            out.append(reduce_degeneralized(prune(d), backward))
    return out


# Only the degeneralised automata within this factor of the fewest states (before
# simulation) are reduced: on the literature set and 300 random formulas the others
# never gave a smaller Büchi automaton (1.0x lost a state on the random TBAs), and they
# were an eighth of the reductions (401 -> 349 on the random set).  The LDBA's inputs
# are all reduced: fewer of them cost 10 of 1614 LDBA states on the random set.
DEGENERALIZED_RATIO = 1.1


def _is_reduced_tba(aut: Automaton, type: str) -> bool:
    """A reduced TGBA with one acceptance set is already its own TBA: degeneralising
    returns it as it is, and reducing it again changes nothing."""
    return type == "tba" and aut.num_sets == 1 and not aut.state_based


def _size(aut: Automaton) -> tuple[int, int]:
    return aut.num_states(), aut.num_edges()


def _preferred(candidates: list[Automaton]) -> Automaton:
    """The candidate that wins: fewest states, then a deterministic one (the WDBA, the
    GF(guarantee) DBA: ``GF(a & X(b U c))``'s 2-state DBA over a 2-state TGBA with one
    edge fewer), then fewest edges; the first of equals.  (Determinism is looked at
    only where states tie.)"""
    fewest = min(a.num_states() for a in candidates)
    tied = [a for a in candidates if a.num_states() == fewest]
    if len(tied) == 1:
        return tied[0]
    return min(tied, key=lambda a: (not a.is_deterministic(), a.num_edges()))


# The merged-successor tableau is abandoned beyond this many times the other's states.
VARIANT_RATIO = 3


def _tgbas(g: Formula, alphabet: Alphabet, backward: bool = True) -> list[Automaton]:
    """Reduced TGBAs of the NNF formula ``g`` from the two tableau variants
    (neither is always smaller).  Automata above :data:`~ltlmon.algorithms.reduce.SIMULATION_LIMIT`
    states, and the counter chains of bounded operators above
    :data:`~ltlmon.algorithms.reduce.SIMULATION_SMALL`, get no simulation
    reductions (see :func:`~ltlmon.algorithms.reduce.simulation_reduce`).
    ``backward``: as for :func:`reduce_tgba`."""
    # The variant with separate successors first: where the merged one blows
    # up it does (((p1 R p2) R ...) R p10: 512 merged-successor states against
    # 10), and the merged one is built only up to VARIANT_RATIO times its size.
    # On the literature set the raw sizes never differ by more than 2x, and
    # the raw-larger variant never wins.  So a variant above SIMULATION_SMALL
    # states, where the simulations are budgeted and cost most, is dropped when
    # the other has fewer states (pps-arbiter-strict's 413 merged-successor
    # states, against 175: 5 s; Declare-10's 301, against 201: 0.7 s before the
    # budget gave up; kv-psi n = 6's 1032, against 648: 0.7 s for 640 states
    # against 319).
    variants = tableau_variants(g, alphabet, VARIANT_RATIO, kept_up_to=SIMULATION_SMALL)
    fewest = min(a.num_states() for a in variants)
    return [reduce_tgba(a, backward) for a in variants if a.num_states() <= max(SIMULATION_SMALL, fewest)]


# Subset constructions beyond this many states are abandoned: a WDBA that
# large is rarely smaller than the Büchi automaton it would replace.
WDBA_LIMIT = 512
WDBA_RATIO = 16


def checked_wdba(formula: Formula | str) -> WeakDBA | None:
    """The minimal weak DBA of ``formula``, or None when the formula is not
    an obligation property (or its subset construction is too large)."""
    f = as_formula(formula)
    if f.has_past:  # exactness by products with both automata, as below
        tgba = omega_automaton(f, "tgba")
        wdba = weak_dba(tgba, limit=WDBA_LIMIT)
        if (wdba is None or not wdba.is_weak()
                or not intersection_is_empty(tgba, wdba.to_automaton(complement=True))
                or not intersection_is_empty(wdba.to_automaton(), omega_automaton(Not(f), "tgba"))):
            return None
        return wdba
    alphabet = Alphabet(f.atoms())
    g = simplified(f, alphabet)
    return _checked_wdba(g, min(_tgbas(g, alphabet), key=_size))


def _checked_wdba(g: Formula, tgba: Automaton, limit: int = WDBA_LIMIT,
                  fewest: int | None = None) -> WeakDBA | None:
    """The minimal WDBA of ``g`` when it provably recognises ``g``; None also when its
    pruned automaton has more than ``fewest`` states (the checks by products, a seventh of
    the literature set's translation time, are then skipped: it could not be chosen)."""
    obligation = is_syntactic_obligation(g)
    if not obligation:      # a deterministic TGBA decides it by its shape (41 of the literature's 164)
        shape = obligation_by_shape(tgba)
        if shape is False:
            return None
        obligation = shape is True
    wdba = weak_dba(tgba, limit=limit)
    if wdba is None or not wdba.is_weak():
        return None
    if fewest is not None and wdba.pruned_automaton.num_states() > fewest:
        return None
    if obligation:
        return wdba
    # Not syntactically an obligation: keep the WDBA only if it is exact.
    # L(tgba) ⊆ L(wdba) needs no other automaton, so it is checked first; the
    # emptiness check against !g needs any automaton of !g, not a small one:
    # the tableau without simulation (which would cost more than the check).
    if not intersection_is_empty(tgba, wdba.to_automaton(complement=True)):
        return None
    negation = prune(tableau_tgba(negate(g), tgba.alphabet, merge_successors=False))
    if not intersection_is_empty(wdba.to_automaton(), negation):
        return None
    return wdba


ATTEMPTS_RATIO = 4


def _gf_guarantee_dba(g: Formula, alphabet: Alphabet, attempts_limit: int = WDBA_LIMIT) -> Automaton | None:
    """For ``g = GF φ`` with ``φ`` a syntactic guarantee: a deterministic Büchi automaton
    (transition-based), from the minimal WDBA of ``F φ`` (Spot's ``gf_guarantee``
    translation, after Esparza, Křetínský & Sickert).  That WDBA finds a position
    where ``φ`` holds and reaches its accepting sink at the end of the witness; here
    the edges into the sink carry the mark and go where the start goes on the same
    letter (the search begins again with the attempts from this position on), or to
    the start itself where that too is the sink.  A mark means an occurrence of
    ``φ`` at or after the previous mark's position, so infinitely many marks mean
    infinitely many occurrences, and conversely.  ``GF(a <-> X a)``: 2 states, as
    Spot, not the tableau's 3.  Where it is smaller, the automaton that keeps the
    younger attempts on a mark instead (:mod:`ltlmon.algorithms.attempts`:
    ``GF(a <-> XX a)``, 4 states, not 5; tried up to ``attempts_limit`` states).  None
    for other formulas, or a subset construction beyond :data:`WDBA_LIMIT` states."""
    if g.op != fm.G_OP or g.children[0].op != fm.F_OP or not is_syntactic_guarantee(g.children[0].children[0]):
        return None
    eventually = simplified(g.children[0], alphabet)
    tgba = min(_tgbas(eventually, alphabet), key=_size)
    wdba = weak_dba(tgba, limit=WDBA_LIMIT)
    if wdba is None or wdba.accepting[wdba.initial]:
        return None
    keep = [q for q in range(wdba.num_states()) if not wdba.accepting[q]]
    number = {q: i for i, q in enumerate(keep)}
    start = wdba.delta[wdba.initial]
    edges = []
    for q in keep:
        row = []
        for guard, t in wdba.delta[q]:
            if t in number:
                row.append(Edge(number[t], guard, 0))
                continue
            for h, u in start:                 # restart: where the start goes on the letter
                part = guard & h
                if part:
                    row.append(Edge(number.get(u, number[wdba.initial]), part, 1))
        edges.append(row)
    aut = Automaton(alphabet, edges, initial=number[wdba.initial], num_sets=1)
    restarted = simulation_reduce(prune(merge_edges(aut)))
    kept = ordered_attempts_dba(simplified(g.children[0].children[0], alphabet), alphabet, attempts_limit)
    return kept if kept is not None and _size(kept) < _size(restarted) else restarted


def _wdba_as(wdba: WeakDBA, type: str) -> Automaton:
    aut = wdba.pruned_automaton
    if type == "buchi":
        return merge_edges(aut)
    edges = [[Edge(e.dst, e.guard, e.marks) for e in out] for out in aut.edges]
    all_accepting = all(e.marks for out in edges for e in out)
    if type == "tgba" and all_accepting:
        edges = [[Edge(e.dst, e.guard, 0) for e in out] for out in edges]
        return merge_edges(Automaton(aut.alphabet, edges, num_sets=0))
    return merge_edges(Automaton(aut.alphabet, edges, num_sets=1))


def reduce_degeneralized(aut: Automaton, backward: bool = True) -> Automaton:
    """A degeneralised automaton reduced by direct simulation and, with ``backward``,
    backward simulation (:func:`~ltlmon.algorithms.reduce.backward_reduce`) until
    nothing changes, as Spot iterates both on Büchi automata (a merge by one lets the
    other merge more: the literature's ``G(p0 -> (((p1 & X(!p2 U p3)) -> ...) U (p2 |
    G(...))))``, TBA 10 -> 8, state-based 11 -> 9)."""
    while True:
        before = _size(aut)
        aut = simulation_reduce(aut)
        if not backward:
            return aut
        aut = backward_reduce(aut)
        if _size(aut) == before:
            return aut


def reduce_tgba(aut: Automaton, backward: bool = True) -> Automaton:
    """Prune, clean acceptance and reduce by direct simulation (and, with ``backward``,
    backward simulation: :func:`~ltlmon.algorithms.reduce.backward_reduce`) until
    nothing changes; then renumber the acceptance sets SCC by SCC
    (:func:`~ltlmon.algorithms.reduce.scc_acceptance_sets`) and, where that leaves
    fewer, reduce by direct simulation once more (``GF(F(p0 & p1) W p1)``: 2 states
    with two sets, 1 with one; the whole fixpoint again gave no fewer states on the
    literature set nor on 400 random formulas).  (Renumbered inside the loop, SCCs alike
    but for their numbering no longer simulate each other: sejk-f n = 2,
    ``GFa2 U G(GFa1 U G(GFa0 U XXb))``, 13 states, not 10.)"""
    aut = _reduce_tgba(aut, backward)
    fewer = scc_acceptance_sets(aut)
    return aut if fewer is aut else cleanup_acceptance(simulation_reduce(fewer))


def _reduce_tgba(aut: Automaton, backward: bool) -> Automaton:
    """:func:`reduce_tgba`'s fixpoint of reductions."""
    aut = cleanup_acceptance(prune(merge_edges(aut)))
    while True:
        before = _size(aut)
        aut = cleanup_acceptance(simulation_reduce(aut))
        if _size(aut) != before:
            continue
        if not backward:
            return aut
        # backward simulation once direct simulation is done: the last round of a
        # fixpoint then costs one backward relation, not one per round
        aut = cleanup_acceptance(backward_reduce(aut))
        if _size(aut) == before:
            return aut
