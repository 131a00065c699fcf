"""Language-preserving reductions of generalised Büchi automata.

* :func:`prune` removes unreachable states and states from which no
  accepting cycle can be reached (SCC analysis), and clears
  acceptance marks that cannot matter (edges inside SCCs that are not
  accepting, edges between SCCs into those); :func:`clear_transient_marks`
  clears those of every edge between SCCs.
* :func:`merge_edges` joins the guards of parallel edges with equal marks.
* :func:`simulation_reduce` merges states that simulate each other (direct
  simulation), redirects transient states into language-equivalent states,
  and drops "little brothers": letters of an edge that another edge of the
  same state also reads, into a state that simulates the target, with at
  least the same marks.  On a deterministic automaton the states that
  simulate each other are the bisimilar ones and no edge has a little
  brother, so it computes a bisimulation (Moore's refinement) instead of
  the simulation preorder.
* :func:`cleanup_acceptance` removes acceptance sets implied by others;
  :func:`scc_acceptance_sets` renumbers them SCC by SCC, fewer where one SCC needs fewer.
"""

from __future__ import annotations

from collections import Counter
from collections.abc import Iterator
from contextlib import contextmanager
from contextvars import ContextVar
from functools import lru_cache, reduce
from operator import or_

from ..automata.automaton import Automaton, Edge, facts, pick_names, scc_numbers
from ..automata.guards import FALSE, Guard, cube_node


def _rebuild(aut: Automaton, keep: list[int], edges_of, initial: int,
             num_sets: int | None = None) -> Automaton:
    """A copy of ``aut`` restricted to ``keep`` (in that order), renumbered."""
    number = {q: i for i, q in enumerate(keep)}
    edges = []
    for q in keep:
        row = [Edge(number[e.dst], e.guard, e.marks) for e in edges_of(q) if e.dst in number]
        edges.append(row)
    names = pick_names(aut.state_names, keep)
    return Automaton(aut.alphabet, edges, initial=number[initial],
                     num_sets=aut.num_sets if num_sets is None else num_sets,
                     state_based=aut.state_based, state_names=names, name=aut.name)


def _empty_like(aut: Automaton) -> Automaton:
    return Automaton(aut.alphabet, [[]], num_sets=aut.num_sets, state_based=aut.state_based,
                     state_names=["false"] if aut.state_names is not None else None, name=aut.name)


def scc_info(aut: Automaton, succ: list[list[int]] | None = None) -> tuple[list[int], list[bool]]:
    """For each state its SCC number, and for each SCC whether it is accepting
    (``succ``: the automaton's :meth:`~Automaton.successors`, when already known).
    Remembered for the automaton where :func:`~ltlmon.automata.automaton.facts` are:
    the lists must not be changed."""
    known = facts(aut)
    if known is not None:
        info = known.get("scc")
        if info is None:
            info = known["scc"] = _scc_info(aut, succ)
        return info
    return _scc_info(aut, succ)


def _scc_info(aut: Automaton, succ: list[list[int]] | None) -> tuple[list[int], list[bool]]:
    scc_of = scc_numbers(succ) if succ is not None else aut.scc_numbers()
    count = max(scc_of) + 1
    accepting = [False] * count
    marks = [0] * count
    cyclic = [False] * count
    for q, out in enumerate(aut.edges):
        for e in out:
            if scc_of[e.dst] == scc_of[q]:
                cyclic[scc_of[q]] = True
                marks[scc_of[q]] |= e.marks
    for i in range(count):
        accepting[i] = cyclic[i] and marks[i] & aut.all_marks == aut.all_marks
    return scc_of, accepting


def _idempotent(aut: Automaton, key: str, make) -> Automaton:
    """``make(aut)`` for an idempotent ``make``, or ``aut`` itself where the translation's
    :func:`~ltlmon.automata.automaton.facts` record under ``key`` that ``make`` returned it."""
    known = facts(aut)
    if known is not None and known.get(key):
        return aut
    result = make(aut)
    if known is not None:
        facts(result)[key] = True
    return result


def prune(aut: Automaton) -> Automaton:
    """Drop states that are unreachable or cannot reach an accepting cycle, and clear
    the marks of the edges inside SCCs that are not accepting and of the edges into
    them (``aut`` itself when nothing changes:
    three in four calls of a translation).  Automata with ε-jumps are not taken.
    Where :func:`~ltlmon.automata.automaton.facts` are remembered, an automaton that
    prune returned is returned at once (half the calls of a translation: prune is
    idempotent, and returns its own results as they are)."""
    return _idempotent(aut, "pruned", _prune)


def _prune(aut: Automaton) -> Automaton:
    _no_jumps(aut, "prune")
    succ = aut.successors()
    reachable = _closure(succ, {aut.initial})
    scc_of, accepting = scc_info(aut, succ)
    good = {q for q in aut.states() if accepting[scc_of[q]]}
    if not good & reachable:
        return _empty_like(aut)
    pred: list[list[int]] = [[] for _ in succ]
    for q, out in enumerate(succ):
        for t in out:
            pred[t].append(q)
    useful = _closure(pred, good)
    keep = sorted(reachable & useful)
    if aut.initial in keep:
        keep.remove(aut.initial)
    keep.insert(0, aut.initial)

    full = aut.all_marks
    keep_transient = _transient_marks_kept.get()
    # (a state-based automaton keeps its marks: no SCC's weakness to look for)
    weak = set() if aut.state_based else weak_accepting_sccs(aut, scc_of, accepting)

    def edges_of(q: int) -> list[Edge]:
        out = []
        for e in aut.edges[q]:
            if scc_of[e.dst] != scc_of[q]:
                # A run takes a transient edge once: its marks change no language, so
                # they are chosen for the simulations.  Into an accepting SCC the edge
                # keeps the marks it has, so that it can match the accepting edges of
                # the states it should simulate (as Spot's scc_filter keeps them):
                # dac-patterns 50's start state then simulates the state it enters,
                # 7 -> 6 states.  Elsewhere none: such an edge has nothing to match.
                # (Unless transient_marks_cleared; and cleared on the result of a
                # translation: clear_transient_marks.)
                marks = e.marks & full if keep_transient and accepting[scc_of[e.dst]] else 0
            elif not accepting[scc_of[q]]:
                marks = 0
            elif scc_of[q] in weak:
                marks = full  # every cycle of this SCC is accepting
            else:
                marks = e.marks
            if aut.state_based:
                marks = e.marks
            out.append(e if marks == e.marks else Edge(e.dst, e.guard, marks))
        return out

    if len(keep) == aut.num_states() and aut.initial == 0:
        rows = [edges_of(q) for q in keep]
        if all(new is old for row, out in zip(rows, aut.edges) for new, old in zip(row, out)):
            return aut
        result = Automaton(aut.alphabet, rows, initial=0, num_sets=aut.num_sets, state_based=aut.state_based,
                           state_names=aut.state_names, name=aut.name)
        _same_sccs(result, scc_of, accepting)
        return result
    result = _rebuild(aut, keep, edges_of, aut.initial)
    _same_sccs(result, *_restricted_sccs(scc_of, accepting, keep))
    return result


def _same_sccs(aut: Automaton, scc_of: list[int], accepting: list[bool]) -> None:
    """Record, where :func:`~ltlmon.automata.automaton.facts` are remembered, that ``aut``
    has these SCCs (:func:`scc_info`'s lists): an automaton made from another with the
    same graph and the same accepting SCCs needs no new search (a 10,000-state tableau:
    20 ms each)."""
    known = facts(aut)
    if known is not None:
        known["scc"] = (scc_of, accepting)


