"""Limit-deterministic Büchi automata (LDBA) by semi-determinisation.

Input: a transition-based Büchi automaton A.  If A is already
semi-deterministic (every state reachable from an accepting SCC is
deterministic) it is kept as it is.  Otherwise (Courcoubetis & Yannakakis's
breakpoint construction, restricted to SCCs as in Seminator):

* the initial part is never accepting.  With ``jumps="letter"`` it is A
  itself and every edge of A into an accepting SCC C also jumps, on the same
  letters, to the deterministic state ``(C, {q}, ∅)`` of its target q (a plain
  Büchi automaton).  With ``jumps="epsilon"`` it is the subset construction of
  A, deterministic as the product MDPs of LDBA-based RL need, and a subset S
  jumps without reading a letter to ``(C, {q}, ∅)`` for each q in S;
* where A is deterministic inside C, the jump goes to a copy of C instead
  (a single run needs no breakpoint);
* states of A from which every reachable state is deterministic ("good"
  states, Seminator 2's reuse of good SCCs) are kept as they are, with their
  marks, and belong to the deterministic part: an edge of the initial part
  into one goes there directly (letter jumps), or the subset holds it only to
  jump to it and does not follow it further (ε-jumps); an accepting run that
  enters them is followed exactly;
* a deterministic state ``(C, L, R)`` follows all runs of A from L that stay
  in C; R holds the states reached by runs that took an accepting edge since
  the last breakpoint.  When R catches up with L, the edge is accepting and R
  restarts empty.

A breakpoint state drops every state q of L for which it holds another r
that directly simulates q inside C (A restricted to C, marks included) and
is in R if q is (of equivalent ones the least is kept).  This keeps
soundness (kept states are still reached along A's edges, R ones along an
accepting edge since the last breakpoint) and completeness: by induction
every state of the unpruned sets is dominated, with its R status, by a kept
one, so a kept state that never gets into R (π below) is never reachable
from an accepting edge of ρ (else a caught state would dominate it and it
would have been dropped), which is all the argument below needs.  With
generalised Büchi input (several acceptance sets) R follows one set at a
time: when it catches up with L the next set is followed, and an accepting
edge marks the return to the first.

The result is reduced by simulation (:func:`simulation_reduce`; with
ε-jumps, on the automaton where a jump reads a letter of its own) and the
reduced automaton kept where it is smaller and still a valid LDBA.

An accepting run eventually stays in one accepting SCC; jumping there late
enough makes the breakpoint run accept, and breakpoints infinitely often
imply an accepting run of A inside C (König's lemma).

Jumps into a breakpoint component may be restricted to A's accepting edges
inside C (with ε-jumps: to the targets of such edges), as Seminator's cut
edges.  Let ρ be an accepting run, inside C from some point.  A jump along
an accepting edge of ρ into ``({ρ_j}, ∅)`` that sees finitely many
breakpoints leaves, after the last one, an infinite path π whose states are
never in R (König's lemma again); the next accepting edge of ρ puts ρ's
successor, and everything reachable from it in C, into R, so a jump along
that edge tracks, from then on, a set that lacks π's state at every step.
Each failed jump so removes a state from the sets of the next, so one of
the first |C| jumps along ρ's accepting edges succeeds.  semi_determinize
builds both variants (all edges, accepting edges only) and keeps the smaller.
"""

from __future__ import annotations

import networkx as nx

from ..automata.automaton import Automaton, Edge
from ..automata.explore import Exploration
from ..automata.guards import FALSE, Alphabet, Guard
from ..errors import TranslationError
from .powerset import split_letters
from .reduce import direct_simulation, scc_info, simulation_reduce

JUMP_STYLES = ("letter", "epsilon")
MAX_STATES = 20_000


def deterministic_states(aut: Automaton) -> set[int]:
    """States reachable from an accepting SCC (they must all be deterministic in an LDBA)."""
    scc_of, accepting = scc_info(aut)
    graph = aut.graph()
    seeds = {q for q in aut.states() if accepting[scc_of[q]]}
    closure = set(seeds)
    for q in seeds:
        closure |= nx.descendants(graph, q)
    return closure


def is_semi_deterministic(aut: Automaton) -> bool:
    """Every state reachable from an accepting SCC is deterministic, and no
    ε-transition leaves such a state."""
    for q in deterministic_states(aut):
        seen = FALSE
        for e in aut.edges[q]:
            if seen & e.guard:
                return False
            seen |= e.guard
        if aut.epsilon is not None and aut.epsilon[q]:
            return False
    return True


