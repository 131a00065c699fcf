"""Many monitors over many environments at once, as array gathers: numpy or torch.

All monitors of a :class:`MonitorBank` live in one flat table: a monitor
state is identified by the start of its row, and a step of every monitor in
every environment is a gather, ``row = next[row + local letter]``, after
projecting each environment's letter (a bitmask over the bank's atoms) onto
each monitor's own atoms.  The bank runs on row *codes*, ``4 * row + verdict``
(:func:`coded_tables`): the verdict then comes with the row, a bitwise and
instead of a second gather (which was half of a step).

``backend="numpy"`` (the default) keeps the arrays in numpy;
``backend="torch"`` keeps them as torch tensors on ``device`` (any torch
device: no host round trip per step; letters may be a bool tensor
``[envs, atoms]``, packed to bitmasks on the device).  JAX, whose arrays are
immutable, gets pure functions instead (:mod:`ltlmon.runtime.bank_jax`).
numpy and torch are imported on first use: ``import ltlmon`` needs neither.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

from ..algorithms.monitor import MonitorAutomaton, monitor_automaton
from ..errors import EmptyTraceError, LetterError, NoFiniteOutputError
from ..logic.formula import Formula
from .letters import Letter, LetterEncoder, project_letters
from .monitor import Monitor

BACKENDS = ("numpy", "torch")
PROJECTION_ATOMS = 16  # a global-letter -> local-letter table per monitor up to this many atoms


def bank_tables(machines: Sequence[MonitorAutomaton]) -> dict[str, Any]:
    """The flat numpy tables of a bank of ``machines`` (shared by every backend):
    ``next`` (row starts), ``verdict_at`` and ``finite_at`` (codes per row start),
    ``offset`` and ``width`` per monitor, the bank's ``atoms``, each monitor's atom
    ``positions`` among them, and ``projection[letter, monitor]`` (the local letter
    of each global one; None over more than :data:`PROJECTION_ATOMS` atoms)."""
    import numpy as np

    atoms: dict[str, None] = {}
    for m in machines:
        atoms.update(dict.fromkeys(m.atoms))
    position = {a: i for i, a in enumerate(atoms)}
    tables, offsets, widths = [], [], []
    total = 0
    for m in machines:
        dense = np.asarray(m.table(), dtype=np.int64)  # (states, letters)
        offsets.append(total)
        widths.append(dense.shape[1])
        tables.append((total + dense * dense.shape[1]).reshape(-1))
        total += dense.size
    index = np.int32 if total < 2**31 else np.int64  # half the memory traffic of int64
    verdict_at = np.zeros(total, dtype=np.int8)
    finite_at = np.zeros(total, dtype=np.int8)  # 1 satisfied, 2 violated, 0 without LTLf output
    codes = {"undecided": 0, "satisfied": 1, "violated": 2}
    for m, offset, width in zip(machines, offsets, widths):
        rows = offset + width * np.arange(m.num_states())
        verdict_at[rows] = [codes[str(v)] for v in m.verdicts]
        if m.finite is not None:
            finite_at[rows] = [1 if ok else 2 for ok in m.finite]
    positions = [[position[a] for a in m.atoms] for m in machines]
    projection = None
    if len(atoms) <= PROJECTION_ATOMS:
        letters = np.arange(1 << len(atoms), dtype=np.int64)
        projection = np.stack([project_letters(letters, p) for p in positions], axis=1).astype(index)
    return {"next": np.concatenate(tables).astype(index), "verdict_at": verdict_at, "finite_at": finite_at,
            "offset": np.asarray(offsets, dtype=index), "width": np.asarray(widths, dtype=index),
            "atoms": tuple(atoms), "positions": positions, "projection": projection,
            "has_finite": np.asarray([m.finite is not None for m in machines])}


def coded_tables(tables: dict[str, Any]) -> dict[str, Any]:
    """:func:`bank_tables` over row codes ``4 * row + verdict``, the bank's running state:
    ``next[code + 4 * local]`` is the code of the successor row (each row's entry repeated
    over the four low bits, which the index carries through unchanged), ``projection``
    holds ``4 * local`` letters, ``start`` is each monitor's initial code and
    ``finite[code]`` the LTLf code of its row.  ``code & 3`` is the verdict,
    ``code >> 2`` the row."""
    import numpy as np

    nxt, verdict_at = tables["next"], tables["verdict_at"]
    index = np.int32 if 4 * len(nxt) < 2**31 else np.int64
    target = 4 * nxt.astype(index) + verdict_at[nxt]
    projection = tables["projection"]
    return {"next": np.repeat(target, 4), "finite": np.repeat(tables["finite_at"], 4),
            "projection": None if projection is None else 4 * projection.astype(index),
            "start": 4 * tables["offset"].astype(index) + verdict_at[tables["offset"]]}


def _machines(specs) -> list[MonitorAutomaton]:
    machines = []
    for spec in specs:
        if isinstance(spec, Monitor):
            spec = spec.machine
        if not isinstance(spec, MonitorAutomaton):
            spec = monitor_automaton(spec, finite=True)
        machines.append(spec)
    if not machines:
        raise ValueError("a MonitorBank needs at least one monitor")
    return machines


class _Numpy:
    """The array operations a bank needs, on numpy."""

    def __init__(self, device=None) -> None:
        import numpy as np

        if device not in (None, "cpu"):
            raise ValueError(f"the numpy backend runs on the CPU, not on {device!r}")
        self.np = np

    def const(self, array):
        return array

    def zeros(self, shape, like):
        return self.np.zeros(shape, dtype=like.dtype)

    def where(self, cond, a, b):
        return self.np.where(cond, a, b)

    def mask(self, mask, n: int):
        return self.np.ones(n, dtype=bool) if mask is None else self.np.asarray(mask, dtype=bool)

    def letters(self, letters, n: int, width: int):
        letters = self.np.asarray(letters)
        if letters.ndim == 2 and letters.dtype == bool:  # [envs, atoms] labels
            letters = (letters.astype(self.np.int64) << self.np.arange(letters.shape[1])).sum(axis=1)
        return letters.astype(self.np.int64, copy=False)

    def host(self, array):
        return self.np.asarray(array)

    def gather(self, table, index):
        return self.np.take(table, index)

    def advance(self, projection, table, rows, letters, scratch):
        """``rows = table[rows + projection[letters]]`` in place (buffers reused: the
        allocations were two thirds of a step).  The indices are in range by construction
        (letters checked by the caller): ``mode="wrap"`` spares numpy's buffered bounds
        check, 20-40% of a gather."""
        local, index = scratch
        self.np.take(projection, letters, axis=0, out=local, mode="wrap")
        self.np.add(rows, local, out=index)
        self.np.take(table, index, out=rows, mode="wrap")

    def verdicts(self, codes):
        """The verdict codes (int8) carried in the low bits of row codes (a new array)."""
        return self.np.bitwise_and(codes, 3, out=self.np.empty(codes.shape, self.np.int8), casting="unsafe")

    def empty_like(self, array):
        return self.np.empty_like(array)


class _Torch:
    """The same operations on torch tensors on one device."""

    def __init__(self, device=None) -> None:
        import torch

        self.torch = torch
        self.device = torch.device(device or "cpu")

    def const(self, array):
        return self.torch.as_tensor(array, device=self.device)

    def zeros(self, shape, like):
        return self.torch.zeros(shape, dtype=like.dtype, device=self.device)

    def where(self, cond, a, b):
        return self.torch.where(cond, a, b)

    def mask(self, mask, n: int):
        if mask is None:
            return self.torch.ones(n, dtype=self.torch.bool, device=self.device)
        return self.torch.as_tensor(mask, dtype=self.torch.bool, device=self.device)

    def letters(self, letters, n: int, width: int):
        torch = self.torch
        letters = torch.as_tensor(letters, device=self.device)
        if letters.ndim == 2 and letters.dtype == torch.bool:  # [envs, atoms] labels, packed here
            shifts = torch.arange(letters.shape[1], device=self.device)
            letters = (letters.long() << shifts).sum(dim=1)
        return letters.to(self.torch.int32 if letters.dtype != self.torch.int64 else letters.dtype)

    def host(self, array):
        return array.detach().cpu().numpy()

    def gather(self, table, index):  # index_select on a flat view: 4x faster than table[index]
        return self.torch.index_select(table, 0, index.reshape(-1)).reshape(index.shape)

    def advance(self, projection, table, rows, letters, scratch):
        local, index = scratch
        self.torch.index_select(projection, 0, letters, out=local)
        self.torch.add(rows, local, out=index)
        self.torch.index_select(table, 0, index.view(-1), out=rows.view(-1))

    def verdicts(self, codes):
        return (codes & 3).to(self.torch.int8)

    def empty_like(self, array):
        return self.torch.empty_like(array)


class MonitorBank:
    """Many monitors stepped together over ``num_envs`` parallel environments.

    All monitors read letters as bitmasks over :attr:`atoms`, the union of
    their atoms in order of first appearance.  ``states`` and ``verdicts`` are
    arrays of shape ``(num_envs, num_monitors)`` (numpy arrays, or torch
    tensors with ``backend="torch"``); verdicts are coded as in
    :data:`~ltlmon.runtime.monitor.VERDICT_CODES`.  :meth:`finish` gives the
    LTLf verdicts of the traces read so far, coded the same way.
    """

    def __init__(self, specs: Sequence[Formula | str | MonitorAutomaton | Any], num_envs: int = 1,
                 *, backend: str = "numpy", device: Any = None):
        import numpy as np

        if backend not in BACKENDS:
            raise ValueError(f"unknown backend {backend!r}; expected one of {', '.join(BACKENDS)} "
                             "(JAX: ltlmon.runtime.bank_jax)")
        machines = _machines(specs)
        tables = bank_tables(machines)
        xp = self._xp = _Numpy(device) if backend == "numpy" else _Torch(device)
        self.backend = backend
        self.machines = machines
        self.atoms: tuple[str, ...] = tables["atoms"]
        self.num_envs = num_envs
        self.encoder = LetterEncoder(self.atoms)
        coded = coded_tables(tables)
        self._next = xp.const(coded["next"])        # the step's table, over row codes
        self._finite_of = xp.const(coded["finite"])
        self._start = xp.const(coded["start"])
        # per row start, uncoded (VectorCostModel.step_from reads them)
        self._verdict_at = xp.const(tables["verdict_at"])
        self._finite_at = xp.const(tables["finite_at"])
        self._offset = xp.const(tables["offset"])
        self._width = xp.const(tables["width"])
        self._has_finite = tables["has_finite"]
        self._positions = tables["positions"]
        self._projection = None if coded["projection"] is None else xp.const(coded["projection"])
        self._monitor_index = xp.const(np.arange(len(machines), dtype=np.int64))  # column of projection
        self.num_states = np.asarray([m.num_states() for m in machines], dtype=np.int64)
        self._codes = xp.zeros((num_envs, len(machines)), self._start) + self._start
        self._fresh = xp.const(np.ones((num_envs, len(machines)), dtype=bool))  # nothing read yet
        self._some_fresh = True  # whether _fresh may hold a True (step clears it only then)
        self._limit = 1 << len(self.atoms)
        self._scratch = (xp.empty_like(self._codes), xp.empty_like(self._codes))

    def reset(self, mask=None) -> None:
        """Reset all environments, or those where the boolean ``mask`` is true."""
        if mask is None:
            self._codes[:] = self._start
            self._fresh[:] = True
        else:
            mask = self._xp.mask(mask, self.num_envs)
            self._codes[mask] = self._start
            self._fresh[mask] = True
        self._some_fresh = True

    def restart(self, which) -> None:
        """Put single monitors back to their initial state: ``which`` is a
        boolean array of shape ``(num_envs, num_monitors)``."""
        self._codes = self._xp.where(which, self._start, self._codes)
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
        selected = self._xp.mask(mask, self.num_envs)
        judged = selected[:, None] & ~self._fresh
        codes = self._xp.gather(self._finite_of, self._codes)
        return self._xp.where(judged, codes, codes * 0)

    @property
    def states(self):
        """Local state numbers, shape ``(num_envs, num_monitors)``."""
        return self._local_states(self._codes)

    def _local_states(self, codes):
        """Each monitor's local state number of row ``codes``."""
        return ((codes >> 2) - self._offset) // self._width

    @property
    def verdicts(self):
        """Verdict codes, shape ``(num_envs, num_monitors)``."""
        return self._xp.verdicts(self._codes)

    def encode(self, letters: Sequence[Letter]):
        """Bitmasks over :attr:`atoms` for one letter per environment (sets of true
        atoms or mappings; on the host: a numpy array)."""
        import numpy as np

        return np.asarray([self.encoder.encode(x) for x in letters], dtype=np.int64)

    def step(self, letters, check: bool = True):
        """Advance every monitor in every environment.

        ``letters``: one bitmask over :attr:`atoms` per environment (an int array
        of shape ``(num_envs,)``, see :meth:`encode`), or the labels as a bool
        array ``(num_envs, len(atoms))``.  Returns the verdict codes.
        ``check=False`` skips the range check, for letters from :meth:`encode` or
        a :class:`LetterEncoder` over :attr:`atoms` (the check is a third of a step).
        """
        letters = self._xp.letters(letters, self.num_envs, len(self.atoms))
        if tuple(letters.shape) != (self.num_envs,):
            raise LetterError(f"expected {self.num_envs} letters, got an array of shape {tuple(letters.shape)}")
        if check and self.num_envs and (int(letters.min()) < 0 or int(letters.max()) >= self._limit):
            raise LetterError(f"letter bitmasks must lie in [0, {self._limit})")
        if self._projection is not None:
            self._xp.advance(self._projection, self._next, self._codes, letters, self._scratch)
        else:
            local = 4 * self._stack([project_letters(letters, p) for p in self._positions])
            self._codes = self._xp.gather(self._next, self._codes + local.to(self._codes.dtype)
                                          if self.backend == "torch" else self._codes + local)
        if self._some_fresh:
            self._fresh[:] = False
            self._some_fresh = False
        return self._xp.verdicts(self._codes)

    def successors(self, states, letters):
        """Where every monitor goes from ``states`` (local state numbers, shape
        ``(n, num_monitors)``) on ``letters`` (``n`` bitmasks over :attr:`atoms`), without
        touching the bank's own states: ``(next_states, verdicts)``, both of shape
        ``(n, num_monitors)``.  Counterfactual experience replays one step's letter from
        monitor states the environment was not in; ``n`` need not be :attr:`num_envs`."""
        import numpy as np

        if self.backend != "numpy":
            raise NotImplementedError("MonitorBank.successors runs on the numpy backend only")
        states = np.asarray(states, dtype=np.int64)
        if states.ndim != 2 or states.shape[1] != len(self.machines):
            raise ValueError(f"states must have shape (n, {len(self.machines)}), not {states.shape}")
        if ((states < 0) | (states >= self.num_states)).any():
            raise ValueError(f"states out of range: monitor k has states 0..{list(self.num_states - 1)}[k]")
        letters = self._xp.letters(letters, len(letters), len(self.atoms))
        if len(letters) != len(states):
            raise ValueError(f"{len(states)} state rows but {len(letters)} letters")
        rows = self._offset + states * self._width
        codes = 4 * rows + self._verdict_at[rows]
        if self._projection is not None:
            local = self._xp.gather(self._projection, letters[:, None] * len(self.machines) + self._monitor_index)
        else:
            local = 4 * self._stack([project_letters(letters, p) for p in self._positions])
        codes = self._xp.gather(self._next, codes + local)
        return self._local_states(codes), self._xp.verdicts(codes)

    def _stack(self, columns):
        if self.backend == "torch":
            return self._xp.torch.stack(columns, dim=1)
        return self._xp.np.stack(columns, axis=1)

    def finish(self, mask=None):
        """LTLf verdict codes of the traces read since each monitor's last
        (re)start, shape ``(num_envs, num_monitors)``: 1 satisfied, 2
        violated; rows of environments outside the boolean ``mask`` are 0.
        Changes nothing.

        Raises :class:`EmptyTraceError` if a selected monitor has read no
        letter since its (re)start, :class:`NoFiniteOutputError` if some
        machine has no LTLf output.
        """
        import numpy as np

        if not self._has_finite.all():
            missing = [m.formula for m, ok in zip(self.machines, self._has_finite) if not ok]
            raise NoFiniteOutputError(f"no LTLf output in the machines of {missing}; "
                                      "build them with monitor_automaton(f, finite=True)")
        selected = self._xp.mask(mask, self.num_envs)
        empty = self._fresh & selected[:, None]
        if bool(empty.any()):
            pairs = [tuple(map(int, p)) for p in np.argwhere(self._xp.host(empty))[:5]]
            raise EmptyTraceError(f"finish() on empty traces (env, monitor) {pairs}: "
                                  "LTLf has no verdict on the empty trace")
        codes = self._xp.gather(self._finite_of, self._codes)
        return self._xp.where(selected[:, None], codes, codes * 0)