def _restricted_sccs(scc_of: list[int], accepting: list[bool], keep: list[int]) -> tuple[list[int], list[bool]]:
    """:func:`scc_info`'s lists for the states ``keep`` (renumbered in that order), where
    every SCC is kept whole or dropped whole (prune's: an SCC's states are reachable
    alike and reach an accepting cycle alike); the SCCs keep their order, so an edge
    still never leads to a larger number (the numbers may differ from a new search's
    where SCCs are unordered: nothing asks more of them; on the literature set and 150
    random formulas every automaton of the five types came out the same)."""
    old = sorted({scc_of[q] for q in keep})
    number = {c: i for i, c in enumerate(old)}
    return [number[scc_of[q]] for q in keep], [accepting[c] for c in old]


_transient_marks_kept: ContextVar[bool] = ContextVar("transient_marks_kept", default=True)


@contextmanager
def transient_marks_cleared() -> Iterator[None]:
    """Within this block :func:`prune` clears the marks of every edge between SCCs
    (the LDBA construction's inputs and reductions: with the marks kept, the LDBAs of
    the size set were 6734 -> 6766 states, one of them 60 -> 89)."""
    token = _transient_marks_kept.set(False)
    try:
        yield
    finally:
        _transient_marks_kept.reset(token)


def clear_transient_marks(aut: Automaton) -> Automaton:
    """``aut`` without marks on its edges between SCCs (``aut`` itself where none has
    any): a run takes such an edge once, so the language is the same.  :func:`prune`
    keeps them for the simulations; a translation's result goes without them."""
    if aut.state_based or aut.num_sets == 0:
        return aut
    scc_of, _ = scc_info(aut)
    if all(not e.marks or scc_of[e.dst] == scc_of[q] for q, out in enumerate(aut.edges) for e in out):
        return aut
    edges = [[e if not e.marks or scc_of[e.dst] == scc_of[q] else Edge(e.dst, e.guard, 0) for e in out]
             for q, out in enumerate(aut.edges)]
    return Automaton(aut.alphabet, edges, initial=aut.initial, num_sets=aut.num_sets,
                     state_based=False, state_names=aut.state_names, name=aut.name)


def _no_jumps(aut: Automaton, what: str) -> None:
    # the reductions rebuild automata without ε-jumps (LDBAs are reduced with their
    # jumps as letters: ltlmon.algorithms.ldba._reduce_with_jumps)
    if aut.epsilon is not None and any(aut.epsilon):
        raise ValueError(f"{what} takes automata without ε-jumps")


def _closure(step: list[list[int]], start: set[int]) -> set[int]:
    """The states reachable from ``start`` (included) along ``step``: one search
    from all of them at once, not one per state (quadratic on long chains)."""
    seen = set(start)
    todo = list(start)
    while todo:
        for p in step[todo.pop()]:
            if p not in seen:
                seen.add(p)
                todo.append(p)
    return seen


def weak_accepting_sccs(aut: Automaton, scc_of: list[int], accepting: list[bool]) -> set[int]:
    """Accepting SCCs in which every cycle is accepting: for each acceptance
    set, the SCC without that set's edges has no cycle."""
    internal: dict[int, list[tuple[int, int, int]]] = {}
    for q, out in enumerate(aut.edges):
        for e in out:
            if scc_of[e.dst] == scc_of[q] and accepting[scc_of[q]]:
                internal.setdefault(scc_of[q], []).append((q, e.dst, e.marks))
    weak = set()
    for s, edges in internal.items():
        if not any(_has_cycle([(u, v) for u, v, m in edges if not m >> k & 1]) for k in range(aut.num_sets)):
            weak.add(s)
    return weak


def _has_cycle(edges: list[tuple[int, int]]) -> bool:
    """Does the graph of these edges have a cycle?  (Kahn: peel off nodes without
    incoming edges; a cycle is what is left.)"""
    into: Counter = Counter(v for _, v in edges)
    out: dict[int, list[int]] = {}
    for u, v in edges:
        out.setdefault(u, []).append(v)
    nodes = set(out) | set(into)
    free = [q for q in nodes if not into[q]]
    removed = 0
    while free:
        u = free.pop()
        removed += 1
        for v in out.get(u, ()):
            into[v] -= 1
            if not into[v]:
                free.append(v)
    return removed < len(nodes)


def merge_edges(aut: Automaton) -> Automaton:
    """Join edges with the same source, destination and marks, and drop edges that
    read no letter (``aut`` itself when there is nothing to join or drop).  Automata
    with ε-jumps are not taken.  Where :func:`~ltlmon.automata.automaton.facts` are
    remembered, an automaton that merge_edges returned is returned at once (half the
    calls of a translation)."""
    return _idempotent(aut, "merged", _merge_edges)


def _merge_edges(aut: Automaton) -> Automaton:
    _no_jumps(aut, "merge_edges")
    edges = []
    changed = False
    for out in aut.edges:
        joined: dict[tuple[int, int], Guard] = {}
        for e in out:
            key = (e.dst, e.marks)
            g = joined.get(key)
            joined[key] = e.guard if g is None else g | e.guard    # (no BDD operation for a lone edge)
        if len(joined) == len(out) and all(out_edge.guard for out_edge in out):
            edges.append(out)
            continue
        changed = True
        edges.append([Edge(d, g, m) for (d, m), g in joined.items() if g])
    if not changed:
        return aut
    return Automaton(aut.alphabet, edges, initial=aut.initial, num_sets=aut.num_sets,
                     state_based=aut.state_based, state_names=aut.state_names, name=aut.name)


def _relaxed_marks(aut: Automaton, scc_of: list[int]) -> tuple[list[list[int]], list[list[int]]]:
    """Marks of each edge as seen from the simulated side (``low``) and from
    the simulating side (``high``).

    A run takes an edge between two SCCs at most once, so such an edge's
    marks cannot matter: it may count as carrying no set when it must be
    matched and every set when it matches another edge.
    """
    low, high = [], []
    for q, out in enumerate(aut.edges):
        internal = [scc_of[e.dst] == scc_of[q] for e in out]
        low.append([e.marks if i else 0 for e, i in zip(out, internal)])
        high.append([e.marks if i else aut.all_marks for e, i in zip(out, internal)])
    return low, high


def direct_simulation(aut: Automaton, relaxed: bool = True, budget: int | None = None) -> list[set[int]]:
    """``sim[q]``: the states that directly simulate ``q`` (``q`` included).

    ``r`` simulates ``q`` when every edge ``q -(g, M)-> q'`` is matched, on
    each letter of ``g``, by edges ``r -(g', M')-> r'`` with ``M ⊆ M'`` and
    ``r'`` simulating ``q'``.  This implies L(q) ⊆ L(r).  With ``relaxed``,
    marks of edges between SCCs are relaxed as in :func:`_relaxed_marks`:
    each pair still gives L(q) ⊆ L(r), but the relation is not transitive,
    so it may justify neither a quotient nor removing edges, only the
    redirection of transient states (:func:`_redirect_transients`).  Computed as the
    greatest fixpoint by refining classes of states (:func:`_signature_simulation`).

    A pair is checked by one BDD implication (as Spot computes simulation):
    auxiliary variables above the alphabet's encode a class of states
    (``point``) and the acceptance marks.  q's edge (g, M, q') becomes the term
    g & point(class of q') & down(M), with down(M) the mark valuations within M;
    r's edge (g', M', r') the term g' & below(class of r') & down(M'), with
    below the points of the classes that r' simulates.  Every term of q implies
    the disjunction of r's terms exactly when each letter of each q edge is read
    by an r edge with M ⊆ M' into a state simulating q' (take the valuation M
    itself).  ``budget``: the most edge terms the refinement may build (and
    :data:`PAIR_CHECKS_PER_WORK` times as many pair checks), and then in at most
    :data:`SIMULATION_ROUNDS` rounds, beyond which it
    gives up and returns the identity (a simulation too); with a budget, an automaton
    with a path through more than SIMULATION_ROUNDS transient states gets the
    identity at once.

    The last few relations are kept, by the automaton's edges: :func:`reduce_tgba`'s
    last round of reductions is on the automaton that the round before it left,
    whose relations that round's transient redirection and pruning computed
    (Declare-10's 161-state tableau: 2 of its 5 relations).
    """
    key = (tuple(tuple(out) for out in aut.edges), aut.num_sets, relaxed, budget)
    cached = _SIMULATIONS.pop(key, None)
    if cached is None and budget is not None and _transient_depth(aut) > SIMULATION_ROUNDS:
        # a chain of transient counter states (the 1000 of F(a & F[1..1000] b), of
        # X[1000] a) takes the refinement a round per state: it would give up after
        # SIMULATION_ROUNDS rounds (0.1-0.2 s) for the same identity.  kv-psi's chains:
        # 7-9 states; rv-counter's, whose transient states this relation redirects: 5-6.
        cached = [{q} for q in range(aut.num_states())]
    if cached is None:
        if relaxed:
            scc_of, _ = scc_info(aut)
            low, high = _relaxed_marks(aut, scc_of)
        else:
            low = high = [[e.marks for e in out] for out in aut.edges]
        cached = _signature_simulation(aut, low, high, budget)
        if len(_SIMULATIONS) >= SIMULATIONS_KEPT:
            del _SIMULATIONS[next(iter(_SIMULATIONS))]      # the least recently used
    _SIMULATIONS[key] = cached
    return [set(s) for s in cached]      # (copies: callers may change theirs)


