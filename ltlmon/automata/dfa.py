"""Deterministic finite automata over finite traces (the ``dfa`` target).

A :class:`DFA` is a complete deterministic :class:`~ltlmon.automata.moore.MooreMachine`
whose output per state is whether a finite trace ending there is accepted.
State 0 is the initial state.  The DFAs ltlmon builds are those of LTLf
formulas (:func:`ltlmon.translate` with ``type="dfa"``), which give the empty
trace no verdict: :meth:`DFA.accepts` refuses it, and ``accepting[0]`` speaks
only for the non-empty traces that return to the initial state (where none
does, it was set to whichever value gives fewer states, rejecting on a tie).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass

from ..errors import EmptyTraceError
from .automaton import Writable
from .moore import MooreMachine

TraceLetter = int | frozenset | set | Mapping  # a bitmask over ``atoms`` or the true atoms


@dataclass
class DFA(MooreMachine, Writable):
    """A complete DFA: ``delta[q]`` lists ``(guard, successor)`` pairs with
    disjoint guards covering every letter; ``outputs[q]`` (:attr:`accepting`)
    is whether a trace ending in ``q`` is accepted."""

    formula: str = ""

    @property
    def accepting(self) -> list[bool]:
        """Whether each state is accepting (the machine's outputs)."""
        return self.outputs

    def accepts(self, trace: Sequence[TraceLetter]) -> bool:
        """Whether the non-empty finite ``trace`` is accepted.  Letters are sets
        of true atoms (atoms not in the alphabet are ignored), mappings atom ->
        bool, or int bitmasks over :attr:`atoms`.  An empty trace raises
        :class:`~ltlmon.errors.EmptyTraceError` (LTLf has no verdict on it)."""
        if len(trace) == 0:
            raise EmptyTraceError("a DFA of LTLf gives no verdict on the empty trace")
        width = self.alphabet.num_letters
        q = 0
        for x in trace:
            if isinstance(x, str):
                raise TypeError(f"a letter is a set of true atoms or a bitmask, not the string {x!r}")
            code = x if type(x) is int and 0 <= x < width else self.alphabet.letter(x)
            q = self.successor(q, code)
        return bool(self.outputs[q])

    def __repr__(self) -> str:
        return f"<DFA {self.formula!r}: {self.num_states()} states, {sum(map(bool, self.outputs))} accepting>"
