"""Reach-avoid decomposition (after DeepLTL, Jackermeier & Abate, ICLR 2025).

From a state of a Büchi automaton (by default the initial state of the
formula's LDBA), enumerate the simple lassos of the state graph that end in
an accepting cycle.  Each lasso becomes a sequence of steps; a step says
which letters to *reach* (those that move along the lasso, as a Boolean
formula over the atoms) and which to *avoid* (those after which no accepting
run is possible any more: the automaton has no edge for them, since states
of empty language are pruned).  Letters that are in neither set are safe
detours: they stay somewhere from which acceptance is still possible.  The
last steps, from ``loop_start`` on, repeat forever; on at least one of them
the reach letters are those of accepting edges.

Following a sequence (any letter from each reach set, each step once, the
loop repeated) gives a word the automaton accepts, so one that satisfies the
formula.
"""

from __future__ import annotations

from dataclasses import dataclass

from ..automata.automaton import Automaton
from ..automata.guards import FALSE, Guard
from ..logic.formula import Formula
from .pipeline import omega_automaton


@dataclass(frozen=True)
class Step:
    """Move from ``source`` to ``target`` reading a letter of ``reach``; never read one of ``avoid``."""

    source: int
    target: int
    reach: Guard     # over the automaton's atoms
    avoid: Guard
    accepting: bool  # the reach letters are those of accepting edges


@dataclass(frozen=True)
class ReachAvoid:
    """A lasso of steps; ``steps[loop_start:]`` repeats forever."""

    automaton: Automaton
    steps: tuple[Step, ...]
    loop_start: int

    @property
    def prefix(self) -> tuple[Step, ...]:
        return self.steps[: self.loop_start]

    @property
    def loop(self) -> tuple[Step, ...]:
        return self.steps[self.loop_start:]

    def describe(self) -> list[str]:
        """One line per step: ``reach ... avoid ...`` with formulas over atom names."""
        alpha = self.automaton.alphabet
        lines = []
        for i, s in enumerate(self.steps):
            tag = "loop " if i >= self.loop_start else "     "
            acc = " (accepting)" if s.accepting else ""
            lines.append(f"{tag}{i + 1}. reach {alpha.to_text(s.reach)}, avoid {alpha.to_text(s.avoid)}"
                         f"   [{s.source} -> {s.target}]{acc}")
        return lines

    def witness(self) -> tuple[list[frozenset[str]], list[frozenset[str]]]:
        """A lasso word that follows the sequence: one letter per step."""
        alpha = self.automaton.alphabet

        def letter(guard: Guard) -> frozenset[str]:
            return alpha.letter_atoms(guard.some_letter())

        return [letter(s.reach) for s in self.prefix], [letter(s.reach) for s in self.loop]


def reach_avoid(source: Formula | str | Automaton, state: int | None = None, max_sequences: int = 20,
                max_length: int = 12) -> list[ReachAvoid]:
    """Reach-avoid sequences from ``state`` (default: initial), shortest first.

    ``source`` is a formula (its letter-jump LDBA is used) or a Büchi
    automaton with one acceptance set, transition- or state-based.
    """
    if isinstance(source, Automaton):
        aut = source
    else:
        aut = omega_automaton(source, "ldba")
    if aut.num_sets > 1:
        raise ValueError("reach-avoid decomposition needs a Büchi automaton (one acceptance set)")
    if aut.epsilon is not None and any(aut.epsilon):
        raise ValueError("reach-avoid decomposition needs an automaton without ε-jumps (use jumps='letter')")
    start = aut.initial if state is None else state
    if not 0 <= start < aut.num_states():
        raise ValueError(f"state {start} out of range (the automaton has {aut.num_states()} states)")
    full = aut.alphabet.full
    accepting_all = aut.num_sets == 0
    # guards between states, split by acceptance
    moves: list[dict[int, tuple[Guard, Guard]]] = []
    dead: list[int] = []
    for out in aut.edges:
        by_target: dict[int, tuple[Guard, Guard]] = {}
        enabled = FALSE
        for e in out:
            plain, acc = by_target.get(e.dst, (FALSE, FALSE))
            if e.marks or accepting_all:
                acc |= e.guard
            else:
                plain |= e.guard
            by_target[e.dst] = (plain, acc)
            enabled |= e.guard
        moves.append(by_target)
        dead.append(full & ~enabled)

    found: list[ReachAvoid] = []

    def close(path: list[int], back: int) -> None:
        """The path closes a cycle from path[-1] back to path[back]."""
        cycle = path[back:] + [path[back]]
        steps = []
        accepting_done = False
        for i in range(len(path) - 1):
            plain, acc = moves[path[i]][path[i + 1]]
            steps.append(Step(path[i], path[i + 1], plain | acc, dead[path[i]], False))
        loop_steps = []
        for i in range(len(cycle) - 1):
            u, v = cycle[i], cycle[i + 1]
            plain, acc = moves[u][v]
            use_acc = bool(acc) and not accepting_done
            accepting_done |= use_acc
            loop_steps.append(Step(u, v, acc if use_acc else plain | acc, dead[u], use_acc))
        if not accepting_done:
            return
        prefix = steps[:back]
        found.append(ReachAvoid(aut, tuple(prefix + loop_steps), len(prefix)))

    # Depth-first over simple paths from start, in the order of a recursion over the
    # sorted successors; an explicit stack, because a closure that calls itself is a
    # reference cycle and would leave the guards it holds to Python's cyclic
    # collector (see ltlmon/automata/guards.py, before _visit).
    path, pending = [start], [iter(sorted(moves[start]))] if max_length >= 1 else []
    while pending:
        t = next(pending[-1], None)
        if t is None:
            pending.pop()
            path.pop()
        elif t in path:
            close(path, path.index(t))
        elif len(path) < max_length:
            path.append(t)
            pending.append(iter(sorted(moves[t])))
    found.sort(key=lambda r: (len(r.steps), r.loop_start))
    return found[:max_sequences]