# direct_simulation's last relations, least recently used first
_SIMULATIONS: dict[tuple, list[set[int]]] = {}
SIMULATIONS_KEPT = 8


def _signature_simulation(aut: Automaton, low: list[list[int]], high: list[list[int]],
                          budget: int | None = None, alone: int | None = None) -> list[set[int]]:
    """:func:`direct_simulation` by refining classes of states with equal signatures
    (Spot's way), not pairs: each round gives every state the signature of its
    edges over the current classes, ``ask`` (``g & point(class of q') & down(M)``,
    marks ``low``) and ``offer`` (``g & below(class of r') & down(M)``, marks
    ``high``), as the pair refinement's terms with classes for states; the states
    of one class with equal signatures form a new class, and a new class ``A``
    simulates ``B`` when ``A``'s old class simulated ``B``'s and ``ask(B)``
    implies ``offer(A)``.  The relation only shrinks (one step of the greatest
    fixpoint per round, each a preorder of classes), so it stops where a round
    splits no class and drops no pair: the same relation, after a few rounds of
    (states + related class pairs) BDD operations, where equivalent states are many
    (GF(a <-> X^n a)'s, kv-psi's tableaux) rather than (candidate pairs) ones.
    ``alone``: a state that no other state may simulate (it may simulate others):
    the initial state of :func:`backward_simulation`'s reversed automaton."""
    n = aut.num_states()
    atoms = len(aut.alphabet.atoms)
    bits = max(1, (n - 1).bit_length())
    marks_at, num_sets = atoms + bits, aut.num_sets
    empty = FALSE.node
    parts = [_terms_by_target(out, low[q], high[q], marks_at, num_sets) for q, out in enumerate(aut.edges)]
    klass = [0] * n
    above: list[set[int]] = [{0}]          # above[c]: the classes that simulate class c (c too)
    pairs = 1
    if alone is not None and n > 1:        # class 1, {alone}, is above class 0 and below none
        klass[alone] = 1
        above = [{0, 1}, {1}]
        pairs = 3
    edges = sum(len(out) for out in aut.edges)     # (the budget's unit: an edge, joined or not)
    if budget is not None and 2 * edges > budget:    # not even the two rounds of a fixpoint
        return [{q} for q in range(n)]
    work = checks = rounds = 0
    while True:
        work += edges                  # the round's edge terms; its pair checks below
        rounds += 1
        if rounds > SIMULATION_ROUNDS:
            if budget is not None:
                return [{q} for q in range(n)]
            return _pair_refinement(aut, low, high, _states_above(klass, above))
        if budget is not None and work > budget:
            return [{q} for q in range(n)]     # (checked before the round's edge terms)
        count = len(above)
        point = [_point(atoms, bits, c) for c in range(count)]
        below = [empty] * count            # below[c]: the points of the classes c simulates
        for c, ups in enumerate(above):
            for d in ups:
                below[d] = below[d] | point[c]
        keys: dict[tuple, int] = {}
        new_klass = [0] * n
        asks: list = []
        offers: list = []
        olds: list[int] = []
        for q in range(n):
            row = parts[q]
            if count == 1:
                # one class: its point is on every term of every state, so the signatures
                # without it are equal, and imply each other, exactly where they are with it
                ask = _disjunction([part for _, part, _ in row], empty)
                offer = _disjunction([part for _, _, part in row], empty)
            elif len(row) == 1:          # (a fifth of the rows: no lists to build and join)
                dst, lo, hi = row[0]
                ask, offer = lo & point[klass[dst]], hi & below[klass[dst]]
            else:
                ask = _disjunction([part & point[klass[dst]] for dst, part, _ in row], empty)
                offer = _disjunction([part & below[klass[dst]] for dst, _, part in row], empty)
            key = (klass[q], ask, offer)
            c = keys.get(key)
            if c is None:
                c = keys[key] = len(asks)
                asks.append(ask)
                offers.append(offer)
                olds.append(klass[q])
            new_klass[q] = c
        members_of_old: list[list[int]] = [[] for _ in range(count)]
        for c, old in enumerate(olds):
            members_of_old[old].append(c)
        if budget is not None:
            # the round's pair checks are counted before any is made: a round that
            # would go over the budget gives up at once, not after the BDD checks up
            # to it (the result, the identity, is the same)
            splits = [len(members) for members in members_of_old]
            checks += sum(splits[up] for old in olds for up in above[old])
            if checks > PAIR_CHECKS_PER_WORK * budget:
                return [{q} for q in range(n)]
        new_above: list[set[int]] = []
        new_pairs = 0
        lacking = [~offer for offer in offers]     # each class's, once: a pair check is one AND
        for b, old in enumerate(olds):
            ask = asks[b]
            ups = {a for up in above[old] for a in members_of_old[up] if a == b or ask & lacking[a] == empty}
            new_above.append(ups)
            new_pairs += len(ups)
        klass = new_klass
        done = len(new_above) == count and new_pairs == pairs
        above, pairs = new_above, new_pairs
        if done:
            break
    return _states_above(klass, above)


def _terms_by_target(out: list[Edge], low: list[int], high: list[int], marks_at: int, num_sets: int) -> list[tuple]:
    """A row's terms of :func:`_signature_simulation`, ``(target, ask term, offer term)``,
    joined per target: a round multiplies each with its target's class point, and
    ``(g1 & P) | (g2 & P)`` is ``(g1 | g2) & P``, so a round costs one conjunction per
    target, not per edge (GF(p1) & ... & GF(pn)'s rows of 2^n edges into two states)."""
    terms = [(e.dst, e.guard.node & _down(marks_at, num_sets, lo), e.guard.node & _down(marks_at, num_sets, hi))
             for e, lo, hi in zip(out, low, high)]
    if len(terms) <= JOINED_TERMS or len({dst for dst, _, _ in terms}) == len(terms):
        return terms
    asks: dict[int, list] = {}
    offers: dict[int, list] = {}
    for dst, ask, offer in terms:
        asks.setdefault(dst, []).append(ask)
        offers.setdefault(dst, []).append(offer)
    empty = FALSE.node
    return [(dst, _disjunction(asks[dst], empty), _disjunction(offers[dst], empty)) for dst in asks]


def _states_above(klass: list[int], above: list[set[int]]) -> list[set[int]]:
    """Per state, the states whose class is above its class."""
    members: list[list[int]] = [[] for _ in above]
    for q, c in enumerate(klass):
        members[c].append(q)
    by_class = [{r for a in ups for r in members[a]} for ups in above]
    return [set(by_class[c]) for c in klass]


