"""Exact Boolean functions over a small set of atoms, as truth tables.

A guard over ``n`` atoms is a Python int with ``2**n`` bits: bit ``v`` is set
when the valuation ``v`` satisfies the guard, where bit ``i`` of ``v`` is the
truth value of atom ``i``.  Conjunction, disjunction and complement are one
integer operation each, and "does letter v satisfy the guard" is one shift.
This is also exactly the layout the monitor runtime indexes by.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping, Sequence
from functools import lru_cache

from ..errors import TranslationError
from ..logic.printer import quote_atom

MAX_ATOMS = 20
Cube = tuple[tuple[int, bool], ...]  # ((atom index, polarity), ...)


class Alphabet:
    """The letters ``2^AP`` over an ordered tuple of atom names."""

    __slots__ = ("atoms", "index", "num_letters", "full", "_vars")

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
        self.full = (1 << self.num_letters) - 1
        self._vars = tuple(_variable_table(len(atoms), i) for i in range(len(atoms)))

    def __repr__(self) -> str:
        return f"Alphabet({self.atoms!r})"

    def __eq__(self, other: object) -> bool:
        return isinstance(other, Alphabet) and other.atoms == self.atoms

    def __hash__(self) -> int:
        return hash(self.atoms)

    def var(self, i: int) -> int:
        """The guard "atom ``i`` is true"."""
        return self._vars[i]

    def literal(self, name: str, positive: bool = True) -> int:
        """The guard ``name`` (or ``!name``)."""
        g = self._vars[self.index[name]]
        return g if positive else self.full & ~g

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

    def cubes(self, guard: int) -> list[Cube]:
        """An irredundant sum-of-products cover of ``guard`` (Minato-Morreale)."""
        return list(_isop(guard, guard, len(self.atoms), self.full))

    def to_text(self, guard: int, style: str = "spot") -> str:
        """``guard`` as a Boolean formula: ``style="spot"`` uses atom names
        (``a & !b | c``), ``style="hoa"`` uses HOA atom indices (``0&!1 | 2``)."""
        if guard == 0:
            return "false" if style == "spot" else "f"
        if guard == self.full:
            return "true" if style == "spot" else "t"

        def lit(i: int, pos: bool) -> str:
            name = quote_atom(self.atoms[i]) if style == "spot" else str(i)
            return name if pos else "!" + name

        conj = " & " if style == "spot" else "&"
        cubes = sorted(self.cubes(guard), key=lambda c: (len(c), sorted((i, not p) for i, p in c)))
        products = [conj.join(lit(i, p) for i, p in sorted(cube)) for cube in cubes]
        if style == "spot" and len(products) > 1:
            products = [f"({p})" if conj in p else p for p in products]
        return " | ".join(products)


@lru_cache(maxsize=None)
def _variable_table(n: int, i: int) -> int:
    """Truth table of atom ``i`` over ``n`` atoms: blocks of 2^i zeros then 2^i ones."""
    width = 1 << i
    block = ((1 << width) - 1) << width  # one period: 2^i zeros, 2^i ones
    period = width << 1
    total = 1 << n
    repeat = ((1 << total) - 1) // ((1 << period) - 1)  # a 1 at every period start
    return block * repeat


def _cofactors(f: int, var: int, width: int) -> tuple[int, int]:
    """Cofactors of ``f`` for a variable, each as a full-width table independent of it."""
    hi = f & var
    lo = f & ~var
    return lo | (lo << width), hi | (hi >> width)


def _isop(lower: int, upper: int, n: int, full: int) -> Iterable[Cube]:
    cover, _ = _isop_rec(lower, upper, n, full, {})
    return cover


def _isop_rec(lower: int, upper: int, n: int, full: int, memo: dict) -> tuple[list[Cube], int]:
    """Cubes covering ``lower`` inside ``upper``; returns (cubes, their union)."""
    if lower == 0:
        return [], 0
    if upper == full:
        return [()], full
    key = (lower, upper)
    if key in memo:
        return memo[key]
    # Highest variable that either bound depends on.
    i = n - 1
    while i >= 0:
        var, width = _variable_table(n, i), 1 << i
        l0, l1 = _cofactors(lower, var, width)
        u0, u1 = _cofactors(upper, var, width)
        if l0 != l1 or u0 != u1:
            break
        i -= 1
    assert i >= 0, "a non-constant function depends on some variable"
    c0, f0 = _isop_rec(l0 & ~u1 & full, u0, n, full, memo)
    c1, f1 = _isop_rec(l1 & ~u0 & full, u1, n, full, memo)
    rest_lower = ((l0 & ~f0) | (l1 & ~f1)) & full
    cs, fs = _isop_rec(rest_lower, u0 & u1, n, full, memo)
    cubes = [((i, False),) + c for c in c0] + [((i, True),) + c for c in c1] + cs
    union = (f0 & ~var) | (f1 & var) | fs
    memo[key] = (cubes, union & full)
    return memo[key]
