"""Monitors and LDBAs as arrays: the layout batched RL code steps (``docs/arrays.md``).

People who train on thousands of environments at once (CleanRL, TorchRL, MJX,
Brax, Isaac Lab) step automata as tables on the accelerator.  This module
exports ltlmon's machines as plain numpy arrays in a documented, versioned
layout (:data:`LAYOUT`, :data:`VERSION`), saved as one ``.npz`` file that
``numpy.load`` reads without ltlmon:

* :func:`monitor_arrays`: a monitor's transition table over letters (bit ``i``
  of a letter is ``atoms[i]``), its LTL3 verdict and LTLf output per state,
  its sinks, and per state the fewest letters to a violation and to
  satisfaction; above :data:`~ltlmon.automata.guards.TABLE_CELLS` cells a
  decision-diagram form with the same step semantics;
* :func:`rule_arrays`: one file for all rules of a :class:`~ltlmon.CostModel`
  or spec, with each rule's weight, limit and charging policy;
* :func:`ldba_arrays`: an LDBA with ε-jumps (``translate(f, "ldba",
  jumps="epsilon")``): letter table, transition acceptance, ε column.
"""

from __future__ import annotations

import json
from collections import deque
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from ..algorithms.monitor import MonitorAutomaton, Verdict, monitor_automaton
from ..automata.automaton import Automaton
from ..automata.guards import TABLE_ATOMS, TABLE_CELLS, decision_diagram
from ..logic.formula import Formula
from .costs import compile_rules

LAYOUT = "ltlmon-arrays"
VERSION = 1
VERDICTS = ("undecided", "satisfied", "violated")  # verdict codes 0, 1, 2


def _np():
    import numpy as np

    return np


@dataclass
class MonitorArrays:
    """One monitor as arrays (see ``docs/arrays.md`` for the layout).

    ``next[q, letter]`` (int32, shape ``(states, 2**len(atoms))``) is the
    successor of state ``q``, or None above the dense limit, where the
    decision form steps instead: from ``root[q]``, a node ``i >= 0`` tests bit
    ``var[i]`` of the letter and goes to ``high[i]`` if set, else ``low[i]``;
    a value ``v < 0`` is the successor ``-v - 1``.  ``verdict[q]``: 0
    undecided, 1 satisfied, 2 violated; ``finite[q]``: the LTLf verdict of a
    trace ending in ``q`` (1 satisfied, 2 violated, 0 without that output);
    ``sink[q]``: every letter stays in ``q``; ``to_violation[q]`` and
    ``to_satisfaction[q]``: the fewest letters from ``q`` to a violated (a
    satisfied) state, -1 if none is reachable.  State 0 is initial.
    """

    formula: str
    atoms: tuple[str, ...]
    verdict: Any
    finite: Any
    sink: Any
    to_violation: Any
    to_satisfaction: Any
    next: Any = None
    root: Any = None
    var: Any = None
    low: Any = None
    high: Any = None

    @property
    def num_states(self) -> int:
        return len(self.verdict)

    def step(self, state: int, letter: int) -> int:
        """The successor of ``state`` on ``letter`` (a bitmask over :attr:`atoms`): the
        reference the array steppers are checked against."""
        if self.next is not None:
            return int(self.next[state, letter])
        node = int(self.root[state])
        while node >= 0:
            node = int(self.high[node] if letter >> int(self.var[node]) & 1 else self.low[node])
        return -node - 1

    def fields(self) -> dict[str, Any]:
        """The arrays by name (those that are set)."""
        names = ("verdict", "finite", "sink", "to_violation", "to_satisfaction", "next", "root", "var",
                 "low", "high")
        return {n: getattr(self, n) for n in names if getattr(self, n) is not None}

    def header(self) -> dict[str, Any]:
        return {"kind": "monitor", "formula": self.formula, "atoms": list(self.atoms),
                "states": self.num_states, "dense": self.next is not None}

    def save(self, path: str | Path) -> None:
        """Write a ``.npz`` file (``numpy.load`` reads it; its ``header`` is JSON)."""
        _save(path, [self.header()], {f"rule0/{k}": v for k, v in self.fields().items()})


def monitor_arrays(spec: MonitorAutomaton | Formula | str, *, dense: bool | None = None) -> MonitorArrays:
    """The arrays of a monitor (a :class:`MonitorAutomaton`, or a formula whose
    monitor with the LTLf output is built).  ``dense``: force the dense table
    (True) or the decision form (False); by default dense up to
    :data:`~ltlmon.automata.guards.TABLE_CELLS` cells."""
    np = _np()
    machine = spec if isinstance(spec, MonitorAutomaton) else monitor_automaton(spec, finite=True)
    n, width = machine.num_states(), machine.alphabet.num_letters
    if dense is None:
        dense = len(machine.atoms) <= TABLE_ATOMS and n * width <= TABLE_CELLS
    codes = {v: i for i, v in enumerate((Verdict.UNDECIDED, Verdict.SATISFIED, Verdict.VIOLATED))}
    verdict = np.asarray([codes[v] for v in machine.verdicts], dtype=np.int8)
    finite = np.zeros(n, dtype=np.int8) if machine.finite is None else \
        np.asarray([1 if ok else 2 for ok in machine.finite], dtype=np.int8)
    sink = np.asarray([all(t == q for _, t in row) for q, row in enumerate(machine.delta)])
    successors = [{t for _, t in row} for row in machine.delta]
    out = MonitorArrays(str(machine.formula), machine.atoms, verdict, finite, sink,
                        _distances(successors, verdict == 2), _distances(successors, verdict == 1))
    if dense:
        out.next = np.asarray(machine.table(), dtype=np.int32)
    else:
        out.root, out.var, out.low, out.high = _decision_arrays(machine.delta)
    return out