def _pair_refinement(aut: Automaton, low: list[list[int]], high: list[list[int]],
                     sim: list[set[int]]) -> list[set[int]]:
    """The greatest simulation within the candidates ``sim`` (``sim[q]``: the states
    that may simulate ``q``, a superset of those that do), by refining pairs from a
    work-list: where the class refinement would take a round per step, on the long
    chains of counter states that bounded operators give (X[100] a), it takes over
    after :data:`SIMULATION_ROUNDS` rounds.  The terms are the class refinement's,
    with a point per state."""
    n = aut.num_states()
    edges = aut.edges
    into: list[set[int]] = [set() for _ in range(n)]  # predecessors of each state
    for q, out in enumerate(edges):
        for e in out:
            into[e.dst].add(q)
    atoms = len(aut.alphabet.atoms)
    bits = max(1, (n - 1).bit_length())
    point = [_point(atoms, bits, q) for q in range(n)]
    marks_at, num_sets = atoms + bits, aut.num_sets
    empty = FALSE.node
    asks = [_disjunction([e.guard.node & point[e.dst] & _down(marks_at, num_sets, need)
                          for e, need in zip(out, low[q])], empty) for q, out in enumerate(edges)]
    # r's edges as (target, guard & down(marks)); the offer adds below(target)
    offered = [[(e.dst, e.guard.node & _down(marks_at, num_sets, marks)) for e, marks in zip(out, high[q])]
               for q, out in enumerate(edges)]
    below = [empty] * n
    simulated: list[set[int]] = [set() for _ in range(n)]  # simulated[r]: the q with r in sim[q]
    for q in range(n):
        for r in sim[q]:
            below[r] = below[r] | point[q]
            simulated[r].add(q)
    offers: list = [empty] * n

    # Greatest fixpoint in rounds: when r stops simulating q, below(r)
    # shrinks, so the offers of r's predecessors s do, and only the pairs
    # (p, s) with p -> q can lose their justification (p's terms are fixed):
    # those are checked in the next round, after their offers are rebuilt.
    # A pair checked on an offer that shrank later in its round is among
    # them, so the last round (no removal) is exact.  Where q has many
    # predecessors (dense automata) listing those pairs per removal costs
    # more than rechecking, once per round, every pair of the columns s.
    # Passes over all pairs would take one pass per state on the long chains
    # of counter states that bounded operators give (X[100] a).
    todo = [(q, r) for q in range(n) for r in sim[q] if r != q]
    stale = set(range(n))
    while todo:
        for r in stale:
            offers[r] = _disjunction([part & below[dst] for dst, part in offered[r]], empty)
        stale = set()
        pairs: set[tuple[int, int]] = set()
        columns: set[int] = set()
        for q, r in todo:
            if r not in sim[q] or asks[q] & ~offers[r] == empty:
                continue
            sim[q].discard(r)
            simulated[r].discard(q)
            below[r] = below[r] & ~point[q]
            stale.update(into[r])
            if len(into[q]) <= FEW_PREDECESSORS:
                for p in into[q]:
                    above = sim[p]
                    pairs.update((p, s) for s in into[r] if s in above and s != p)
            else:
                columns.update(into[r])
        todo = list(pairs) + [(p, s) for s in columns for p in simulated[s] if p != s]
    return sim


# The auxiliary cubes of direct_simulation, built once per process (a translation
# asks for the same few hundred thousands of times).
@lru_cache(maxsize=1 << 16)
def _point(first: int, bits: int, q: int):
    """State ``q`` as a cube of the ``bits`` variables from position ``first``."""
    return cube_node((first + b, bool(q >> b & 1)) for b in range(bits))


@lru_cache(maxsize=1 << 16)
def _down(first: int, num_sets: int, marks: int):
    """The valuations of the mark variables from ``first`` within ``marks``."""
    return cube_node((first + k, False) for k in range(num_sets) if not marks >> k & 1)


def _disjunction(nodes: list, empty):
    """The disjunction of BDD ``nodes``, joined pairwise (a balanced tree) where they are
    many: a long chain of ``|`` rebuilds an ever larger BDD at each step.  (A BDD is
    canonical: the order of the joins changes the cost, not the node.)"""
    if len(nodes) <= 2:         # most rows of a translation: no loop to set up, no OR of a node with itself
        return empty if not nodes else nodes[0] if len(nodes) == 1 else nodes[0] | nodes[1]
    if len(nodes) <= CHAINED_DISJUNCTION:      # a chain joined in C, no Python step per join
        return reduce(or_, nodes)
    while len(nodes) > 1:
        nodes = [nodes[i] | nodes[i + 1] if i + 1 < len(nodes) else nodes[i] for i in range(0, len(nodes), 2)]
    return nodes[0]


# _prune_little_brothers finds the edges of a row with at least an edge's marks by a
# scan up to this many edges, by an index of the row's marks beyond
MARKS_SCAN = 32


# _signature_simulation joins the terms of a row per target beyond this many edges
# (below, the joins cost about what they save)
JOINED_TERMS = 8


# _disjunction joins up to this many nodes in a chain, more in a balanced tree
CHAINED_DISJUNCTION = 16


# _pair_refinement lists the pairs to recheck after a removal (q, r) when q
# has at most this many predecessors, else rechecks the columns of r's.
FEW_PREDECESSORS = 4


# Simulation-based reductions are skipped on automata larger than this (Spot's
# simul-max); above SIMULATION_SMALL states the relation is given up (no
# reduction) beyond SIMULATION_WORK edge terms or PAIR_CHECKS_PER_WORK times as many
# pair checks (direct_simulation's budget) or SIMULATION_ROUNDS rounds: a round of the
# class refinement splits off what one more step tells apart, so the long counter
# chains of bounded operators (X[1000] a, which come out of the tableau with nothing
# left for simulation to merge) take as many rounds as the chain is long, with ever
# more related pairs, and dense automata (ccj-alpha's 441 states with 53k edges) cost much per round,
# where tableaux with many equivalent states take a dozen rounds (kv-psi at n = 7:
# 1408 states down to Spot's 639 in 0.8 s all told; skipped above 256 states
# before).  Up to SIMULATION_SMALL states the pair refinement finishes what
# SIMULATION_ROUNDS rounds of classes leave.
SIMULATION_LIMIT = 4096
SIMULATION_SMALL = 256
SIMULATION_WORK = 80_000
SIMULATION_ROUNDS = 24
# The pair checks (one AND of two BDDs each) have a budget of their own, this many times
# the edge terms' (each a disjunction built per state and round): kv-psi n = 8's
# 3072-state tableau converges to Spot's 1279 states after 13 rounds of 3584 edge terms
# but 160k pair checks, where one shared budget of 80k gave up at round 9 (3072 states
# kept); the dense automata that the budget is for spend it on edge terms (gh-q n = 9:
# 59k per round).
PAIR_CHECKS_PER_WORK = 3


def simulation_reduce(aut: Automaton) -> Automaton:
    """Merge simulation-equivalent states, redirect transient states into
    equivalent ones, then remove little brothers (nothing above
    :data:`SIMULATION_LIMIT` states)."""
    if aut.num_states() == 1 and not aut.edges[0]:
        return aut
    if aut.num_states() > SIMULATION_LIMIT:
        return aut
    budget = None if aut.num_states() <= SIMULATION_SMALL else SIMULATION_WORK
    # A deterministic automaton needs no preorder: two of its states simulate
    # each other exactly when they are bisimilar (each letter has one successor),
    # and no two edges of a state share a letter, so there is no little brother.
    # ((p1 U p2) U ...) U p9: 256 states, 15760 edges; the preorder took 0.9 s.
    deterministic = aut.is_deterministic()
    sim = _bisimulation(aut) if deterministic else direct_simulation(aut, relaxed=False, budget=budget)
    if budget is not None and not deterministic and all(len(s) == 1 for s in sim):
        return aut    # given up (or nothing simulates anything): the relaxed relation and the
                      # little brothers of the identity would cost as much for next to nothing
    merged = merge_edges(_redirect_transients(prune(merge_edges(_quotient(aut, sim, deterministic))), budget))
    if deterministic:     # (the quotient and the redirections keep it deterministic)
        return prune(merged)
    # Where neither step changed anything (automata that come out of the
    # tableau already reduced), the relation is still the one computed above.
    if not same_automaton(merged, aut):
        sim = None
    return prune(merge_edges(_prune_little_brothers(merged, sim, budget)))