def semi_determinize(aut: Automaton, jumps: str = "letter") -> Automaton:
    """An equivalent LDBA (one acceptance set) of the transition-based
    (generalised) Büchi automaton ``aut``."""
    return semi_determinize_best([aut], jumps)


def semi_determinize_best(inputs: list[Automaton], jumps: str = "letter",
                          reduce_best: int | None = None) -> Automaton:
    """The smallest LDBA that :func:`semi_determinize` can make from any of
    ``inputs`` (equivalent automata): an input that is already
    semi-deterministic is kept as it is; the others are built with both jump
    sets (every edge into an accepting SCC, accepting edges only: neither
    always gives the smaller automaton), and the ``reduce_best`` smallest
    built automata (default :data:`REDUCE_BEST`) are reduced by simulation."""
    if jumps not in JUMP_STYLES:
        raise ValueError(f"unknown jump style {jumps!r}; expected one of {', '.join(JUMP_STYLES)}")
    results, built = [], []
    for aut in inputs:
        if aut.num_sets < 1 or aut.state_based:
            raise ValueError("semi_determinize expects a transition-based (generalised) Büchi automaton "
                             "(at least one acceptance set)")
        if aut.num_sets == 1 and is_semi_deterministic(aut):
            result = Automaton(aut.alphabet, aut.edges, initial=aut.initial, num_sets=1,
                               state_names=aut.state_names, name=aut.name)
            result.jumps = "letter"
            result.deterministic_part = frozenset(deterministic_states(result))
            results.append(result)
        else:
            built += [_Builder(aut, jumps, marked_jumps=m).build() for m in JUMP_EDGES]
    built.sort(key=_size)
    if built:
        ratio = REDUCE_RATIO if reduce_best is None else reduce_best
        results += [_reduced(b, jumps) for b in built if b.num_states() <= ratio * built[0].num_states()]
    return min(results, key=_size)


def _size(aut: Automaton) -> tuple[int, int]:
    return aut.num_states(), aut.num_edges() + sum(map(len, aut.epsilon or ()))


# Which jump sets semi_determinize tries (True: accepting edges only).
JUMP_EDGES = (False, True)
# How many of the automata built by semi_determinize_best are reduced.
REDUCE_RATIO = 1.5


def _reduced(built: Automaton, jumps: str) -> Automaton:
    if jumps == "letter":
        # Simulation-based reductions may merge states; keep their result
        # only if it is still semi-deterministic (and smaller).
        reduced = _reduce(built)
        if reduced.num_states() < built.num_states() and is_semi_deterministic(reduced):
            reduced.jumps = "letter"
            reduced.deterministic_part = frozenset(deterministic_states(reduced))
            return reduced
    else:
        reduced = _reduce_with_jumps(built)
        if reduced is not None and reduced.num_states() < built.num_states():
            return reduced
    return built


def _reduce(aut: Automaton) -> Automaton:
    """:func:`simulation_reduce` until nothing changes, at most :data:`REDUCE_ROUNDS` times
    (on the benchmark set a third round never removed a state)."""
    for _ in range(REDUCE_ROUNDS):
        before = aut.num_states(), aut.num_edges()
        aut = simulation_reduce(aut)
        if (aut.num_states(), aut.num_edges()) == before:
            return aut
    return aut


REDUCE_ROUNDS = 2


def _reduce_with_jumps(aut: Automaton) -> Automaton | None:
    """:func:`simulation_reduce` of an LDBA with ε-jumps, or None where the
    result is not a valid one (see :func:`_epsilon_part`).

    The jumps become edges on a letter of their own (an extra atom, true on
    jumps and false on every other edge), so that the reductions, which
    preserve the language over that larger alphabet, preserve the LDBA's:
    its words are those of the larger automaton with the jump letters erased.
    The quotient and the redirections only redirect edges and the little
    brothers only remove some, so a deterministic initial part stays
    deterministic; whatever else comes out is checked.
    """
    n = len(aut.alphabet.atoms)
    name = "__jump__"
    while name in aut.alphabet.atoms:
        name += "_"
    wide = Alphabet(tuple(aut.alphabet.atoms) + (name,))
    jump = wide.var(n)
    edges = [[Edge(e.dst, e.guard & ~jump, e.marks) for e in out] + [Edge(t, jump, 0) for t in aut.epsilon[q]]
             for q, out in enumerate(aut.edges)]
    reduced = _reduce(Automaton(wide, edges, num_sets=1, state_names=aut.state_names, name=aut.name))
    letters, epsilon = [], []
    for out in reduced.edges:
        row, eps = [], []
        for e in out:
            on_letters, on_jump = e.guard.cofactor(n, False), e.guard.cofactor(n, True)
            if on_letters:
                row.append(Edge(e.dst, on_letters, e.marks))
            if on_jump:
                if not on_jump.is_true() or e.marks:
                    return None  # not a jump any more
                eps.append(e.dst)
        letters.append(row)
        epsilon.append(eps)
    result = Automaton(aut.alphabet, letters, initial=reduced.initial, num_sets=1,
                       state_names=reduced.state_names, name=aut.name, epsilon=epsilon)
    det = _epsilon_part(result)
    if det is None:
        return None
    result.jumps = "epsilon"
    result.deterministic_part = det
    return result


