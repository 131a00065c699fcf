"""Guards: sets of letters as binary decision diagrams (BDDs).

A :class:`Guard` is a Boolean function of atom *positions*: variable ``i``
is "the atom at position ``i`` of the alphabet is true", and a letter is an
int bitmask whose bit ``i`` is that atom's truth value.  Guards are nodes of
one process-wide BDD manager (CUDD through the ``dd`` package, or ``dd``'s
pure-Python BDDs where its CUDD binding is missing), so conjunction,
disjunction, complement and equality cost one BDD operation each whatever
the number of atoms, and guards of alphabets with equally many atoms are
interchangeable.  ``&``, ``|``, ``~`` and truthiness (``bool(g)``: does
``g`` read any letter?) work as on sets; ``letter in g`` tests a letter.

Positions below 64 are ordered with the highest position at the top of the
BDD, so the sum-of-products cover of :meth:`Alphabet.cubes` (Minato-Morreale)
splits on the highest atom first.  Constructions that need a dense table
over all ``2**n`` letters (the monitor runtime's fast path, the LTLf DFA)
get one from :meth:`Alphabet.table` up to :data:`TABLE_ATOMS` atoms.
"""

from __future__ import annotations

import ctypes
from collections.abc import Iterable, Mapping, Sequence
from functools import lru_cache

try:  # CUDD's C implementation when the dd wheel ships it, else dd's own Python BDDs
    from dd import cudd as _backend
except ImportError:  # pragma: no cover - depends on the installed wheel
    from dd import autoref as _backend

from ..errors import TranslationError
from ..logic.printer import quote_atom

BACKEND = _backend.__name__  # "dd.cudd" or "dd.autoref"
MAX_ATOMS = 1000  # a sanity bound (CUDD's default variable limit), not a cost limit
TABLE_ATOMS = 20  # dense per-letter tables (2**n entries) only up to this many atoms
# A running monitor's dense table (states x 2**n cells) only up to this many cells: building
# one costs a Python step per cell (257 states over 16 atoms: 16.8M cells, 30 s).
TABLE_CELLS = 1 << 21
COVER_LIMIT = 256  # printed guards: a cover of g, else !(a cover of !g), if either is this small
Cube = tuple[tuple[int, bool], ...]  # ((atom position, polarity), ...)

_ORDERED = 64  # positions 0..63 are declared top-down from 63; later ones below them
_bdd = _backend.BDD()
_bdd.configure(reordering=False)  # a fixed order: deterministic covers and letters
# The manager lives as long as the process: at interpreter shutdown CUDD's
# manager would otherwise be freed while guards still reference nodes, and
# dd.cudd reports that on stderr ("Still n nodes referenced upon shutdown").
ctypes.pythonapi.Py_IncRef(ctypes.py_object(_bdd))
_bdd.declare(*(f"v{i}" for i in reversed(range(_ORDERED))))
_position_of_level: list[int] = [_ORDERED - 1 - level for level in range(_ORDERED)]
_TRUE_NODE, _FALSE_NODE = _bdd.true, _bdd.false


def _variable(position: int):
    """The BDD variable of ``position``, declared on first use beyond the first 64."""
    while position >= len(_position_of_level):
        p = len(_position_of_level)
        _bdd.add_var(f"v{p}")
        _position_of_level.append(p)
    return _bdd.var(f"v{position}")