def _bisimulation(aut: Automaton) -> list[set[int]]:
    """For a deterministic automaton, each state's class of the largest bisimulation
    (same letters, same marks, bisimilar successors), which is its mutual direct
    simulation: Moore's refinement, the letters of the edges into one class with
    the same marks joined into one guard.  Shaped as :func:`direct_simulation`'s
    result, for :func:`_quotient`.

    Only the states with a successor that changed class since their signature was
    taken are looked at again (the others keep theirs, so they stay together), and
    of the parts a block splits into the largest keeps the block, the others move
    (Hopcroft's "all but the largest"): a state moves only into a part at most half
    its block, so at most log n times, and each move has its predecessors looked at
    again.  A chain of n counter states (``F[0..1000] ack``) splits one state a round
    for n rounds, which full rounds made quadratic (3 s at n = 1000); the past window
    of ``G(a -> !Y O[0..1000] a)``, every state with an edge back to the start, took
    0.9 s while the unchanged states rather than the largest part kept the block."""
    n = aut.num_states()
    edges = aut.edges
    pred: list[set[int]] = [set() for _ in range(n)]
    for q, out in enumerate(edges):
        for e in out:
            if e.guard:            # an edge that reads nothing is no part of the relation
                pred[e.dst].add(q)
    block = [0] * n
    members: list[set[int]] = [set(range(n))]
    kept: list[frozenset | None] = [None]   # kept[b]: the signature of b's unchanged states
    dirty = set(range(n))
    while dirty:
        signature = {}
        for q in dirty:            # all against the blocks at the start of the round
            joined: dict[tuple[int, int], object] = {}
            for e in edges[q]:
                if e.guard:
                    key = (block[e.dst], e.marks)
                    g = joined.get(key)
                    joined[key] = e.guard.node if g is None else g | e.guard.node
            signature[q] = frozenset(joined.items())
        by_block: dict[int, dict[frozenset, list[int]]] = {}
        for q, sig in signature.items():
            by_block.setdefault(block[q], {}).setdefault(sig, []).append(q)
        moved: list[int] = []
        for b, groups in by_block.items():
            clean = len(members[b]) - sum(len(qs) for qs in groups.values())
            sizes = {sig: len(qs) for sig, qs in groups.items()}
            if clean:              # the unchanged states, with the dirty ones that kept their signature
                sizes[kept[b]] = sizes.get(kept[b], 0) + clean
            largest = max(sizes, key=sizes.__getitem__)
            for sig in sizes:
                if sig == largest:
                    continue
                if clean and sig == kept[b]:
                    part = members[b].difference(*(qs for s, qs in groups.items() if s != sig))
                else:
                    part = set(groups[sig])
                new = len(members)
                members.append(part)
                kept.append(sig)
                members[b] -= part
                for q in part:
                    block[q] = new
                moved.extend(part)
            kept[b] = largest
        dirty = {p for q in moved for p in pred[q]}
    return [members[b] for b in block]


def same_automaton(a: Automaton, b: Automaton) -> bool:
    """Do ``a`` and ``b`` have the same states, initial state, edges and acceptance sets?"""
    return (a.initial == b.initial and a.num_sets == b.num_sets and a.state_based == b.state_based
            and a.edges == b.edges)


def _quotient(aut: Automaton, sim: list[set[int]], equivalence: bool = False) -> Automaton:
    """Merge states that directly simulate each other (``equivalence``: ``sim[q]`` is
    q's class of an equivalence, as :func:`_bisimulation` gives).

    The relation is the genuine one: a preorder, so a class's representative
    simulates every member and its edges suffice.  Representatives are the
    members in the SCC that comes last in topological order.
    """
    scc_of, _ = scc_info(aut)
    depth = _topological_depth(aut, scc_of)
    n = aut.num_states()

    def preference(q: int) -> tuple[int, int]:
        return (-depth[scc_of[q]], q)

    rep = list(range(n))
    if equivalence:         # a class's best member, once per class (a class of 1004 states: 0.17 s)
        for q in range(n):
            if rep[q] == q:
                best = min(sim[q], key=preference)
                for r in sim[q]:
                    rep[r] = best
    else:
        for q in range(n):
            for r in sim[q]:
                if q in sim[r] and preference(r) < preference(rep[q]):
                    rep[q] = r
    classes = sorted(set(rep), key=lambda q: (q != rep[aut.initial], q))
    if len(classes) == n:
        return aut

    def edges_of(c: int) -> list[Edge]:
        return [Edge(rep[e.dst], e.guard, e.marks) for e in aut.edges[c]]

    return _rebuild(aut, classes, edges_of, rep[aut.initial])


def _redirect_transients(aut: Automaton, budget: int | None = None) -> Automaton:
    """Send the edges into a transient state q (one on no cycle) to a state r
    on a cycle with the same language, and drop q.

    Mutual *relaxed* simulation proves L(q) = L(r) (each direction is a valid
    inclusion, though the relation is not transitive, so it cannot justify a
    quotient).  A run visits q at most once, so replacing "enter q" by "enter
    r" keeps the language, provided no new cycle appears: r must not reach
    any predecessor of q.  Redirections are made one at a time, each checked
    on the current graph.  ``aut`` is pruned (:func:`prune`: no state has an
    empty language).
    """
    scc_of, _ = scc_info(aut)
    succ = [set(targets) for targets in aut.successors()]    # the current graph, edited below
    scc_size = Counter(scc_of)
    cyclic = {q for q in aut.states() if q in succ[q] or scc_size[scc_of[q]] > 1}
    if not cyclic or len(cyclic) == aut.num_states():       # no transient state, or nowhere to send one
        return aut
    # L(q) = L(r), where no state has an empty language, needs the same first letters:
    # where no transient state reads those of a cyclic one, the relaxed relation would
    # redirect nothing (34 of its 100 computations in a Büchi pass over the literature set)
    empty = FALSE.node
    reads = [_disjunction([e.guard.node for e in out], empty) for out in aut.edges]
    cyclic_reads = {reads[r] for r in cyclic}
    if not any(reads[q] in cyclic_reads for q in aut.states() if q not in cyclic):
        return aut
    sim = direct_simulation(aut, relaxed=True, budget=budget)
    pred: list[set[int]] = [set() for _ in succ]
    for q, targets in enumerate(succ):
        for t in targets:
            pred[t].add(q)
    target: dict[int, int] = {}
    for q in aut.states():
        if q in cyclic:
            continue
        for r in sorted(sim[q] & cyclic):
            if q not in sim[r]:
                continue
            preds = set(pred[q])
            if not preds.isdisjoint(_closure(succ, {r})):
                continue
            for u in preds:
                succ[u].discard(q)
                succ[u].add(r)
                pred[r].add(u)
            pred[q] = set()
            target[q] = r
            break
    if not target:
        return aut

    def edges_of(c: int) -> list[Edge]:
        return [Edge(target.get(e.dst, e.dst), e.guard, e.marks) for e in aut.edges[c]]

    keep = [q for q in aut.states() if q not in target]
    initial = target.get(aut.initial, aut.initial)
    keep.remove(initial)
    return _rebuild(aut, [initial] + keep, edges_of, initial)


