"""Immutable, hash-consed LTL formulas.

Every formula is interned: building the same formula twice returns the same
object, so equality is identity and hashing is a stored integer.  Constructors
only flatten nested ``&``/``|`` (associativity) so that printing and parsing
round-trip; all other rewriting lives in :mod:`ltlmon.logic.simplify`.
"""

from __future__ import annotations

import weakref
from typing import Iterable, Iterator

from .operators import (  # noqa: F401  (re-exported: fm.AND, fm.U_OP, ...)
    AND,
    AP,
    BINARY_OPS,
    EQUIV,
    F_OP,
    FALSE_OP,
    G_OP,
    IMPLIES,
    M_OP,
    NARY_OPS,
    NOT,
    O_OP,
    OR,
    PAST_OPS,
    FUTURE_OPS,
    H_OP,
    R_OP,
    S_OP,
    T_OP,
    Y_OP,
    Z_OP,
    TEMPORAL_BINARY_OPS,
    TRUE_OP,
    U_OP,
    UNARY_OPS,
    W_OP,
    X_OP,
    XOR,
)
from .printer import to_spot

# The interning table: (op, name, children) -> a weak reference to the one node.  A plain dict
# of KeyedRefs, not a WeakValueDictionary: its lookups are Python-level method calls, and a
# translation builds or looks up tens of thousands of nodes.  A node that dies removes its
# own entry (unless the key was taken by a newer node meanwhile).
_interned: dict[tuple, weakref.KeyedRef] = {}


def _forget(ref: weakref.KeyedRef) -> None:
    if _interned.get(ref.key) is ref:
        del _interned[ref.key]


#: the longest text a formula keeps in its own slot: deep chains (X[10000] a) have
#: texts that grow with the depth, and all of them together with its square
SLOT_TEXT = 256


class TextMemo:
    """A memo for :func:`~ltlmon.logic.printer.to_spot`: texts of at most
    :data:`SLOT_TEXT` characters are kept in the formulas' own slots, for the whole
    process (formulas are immutable; the tableau sorts by text and every automaton is
    named by its formula), longer ones in this object only, for as long as it lives
    (one ``str()`` call, one tableau)."""

    __slots__ = ("_long",)

    def __init__(self) -> None:
        self._long: dict[Formula, str] = {}

    def get(self, f: "Formula", default: str | None = None) -> str | None:
        text = f._text
        return self._long.get(f, default) if text is None else text

    def __contains__(self, f: "Formula") -> bool:
        return f._text is not None or f in self._long

    def __getitem__(self, f: "Formula") -> str:
        text = f._text
        return self._long[f] if text is None else text

    def __setitem__(self, f: "Formula", text: str) -> None:
        if len(text) <= SLOT_TEXT:
            object.__setattr__(f, "_text", text)
        else:
            self._long[f] = text


class Formula:
    """An LTL formula node.  Build formulas with the constructor functions
    (:func:`Atom`, :func:`And`, :func:`U`, ...) or with :func:`ltlmon.parse`."""

    # (_classes: the syntactic class bits of ltlmon.logic.syntactic, computed on first use)
    __slots__ = ("op", "children", "name", "_size", "_text", "_classes", "__weakref__")

    op: str
    children: tuple["Formula", ...]
    name: str | None

    def __new__(cls, op: str, children: tuple["Formula", ...] = (), name: str | None = None) -> "Formula":
        key = (op, name, children)
        ref = _interned.get(key)
        if ref is not None:
            node = ref()
            if node is not None:
                return node
        node = object.__new__(cls)
        object.__setattr__(node, "op", op)
        object.__setattr__(node, "children", children)
        object.__setattr__(node, "name", name)
        if op in NARY_OPS:
            size = sum(c._size for c in children) + len(children) - 1
        else:
            size = 1 + sum(c._size for c in children)
        object.__setattr__(node, "_size", size)
        object.__setattr__(node, "_text", None)    # str(), rendered on first use
        object.__setattr__(node, "_classes", None)
        _interned[key] = weakref.KeyedRef(node, _forget, key)
        return node

    def __setattr__(self, key: str, value: object) -> None:
        raise AttributeError("Formula objects are immutable")

    def __delattr__(self, key: str) -> None:
        raise AttributeError("Formula objects are immutable")

    # Equality and hashing are object's own, by identity: hash-consing makes equal
    # formulas one object, and a translation hashes formulas hundreds of thousands of
    # times (memo keys, obligation sets), which a Python-level __hash__ paid a call for.

    def __reduce__(self):
        return (Formula, (self.op, self.children, self.name))

    def __copy__(self) -> "Formula":
        return self

    def __deepcopy__(self, memo: dict) -> "Formula":
        return self

    def __repr__(self) -> str:
        return f"Formula({str(self)!r})"

    def __str__(self) -> str:
        text = self._text
        return text if text is not None else to_spot(self, TextMemo())

    # Python operators as a small convenience for building formulas in code.
    def __and__(self, other: "Formula") -> "Formula":
        return And(self, other)

    def __or__(self, other: "Formula") -> "Formula":
        return Or(self, other)

    def __invert__(self) -> "Formula":
        return Not(self)

    def __rshift__(self, other: "Formula") -> "Formula":
        return Implies(self, other)

    @property
    def size(self) -> int:
        """Number of operators and atoms, counting ``a & b & c`` as two ``&``."""
        return self._size

    @property
    def is_literal(self) -> bool:
        """True for an atom or a negated atom."""
        return self.op == AP or (self.op == NOT and self.children[0].op == AP)

    @property
    def has_past(self) -> bool:
        """True when the formula contains a past-time operator (``Y Z O H S T``)."""
        return any(n.op in PAST_OPS for n in self.subformulas())

    @property
    def is_boolean(self) -> bool:
        """True when the formula contains no temporal operator."""
        return all(n.op not in _TEMPORAL for n in self.subformulas())

    def subformulas(self) -> Iterator["Formula"]:
        """All distinct subformulas, children before parents (post-order)."""
        seen: set[Formula] = set()
        stack: list[tuple[Formula, bool]] = [(self, False)]
        while stack:
            node, expanded = stack.pop()
            if expanded:
                yield node
                continue
            if node in seen:
                continue
            seen.add(node)
            stack.append((node, True))
            for child in reversed(node.children):
                if child not in seen:
                    stack.append((child, False))

    def atoms(self) -> tuple[str, ...]:
        """Atomic proposition names in order of first appearance (left to right)."""
        names: dict[str, None] = {}
        stack = [self]
        seen: set[Formula] = set()
        while stack:
            node = stack.pop()
            if node in seen:
                continue
            seen.add(node)
            if node.op == AP:
                names.setdefault(node.name, None)
            stack.extend(reversed(node.children))
        return tuple(names)