class Guard:
    """A set of letters: a BDD over atom positions (see the module)."""

    __slots__ = ("node",)

    def __init__(self, node):
        self.node = node

    def __and__(self, other: Guard) -> Guard:
        return Guard(self.node & other.node)

    def __or__(self, other: Guard) -> Guard:
        return Guard(self.node | other.node)

    def __invert__(self) -> Guard:
        return Guard(~self.node)

    def __bool__(self) -> bool:
        return self.node != _FALSE_NODE

    def __eq__(self, other: object) -> bool:
        return isinstance(other, Guard) and self.node == other.node

    def __hash__(self) -> int:
        return hash(self.node)

    def __contains__(self, letter: int) -> bool:
        """Does the letter (bitmask over atom positions) satisfy the guard?"""
        u, negated = self.node, False
        while u != _TRUE_NODE and u != _FALSE_NODE:
            negated ^= u.negated  # the children belong to the regular node
            u = u.high if letter >> _position_of_level[u.level] & 1 else u.low
        return (u == _TRUE_NODE) != negated

    def is_true(self) -> bool:
        """Does the guard read every letter?"""
        return self.node == _TRUE_NODE

    def implies(self, other: Guard) -> bool:
        """Is every letter of this guard one of ``other``?"""
        return (self.node & ~other.node) == _FALSE_NODE

    def cofactor(self, position: int, value: bool) -> Guard:
        """The guard with the atom at ``position`` fixed to ``value``."""
        _variable(position)
        return Guard(_bdd.let({f"v{position}": value}, self.node))

    def some_letter(self) -> int:
        """A letter of the (non-empty) guard: the least one over positions below 64."""
        u, letter = self.node, 0
        while u != _TRUE_NODE:
            if u == _FALSE_NODE:
                raise ValueError("the empty guard has no letter")
            low, high = _cofactors(u, u.level)
            if low != _FALSE_NODE:
                u = low
            else:
                letter |= 1 << _position_of_level[u.level]
                u = high
        return letter

    def cubes(self, limit: int | None = None) -> list[Cube] | None:
        """An irredundant sum-of-products cover (Minato-Morreale), highest atom
        first; None if it has more than ``limit`` cubes (some guards over many
        atoms, such as ``!(a0 & a1) & ... & !(a60 & a61)``, have no small cover)."""
        try:
            cover, _ = _isop(self.node, self.node, {}, limit)
        except _TooManyCubes:
            return None
        return cover

    def __reduce__(self):  # pickled as its node list: BDD nodes live in one process
        return (_from_nodes, (_to_nodes(self.node),))

    def __repr__(self) -> str:
        return f"Guard({self.cubes()!r})"


TRUE = Guard(_TRUE_NODE)
FALSE = Guard(_FALSE_NODE)


def _cube(cube: Iterable[tuple[int, bool]]):
    literals = {}
    for i, p in cube:
        _variable(i)
        literals[f"v{i}"] = bool(p)
    return _bdd.cube(literals) if literals else _TRUE_NODE


def cube_node(literals: Iterable[tuple[int, bool]]):
    """The BDD node of the conjunction of ``(position, polarity)`` literals: positions
    name variables, whatever the alphabet (the reductions' auxiliary variables)."""
    return _cube(literals)


def _to_nodes(root) -> list[tuple[int, int, int]]:
    """The BDD as ``(position, low, high)`` rows, children first; a reference
    is 0 (false), 1 (true) or 2 + a row number; the last row is the root."""
    rows: list[tuple[int, int, int]] = []
    top = _visit(root, rows, {_FALSE_NODE: 0, _TRUE_NODE: 1})
    return rows if top > 1 else [(-1, top, top)]  # a constant: one row naming it


# The recursions over BDD nodes below are module functions with their memo passed
# in, not closures that call themselves: such a closure is a reference cycle, so
# its memo (BDD nodes) would be freed by Python's cyclic collector, which may run
# inside dd.cudd between a CUDD operation and its Cudd_Ref of the result.  A node
# dereferenced there is left counted dead while referenced, and CUDD aborts in its
# next garbage collection ("dead count != deleted").

def _visit(u, rows: list[tuple[int, int, int]], ref: dict) -> int:
    """The reference of ``u`` in ``rows`` (see :func:`_to_nodes`), its rows added first."""
    r = ref.get(u)
    if r is None:
        low, high = _cofactors(u, u.level)
        row = (_position_of_level[u.level], _visit(low, rows, ref), _visit(high, rows, ref))
        rows.append(row)
        r = ref[u] = len(rows) + 1
    return r


def _from_nodes(rows: list[tuple[int, int, int]]) -> Guard:
    built = [_FALSE_NODE, _TRUE_NODE]
    for position, low, high in rows:
        built.append(built[low] if position < 0 else _bdd.ite(_variable(position), built[high], built[low]))
    return Guard(built[-1])


class _TooManyCubes(Exception):
    pass


def _cofactors(u, level: int):
    """Low and high cofactors of node ``u`` for the variable at ``level``."""
    if u.level != level:
        return u, u
    if u.negated:
        return ~u.low, ~u.high
    return u.low, u.high