def _epsilon_part(aut: Automaton) -> frozenset[int] | None:
    """The deterministic part of an LDBA with ε-jumps: the states reachable
    from a jump target or an accepting SCC; None unless it is closed under
    letters and deterministic, has no jumps, every state is deterministic on
    letters and acceptance marks are only on its edges."""
    graph = aut.graph()
    scc_of, accepting = scc_info(aut)
    seeds = {t for eps in aut.epsilon for t in eps} | {q for q in aut.states() if accepting[scc_of[q]]}
    det = set(seeds)
    for q in seeds:
        det |= nx.descendants(graph, q)
    for q in aut.states():
        if q in det and aut.epsilon[q]:
            return None
        if q not in det and any(e.marks for e in aut.edges[q]):
            return None
        seen = FALSE
        for e in aut.edges[q]:
            if seen & e.guard:
                return None
            seen |= e.guard
    return frozenset(det)


class _Builder:
    def __init__(self, aut: Automaton, jumps: str, reuse: bool = True, marked_jumps: bool = True,
                 prune_simulated: bool = True):
        self.aut = aut
        self.jumps = jumps
        self.marked_jumps = marked_jumps
        self.full = aut.alphabet.full
        self.scc_of, accepting = scc_info(aut)
        self.targets = {q for q in aut.states() if accepting[self.scc_of[q]]}
        # Into a breakpoint component, jumps along accepting edges inside C
        # suffice (see the module): with ε-jumps, to their targets.
        self.landing = {e.dst for q in aut.states() for e in aut.edges[q]
                        if e.marks and self.scc_of[e.dst] == self.scc_of[q]}
        # States from which A is deterministic all the way: they serve as they
        # are, in both parts, and need neither a copy in the initial part nor
        # a breakpoint ("reuse good SCCs").
        # With several acceptance sets neither is kept as it is (the breakpoint
        # construction degeneralises them).
        generalised = aut.num_sets > 1
        self.good = _deterministic_downstream(aut) if reuse and not generalised else set()
        # Inside an SCC where A is deterministic a single run needs no breakpoint.
        self.deterministic_scc = ({c for c in set(self.scc_of) if self._deterministic_inside(c)}
                                  if not generalised else set())
        self.states: Exploration[tuple] = Exploration(limit=MAX_STATES, too_many=_too_many)
        self.prune_simulated = prune_simulated
        self.simulated_by: dict[int, dict[int, set[int]]] = {}

    def _deterministic_inside(self, scc: int) -> bool:
        for q in self.aut.states():
            if self.scc_of[q] != scc:
                continue
            seen = FALSE
            for e in self.aut.edges[q]:
                if self.scc_of[e.dst] == scc:
                    if seen & e.guard:
                        return False
                    seen |= e.guard
        return True

    def state(self, key: tuple) -> int:
        return self.states.number(key)

    def may_jump(self, q: int, source: int | None = None, edge: Edge | None = None) -> bool:
        """Whether to jump to q (along ``edge`` from ``source``, with letter jumps)."""
        if not self.marked_jumps or q in self.good or self.scc_of[q] in self.deterministic_scc:
            return True
        if edge is None:
            return q in self.landing
        return bool(edge.marks) and self.scc_of[source] == self.scc_of[q]

    def jump_target(self, q: int) -> int:
        if q in self.good:
            return self.state(("G", q))
        if self.scc_of[q] in self.deterministic_scc:
            return self.state(("C", q))
        return self.state(("D", self.scc_of[q], frozenset((q,)), frozenset(), 0))

    def build(self) -> Automaton:
        aut = self.aut
        # With letter jumps the initial part may stay nondeterministic: it is
        # A itself.  ε-jumps come with a deterministic initial part (the
        # subset construction), as the product MDPs of LDBA-based RL need.
        self.state(("N", frozenset((aut.initial,))) if self.jumps == "epsilon" else ("A", aut.initial))
        edges: list[list[Edge]] = []
        epsilon: list[list[int]] = []
        for _, key in self.states:
            if key[0] == "N":
                row, eps = self.expand_initial(key[1])
            elif key[0] == "A":
                row, eps = self.expand_original(key[1]), []
            elif key[0] == "C":
                row, eps = self.expand_copy(key[1]), []
            elif key[0] == "G":
                row, eps = self.expand_good(key[1]), []
            else:
                row, eps = self.expand_deterministic(*key[1:]), []
            edges.append(row)
            epsilon.append(eps)
        names = [self.describe(k) for k in self.states.keys]
        result = Automaton(aut.alphabet, edges, num_sets=1, state_names=names, name=aut.name,
                           epsilon=epsilon if self.jumps == "epsilon" else None)
        det = {i for i, k in enumerate(self.states.keys) if k[0] in ("C", "D", "G")}
        return _prune(result, det, self.jumps)

    def expand_initial(self, subset: frozenset[int]) -> tuple[list[Edge], list[int]]:
        # A good state is in the subset only to be jumped to: from there on
        # the jump follows A itself, so its successors need no tracking.
        out = [e for q in sorted(subset - self.good) for e in self.aut.edges[q]]
        row: list[Edge] = []
        successors: dict[frozenset[int], int] = {}
        for part, members in split_letters([e.guard for e in out], self.full):
            target = frozenset(out[m].dst for m in members)
            successors[target] = successors.get(target, FALSE) | part
            if self.jumps == "letter":
                for q in sorted({out[m].dst for m in members} & self.targets):
                    row.append(Edge(self.jump_target(q), part, 0))
        for target, guard in successors.items():
            if target:
                row.append(Edge(self.state(("N", target)), guard, 0))
        eps = ([self.jump_target(q) for q in sorted(subset & (self.targets | self.good)) if self.may_jump(q)]
               if self.jumps == "epsilon" else [])
        return _join(row), eps

    def expand_original(self, q: int) -> list[Edge]:
        """A state of the nondeterministic initial part: A's edges, without
        acceptance, plus a letter jump along every edge into an accepting SCC."""
        row = []
        for e in self.aut.edges[q]:
            if e.dst in self.good:  # A itself from there on
                row.append(Edge(self.state(("G", e.dst)), e.guard, 0))
                continue
            row.append(Edge(self.state(("A", e.dst)), e.guard, 0))
            if e.dst in self.targets and self.may_jump(e.dst, q, e):
                row.append(Edge(self.jump_target(e.dst), e.guard, 0))
        return _join(row)

    def expand_copy(self, q: int) -> list[Edge]:
        """A state of a deterministic accepting SCC, followed as it is."""
        c = self.scc_of[q]
        return _join([Edge(self.state(("C", e.dst)), e.guard, e.marks)
                      for e in self.aut.edges[q] if self.scc_of[e.dst] == c])

    def expand_good(self, q: int) -> list[Edge]:
        """A state from which A is deterministic: A's edges, with their marks."""
        return _join([Edge(self.state(("G", e.dst)), e.guard, e.marks) for e in self.aut.edges[q]])

    def expand_deterministic(self, scc: int, tracked: frozenset[int], seen: frozenset[int],
                             level: int) -> list[Edge]:
        """R (``seen``) holds the states reached since the last breakpoint by
        runs that took an edge of acceptance set ``level``; when it catches up
        with L the level moves on, and back to 0 with an accepting edge
        after the last set (one level, always 0, with a Büchi input)."""
        out = [(e, q in seen) for q in sorted(tracked) for e in self.aut.edges[q] if self.scc_of[e.dst] == scc]
        bit = 1 << level
        row = []
        for part, members in split_letters([e.guard for e, _ in out], self.full):
            if not members:
                continue
            nxt = frozenset(out[m][0].dst for m in members)
            caught = frozenset(out[m][0].dst for m in members if out[m][0].marks & bit or out[m][1])
            if self.prune_simulated:
                nxt, caught = self.prune(scc, nxt, caught)
            if caught == nxt:
                following = (level + 1) % self.aut.num_sets
                row.append(Edge(self.state(("D", scc, nxt, frozenset(), following)), part, int(following == 0)))
            else:
                row.append(Edge(self.state(("D", scc, nxt, caught, level)), part, 0))
        return _join(row)

    def prune(self, scc: int, tracked: frozenset[int], seen: frozenset[int]) -> tuple[frozenset[int], frozenset[int]]:
        """Drop from a breakpoint state the states q for which it also holds
        an r that simulates q inside C (direct simulation, marks included)
        and is in R if q is; of equivalent ones the least is kept.  Every
        run of the full sets is then matched, step by step and with at least
        its R status, by a run of the kept ones, so a run π of tracked
        states that never gets into R cannot meet the descendants of an
        accepting edge of ρ, and the argument of the module goes through."""
        sim = self.simulation(scc)
        drop = set()
        for q in tracked:
            for r in sim[q]:
                if r == q or r not in tracked or (q in seen and r not in seen):
                    continue
                equivalent = q in sim[r] and (r in seen) == (q in seen)
                if not equivalent or r < q:
                    drop.add(q)
                    break
        if not drop:
            return tracked, seen
        return tracked - drop, seen - drop

    def simulation(self, scc: int) -> dict[int, set[int]]:
        """For each state q of C the states of C that directly simulate q in A restricted to C."""
        sim = self.simulated_by.get(scc)
        if sim is None:
            members = [q for q in self.aut.states() if self.scc_of[q] == scc]
            index = {q: i for i, q in enumerate(members)}
            edges = [[Edge(index[e.dst], e.guard, e.marks) for e in self.aut.edges[q] if e.dst in index]
                     for q in members]
            inside = Automaton(self.aut.alphabet, edges, num_sets=self.aut.num_sets)
            relation = direct_simulation(inside, relaxed=False)
            sim = self.simulated_by[scc] = {q: {members[i] for i in relation[index[q]]} for q in members}
        return sim

    def describe(self, key: tuple) -> str:
        names = self.aut.state_names
        if key[0] in ("A", "C", "G"):
            label = names[key[1]] if names is not None else str(key[1])
            return label if key[0] == "A" else f"[{label}]"
        if key[0] == "N":
            return "{" + ",".join(map(str, sorted(key[1]))) + "}"
        _, _, tracked, seen, level = key
        text = "({" + ",".join(map(str, sorted(tracked))) + "}, {" + ",".join(map(str, sorted(seen))) + "}"
        return text + (f", {level})" if self.aut.num_sets > 1 else ")")


