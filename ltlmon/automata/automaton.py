"""The ω-automaton type shared by every construction in ltlmon.

An :class:`Automaton` has numbered states, one initial state, and edges
``(dst, guard, marks)`` where ``guard`` is a :class:`~ltlmon.automata.guards.Guard`
(a BDD over the alphabet's atoms) and ``marks`` a bitmask of acceptance sets.  The
acceptance condition is generalised Büchi: a run is accepting when it takes
an edge of every set infinitely often (with zero sets every run is).  A
state-based automaton is stored the same way, with all outgoing edges of an
accepting state carrying its marks; ``state_based`` records the promise.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Iterator, Mapping, Sequence
from contextlib import contextmanager
from contextvars import ContextVar
from pathlib import Path
from typing import NamedTuple

import networkx as nx

from .guards import FALSE, Alphabet, Guard

Letter = Iterable[str] | Mapping[str, bool]

# Text formats of automata, by name.  The writers live in :mod:`ltlmon.io`,
# a layer above this one, which registers them (``"hoa"``, ``"dot"``,
# ``"json"``) when ``ltlmon`` is imported; this layer imports nothing from it.
WRITERS: dict[str, Callable[[object], str]] = {}
SUFFIXES = {".hoa": "hoa", ".dot": "dot", ".gv": "dot", ".json": "json"}


def register_writer(fmt: str, writer: Callable[[object], str]) -> None:
    """Make ``writer(machine) -> str`` the output format ``fmt`` of :meth:`Writable.to_str`."""
    WRITERS[fmt] = writer


class Writable:
    """``to_str(fmt)`` and ``save(path, fmt)`` for automata and monitors, as in Spot."""

    def to_str(self, fmt: str = "hoa") -> str:
        """The machine as text: ``"hoa"`` (HOA v1), ``"dot"`` (Graphviz) or ``"json"``."""
        writer = WRITERS.get(fmt)
        if writer is None:
            raise ValueError(f"unknown format {fmt!r}; expected one of {', '.join(sorted(WRITERS))}")
        return writer(self)

    def save(self, path: str | Path, fmt: str | None = None) -> None:
        """Write :meth:`to_str` to ``path``; ``fmt`` defaults to the one its
        suffix names (``.hoa``, ``.dot``/``.gv``, ``.json``), else HOA."""
        path = Path(path)
        text = self.to_str(fmt or SUFFIXES.get(path.suffix.lower(), "hoa"))
        path.write_text(text, encoding="utf-8")


class Edge(NamedTuple):
    """One transition: to ``dst`` on the letters of ``guard``, in the sets of ``marks``.
    (A named tuple, immutable: a translation builds tens of thousands, and a frozen
    dataclass's ``__init__`` cost three times a tuple's.)"""

    dst: int
    guard: Guard
    marks: int = 0


def scc_numbers(succ: list[list[int]]) -> list[int]:
    """The strongly connected component of each vertex of the graph ``succ``
    (successor lists), numbered so that an edge never leads to a component with
    a larger number: sinks first, a reverse topological order (iterative Tarjan,
    without building a graph object: the reductions ask this thousands of times
    per translation)."""
    n = len(succ)
    index = [-1] * n
    low = [0] * n
    on_stack = [False] * n
    component = [-1] * n
    stack: list[int] = []
    counter = found = 0
    for root in range(n):
        if index[root] >= 0:
            continue
        index[root] = low[root] = counter
        counter += 1
        stack.append(root)
        on_stack[root] = True
        work = [(root, iter(succ[root]))]     # (vertex, its successors not yet looked at)
        while work:
            v, children = work[-1]
            for w in children:
                if index[w] < 0:
                    index[w] = low[w] = counter
                    counter += 1
                    stack.append(w)
                    on_stack[w] = True
                    work.append((w, iter(succ[w])))
                    break
                if on_stack[w] and index[w] < low[v]:
                    low[v] = index[w]
            else:                   # every successor looked at: v is done
                work.pop()
                if work:
                    parent = work[-1][0]
                    if low[v] < low[parent]:
                        low[parent] = low[v]
                if low[v] == index[v]:
                    while True:
                        w = stack.pop()
                        on_stack[w] = False
                        component[w] = found
                        if w == v:
                            break
                    found += 1
    return component


# Facts derived from an automaton's edges (its SCCs, whether it is pruned) that one
# translation's reductions ask again and again of the same automaton (of a literature
# pass's 2822 SCC decompositions, 1861 were of an automaton already decomposed).  They
# are remembered on the automaton only within a remembering_facts() block, where no
# automaton is changed once built: a scope token, not a copy of the edges, marks them
# valid, so an automaton that a caller edits later never meets stale facts.
_FACTS_SCOPE: ContextVar[object | None] = ContextVar("automaton_facts", default=None)


@contextmanager
def remembering_facts() -> Iterator[None]:
    """Within the block, :func:`facts` remembers per automaton what the reductions derive
    from its edges; the automata built there must not be changed afterwards (a block
    inside another one shares the outer one's scope)."""
    if _FACTS_SCOPE.get() is not None:
        yield
        return
    token = _FACTS_SCOPE.set(object())
    try:
        yield
    finally:
        _FACTS_SCOPE.reset(token)


def facts(aut: Automaton) -> dict | None:
    """The facts remembered for ``aut`` in the current :func:`remembering_facts` block, a
    dict to read and fill; None outside such a block (nothing is remembered)."""
    scope = _FACTS_SCOPE.get()
    if scope is None:
        return None
    memo = aut._facts
    if memo is None or memo[0] is not scope:
        memo = aut._facts = (scope, {})
    return memo[1]


class LazyNames(Sequence[str]):
    """State names rendered when first read: ``render(item)`` for the state's item (a
    tableau state's formula), kept once rendered.  A 10,000-state tableau of long
    formulas spent a fifth of its time on names that a size count or a monitor never
    reads (rv-counter n = 10); HOA, DOT and JSON output read them as they would a list.
    :meth:`pick` keeps a subset lazy.  Pickled as the plain list of its texts."""

    __slots__ = ("_items", "_render", "_texts")

    def __init__(self, items: Sequence[object], render: Callable[[object], str]):
        self._items = items
        self._render = render
        self._texts: dict[int, str] = {}

    def __len__(self) -> int:
        return len(self._items)

    def __getitem__(self, q):
        if isinstance(q, slice):
            return [self[i] for i in range(*q.indices(len(self)))]
        text = self._texts.get(q)
        if text is None:
            text = self._texts[q] = self._render(self._items[q])
        return text

    def __eq__(self, other: object) -> bool:
        """Equal to any list, tuple or LazyNames of the same texts (as a list would be)."""
        if isinstance(other, (list, tuple, LazyNames)):
            return len(self) == len(other) and all(a == b for a, b in zip(self, other))
        return NotImplemented

    __hash__ = None     # (mutable in its cache, compared by value: like a list)

    def pick(self, keep: Iterable[int]) -> LazyNames:
        """The names of the states ``keep``, in that order, still unrendered."""
        return LazyNames([self._items[q] for q in keep], self._render)

    def __reduce__(self):
        return (list, (list(self),))


def pick_names(names: Sequence[str] | None, keep: Sequence[int]) -> Sequence[str] | None:
    """``[names[q] for q in keep]``, lazy where ``names`` is (None stays None)."""
    if names is None:
        return None
    if isinstance(names, LazyNames):
        return names.pick(keep)
    return [names[q] for q in keep]


class Automaton(Writable):
    """A generalised Büchi automaton over the letters of ``alphabet``."""

    def __init__(
        self,
        alphabet: Alphabet,
        edges: Sequence[Sequence[Edge]],
        initial: int = 0,
        num_sets: int = 1,
        state_based: bool = False,
        state_names: Sequence[str] | None = None,
        name: str | None = None,
        epsilon: Sequence[Sequence[int]] | None = None,
    ):
        self.alphabet = alphabet
        self.edges: list[list[Edge]] = [list(out) for out in edges]
        self.initial = initial
        self.num_sets = num_sets
        self.state_based = state_based
        self.state_names: Sequence[str] | None = (
            state_names if state_names is None or isinstance(state_names, LazyNames) else list(state_names))
        self.name = name
        # ε-transitions (LDBA jumps): epsilon[q] lists the states q reaches
        # without reading a letter.  None for ordinary automata.
        self.epsilon: list[list[int]] | None = [list(x) for x in epsilon] if epsilon is not None else None
        # Set by the LDBA construction: how jumps are made ("letter" or
        # "epsilon") and which states form the deterministic part.
        self.jumps: str | None = None
        self.deterministic_part: frozenset[int] | None = None
        self._facts: tuple[object, dict] | None = None    # see facts()
        if not self.edges:
            raise ValueError("an automaton needs at least one state")
        if not 0 <= initial < len(self.edges):
            raise ValueError(f"initial state {initial} out of range")

    # -- basic facts ---------------------------------------------------------
    @property
    def atoms(self) -> tuple[str, ...]:
        """The atomic propositions, in the order of the alphabet."""
        return self.alphabet.atoms

    @property
    def all_marks(self) -> int:
        return (1 << self.num_sets) - 1

    def num_states(self) -> int:
        """Number of states."""
        return len(self.edges)

    def num_edges(self) -> int:
        """Number of edges (each edge carries a guard that may cover many letters)."""
        return sum(len(out) for out in self.edges)

    def states(self) -> range:
        return range(len(self.edges))

    def is_accepting_state(self, q: int) -> bool:
        """For state-based automata: does ``q`` belong to every acceptance set?"""
        if not self.state_based:
            raise ValueError("state acceptance is only defined for state-based automata")
        return self.state_marks(q) == self.all_marks

    def state_marks(self, q: int) -> int:
        """Marks of a state-based automaton's state (those of its outgoing edges)."""
        out = self.edges[q]
        if self.num_sets == 0:
            return 0
        return out[0].marks if out else 0

    @property
    def acceptance_name(self) -> str:
        if self.num_sets == 0:
            return "all"
        if self.num_sets == 1:
            return "Buchi"
        return f"generalized-Buchi {self.num_sets}"

    # -- queries -----------------------------------------------------------
    def is_deterministic(self) -> bool:
        """One initial state, no ε-transitions, and pairwise disjoint guards on
        the edges of every state."""
        if self.epsilon is not None and any(self.epsilon):
            return False
        empty = FALSE.node
        for out in self.edges:
            seen = empty
            for e in out:
                g = e.guard.node
                if seen & g != empty:
                    return False
                seen = seen | g
        return True

    def is_complete(self) -> bool:
        """Every state has an edge for every letter."""
        for out in self.edges:
            union = FALSE
            for e in out:
                union |= e.guard
            if not union.is_true():
                return False
        return True

    def accepts(self, prefix: Sequence[Letter], loop: Sequence[Letter]) -> bool:
        """Whether the lasso word ``prefix · loop^ω`` is accepted.

        Letters are sets of true atoms (or mappings atom → bool); atoms that
        are not in the automaton's alphabet are ignored.
        """
        if len(loop) == 0:
            raise ValueError("the loop of a lasso word must not be empty")
        return self.accepts_letters([self.alphabet.letter(x) for x in prefix],
                                    [self.alphabet.letter(x) for x in loop])

    def accepts_letters(self, prefix: Sequence[int], loop: Sequence[int]) -> bool:
        """:meth:`accepts` for letters given as indices (bitmasks over ``atoms``)."""
        if len(loop) == 0:
            raise ValueError("the loop of a lasso word must not be empty")
        letters = list(prefix) + list(loop)
        n, start = len(letters), len(prefix)
        # the product of the automaton with the lasso's positions: per node its
        # letter successors with their marks, and its ε-jumps (plain lists: the WDBA
        # construction asks this per SCC)
        number = {(self.initial, 0): 0}
        nodes = [(self.initial, 0)]
        out: list[dict[int, int]] = []
        jumps: list[list[int]] = []
        eps = self.epsilon

        def node(key: tuple[int, int]) -> int:
            k = number.get(key)
            if k is None:
                k = number[key] = len(nodes)
                nodes.append(key)
            return k

        while len(out) < len(nodes):
            q, i = nodes[len(out)]
            row: dict[int, int] = {}
            out.append(row)
            jumps.append([node((t, i)) for t in eps[q]] if eps is not None else [])  # read no letter
            j = i + 1 if i + 1 < n else start
            letter = letters[i]
            for e in self.edges[q]:
                if letter in e.guard:
                    k = node((e.dst, j))
                    row[k] = row.get(k, 0) | e.marks
        return _has_accepting_cycle(out, jumps, self.all_marks)

    def is_empty(self) -> bool:
        """Whether the automaton accepts no word at all: no reachable strongly
        connected component has a cycle whose edges cover every acceptance set."""
        succ = self.successors()
        reachable, todo = {self.initial}, [self.initial]
        while todo:
            for t in succ[todo.pop()]:
                if t not in reachable:
                    reachable.add(t)
                    todo.append(t)
        scc = self.scc_numbers()
        # per SCC with an internal letter edge, the union of their marks (a loop of
        # ε-jumps alone reads no letter: no infinite run stays on it)
        marks: dict[int, int] = {}
        for q in reachable:
            for e in self.edges[q]:
                if scc[e.dst] == scc[q]:
                    marks[scc[q]] = marks.get(scc[q], 0) | e.marks
        everything = self.all_marks
        return not any(m & everything == everything for m in marks.values())

    # -- graph views ---------------------------------------------------------
    def successors(self) -> list[list[int]]:
        """For each state the states it reaches in one step (by a letter or an ε-jump)."""
        eps = self.epsilon
        return [list({e.dst for e in out}.union(eps[q] if eps is not None else ()))
                for q, out in enumerate(self.edges)]

    def scc_numbers(self) -> list[int]:
        """The strongly connected component of each state, numbered so that an
        edge never leads to a component with a larger number (:func:`scc_numbers`)."""
        return scc_numbers(self.successors())

    def graph(self, reachable_only: bool = False) -> nx.DiGraph:
        """The state graph as a networkx DiGraph; edge attribute ``marks`` is the
        union of the marks of the automaton edges between the two states."""
        g = nx.DiGraph()
        g.add_nodes_from(self.states())
        for q, out in enumerate(self.edges):
            for e in out:
                if g.has_edge(q, e.dst):
                    g[q][e.dst]["marks"] |= e.marks
                else:
                    g.add_edge(q, e.dst, marks=e.marks)
            for t in self.epsilon[q] if self.epsilon is not None else ():
                if not g.has_edge(q, t):
                    g.add_edge(q, t, marks=0)
        if reachable_only:
            g = g.subgraph(nx.descendants(g, self.initial) | {self.initial}).copy()
        return g

    def to_hoa(self) -> str:
        """The automaton in the Hanoi Omega-Automata format, version 1: ``to_str("hoa")``."""
        return self.to_str("hoa")

    def __repr__(self) -> str:
        kind = "state-based" if self.state_based else "transition-based"
        if self.epsilon is not None:
            kind += f", {sum(map(len, self.epsilon))} ε-jumps"
        return (f"<Automaton {self.num_states()} states, {self.num_edges()} edges, "
                f"{self.acceptance_name} ({kind}), atoms={list(self.atoms)}>")


def _has_accepting_cycle(out: list[dict[int, int]], jumps: list[list[int]], all_marks: int) -> bool:
    """Is there a strongly connected component of the graph (per node, its letter
    successors ``out`` with the marks of the edge, and its ε-successors ``jumps``)
    with an internal letter edge, whose internal letter edges cover all marks?
    (A cycle of ε-jumps alone reads no letter: no infinite run stays on it.)"""
    scc_of = scc_numbers([list(row) + jumped for row, jumped in zip(out, jumps)])
    marks: dict[int, int] = {}     # per SCC with an internal letter edge, the union of their marks
    for u, row in enumerate(out):
        for v, m in row.items():
            if scc_of[v] == scc_of[u]:
                marks[scc_of[u]] = marks.get(scc_of[u], 0) | m
    return any(m & all_marks == all_marks for m in marks.values())