def _distances(successors: list[set[int]], goal) -> Any:
    """Fewest steps from each state to one where ``goal`` holds (-1: never), by a
    breadth-first search backwards from the goal states."""
    np = _np()
    preds: list[list[int]] = [[] for _ in successors]
    for q, ts in enumerate(successors):
        for t in ts:
            preds[t].append(q)
    dist = np.full(len(successors), -1, dtype=np.int32)
    queue = deque(int(q) for q in np.flatnonzero(goal))
    for q in queue:
        dist[q] = 0
    while queue:
        t = queue.popleft()
        for q in preds[t]:
            if dist[q] < 0:
                dist[q] = dist[t] + 1
                queue.append(q)
    return dist


def _decision_arrays(delta) -> tuple[Any, Any, Any, Any]:
    """Per-state decision diagrams flattened into node arrays (leaves negative)."""
    np = _np()
    var: list[int] = []
    low: list[int] = []
    high: list[int] = []
    index: dict[int, int] = {}  # id of a diagram tuple -> node number

    def flatten(diagram) -> int:
        stack = [diagram]
        while stack:  # children first, iteratively
            d = stack[-1]
            if type(d) is not tuple or id(d) in index:
                stack.pop()
                continue
            pending = [c for c in d[1:] if type(c) is tuple and id(c) not in index]
            if pending:
                stack.extend(pending)
                continue
            stack.pop()
            index[id(d)] = len(var)
            var.append(d[0])
            low.append(_ref(d[1], index))
            high.append(_ref(d[2], index))
        return _ref(diagram, index)

    diagrams = [decision_diagram(row) for row in delta]  # kept alive: ids stay unique
    root = [flatten(d) for d in diagrams]
    as_array = lambda xs, t: np.asarray(xs, dtype=t)  # noqa: E731
    return as_array(root, np.int32), as_array(var, np.int16), as_array(low, np.int32), as_array(high, np.int32)


def _ref(d, index: dict[int, int]) -> int:
    return index[id(d)] if type(d) is tuple else -int(d) - 1


@dataclass
class RuleArrays:
    """All rules of a cost model: per rule its :class:`MonitorArrays` and charging
    policy, and the union of their atoms (``positions[k]``: where rule ``k``'s atoms
    sit in :attr:`atoms`, so that a global letter projects onto a rule's own)."""

    atoms: tuple[str, ...]
    names: list[str]
    monitors: list[MonitorArrays]
    weight: Any
    limit: Any
    pending: Any
    reset_on_violation: Any
    charge_at_end: Any
    positions: list[list[int]] = field(default_factory=list)

    def save(self, path: str | Path) -> None:
        headers = [{**m.header(), "name": n, "weight": float(w), "limit": float(lim), "pending": float(p),
                    "on_violation": "reset" if r else "stay", "at_end": "charge" if c else "ignore",
                    "positions": pos}
                   for n, m, w, lim, p, r, c, pos in zip(self.names, self.monitors, self.weight, self.limit,
                                                         self.pending, self.reset_on_violation,
                                                         self.charge_at_end, self.positions)]
        arrays = {f"rule{k}/{name}": v for k, m in enumerate(self.monitors) for name, v in m.fields().items()}
        _save(path, headers, arrays, atoms=list(self.atoms))


def rule_arrays(rules: Sequence[Any] | Any) -> RuleArrays:
    """The arrays of a :class:`~ltlmon.CostModel`, a :class:`~ltlmon.Spec` or a list of
    :class:`~ltlmon.Rule` (each rule's monitor as the cost model builds it)."""
    np = _np()
    rules = list(getattr(rules, "rules", rules))
    machines = compile_rules(rules)
    atoms: dict[str, None] = {}
    for m in machines:
        atoms.update(dict.fromkeys(m.atoms))
    position = {a: i for i, a in enumerate(atoms)}
    return RuleArrays(
        tuple(atoms), [r.name for r in rules], [monitor_arrays(m) for m in machines],
        np.asarray([r.weight for r in rules], dtype=np.float32), np.asarray([r.limit for r in rules], np.float32),
        np.asarray([r.pending for r in rules], dtype=np.float32),
        np.asarray([r.on_violation == "reset" for r in rules]), np.asarray([r.at_end == "charge" for r in rules]),
        [[position[a] for a in m.atoms] for m in machines])


