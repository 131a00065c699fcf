"""Stepping monitors at run time.

:class:`Monitor` runs one LTL3 monitor: a dense transition table indexed by
``state * 2**len(atoms) + letter``, so a step is one list lookup once the
letter is encoded.  Over more than
:data:`~ltlmon.automata.guards.TABLE_ATOMS` atoms, or more than
:data:`~ltlmon.automata.guards.TABLE_CELLS` cells, where that table would
not fit or take long to build, a step follows the current state's decision diagram instead (one
bit test per atom on the path, :func:`~ltlmon.automata.guards.decision_diagram`).  Letters are an int bitmask over ``monitor.atoms`` (bit
``i`` is atom ``i``), a set of the true atoms, or a mapping atom → bool.

:class:`MonitorBank` steps many monitors over many environments at once with
numpy (imported lazily: ``ltlmon`` itself needs only lark and networkx).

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

from collections.abc import Iterable, Sequence

from ..algorithms.monitor import MonitorAutomaton, Verdict, monitor_automaton
from ..automata.guards import TABLE_ATOMS, TABLE_CELLS, decision_diagram
from ..errors import EmptyTraceError, LetterError, NoFiniteOutputError
from ..logic.formula import Formula
from .letters import Letter, LetterEncoder, project_letters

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
        # One state more than the machine's: a copy of the initial state that only
        # reset() enters, so that "no letter read yet" costs the hot path no store.
        self._fresh_state = n = len(machine.verdicts)
        if len(self.atoms) <= TABLE_ATOMS and (n + 1) * self._width <= TABLE_CELLS:
            rows = machine.table()
            self._table = [t for row in [*rows, rows[0]] for t in row]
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

    def step(self, letter: Letter) -> Verdict:
        """Read one letter; return the verdict of the prefix read so far."""
        if type(letter) is int and 0 <= letter < self._width:
            state = self._table[self._state * self._width + letter]
        else:
            state = self._table[self._state * self._width + self.encoder.encode(letter)]
        self._state = state
        return self._verdicts[state]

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


class MonitorBank:
    """Many monitors stepped together over ``num_envs`` parallel environments.

    All monitors read letters as bitmasks over :attr:`atoms`, the union of
    their atoms in order of first appearance.  ``states`` and ``verdicts`` are
    numpy arrays of shape ``(num_envs, num_monitors)``; verdicts are coded as
    in :data:`VERDICT_CODES`.  :meth:`finish` gives the LTLf verdicts of the
    traces read so far, coded the same way.
    """

    def __init__(self, specs: Sequence[Formula | str | MonitorAutomaton | Monitor], num_envs: int = 1):
        import numpy as np

        machines = []
        for spec in specs:
            if isinstance(spec, Monitor):
                spec = spec.machine
            if not isinstance(spec, MonitorAutomaton):
                spec = monitor_automaton(spec, finite=True)
            machines.append(spec)
        if not machines:
            raise ValueError("a MonitorBank needs at least one monitor")
        atoms: dict[str, None] = {}
        for m in machines:
            atoms.update(dict.fromkeys(m.atoms))
        self.atoms = tuple(atoms)
        self.machines = machines
        self.num_envs = num_envs
        self.encoder = LetterEncoder(self.atoms)
        position = {a: i for i, a in enumerate(self.atoms)}
        # One flat table for all monitors.  A monitor state is identified by
        # the start of its row; a step is ``row = next[row + local letter]``.
        tables, offsets, widths = [], [], []
        total = 0
        for m in machines:
            dense = np.asarray(m.table(), dtype=np.int64)  # (states, letters)
            offsets.append(total)
            widths.append(dense.shape[1])
            tables.append((total + dense * dense.shape[1]).reshape(-1))
            total += dense.size
        self._next = np.concatenate(tables)
        self._verdict_at = np.zeros(total, dtype=np.int8)
        for m, offset, width in zip(machines, offsets, widths):
            codes = [VERDICT_CODES.index(v) for v in m.verdicts]
            self._verdict_at[offset + width * np.arange(len(codes))] = codes
        # LTLf verdict code per row start: 1 satisfied, 2 violated, 0 without LTLf output
        self._finite_at = np.zeros(total, dtype=np.int8)
        for m, offset, width in zip(machines, offsets, widths):
            if m.finite is not None:
                rows = offset + width * np.arange(len(m.finite))
                self._finite_at[rows] = [1 if ok else 2 for ok in m.finite]
        self._has_finite = np.asarray([m.finite is not None for m in machines])
        self._offset = np.asarray(offsets, dtype=np.int64)
        self._width = np.asarray(widths, dtype=np.int64)
        self.num_states = np.asarray([m.num_states() for m in machines], dtype=np.int64)
        # Projection of a global letter onto each monitor's own atoms.
        self._positions = [[position[a] for a in m.atoms] for m in machines]
        n = len(self.atoms)
        self._projection = None
        if n <= 16:
            letters = np.arange(1 << n, dtype=np.int64)
            self._projection = np.stack([project_letters(letters, p) for p in self._positions], axis=1)
        self._rows = np.empty((num_envs, len(machines)), dtype=np.int64)
        self._fresh = np.ones((num_envs, len(machines)), dtype=bool)  # nothing read since (re)start
        self._some_fresh = True     # whether _fresh may hold a True (step clears it only then)
        self.reset()

    def reset(self, mask=None) -> None:
        """Reset all environments, or those where the boolean ``mask`` is true."""
        if mask is None:
            self._rows[:] = self._offset
            self._fresh[:] = True
        else:
            self._rows[mask] = self._offset
            self._fresh[mask] = True
        self._some_fresh = True

    def restart(self, which) -> None:
        """Put single monitors back to their initial state: ``which`` is a
        boolean array of shape ``(num_envs, num_monitors)``."""
        import numpy as np

        self._rows = np.where(which, self._offset, self._rows)
        self._fresh |= which
        self._some_fresh = True

    @property
    def empty_traces(self):
        """Boolean array ``(num_envs, num_monitors)``: true where a monitor has
        read no letter since its last (re)start."""
        return self._fresh

    def finite_codes(self, mask=None):
        """LTLf verdict codes (1 satisfied, 2 violated) of the monitors that
        have read a letter since their (re)start and have that output, in the
        environments where the boolean ``mask`` is true (all by default); 0
        elsewhere.  Shape ``(num_envs, num_monitors)``; raises nothing, changes
        nothing (:meth:`finish` is the checked version)."""
        import numpy as np

        selected = np.ones(self.num_envs, dtype=bool) if mask is None else np.asarray(mask, dtype=bool)
        judged = selected[:, None] & ~self._fresh
        return np.where(judged, self._finite_at[self._rows], 0).astype(np.int8)

    @property
    def states(self):
        """Local state numbers, shape ``(num_envs, num_monitors)``."""
        return (self._rows - self._offset) // self._width

    @property
    def verdicts(self):
        """Verdict codes, shape ``(num_envs, num_monitors)``."""
        return self._verdict_at[self._rows]

    def encode(self, letters: Sequence[Letter]):
        """Bitmasks over :attr:`atoms` for one letter per environment."""
        import numpy as np

        return np.asarray([self.encoder.encode(x) for x in letters], dtype=np.int64)

    def step(self, letters, check: bool = True):
        """Advance every monitor in every environment.

        ``letters``: numpy int array of shape ``(num_envs,)`` with bitmasks over
        :attr:`atoms` (see :meth:`encode`).  Returns the verdict codes.
        ``check=False`` skips the range check, for letters from :meth:`encode` or
        a :class:`LetterEncoder` over :attr:`atoms` (the check is a third of a step).
        """
        import numpy as np

        letters = np.asarray(letters, dtype=np.int64)
        if letters.shape != (self.num_envs,):
            raise LetterError(f"expected {self.num_envs} letters, got an array of shape {letters.shape}")
        if check and letters.size and (letters.min() < 0 or letters.max() >= 1 << len(self.atoms)):
            raise LetterError(f"letter bitmasks must lie in [0, {1 << len(self.atoms)})")
        if self._projection is not None:
            local = self._projection[letters]
        else:
            local = np.stack([project_letters(letters, p) for p in self._positions], axis=1)
        self._rows = self._next[self._rows + local]
        if self._some_fresh:
            self._fresh[:] = False
            self._some_fresh = False
        return self._verdict_at[self._rows]

    def finish(self, mask=None):
        """LTLf verdict codes of the traces read since each monitor's last
        (re)start, shape ``(num_envs, num_monitors)``: 1 satisfied, 2
        violated (:data:`VERDICT_CODES`); rows of environments outside the
        boolean ``mask`` are 0.  Changes nothing.

        Raises :class:`EmptyTraceError` if a selected monitor has read no
        letter since its (re)start, :class:`NoFiniteOutputError` if some
        machine has no LTLf output.
        """
        import numpy as np

        if not self._has_finite.all():
            missing = [m.formula for m, ok in zip(self.machines, self._has_finite) if not ok]
            raise NoFiniteOutputError(f"no LTLf output in the machines of {missing}; "
                                      "build them with monitor_automaton(f, finite=True)")
        selected = np.ones(self.num_envs, dtype=bool) if mask is None else np.asarray(mask, dtype=bool)
        empty = self._fresh & selected[:, None]
        if empty.any():
            pairs = [tuple(map(int, p)) for p in np.argwhere(empty)[:5]]
            raise EmptyTraceError(f"finish() on empty traces (env, monitor) {pairs}: "
                                  "LTLf has no verdict on the empty trace")
        return np.where(selected[:, None], self._finite_at[self._rows], 0).astype(np.int8)