def _transient_depth(aut: Automaton) -> int:
    """The most transient states (states on no cycle) on one path."""
    scc_of, _ = scc_info(aut)
    succ = aut.successors()
    size = Counter(scc_of)
    cyclic = {q for q in aut.states() if q in succ[q] or size[scc_of[q]] > 1}
    depth = [0] * len(succ)
    # an edge never leads to a larger SCC number, and a transient state's successors
    # other than itself are in other SCCs: increasing numbers see successors first
    for q in sorted(range(len(succ)), key=scc_of.__getitem__):
        if q not in cyclic:
            depth[q] = 1 + max((depth[t] for t in succ[q]), default=0)
    return max(depth, default=0)


def _prune_little_brothers(aut: Automaton, sim: list[set[int]] | None = None,
                           budget: int | None = None) -> Automaton:
    """Remove letters of an edge that a strictly better edge of the same state
    reads: one into a strictly simulating state with at least the same marks,
    or into the same state with more marks (Clemente & Mayr's pruning with
    direct simulation, which needs the unrelaxed relation; ``sim`` when it is
    known).  ``aut`` itself when nothing is pruned."""
    if sim is None:
        sim = direct_simulation(aut, relaxed=False, budget=budget)
    edges = []
    changed = False
    empty = FALSE.node
    for out in aut.edges:
        if len(out) < 2:            # no other edge to be better
            edges.append(out)
            continue
        row = []
        nodes = [e.guard.node for e in out]     # (BDD nodes: a row's unions and tests)
        others = _others_nodes(nodes, empty)
        # a long row's edges with at least some marks (an index), and those of each target
        # with a common letter (where a row of 2^n edges into two states has the edges
        # into one state disjoint, GF(p1) & ... & GF(pn)'s, most edges have none)
        long_row = len(out) > MARKS_SCAN
        with_marks = _edges_by_marks(out) if long_row else None
        near = _near_targets(out, nodes, empty) if long_row else None
        for i, e in enumerate(out):
            u = nodes[i]
            if u & others[i] == empty:     # no other edge reads its letters: nothing to prune
                row.append(e)
                continue
            better = empty  # the letters of strictly better edges (set tests before BDD ones)
            above = sim[e.dst]
            if long_row:
                targets = near(i, [d for d in above if e.dst not in sim[d]])
                candidates = [j for j in with_marks(e.marks) if out[j].dst in targets] if targets else ()
            else:
                candidates = range(len(out))
            for j in candidates:
                f = out[j]
                if j == i or e.marks & ~f.marks:
                    continue
                if f.dst == e.dst:  # more marks, or an identical edge (keep the first)
                    if f.marks != e.marks or j < i:
                        better = better | nodes[j]
                elif f.dst in above and e.dst not in sim[f.dst]:
                    better = better | nodes[j]
            guard = u & ~better if better != empty else u
            if guard == u:
                row.append(e)
            elif guard != empty:
                row.append(Edge(e.dst, Guard(guard), e.marks))
        changed = changed or len(row) != len(out) or any(new is not old for new, old in zip(row, out))
        edges.append(row)
    if not changed:
        return aut
    return Automaton(aut.alphabet, edges, initial=aut.initial, num_sets=aut.num_sets,
                     state_based=aut.state_based, state_names=aut.state_names, name=aut.name)


def _near_targets(out: list[Edge], nodes: list, empty):
    """A function giving, for edge ``i`` of ``out`` and states ``strictly_above`` its
    target, the targets whose edges can prune it: its own target where another edge
    into it shares a letter with it, and each of ``strictly_above`` that an edge of
    ``out`` into it does."""
    by_target: dict[int, list[int]] = {}
    for j, f in enumerate(out):
        by_target.setdefault(f.dst, []).append(j)
    union = {d: _disjunction([nodes[j] for j in js], empty) for d, js in by_target.items()}
    others_into_own: dict[int, object] = {}
    for js in by_target.values():
        for j, other in zip(js, _others_nodes([nodes[j] for j in js], empty)):
            others_into_own[j] = other

    def near(i: int, strictly_above: list[int]) -> set[int]:
        u = nodes[i]
        found = {d for d in strictly_above if d in union and u & union[d] != empty}
        if u & others_into_own[i] != empty:
            found.add(out[i].dst)
        return found
    return near


def _edges_by_marks(out: list[Edge]):
    """A function giving, for the marks ``M`` of an edge of ``out``, the indices of the
    edges of ``out`` with at least ``M``: from the supersets of ``M`` among the row's
    marks where they are fewer than its distinct marks, else from a scan of those.
    (The TGBA of ``GFp1 & ... & GFpn`` has a row of 2^n edges with 2^n distinct marks:
    3^n pairs of edges with comparable marks, against 4^n pairs in all; go-theta
    n = 9 spent half its translation time on those pairs.)"""
    by_marks: dict[int, list[int]] = {}
    union = 0
    for j, f in enumerate(out):
        by_marks.setdefault(f.marks, []).append(j)
        union |= f.marks
    if len(by_marks) == 1:
        everything = list(range(len(out)))
        return lambda marks: everything
    keys = list(by_marks)

    def with_marks(marks: int) -> list[int]:
        free = union & ~marks
        if 1 << free.bit_count() >= len(keys):
            return [j for key in keys if not marks & ~key for j in by_marks[key]]
        found: list[int] = []
        sub = free
        while True:             # the submasks of free, each with the marks added
            found.extend(by_marks.get(marks | sub, ()))
            if not sub:
                return found
            sub = (sub - 1) & free
    return with_marks


def backward_simulation(aut: Automaton, budget: int | None = None) -> list[set[int]]:
    """``sim[q]``: the states that backward-simulate ``q`` (``q`` included).

    ``r`` backward-simulates ``q`` when ``q`` is not the initial state or ``r`` is,
    and every edge ``p -(g, M)-> q`` is matched, on each letter of ``g``, by edges
    ``p' -(g', M')-> r`` with ``M ⊆ M'`` and ``p'`` backward-simulating ``p``: then
    every run prefix that ends in ``q`` has a run prefix on the same word that ends
    in ``r`` with at least its marks at every step.  This is the direct simulation
    of the reversed automaton, with the initial state below no other at the start;
    marks are taken as they are (a merge may close cycles through edges between
    SCCs); in a state-based automaton an edge into ``q`` counts with ``q``'s marks.
    ``budget`` as for :func:`direct_simulation`."""
    n = aut.num_states()
    if budget is not None and _transient_depth(aut) > SIMULATION_ROUNDS:
        return [{q} for q in range(n)]      # (as direct_simulation: a round per chain state)
    reversed_aut, marks = _reversed(aut)
    return _signature_simulation(reversed_aut, marks, marks, budget, alone=aut.initial)


def _reversed(aut: Automaton) -> tuple[Automaton, list[list[int]]]:
    """``aut`` with its edges reversed (:func:`_incoming`), and the marks of each reversed edge."""
    into = _incoming(aut)
    reversed_aut = Automaton(aut.alphabet, into, initial=aut.initial, num_sets=aut.num_sets)
    return reversed_aut, [[e.marks for e in row] for row in into]


def _incoming(aut: Automaton) -> list[list[Edge]]:
    """Per state ``q``, its incoming edges as ``Edge(source, guard, marks)``, with the marks
    a step into ``q`` visits: the edge's, or in a state-based automaton ``q``'s (Spot's
    cosimulation of an SBA)."""
    into: list[list[Edge]] = [[] for _ in aut.edges]
    for p, out in enumerate(aut.edges):
        for e in out:
            into[e.dst].append(Edge(p, e.guard, aut.state_marks(e.dst) if aut.state_based else e.marks))
    return into