@dataclass
class LDBAArrays:
    """An LDBA with ε-jumps as arrays: ``next[q, letter]`` (int32; -1: no
    successor, the run dies), ``accepting[q, letter]`` (the transition is in
    the Büchi set), ``epsilon[q, k]`` (the ε-jumps of ``q``, padded with -1),
    ``deterministic[q]`` (``q`` is in the deterministic part), initial state 0.
    As jaxltl's ``JaxLDBA`` and the LDBA-based RL literature use them, with the
    ε column kept apart instead of appended to the letters."""

    formula: str
    atoms: tuple[str, ...]
    next: Any
    accepting: Any
    epsilon: Any
    deterministic: Any
    initial: int = 0

    def save(self, path: str | Path) -> None:
        header = {"kind": "ldba", "formula": self.formula, "atoms": list(self.atoms),
                  "states": int(self.next.shape[0]), "initial": self.initial}
        _save(path, [header], {"rule0/next": self.next, "rule0/accepting": self.accepting,
                               "rule0/epsilon": self.epsilon, "rule0/deterministic": self.deterministic})


def ldba_arrays(aut: Automaton) -> LDBAArrays:
    """The arrays of an LDBA (``translate(f, "ldba")``, either jump style).

    Letter jumps (an edge from the initial part into the deterministic part,
    beside the initial part's own edge on the same letter) become ε-jumps: an
    edge ``q -σ-> d`` into the deterministic part is an ε-jump from ``q`` to a
    new state that reads ``σ`` into ``d``.  Then every state has at most one
    successor per letter; an automaton where that still fails is refused."""
    np = _np()
    if aut.num_sets > 1 or aut.state_based:
        raise ValueError("ldba_arrays takes a transition-based Büchi LDBA (translate(f, 'ldba'))")
    part = aut.deterministic_part
    edges = [list(out) for out in aut.edges]
    jumps = [list(j) for j in aut.epsilon] if aut.epsilon is not None else [[] for _ in edges]
    deterministic = [part is None or q in part for q in range(len(edges))]
    if part is not None and not aut.is_deterministic():
        for q in range(len(aut.edges)):
            if deterministic[q]:
                continue
            by_target: dict[int, list] = {}
            for e in aut.edges[q]:
                if e.dst in part:
                    by_target.setdefault(e.dst, []).append(e)
            if not by_target:
                continue
            edges[q] = [e for e in aut.edges[q] if e.dst not in part]
            for _, into in sorted(by_target.items()):
                jumps[q].append(len(edges))
                edges.append(into)
                deterministic.append(True)
    n, width = len(edges), aut.alphabet.num_letters
    if len(aut.atoms) > TABLE_ATOMS or n * width > TABLE_CELLS:
        raise ValueError(f"{n} states over {len(aut.atoms)} atoms: too large for a dense letter table")
    nxt = np.full((n, width), -1, dtype=np.int32)
    acc = np.zeros((n, width), dtype=bool)
    for q, out in enumerate(edges):
        for e in out:
            letters = aut.alphabet.table(e.guard)
            for x in range(width):
                if letters >> x & 1:
                    if nxt[q, x] >= 0 and nxt[q, x] != e.dst:
                        raise ValueError(f"state {q} has two successors on a letter outside its jumps: "
                                         "not a limit-deterministic automaton with a deterministic initial part")
                    nxt[q, x] = e.dst
                    acc[q, x] = bool(e.marks & 1) or aut.num_sets == 0
    k = max((len(j) for j in jumps), default=0)
    eps = np.full((n, max(k, 1)), -1, dtype=np.int32)
    for q, js in enumerate(jumps):
        eps[q, :len(js)] = js
    det = np.asarray(deterministic)
    return LDBAArrays(str(aut.name or ""), aut.atoms, nxt, acc, eps, det, aut.initial)


def _save(path: str | Path, rules: list[dict], arrays: dict[str, Any], atoms: list[str] | None = None) -> None:
    np = _np()
    header = {"layout": LAYOUT, "version": VERSION, "atoms": atoms if atoms is not None else rules[0]["atoms"],
              "rules": rules}
    with open(path, "wb") as fh:  # a file object: numpy would append ".npz" to a name without it
        np.savez(fh, header=np.asarray(json.dumps(header)), **arrays)


def load_arrays(path: str | Path) -> tuple[dict[str, Any], list[dict[str, Any]]]:
    """Read a file written by ``save``: ``(header, arrays per rule)`` where each
    rule's arrays are a dict by name; the header is the JSON of ``docs/arrays.md``.
    Plain ``numpy.load`` reads the same file without ltlmon."""
    np = _np()
    with np.load(path, allow_pickle=False) as data:
        header = json.loads(str(data["header"]))
        if header.get("layout") != LAYOUT or header.get("version") != VERSION:
            raise ValueError(f"{path}: not an {LAYOUT} version {VERSION} file")
        per_rule: list[dict[str, Any]] = [{} for _ in header["rules"]]
        for key in data.files:
            if key != "header":
                rule, name = key.split("/", 1)
                per_rule[int(rule[4:])][name] = data[key]
    return header, per_rule
