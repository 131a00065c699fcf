"""Deterministic machines with an output per state (Moore machines).

One type for the three deterministic constructions of ltlmon: the subset
construction (output: the subset), the weak DBA (output: accepting or not)
and the LTL3 monitor (output: the verdict).  ``delta[q]`` lists ``(guard,
successor)`` pairs whose guards (BDDs over the alphabet, see
:mod:`ltlmon.automata.guards`) are pairwise disjoint and cover every letter;
``outputs[q]`` is the output after reaching ``q``; state 0 is initial.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

from .guards import Alphabet, Guard


@dataclass
class MooreMachine:
    """A complete deterministic machine over ``alphabet`` with ``outputs[q]`` per state (see the module)."""

    alphabet: Alphabet
    delta: list[list[tuple[Guard, int]]]
    outputs: list[Any]

    @property
    def atoms(self) -> tuple[str, ...]:
        return self.alphabet.atoms

    @property
    def initial(self) -> int:
        return 0

    def num_states(self) -> int:
        """Number of states."""
        return len(self.delta)

    def num_edges(self) -> int:
        return sum(len(row) for row in self.delta)

    def successor(self, state: int, letter: int) -> int:
        """The state reached from ``state`` on the letter with index ``letter``."""
        for guard, t in self.delta[state]:
            if letter in guard:
                return t
        raise ValueError(f"letter {letter} out of range for {len(self.atoms)} atoms")  # pragma: no cover

    def run(self, letters: Sequence[int]) -> list[Any]:
        """Outputs after each prefix of ``letters`` (letter indices)."""
        q, out = 0, []
        for x in letters:
            q = self.successor(q, x)
            out.append(self.outputs[q])
        return out

    def table(self) -> list[list[int]]:
        """The dense transition table ``table[state][letter]`` (at most
        :data:`~ltlmon.automata.guards.TABLE_ATOMS` atoms)."""
        width = self.alphabet.num_letters
        rows = []
        for row in self.delta:
            dense = [0] * width
            for guard, t in row:
                g = self.alphabet.table(guard)
                while g:
                    low = g & -g
                    dense[low.bit_length() - 1] = t
                    g ^= low
            rows.append(dense)
        return rows
