"""Stepping monitors at run time.

:class:`Monitor` runs one LTL3 monitor: a dense transition table indexed by
``state * 2**len(atoms) + letter``, so a step is one list lookup once the
letter is encoded.  Over more than
:data:`~ltlmon.automata.guards.TABLE_ATOMS` atoms, or more than
:data:`~ltlmon.automata.guards.TABLE_CELLS` cells, where that table would
not fit or take long to build, a step follows the current state's decision diagram instead (one
bit test per atom on the path, :func:`~ltlmon.automata.guards.decision_diagram`).  Letters are an int bitmask over ``monitor.atoms`` (bit
``i`` is atom ``i``), a set of the true atoms, or a mapping atom → bool.

:class:`~ltlmon.runtime.bank.MonitorBank` (its own module) steps many
monitors over many environments at once with numpy or torch.

Both also give end-of-episode verdicts (``finish``): whether the finite trace
read since the last reset satisfies the formula under finite-trace LTL
(LTLf, :mod:`ltlmon.algorithms.ltlf`).  A monitor built from a formula carries that
output (``monitor_automaton(f, finite=True)``), a prebuilt LTL3-only machine
does not.  LTLf has no verdict on the empty trace, so ``finish`` before the
first letter is an :class:`EmptyTraceError`.  The first letter is whatever
the caller steps first (the RL wrapper's is the state after the first
action: the initial state's labels are never read).
"""

from __future__ import annotations

from collections.abc import Iterable

from ..algorithms.monitor import MonitorAutomaton, Verdict, monitor_automaton
from ..automata.guards import TABLE_ATOMS, TABLE_CELLS, decision_diagram
from ..errors import EmptyTraceError, LetterError, NoFiniteOutputError
from ..logic.formula import Formula
from .letters import Letter, LetterEncoder

_UNROLLED_ATOMS = 3
"""Dense monitors over at most this many atoms step dict letters through a trie of
per-atom values (one unrolled method per count); over more, through a tuple of them."""

VERDICT_CODES = (Verdict.UNDECIDED, Verdict.SATISFIED, Verdict.VIOLATED)
"""Integer codes of verdicts in batch results: 0 undecided, 1 satisfied, 2 violated."""