def _isop(lower, upper, memo: dict, limit: int | None) -> tuple[list[Cube], object]:
    """Cubes covering ``lower`` inside ``upper``; returns (cubes, their union).
    Raises :class:`_TooManyCubes` as soon as a part of the cover (so the cover
    too) has more than ``limit`` cubes."""
    if lower == _FALSE_NODE:
        return [], _FALSE_NODE
    if upper == _TRUE_NODE:
        return [()], _TRUE_NODE
    key = (lower, upper)
    cached = memo.get(key)
    if cached is not None:
        return cached
    level = min(lower.level, upper.level)  # the top variable of either bound
    l0, l1 = _cofactors(lower, level)
    u0, u1 = _cofactors(upper, level)
    c0, f0 = _isop(l0 & ~u1, u0, memo, limit)
    c1, f1 = _isop(l1 & ~u0, u1, memo, limit)
    cs, fs = _isop((l0 & ~f0) | (l1 & ~f1), u0 & u1, memo, limit)
    if limit is not None and len(c0) + len(c1) + len(cs) > limit:
        raise _TooManyCubes
    i = _position_of_level[level]
    x = _bdd.var(f"v{i}")
    cubes = [((i, False),) + c for c in c0] + [((i, True),) + c for c in c1] + cs
    memo[key] = result = (cubes, (~x & f0) | (x & f1) | fs)
    return result


Diagram = int | tuple  # a leaf value, or (position, diagram if false, diagram if true)


def decision_diagram(row: Sequence[tuple[Guard, int]]) -> Diagram:
    """The function "letter -> value" of ``row``, pairs ``(guard, value)`` whose
    guards partition the letters, as nested tuples ``(position, low, high)``
    with values at the leaves: evaluating it reads at most one bit per atom
    position, whatever the size of the guards' covers."""
    if not row:
        raise ValueError("a decision diagram needs a non-empty partition")
    return _diagram(tuple((g.node, t) for g, t in row), {})


def _diagram(pairs: tuple, memo: dict[tuple, Diagram]) -> Diagram:
    """:func:`decision_diagram` of ``(node, value)`` pairs."""
    live = [(u, t) for u, t in pairs if u != _FALSE_NODE]
    values = {t for _, t in live}
    if len(values) == 1:
        return values.pop()
    key = tuple(live)
    cached = memo.get(key)
    if cached is None:
        level = min(u.level for u, _ in live)
        split = [(_cofactors(u, level), t) for u, t in live]
        low = _diagram(tuple((lo, t) for (lo, _), t in split), memo)
        high = _diagram(tuple((hi, t) for (_, hi), t in split), memo)
        cached = memo[key] = low if low == high else (_position_of_level[level], low, high)
    return cached