def _deterministic_downstream(aut: Automaton) -> set[int]:
    """The states from which every reachable state (itself included) is deterministic."""
    graph = aut.graph()
    bad = set()
    for q in aut.states():
        seen = FALSE
        for e in aut.edges[q]:
            if seen & e.guard:
                bad.add(q)
                break
            seen |= e.guard
    todo = list(bad)
    while todo:  # one backward search from all of them
        for p in graph.predecessors(todo.pop()):
            if p not in bad:
                bad.add(p)
                todo.append(p)
    return set(aut.states()) - bad


def _too_many(limit: int) -> TranslationError:
    return TranslationError(f"the LDBA would have more than {limit} states")


def _join(row: list[Edge]) -> list[Edge]:
    merged: dict[tuple[int, int], Guard] = {}
    for e in row:
        merged[(e.dst, e.marks)] = merged.get((e.dst, e.marks), FALSE) | e.guard
    return [Edge(d, g, m) for (d, m), g in merged.items()]


def _prune(aut: Automaton, det: set[int], jumps: str) -> Automaton:
    """Keep the states that are reachable and can reach an accepting cycle."""
    graph = aut.graph()
    if aut.epsilon is not None:
        for q, eps in enumerate(aut.epsilon):
            graph.add_edges_from((q, t, {"marks": 0}) for t in eps)
    reachable = nx.descendants(graph, aut.initial) | {aut.initial}
    good = set()
    for scc in nx.strongly_connected_components(graph):
        if any(v in scc and data["marks"] for u in scc for v, data in graph[u].items()):
            good |= scc
    useful = set(good)
    for q in good:
        useful |= nx.ancestors(graph, q)
    keep = [aut.initial] + sorted((reachable & useful) - {aut.initial})
    if aut.initial not in useful:
        empty = Automaton(aut.alphabet, [[]], num_sets=1, name=aut.name,
                          epsilon=[[]] if aut.epsilon is not None else None)
        empty.jumps, empty.deterministic_part = jumps, frozenset()
        return empty
    number = {q: i for i, q in enumerate(keep)}
    edges = [[Edge(number[e.dst], e.guard, e.marks) for e in aut.edges[q] if e.dst in number] for q in keep]
    epsilon = None
    if aut.epsilon is not None:
        epsilon = [[number[t] for t in aut.epsilon[q] if t in number] for q in keep]
    result = Automaton(aut.alphabet, edges, num_sets=1, name=aut.name, epsilon=epsilon,
                       state_names=[aut.state_names[q] for q in keep])
    result.jumps = jumps
    result.deterministic_part = frozenset(number[q] for q in keep if q in det)
    return result