_TEMPORAL = frozenset({X_OP, F_OP, G_OP}) | TEMPORAL_BINARY_OPS | PAST_OPS

TRUE = Formula(TRUE_OP)
FALSE = Formula(FALSE_OP)


def Atom(name: str) -> Formula:
    """The atomic proposition ``name`` (any non-empty string)."""
    if not isinstance(name, str):
        raise TypeError(f"atom name must be a string, not {type(name).__name__}")
    return Formula(AP, (), name)


def Not(f: Formula) -> Formula:
    """``!f``."""
    return Formula(NOT, (f,))


def _nary(op: str, unit: Formula, operands: Iterable[Formula]) -> Formula:
    flat: list[Formula] = []
    for f in operands:
        if f.op == op:
            flat.extend(f.children)
        else:
            flat.append(f)
    if not flat:
        return unit
    if len(flat) == 1:
        return flat[0]
    return Formula(op, tuple(flat))


def And(*operands: Formula) -> Formula:
    """Conjunction; nested conjunctions are flattened, ``And()`` is true."""
    return _nary(AND, TRUE, operands)


def Or(*operands: Formula) -> Formula:
    """Disjunction; nested disjunctions are flattened, ``Or()`` is false."""
    return _nary(OR, FALSE, operands)


def Xor(a: Formula, b: Formula) -> Formula:
    """``a xor b``."""
    return Formula(XOR, (a, b))


def Implies(a: Formula, b: Formula) -> Formula:
    """``a -> b``."""
    return Formula(IMPLIES, (a, b))


def Equiv(a: Formula, b: Formula) -> Formula:
    """``a <-> b``."""
    return Formula(EQUIV, (a, b))


def X(f: Formula) -> Formula:
    """Next: ``X f``."""
    return Formula(X_OP, (f,))


def F(f: Formula) -> Formula:
    """Eventually: ``F f``."""
    return Formula(F_OP, (f,))


def G(f: Formula) -> Formula:
    """Globally: ``G f``."""
    return Formula(G_OP, (f,))


def U(a: Formula, b: Formula) -> Formula:
    """Strong until: ``a U b``."""
    return Formula(U_OP, (a, b))


def R(a: Formula, b: Formula) -> Formula:
    """Weak release: ``a R b``."""
    return Formula(R_OP, (a, b))


def W(a: Formula, b: Formula) -> Formula:
    """Weak until: ``a W b``."""
    return Formula(W_OP, (a, b))


def M(a: Formula, b: Formula) -> Formula:
    """Strong release: ``a M b``."""
    return Formula(M_OP, (a, b))


def Y(f: Formula) -> Formula:
    """Yesterday: ``Y f`` (false at the first position)."""
    return Formula(Y_OP, (f,))


def Z(f: Formula) -> Formula:
    """Weak yesterday: ``Z f`` (true at the first position)."""
    return Formula(Z_OP, (f,))


def O(f: Formula) -> Formula:
    """Once: ``O f`` (at some position up to this one)."""
    return Formula(O_OP, (f,))


def H(f: Formula) -> Formula:
    """Historically: ``H f`` (at every position up to this one)."""
    return Formula(H_OP, (f,))


def S(a: Formula, b: Formula) -> Formula:
    """Since: ``a S b`` (``b`` at some position up to this one, ``a`` at every one after it)."""
    return Formula(S_OP, (a, b))


def T(a: Formula, b: Formula) -> Formula:
    """Triggered, the dual of since: ``a T b`` is ``!(!a S !b)``."""
    return Formula(T_OP, (a, b))


CONSTRUCTORS = {
    NOT: Not, X_OP: X, F_OP: F, G_OP: G, AND: And, OR: Or, XOR: Xor,
    IMPLIES: Implies, EQUIV: Equiv, U_OP: U, R_OP: R, W_OP: W, M_OP: M,
    Y_OP: Y, Z_OP: Z, O_OP: O, H_OP: H, S_OP: S, T_OP: T,
}


def rebuild(f: Formula, children: Iterable[Formula]) -> Formula:
    """A formula with ``f``'s operator over new children."""
    return CONSTRUCTORS[f.op](*children)