def backward_reduce(aut: Automaton) -> Automaton:
    """Merge the states that backward-simulate each other (reverse simulation, after
    Somenzi & Bloem, with transition marks); a merged state has all its members'
    edges.  A run of the quotient is a run of ``aut``: by induction on its prefixes,
    every member of the class reached has a run prefix of ``aut`` on the same word
    with at least the quotient run's marks at each step (extend the one that ends
    in the source of the merged edge taken), and these prefixes, a finitely
    branching tree, hold an infinite run (König).  Direct simulation merges states
    with equal futures, this one states with equal pasts.  In a state-based
    automaton a step into a state visits that state's marks
    (:func:`backward_simulation`), so states that backward-simulate each other
    have the same marks and a merged state keeps them.  ``aut`` itself when
    nothing merges, and above :data:`SIMULATION_LIMIT` states.  A deterministic
    automaton is returned as it is: a word's prefix has one run there, so only
    a state itself backward-simulates it (the bounded operators' counter
    chains, deterministic, would pay a refinement for nothing)."""
    n = aut.num_states()
    if n <= 1 or n > SIMULATION_LIMIT or aut.is_deterministic():
        return aut
    # states that backward-simulate each other are entered on the same letters, and a
    # state that backward-simulates another is entered on at least its letters: where
    # neither can be, there is no relation to compute (most calls on the literature set)
    entries = _entry_letters(aut)
    others = [entries[q] for q in range(n) if q != aut.initial]
    if len(set(others)) == len(others):
        return _prune_backward_brothers_locally(aut, entries) if n <= SIMULATION_SMALL else aut
    sim = backward_simulation(aut, None if n <= SIMULATION_SMALL else SIMULATION_WORK)
    pruned = _prune_backward_little_brothers(aut, sim)
    rep = [min(r for r in sim[q] if q in sim[r]) for q in range(n)]   # mutual: an equivalence
    classes = sorted(set(rep), key=lambda c: (c != rep[aut.initial], c))
    if len(classes) == n:
        return aut if pruned is aut else prune(pruned)
    aut = pruned
    number = {c: i for i, c in enumerate(classes)}
    rows: list[list[Edge]] = [[] for _ in classes]
    names: list[list[str]] = [[] for _ in classes]
    for q in range(n):
        rows[number[rep[q]]].extend(Edge(number[rep[e.dst]], e.guard, e.marks) for e in aut.edges[q])
        if aut.state_names is not None:
            names[number[rep[q]]].append(aut.state_names[q])
    # a merged state recognises the union of its members' languages
    labels = [" | ".join(f"({x})" for x in ns) if len(ns) > 1 else ns[0] for ns in names] \
        if aut.state_names is not None else None
    merged = Automaton(aut.alphabet, rows, initial=0, num_sets=aut.num_sets, state_based=aut.state_based,
                       state_names=labels, name=aut.name)
    return prune(merge_edges(merged))


def _prune_backward_brothers_locally(aut: Automaton, entries: list) -> Automaton:
    """:func:`_prune_backward_little_brothers` where no two states can backward-simulate
    each other (no two non-initial states are entered on the same letters), with the
    backward simulation computed only on the pairs of states it needs: those of edges
    into a common state that could be little brothers, and, from each pair, the pairs
    of sources of their incoming edges that could match (a pair's justification needs
    no other), each kept only where ``r`` is entered on every letter of every edge
    into ``p`` by an edge with at least its marks (as a state that backward-simulates
    ``p`` is).  Those candidates hold every pair of the relation they are about, so the
    greatest fixpoint within them, refined on sets first and then letter by letter, is
    the relation there.
    dac-patterns 55 needs it (7 states against Spot's 6).  On the literature set's
    TGBA pass it runs 76 times and prunes in 9; with it the pass takes 3% more
    instructions (the whole relation each time: 5%)."""
    empty = FALSE.node
    n = aut.num_states()
    # (source, letters as a BDD node, marks) per state: tuples for the loops below
    into = [[(e.dst, e.guard.node, e.marks) for e in row] for row in _incoming(aut)]
    sources = [{s for s, _, _ in row} for row in into]
    initial = aut.initial
    shared = {(s, t) for row in sources if len(row) > 1 for s in row if s != initial for t in row if t != s}
    if not shared:
        return aut
    lacking = [~u for u in entries]
    possible: dict[tuple[int, int], bool] = {}

    def could_simulate(p: int, r: int) -> bool:
        """Whether ``r`` may backward-simulate ``p`` (a necessary condition)."""
        known = possible.get((p, r))
        if known is None:
            # (an unmarked edge's letters are among p's entries, so the first test covers it)
            known = possible[p, r] = p != initial and entries[p] & lacking[r] == empty and all(
                not m or u & ~_disjunction([v for _, v, k in into[r] if not m & ~k], empty) == empty
                for _, u, m in into[p])
        return known

    def matching(p: int, r: int) -> Iterator[tuple[int, int]]:
        """The pairs of sources of edges into ``p`` and ``r`` where the second could
        backward-simulate the first and its edge match the other's (tests by cost)."""
        for s, u, m in into[p]:
            for t, v, k in into[r]:
                if t != s and not m & ~k and could_simulate(s, t) and u & v != empty:
                    yield s, t
    # the pairs of states that share a target and might be related, before any edge
    # is looked at (most automata have none)
    if not any(could_simulate(s, t) for s, t in shared):
        return aut
    work = [pair for q in range(n) if len(sources[q]) > 1 for pair in matching(q, q)]
    if not work:
        return aut
    seen = set(work)
    while work:
        for pair in matching(*work.pop()):
            if pair not in seen:
                seen.add(pair)
                work.append(pair)
    # the refinement without letters first, on sets alone: a pair needs, for each edge
    # into p, an edge into r with at least its marks from the same source or from one
    # of a pair still in (most pairs go here, with no BDD operation)
    alive = seen
    changed = True
    while changed and alive:
        changed = False
        for p, r in list(alive):
            if not all(any(not m & ~k and (t == s or (s, t) in alive) for t, _, k in into[r]) for s, _, m in into[p]):
                alive.discard((p, r))
                changed = True
    # then with letters, on the pairs left alone: each letter of each edge into p needs
    # an edge into r with at least its marks from the same source or one of a pair still in
    # (the definition; no other pair can justify one, so this is the relation there)
    changed = True
    while changed and alive:
        changed = False
        for p, r in list(alive):
            for s, u, m in into[p]:
                cover = _disjunction([v for t, v, k in into[r] if not m & ~k and (t == s or (s, t) in alive)], empty)
                if u & ~cover != empty:
                    alive.discard((p, r))
                    changed = True
                    break
    if not alive:
        return aut
    sim = [{q} for q in range(n)]
    for p, r in alive:
        sim[p].add(r)
    pruned = _prune_backward_little_brothers(aut, sim)
    return aut if pruned is aut else prune(pruned)


def _prune_backward_little_brothers(aut: Automaton, sim: list[set[int]]) -> Automaton:
    """Remove letters of an edge ``p -(g, M)-> q`` that an edge ``p' -(g', M')-> q`` into
    the same state also reads, with ``M ⊆ M'`` and ``p'`` strictly backward-simulating
    ``p`` (``sim``: :func:`backward_simulation`'s relation): Clemente & Mayr's pruning
    with backward simulation, which Spot's cosimulation does as it builds its quotient.
    Every run prefix that ends in ``q`` is matched, step by step with at least its marks,
    by one of the pruned automaton that ends in ``q`` (by induction on the length, taking
    among the edges into ``q`` that dominate the last one a maximal one, which is kept;
    the relation is strict, so one exists), and such prefixes of an accepting run hold an
    accepting run (König).  dac-patterns 55: Spot's 6 states, not 7.  ``aut`` itself when
    nothing is pruned."""
    empty = FALSE.node
    into: list[list[tuple[int, int]]] = [[] for _ in aut.edges]     # (source, index in its row)
    for p, out in enumerate(aut.edges):
        for i, e in enumerate(out):
            into[e.dst].append((p, i))
    # state-based: every edge into q visits q's marks, so marks never tell edges into q apart
    marks_matter = not aut.state_based
    removed: dict[tuple[int, int], object] = {}     # (source, index) -> the letters to remove
    for row in into:
        if len(row) < 2:
            continue
        for p, i in row:
            e = aut.edges[p][i]
            better = empty
            for r, j in row:
                if r == p or r not in sim[p] or p in sim[r]:
                    continue
                f = aut.edges[r][j]
                if marks_matter and e.marks & ~f.marks:
                    continue
                better = better | f.guard.node
            if better != empty and e.guard.node & better != empty:
                removed[p, i] = better
    if not removed:
        return aut
    edges = []
    for p, out in enumerate(aut.edges):
        row = []
        for i, e in enumerate(out):
            if (p, i) not in removed:
                row.append(e)
                continue
            guard = e.guard.node & ~removed[p, i]
            if guard != empty:
                row.append(Edge(e.dst, Guard(guard), e.marks))
        edges.append(row)
    return Automaton(aut.alphabet, edges, initial=aut.initial, num_sets=aut.num_sets,
                     state_based=aut.state_based, state_names=aut.state_names, name=aut.name)


