"""Degeneralisation: generalised Büchi to Büchi, state- or transition-based.

States of the result are pairs ``(q, level)``; the level counts which
acceptance sets have been seen since the last accepting moment.  Levels are
per SCC: inside an accepting SCC only the sets that are not on every one of
its edges need a level, so an SCC whose every edge is accepting costs no
copies, and a non-accepting SCC gets a single copy.

* State-based: level ``len(levels)`` is the accepting copy of a state; its
  successors are those of level 0, so a run entering an SCC starts there.
* Transition-based: the edge that completes a round is accepting; the sets
  it carries may also count towards the next round (``carry``), and then the
  initial state starts at the level such an edge into it gives.

Any level is correct when a run enters a new SCC, so the first level created
for a state is reused for later entries (Spot's "level cache").
"""

from __future__ import annotations

from ..automata.automaton import Automaton, Edge
from ..automata.explore import Exploration
from .reduce import scc_info


def degeneralize(aut: Automaton, state_based: bool = True, carry: bool = False,
                 reverse: bool = False, limit: int | None = None) -> Automaton:
    """An equivalent Büchi automaton (one acceptance set).

    ``carry`` (transition-based only): let the sets on the edge that completes
    a round count towards the next round too.  ``reverse``: wait for the
    acceptance sets in descending order instead of ascending.  Sound either
    way; which gives the smaller automaton depends on the automaton.  More than
    ``limit`` states raise :class:`~ltlmon.errors.TooLarge`.
    """
    if aut.num_sets == 1 and aut.state_based == state_based:
        return aut
    scc_of, accepting = scc_info(aut)
    common: dict[int, int] = {}
    for q, out in enumerate(aut.edges):
        s = scc_of[q]
        for e in out:
            if scc_of[e.dst] == s:
                common[s] = common.get(s, aut.all_marks) & e.marks
    levels: dict[int, list[int]] = {}
    for s, ok in enumerate(accepting):
        if ok:
            levels[s] = [k for k in range(aut.num_sets) if not common.get(s, 0) >> k & 1]
            if reverse:
                levels[s].reverse()

    states: Exploration[tuple[int, int]] = Exploration(limit=limit)
    first_level: dict[int, int] = {}  # the level q was first reached with

    def state(q: int, level: int) -> int:
        i = states.number((q, level))
        first_level.setdefault(q, level)
        return i

    def entry_level(q: int) -> int:
        if q in first_level:
            return first_level[q]
        lv = levels.get(scc_of[q])
        if lv is None:
            return 0
        return len(lv) if state_based else 0

    initial_level = _initial_level(aut, scc_of, levels.get(scc_of[aut.initial])) if carry and not state_based \
        else entry_level(aut.initial)
    state(aut.initial, initial_level)
    rows: list[list[Edge]] = []
    for _, (q, level) in states:
        lv = levels.get(scc_of[q])
        row = []
        for e in aut.edges[q]:
            inside = scc_of[e.dst] == scc_of[q]
            mark = 0
            if not inside:
                nxt = entry_level(e.dst)
            elif lv is None:
                nxt = 0
            elif state_based:
                nxt = _advance(0 if level == len(lv) else level, e.marks, lv, len(lv))
            else:
                nxt = _advance(level, e.marks, lv, len(lv))
                if nxt == len(lv):
                    mark = 1
                    nxt = _advance(0, e.marks, lv, len(lv) - 1) if carry and lv else 0
            row.append(Edge(state(e.dst, nxt), e.guard, mark))
        rows.append(row)
    order = states.keys
    if state_based:
        accepting_state = [scc_of[q] in levels and level == len(levels[scc_of[q]]) for q, level in order]
        rows = [[Edge(e.dst, e.guard, 1 if accepting_state[src] else 0) for e in row]
                for src, row in enumerate(rows)]
    names = None
    if aut.state_names is not None:
        names = [f"{aut.state_names[q]} [{level}]" for q, level in order]
    return Automaton(aut.alphabet, rows, initial=0, num_sets=1, state_based=state_based,
                     state_names=names, name=aut.name)


def _advance(level: int, marks: int, lv: list[int], stop: int) -> int:
    """The level after ``level`` on an edge with ``marks``: past each set of ``lv``
    in turn that the edge carries, up to ``stop``."""
    while level < stop and marks >> lv[level] & 1:
        level += 1
    return level


def _initial_level(aut: Automaton, scc_of: list[int], lv: list[int] | None) -> int:
    """The initial state's level for a transition-based result with ``carry`` (any level
    is correct for it: a run starts there once): the level that an accepting edge into
    it from its SCC gives, with the sets that all those edges carry; so a run that comes
    back to the start after an accepting round is in the start's copy, not in another
    (``G((a1 -> F b1) & ... & (a4 -> F b4))``: 33 TBA states, not 34, as Spot's).
    0 where no edge of its SCC enters it, or its SCC has no levels."""
    q0 = aut.initial
    marks = None
    for q, out in enumerate(aut.edges):
        for e in out:
            if e.dst == q0 and scc_of[q] == scc_of[q0]:
                marks = e.marks if marks is None else marks & e.marks
    if marks is None or not lv:
        return 0
    return _advance(0, marks, lv, len(lv) - 1)