class Monitor:
    """A running LTL3 monitor for one formula, with its LTLf end verdict.

    >>> m = Monitor("G !collision")
    >>> m.step({"collision"})
    <Verdict.VIOLATED: 'violated'>
    >>> m.finish()  # the finite trace [{collision}] breaks G !collision under LTLf too
    <Verdict.VIOLATED: 'violated'>
    """

    def __init__(self, spec: Formula | str | MonitorAutomaton, *, allow_unknown: bool = False,
                 missing_as_false: bool = False):
        machine = spec if isinstance(spec, MonitorAutomaton) else monitor_automaton(spec, finite=True)
        self.machine = machine
        self.atoms: tuple[str, ...] = machine.atoms
        self.encoder = LetterEncoder(self.atoms, allow_unknown, missing_as_false)
        self._width = machine.alphabet.num_letters
        self._num_atoms = len(self.atoms)
        # One state more than the machine's: a copy of the initial state that only
        # reset() enters, so that "no letter read yet" costs the hot path no store.
        self._fresh_state = n = len(machine.verdicts)
        if len(self.atoms) <= TABLE_ATOMS and (n + 1) * self._width <= TABLE_CELLS:
            rows = machine.table()
            self._table = [t for row in [*rows, rows[0]] for t in row]
            self._init_dict_path(n + 1, allow_unknown)
        else:  # no dense table: the same two methods on decision diagrams (instance attributes)
            self._diagrams = [decision_diagram(row) for row in machine.delta]
            self._diagrams.append(self._diagrams[0])
            self.step = self._step_by_guards
            self.advance = self._advance_by_guards
        self._verdicts = [*machine.verdicts, machine.verdicts[0]]
        self._finite = None if machine.finite is None else [
            Verdict.SATISFIED if ok else Verdict.VIOLATED for ok in machine.finite]
        self._state = n

    @property
    def num_states(self) -> int:
        """Number of monitor states (for one-hot encodings of :attr:`state`)."""
        return self._fresh_state

    @property
    def state(self) -> int:
        """The current state, in ``range(num_states)``; 0 is the initial state."""
        state = self._state
        return 0 if state == self._fresh_state else state

    @property
    def verdict(self) -> Verdict:
        """The verdict of the prefix read since the last reset."""
        return self._verdicts[self._state]

    @property
    def trace_is_empty(self) -> bool:
        """True when no letter was read since the last :meth:`reset`."""
        return self._state == self._fresh_state

    @property
    def has_finite_output(self) -> bool:
        """Whether the machine has the LTLf output that :meth:`finish` reads."""
        return self._finite is not None

    def reset(self) -> None:
        """Back to the initial state (the empty prefix)."""
        self._state = self._fresh_state

    def snapshot(self) -> int:
        """The running state (an opaque value for :meth:`restore`)."""
        return self._state

    def restore(self, snapshot: int) -> None:
        """Return to a :meth:`snapshot` of this monitor or of one with the same machine."""
        self._state = snapshot

    def _init_dict_path(self, num_states: int, loose: bool) -> None:
        """The dict hot path of :meth:`step`: per state, a trie over our atoms' values in
        atom order (a tuple of them past :data:`_UNROLLED_ATOMS` atoms) whose leaves are
        ``(successor, its verdict)``, filled by :meth:`_step_checked` once a letter has been
        checked.  A step that finds its leaf costs two dict subscripts per atom and builds
        neither a bitmask nor a tuple (at two atoms ~15% less a step than one lookup keyed by
        an ``itemgetter`` tuple; over four or more the tuple is cheaper, so it is kept there)."""
        self._tries: list[dict] = [{} for _ in range(num_states)]
        self._learned = [0] * num_states
        self._loose = loose
        self._values_of = self.encoder.values_of
        k = len(self.atoms)
        self._nested = 1 <= k <= _UNROLLED_ATOMS
        if self._nested:
            self._a0, self._a1, self._a2 = (*self.atoms, None, None)[:3]
            self.step = (self._step_1, self._step_2, self._step_3)[k - 1]

    def step(self, letter: Letter) -> Verdict:
        """Read one letter; return the verdict of the prefix read so far.

        (The dense monitors of one to three atoms run an unrolled copy of this,
        :meth:`_step_1` .. :meth:`_step_3`, set per instance.)"""
        if type(letter) is dict and (len(letter) == self._num_atoms or self._loose):
            try:
                self._state, verdict = self._tries[self._state][self._values_of(letter)]
                return verdict
            except (KeyError, TypeError):
                pass
        elif type(letter) is int and 0 <= letter < self._width:
            self._state = state = self._table[self._state * self._width + letter]
            return self._verdicts[state]
        return self._step_checked(letter)

    def _step_1(self, letter: Letter) -> Verdict:
        if type(letter) is dict and (len(letter) == 1 or self._loose):
            try:
                self._state, verdict = self._tries[self._state][letter[self._a0]]
                return verdict
            except (KeyError, TypeError):
                pass
        elif type(letter) is int and 0 <= letter < self._width:
            self._state = state = self._table[self._state * self._width + letter]
            return self._verdicts[state]
        return self._step_checked(letter)

    def _step_2(self, letter: Letter) -> Verdict:
        if type(letter) is dict and (len(letter) == 2 or self._loose):
            try:
                self._state, verdict = self._tries[self._state][letter[self._a0]][letter[self._a1]]
                return verdict
            except (KeyError, TypeError):
                pass
        elif type(letter) is int and 0 <= letter < self._width:
            self._state = state = self._table[self._state * self._width + letter]
            return self._verdicts[state]
        return self._step_checked(letter)

    def _step_3(self, letter: Letter) -> Verdict:
        if type(letter) is dict and (len(letter) == 3 or self._loose):
            try:
                self._state, verdict = \
                    self._tries[self._state][letter[self._a0]][letter[self._a1]][letter[self._a2]]
                return verdict
            except (KeyError, TypeError):
                pass
        elif type(letter) is int and 0 <= letter < self._width:
            self._state = state = self._table[self._state * self._width + letter]
            return self._verdicts[state]
        return self._step_checked(letter)

    def _step_checked(self, letter: Letter) -> Verdict:
        """:meth:`step` by the checked path (:meth:`LetterEncoder.encode` raises on bad
        input); a dict letter's leaf is then remembered in the trie where its values are
        hashable and every atom is present."""
        before = self._state
        state = self._table[before * self._width + self.encoder.encode(letter)]
        self._state = state
        verdict = self._verdicts[state]
        if type(letter) is dict and self._learned[before] < 4096:   # labels: a few value tuples a state
            try:
                values = self._values_of(letter)
                *inner, last = values if self._nested else (values,)
                node = self._tries[before]
                for key in inner:
                    node = node.setdefault(key, {})
                if last not in node:
                    node[last] = (state, verdict)
                    self._learned[before] += 1
            except (KeyError, TypeError):  # a missing atom read as false, unhashable values
                pass
        return verdict

    def advance(self, code: int) -> int:
        """Read one letter known to be an int bitmask in ``range(2**len(atoms))``, unchecked,
        and return the new :attr:`state` (its verdict is ``machine.verdicts[state]``): the
        hot path of :class:`~ltlmon.runtime.costs.CostModel`."""
        state = self._table[self._state * self._width + code]
        self._state = state
        return state

    def _step_by_guards(self, letter: Letter) -> Verdict:
        """:meth:`step` over many atoms."""
        return self._verdicts[self._advance_by_guards(self.encoder.encode(letter))]

    def _advance_by_guards(self, code: int) -> int:
        """:meth:`advance` over many atoms: down the current state's decision diagram."""
        node = self._diagrams[self._state]
        while type(node) is tuple:
            position, low, high = node
            node = high if code >> position & 1 else low
        self._state = node
        return node

    def finish(self) -> Verdict:
        """The LTLf verdict of the finite trace read since the last reset:
        ``SATISFIED`` or ``VIOLATED``.  Changes nothing.

        Raises :class:`EmptyTraceError` before the first letter (LTLf has no
        verdict on the empty trace) and :class:`NoFiniteOutputError` if the
        machine was built without the LTLf output.
        """
        if self._finite is None:
            raise NoFiniteOutputError(f"the machine of {self.machine.formula!r} has no LTLf output; "
                                      "build it with monitor_automaton(f, finite=True)")
        if self._state == self._fresh_state:
            raise EmptyTraceError(f"finish() before any letter: LTLf has no verdict on the empty trace "
                                  f"({self.machine.formula!r})")
        return self._finite[self._state]

    def run(self, letters: Iterable[Letter]) -> list[Verdict]:
        """Step through ``letters`` from the current state; the verdict after each."""
        return [self.step(x) for x in letters]

    def __repr__(self) -> str:
        return (f"<Monitor {self.machine.formula!r}: {self.num_states} states, "
                f"state {self.state}, {self.verdict}>")


def monitor(formula: Formula | str | MonitorAutomaton, *, allow_unknown: bool = False,
            missing_as_false: bool = False) -> Monitor:
    """A running monitor of ``formula``: ``ltlmon.monitor("G !crash")``.  Same as :class:`Monitor`."""
    return Monitor(formula, allow_unknown=allow_unknown, missing_as_false=missing_as_false)
