"""Degeneralisation: generalised Büchi to Büchi, state- or transition-based.

States of the result are pairs ``(q, level)``; the level counts which
acceptance sets have been seen since the last accepting moment.  Levels are
per SCC: inside an accepting SCC only the sets that are not on every one of
its edges need a level, so an SCC whose every edge is accepting costs no
copies, and a non-accepting SCC gets a single copy.

* State-based: level ``len(levels)`` is the accepting copy of a state; its
  successors are those of level 0, so a run entering an SCC starts there.
* Transition-based: the edge that completes a round is accepting; the sets
  it carries may also count towards the next round (``carry``).

Any level is correct when a run enters a new SCC, so the first level created
for a state is reused for later entries (Spot's "level cache").
"""

from __future__ import annotations

from ..automata.automaton import Automaton, Edge
from ..automata.explore import Exploration
from .reduce import scc_info


def degeneralize(aut: Automaton, state_based: bool = True, carry: bool = False,
                 reverse: bool = False) -> Automaton:
    """An equivalent Büchi automaton (one acceptance set).

    ``carry`` (transition-based only): let the sets on the edge that completes
    a round count towards the next round too.  ``reverse``: wait for the
    acceptance sets in descending order instead of ascending.  Sound either
    way; which gives the smaller automaton depends on the automaton.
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

    states: Exploration[tuple[int, int]] = Exploration()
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

    def advance(level: int, marks: int, lv: list[int], stop: int) -> int:
        while level < stop and marks >> lv[level] & 1:
            level += 1
        return level

    state(aut.initial, entry_level(aut.initial))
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
                nxt = advance(0 if level == len(lv) else level, e.marks, lv, len(lv))
            else:
                nxt = advance(level, e.marks, lv, len(lv))
                if nxt == len(lv):
                    mark = 1
                    nxt = advance(0, e.marks, lv, len(lv) - 1) if carry and lv else 0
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