class Alphabet:
    """The letters ``2^AP`` over an ordered tuple of atom names."""

    __slots__ = ("atoms", "index", "num_letters", "full", "empty", "_vars")

    def __init__(self, atoms: Sequence[str]):
        atoms = tuple(atoms)
        if len(set(atoms)) != len(atoms):
            raise ValueError(f"duplicate atom names in {atoms}")
        if len(atoms) > MAX_ATOMS:
            raise TranslationError(
                f"{len(atoms)} atomic propositions; ltlmon handles at most {MAX_ATOMS} per formula")
        self.atoms = atoms
        self.index = {name: i for i, name in enumerate(atoms)}
        self.num_letters = 1 << len(atoms)
        self.full = TRUE    # every letter
        self.empty = FALSE  # no letter
        self._vars = tuple(Guard(_variable(i)) for i in range(len(atoms)))

    def __repr__(self) -> str:
        return f"Alphabet({self.atoms!r})"

    def __eq__(self, other: object) -> bool:
        return isinstance(other, Alphabet) and other.atoms == self.atoms

    def __hash__(self) -> int:
        return hash(self.atoms)

    def var(self, i: int) -> Guard:
        """The guard "atom ``i`` is true"."""
        return self._vars[i]

    def literal(self, name: str, positive: bool = True) -> Guard:
        """The guard ``name`` (or ``!name``)."""
        g = self._vars[self.index[name]]
        return g if positive else ~g

    def cube(self, cube: Iterable[tuple[int, bool]]) -> Guard:
        """The conjunction of the literals ``(position, polarity)``."""
        return Guard(_cube(cube))

    def letter_guard(self, v: int) -> Guard:
        """The guard true on the letter ``v`` only."""
        return self.cube((i, bool(v >> i & 1)) for i in range(len(self.atoms)))

    def letter(self, true_atoms: Iterable[str] | Mapping[str, bool]) -> int:
        """Index of the letter in which exactly ``true_atoms`` hold.

        Atoms outside the alphabet are ignored: they cannot influence a guard.
        """
        if isinstance(true_atoms, Mapping):
            true_atoms = [k for k, v in true_atoms.items() if v]
        v = 0
        for name in true_atoms:
            i = self.index.get(name)
            if i is not None:
                v |= 1 << i
        return v

    def letter_atoms(self, v: int) -> frozenset[str]:
        """The atoms true in letter ``v``."""
        return frozenset(a for i, a in enumerate(self.atoms) if v >> i & 1)

    def cubes(self, guard: Guard) -> list[Cube]:
        """An irredundant sum-of-products cover of ``guard`` (Minato-Morreale)."""
        return guard.cubes()

    def table(self, guard: Guard) -> int:
        """``guard`` as a truth table: bit ``v`` is set when letter ``v`` satisfies it.
        Only for alphabets of at most :data:`TABLE_ATOMS` atoms."""
        n = len(self.atoms)
        if n > TABLE_ATOMS:
            raise TranslationError(f"a dense letter table over {n} atoms (at most {TABLE_ATOMS})")
        return _table_of(guard.node, n, (1 << self.num_letters) - 1, {})

    def from_table(self, table: int) -> Guard:
        """The guard of a truth table over this alphabet's letters (see :meth:`table`)."""
        return Guard(_from_table(table, len(self.atoms), {}))

    def to_text(self, guard: Guard, style: str = "spot") -> str:
        """``guard`` as a Boolean formula: ``style="spot"`` uses atom names
        (``a & !b | c``), ``style="hoa"`` uses HOA atom indices (``0&!1 | 2``)."""
        if not guard:
            return "false" if style == "spot" else "f"
        if guard.is_true():
            return "true" if style == "spot" else "t"

        def lit(i: int, pos: bool) -> str:
            name = quote_atom(self.atoms[i]) if style == "spot" else str(i)
            return name if pos else "!" + name

        conj = " & " if style == "spot" else "&"

        def sum_of_products(cubes: list[Cube]) -> str:
            cubes = sorted(cubes, key=lambda c: (len(c), sorted((i, not p) for i, p in c)))
            products = [conj.join(lit(i, p) for i, p in sorted(cube)) for cube in cubes]
            if style == "spot" and len(products) > 1:
                products = [f"({p})" if conj in p else p for p in products]
            return " | ".join(products)

        cover = guard.cubes(COVER_LIMIT)
        if cover is None:  # no small cover: the complement's, negated, if that one is small
            negated = (~guard).cubes(COVER_LIMIT)
            if negated is not None:
                return f"!({sum_of_products(negated)})"
            cover = guard.cubes()
        return sum_of_products(cover)


@lru_cache(maxsize=None)
def _truth_table(n: int, i: int) -> int:
    """Truth table of atom ``i`` over ``n`` atoms: blocks of 2^i zeros then 2^i ones."""
    width = 1 << i
    block = ((1 << width) - 1) << width  # one period: 2^i zeros, 2^i ones
    period = width << 1
    total = 1 << n
    repeat = ((1 << total) - 1) // ((1 << period) - 1)  # a 1 at every period start
    return block * repeat


def _table_of(u, n: int, full: int, memo: dict) -> int:
    """The truth table over ``n`` atoms (all ones: ``full``) of BDD node ``u``."""
    if u == _TRUE_NODE:
        return full
    if u == _FALSE_NODE:
        return 0
    cached = memo.get(u)
    if cached is None:
        low, high = _cofactors(u, u.level)
        var = _truth_table(n, _position_of_level[u.level])
        low_table, high_table = _table_of(low, n, full, memo), _table_of(high, n, full, memo)
        cached = memo[u] = (low_table & ~var | high_table & var) & full
    return cached


def _from_table(t: int, n: int, memo: dict[tuple[int, int], object]):
    """The BDD node of truth table ``t`` over atoms ``0..n-1``."""
    if t == 0:
        return _FALSE_NODE
    if t == (1 << (1 << n)) - 1:
        return _TRUE_NODE
    node = memo.get((t, n))
    if node is None:
        half = 1 << (n - 1)  # atom n-1 false in the low half of the letters
        low, high = _from_table(t & ((1 << half) - 1), n - 1, memo), _from_table(t >> half, n - 1, memo)
        node = memo[(t, n)] = _bdd.ite(_variable(n - 1), high, low)
    return node