def _entry_letters(aut: Automaton) -> list:
    """Per state, the BDD node of the letters its incoming edges read."""
    entries = [FALSE.node] * aut.num_states()
    for out in aut.edges:
        for e in out:
            entries[e.dst] = entries[e.dst] | e.guard.node
    return entries


def _others_nodes(nodes: list, empty) -> list:
    """For each BDD node of a row's guards, the union of the others (prefix and suffix unions)."""
    before, union = [], empty
    for u in nodes:
        before.append(union)
        union = union | u
    others, after = [empty] * len(nodes), empty
    for i in range(len(nodes) - 1, -1, -1):
        others[i] = before[i] | after
        after = after | nodes[i]
    return others


def _topological_depth(aut: Automaton, scc_of: list[int]) -> dict[int, int]:
    """Position of every SCC in a topological order of the SCC graph: the
    reverse of :meth:`~ltlmon.automata.automaton.Automaton.scc_numbers`' order
    (an edge never leads to a larger number)."""
    top = max(scc_of, default=0)
    return {s: top - s for s in set(scc_of)}


def cleanup_acceptance(aut: Automaton) -> Automaton:
    """Remove acceptance sets that every accepting run visits anyway.

    Set ``k`` is redundant when, in every SCC, each internal edge in some
    other kept set ``j`` is also in ``k`` (Inf(j) implies Inf(k) there), or
    when ``k`` is on every internal edge of the SCC.
    """
    if aut.num_sets <= 1 or aut.state_based:
        return aut
    scc_of, accepting = scc_info(aut)
    internal: list[list[int]] = {}
    for q, out in enumerate(aut.edges):
        for e in out:
            if scc_of[e.dst] == scc_of[q]:
                internal.setdefault(scc_of[q], []).append(e.marks)
    kept = list(range(aut.num_sets))
    for k in range(aut.num_sets):
        others = [j for j in kept if j != k]

        def redundant_in(marks_list: list[int]) -> bool:
            if all(m >> k & 1 for m in marks_list):
                return True
            return any(all(m >> k & 1 for m in marks_list if m >> j & 1) for j in others)

        if others and all(redundant_in(ms) for ms in internal.values()):
            kept.remove(k)
    if len(kept) == aut.num_sets:
        return aut
    remap = {k: i for i, k in enumerate(kept)}

    def squash(m: int) -> int:
        out = 0
        for k, i in remap.items():
            if m >> k & 1:
                out |= 1 << i
        return out

    edges = [[Edge(e.dst, e.guard, squash(e.marks)) for e in out] for out in aut.edges]
    result = Automaton(aut.alphabet, edges, initial=aut.initial, num_sets=len(kept),
                       state_based=False, state_names=aut.state_names, name=aut.name)
    # the same graph; an SCC accepting before still sees every kept set, one that was
    # not still misses one (a set goes only where others imply it or it is everywhere)
    _same_sccs(result, scc_of, accepting)
    return result


def scc_acceptance_sets(aut: Automaton) -> Automaton:
    """Fewer acceptance sets, SCC by SCC (an accepting run ends in one SCC, and only
    the edges inside it count).

    In an SCC, set ``k`` is not needed when it is on every internal edge, or when
    the internal edges in some other needed set ``j`` are all in ``k`` too (Inf(j)
    implies Inf(k) there).  Where every cycle of the SCC that visits all its needed
    sets takes an edge that carries them all, those edges alone are one set that
    does the same (:func:`_one_set_suffices`).  The sets of each accepting SCC are
    then renumbered from 0, and the numbers beyond an SCC's own go on all its
    internal edges: the automaton needs as many sets as the SCC that needs most (at
    least one), whichever sets those are (``G(a -> F b) & ... U G c``: one SCC waits
    for ``F b``, the other for the ``U``: one set for both).  Edges of other SCCs and
    between SCCs keep no marks (on no accepting cycle, or on no cycle).
    """
    if aut.num_sets <= 1 or aut.state_based:
        return aut
    scc_of, accepting = scc_info(aut)
    internal: dict[int, list[tuple[int, int, int]]] = {}
    for q, out in enumerate(aut.edges):
        for e in out:
            if scc_of[e.dst] == scc_of[q]:
                internal.setdefault(scc_of[q], []).append((q, e.dst, e.marks))
    needed: dict[int, list[int]] = {}
    for c, ok in enumerate(accepting):
        if ok:
            sets = _needed_sets([m for _, _, m in internal[c]], aut.num_sets)
            needed[c] = sets if len(sets) < 2 or not _one_set_suffices(internal[c], sets) else [sets]
    count = max(1, max((len(n) for n in needed.values()), default=0))
    if count >= aut.num_sets:
        return aut
    full = (1 << count) - 1

    def renumber(c: int, m: int) -> int:
        sets = needed[c]
        out = full & ~((1 << len(sets)) - 1)       # the numbers this SCC does not use
        for i, k in enumerate(sets):
            if _carries(m, k):
                out |= 1 << i
        return out

    edges = [[Edge(e.dst, e.guard, renumber(scc_of[q], e.marks)
                   if scc_of[e.dst] == scc_of[q] and scc_of[q] in needed else 0) for e in out]
             for q, out in enumerate(aut.edges)]
    return Automaton(aut.alphabet, edges, initial=aut.initial, num_sets=count,
                     state_based=False, state_names=aut.state_names, name=aut.name)


def _carries(marks: int, k: int | list[int]) -> bool:
    """Whether ``marks`` hold set ``k``, or every set of the list ``k``."""
    if isinstance(k, list):
        return all(marks >> j & 1 for j in k)
    return bool(marks >> k & 1)


def _needed_sets(marks: list[int], num_sets: int) -> list[int]:
    """The acceptance sets that the internal edges ``marks`` of an accepting SCC need:
    less each set on every edge, and each set that another needed one implies."""
    needed = [k for k in range(num_sets) if not all(m >> k & 1 for m in marks)]
    for k in list(needed):
        others = [j for j in needed if j != k]
        if any(all(m >> k & 1 for m in marks if m >> j & 1) for j in others):
            needed.remove(k)
    return needed


def _one_set_suffices(edges: list[tuple[int, int, int]], sets: list[int]) -> bool:
    """Whether every cycle of the SCC with internal ``edges`` (source, target, marks)
    that visits each of ``sets`` also takes an edge that carries them all: then
    Inf(those edges) is the SCC's acceptance (the converse is plain).  So when the
    edges without all of them hold no cycle that visits each one."""
    partial = [(p, q, m) for p, q, m in edges if not _carries(m, sets)]
    states = sorted({p for p, _, _ in partial} | {q for _, q, _ in partial})
    index = {q: i for i, q in enumerate(states)}
    succ: list[list[int]] = [[] for _ in states]
    for p, q, _ in partial:
        succ[index[p]].append(index[q])
    component = scc_numbers(succ)
    seen: dict[int, int] = {}
    for p, q, m in partial:
        c = component[index[p]]
        if c == component[index[q]]:
            seen[c] = seen.get(c, 0) | m
    wanted = sum(1 << k for k in sets)
    return all(m & wanted != wanted for m in seen.values())
