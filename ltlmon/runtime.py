"""Stepping monitors at run time.

:class:`Monitor` runs one LTL3 monitor: a dense transition table indexed by
``state * 2**len(atoms) + letter``, so a step is one list lookup once the
letter is encoded.  Letters are an int bitmask over ``monitor.atoms`` (bit
``i`` is atom ``i``), a set of the true atoms, or a mapping atom → bool.

:class:`MonitorBank` steps many monitors over many environments at once with
numpy (imported lazily: ``ltlmon`` itself needs only lark and networkx).

Both also give end-of-episode verdicts (``finish``): whether the finite trace
read since the last reset satisfies the formula under finite-trace LTL
(LTLf, :mod:`ltlmon.ltlf`).  A monitor built from a formula carries that
output (``monitor_automaton(f, finite=True)``), a prebuilt LTL3-only machine
does not.  LTLf has no verdict on the empty trace, so ``finish`` before the
first letter is an :class:`EmptyTraceError`.  The first letter is whatever
the caller steps first (the RL wrapper's is the state after the first
action: the initial state's labels are never read).
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping, Sequence
from typing import Union

from .errors import LTLError
from .formula import Formula
from .monitor import MonitorAutomaton, Verdict, monitor_automaton

Letter = Union[int, Iterable[str], Mapping[str, bool]]

VERDICT_CODES = (Verdict.UNDECIDED, Verdict.SATISFIED, Verdict.VIOLATED)
"""Integer codes of verdicts in batch results: 0 undecided, 1 satisfied, 2 violated."""


class LetterError(LTLError, ValueError):
    """A letter names unknown atoms, misses atoms, or is out of range."""


class EmptyTraceError(LTLError, ValueError):
    """``finish`` was asked for the verdict of the empty trace, which LTLf leaves undefined."""


class NoFiniteOutputError(LTLError, ValueError):
    """``finish`` on a monitor whose machine has no LTLf output (an LTL3-only machine)."""


class LetterEncoder:
    """Turns letters into bitmasks over a fixed atom order.

    ``allow_unknown``: ignore names that are not among ``atoms`` (for example
    when one labelling feeds several monitors).  ``missing_as_false``: a
    mapping that lacks some atoms treats them as false instead of failing.
    """

    def __init__(self, atoms: Sequence[str], allow_unknown: bool = False, missing_as_false: bool = False):
        self.atoms = tuple(atoms)
        self.bit = {a: 1 << i for i, a in enumerate(self.atoms)}
        self.num_letters = 1 << len(self.atoms)
        self.allow_unknown = allow_unknown
        self.missing_as_false = missing_as_false

    def encode(self, letter: Letter) -> int:
        """The bitmask of ``letter``; raises :class:`LetterError` on bad input."""
        if isinstance(letter, bool):
            raise LetterError(f"a letter cannot be a bool ({letter!r}); use a set, mapping or int bitmask")
        if isinstance(letter, int):
            if not 0 <= letter < self.num_letters:
                raise LetterError(f"letter bitmask {letter} out of range for {len(self.atoms)} atoms "
                                  f"{list(self.atoms)}")
            return letter
        bit = self.bit
        value = 0
        if isinstance(letter, dict) and self.allow_unknown:
            # hot path (one labelling feeding several monitors): look up our atoms only
            try:
                for name, b in bit.items():
                    if letter[name]:
                        value |= b
                return value
            except KeyError:
                if not self.missing_as_false:
                    missing = [a for a in self.atoms if a not in letter]
                    raise LetterError(f"missing atoms {missing} in letter {letter!r} "
                                      "(pass missing_as_false=True to treat them as false)") from None
                return sum(b for name, b in bit.items() if letter.get(name))
        if isinstance(letter, Mapping):
            unknown = [] if self.allow_unknown else [k for k in letter if k not in bit]
            if unknown:
                raise LetterError(f"unknown atoms {sorted(map(str, unknown))}; this monitor's atoms are "
                                  f"{list(self.atoms)}")
            missing = [] if self.missing_as_false else [a for a in self.atoms if a not in letter]
            if missing:
                raise LetterError(f"missing atoms {missing} in letter {dict(letter)!r} "
                                  "(pass missing_as_false=True to treat them as false)")
            for name, truth in letter.items():
                if truth and name in bit:
                    value |= bit[name]
            return value
        if isinstance(letter, str):
            raise LetterError(f"a letter is a set of true atoms, not the string {letter!r}")
        try:
            items = list(letter)
        except TypeError:
            raise LetterError(f"cannot read {letter!r} as a letter: expected an int bitmask, "
                              "a set of true atoms or a mapping atom -> bool") from None
        for name in items:
            b = bit.get(name)
            if b is None:
                if not self.allow_unknown:
                    raise LetterError(f"unknown atom {name!r}; this monitor's atoms are {list(self.atoms)}")
                continue
            value |= b
        return value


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
        self._table = [t for row in machine.table() for t in row]
        self._verdicts = list(machine.verdicts)
        self._finite = None if machine.finite is None else [
            Verdict.SATISFIED if ok else Verdict.VIOLATED for ok in machine.finite]
        self._state = 0
        self._fresh = True  # no letter read since the last reset

    @property
    def num_states(self) -> int:
        """Number of monitor states (for one-hot encodings of :attr:`state`)."""
        return len(self._verdicts)

    @property
    def state(self) -> int:
        """The current state, in ``range(num_states)``; 0 is the initial state."""
        return self._state

    @property
    def verdict(self) -> Verdict:
        """The verdict of the prefix read since the last reset."""
        return self._verdicts[self._state]

    def reset(self) -> None:
        """Back to the initial state (the empty prefix)."""
        self._state = 0
        self._fresh = True

    def step(self, letter: Letter) -> Verdict:
        """Read one letter; return the verdict of the prefix read so far."""
        if type(letter) is int and 0 <= letter < self._width:
            state = self._table[self._state * self._width + letter]
        else:
            state = self._table[self._state * self._width + self.encoder.encode(letter)]
        self._state = state
        self._fresh = False
        return self._verdicts[state]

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
        if self._fresh:
            raise EmptyTraceError(f"finish() before any letter: LTLf has no verdict on the empty trace "
                                  f"({self.machine.formula!r})")
        return self._finite[self._state]

    def run(self, letters: Iterable[Letter]) -> list[Verdict]:
        """Step through ``letters`` from the current state; the verdict after each."""
        return [self.step(x) for x in letters]

    def __repr__(self) -> str:
        return (f"<Monitor {self.machine.formula!r}: {self.num_states} states, "
                f"state {self._state}, {self.verdict}>")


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
            self._projection = np.stack([self._project(letters, p) for p in self._positions], axis=1)
        self._rows = np.empty((num_envs, len(machines)), dtype=np.int64)
        self._fresh = np.ones((num_envs, len(machines)), dtype=bool)  # nothing read since (re)start
        self.reset()

    @staticmethod
    def _project(letters, positions):
        import numpy as np

        local = np.zeros_like(letters)
        for i, g in enumerate(positions):
            local |= ((letters >> g) & 1) << i
        return local

    def reset(self, mask=None) -> None:
        """Reset all environments, or those where the boolean ``mask`` is true."""
        if mask is None:
            self._rows[:] = self._offset
            self._fresh[:] = True
        else:
            self._rows[mask] = self._offset
            self._fresh[mask] = True

    def restart(self, which) -> None:
        """Put single monitors back to their initial state: ``which`` is a
        boolean array of shape ``(num_envs, num_monitors)``."""
        import numpy as np

        self._rows = np.where(which, self._offset, self._rows)
        self._fresh |= which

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
            local = np.stack([self._project(letters, p) for p in self._positions], axis=1)
        self._rows = self._next[self._rows + local]
        self._fresh[:] = False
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
