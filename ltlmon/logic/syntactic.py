"""Syntactic classes of NNF formulas.

* eventual (``f ≡ F f``) and universal (``f ≡ G f``) formulas, and the
  suspendable ones that are both (``GF a``, ``FG a``): their truth does not
  depend on any finite prefix;
* the syntactic Manna-Pnueli classes of Černá & Pelánek (MFCS 2003): safety,
  guarantee and obligation;
* past operators over future ones (``O F a``), which no construction takes.
"""

from __future__ import annotations

from . import formula as fm
from .formula import Formula
from .traversal import fill_bottom_up

_EVENTUAL, _UNIVERSAL, _SAFETY, _GUARANTEE, _OBLIGATION = 1, 2, 4, 8, 16
_HOLDS_SUSPENDABLE = 32    # a subformula other than true and false is suspendable

# Classes of every formula seen, computed once per node from its children's and kept in
# the node's own slot (a weak-keyed dictionary's lookups were Python-level calls, asked
# tens of thousands of times a translation): bounded operators expand into chains
# thousands of X deep, which a recursive check per call would walk again (quadratic)
# and overflow the stack on.


class _ClassSlots:
    """The class bits in the formulas' slots, as the mapping that
    :func:`~ltlmon.logic.traversal.fill_bottom_up` fills."""

    __slots__ = ()

    def get(self, f: Formula, default: int | None = None) -> int | None:
        bits = f._classes
        return default if bits is None else bits

    def __contains__(self, f: Formula) -> bool:
        return f._classes is not None

    def __getitem__(self, f: Formula) -> int:
        return f._classes

    def __setitem__(self, f: Formula, bits: int) -> None:
        object.__setattr__(f, "_classes", bits)


_classes = _ClassSlots()


def _node_classes(f: Formula, kids: list[int]) -> int:
    """The class bits of ``f`` given those of its children."""
    op = f.op
    every = -1
    for k in kids:
        every &= k
    last = kids[-1] if kids else 0
    out = 0
    if (op in (fm.TRUE_OP, fm.FALSE_OP, fm.F_OP)
            or (op in (fm.AND, fm.OR, fm.X_OP, fm.G_OP) and every & _EVENTUAL)
            or (op == fm.U_OP and last & _EVENTUAL)
            or (op == fm.M_OP and every & _EVENTUAL)):
        out |= _EVENTUAL
    if (op in (fm.TRUE_OP, fm.FALSE_OP, fm.G_OP)
            or (op in (fm.AND, fm.OR, fm.X_OP, fm.F_OP) and every & _UNIVERSAL)
            or (op == fm.R_OP and last & _UNIVERSAL)
            or (op == fm.W_OP and every & _UNIVERSAL)):
        out |= _UNIVERSAL
    if op not in (fm.F_OP, fm.U_OP, fm.M_OP) and every & _SAFETY:
        out |= _SAFETY
    if op not in (fm.G_OP, fm.R_OP, fm.W_OP) and every & _GUARANTEE:
        out |= _GUARANTEE
    if out & (_SAFETY | _GUARANTEE) or (op in (fm.AND, fm.OR, fm.X_OP) and every & _OBLIGATION):
        out |= _OBLIGATION
    suspendable = out & (_EVENTUAL | _UNIVERSAL) == _EVENTUAL | _UNIVERSAL
    if any(k & _HOLDS_SUSPENDABLE for k in kids) or (suspendable and op not in (fm.TRUE_OP, fm.FALSE_OP)):
        out |= _HOLDS_SUSPENDABLE
    return out


def _class_bits(f: Formula) -> int:
    bits = f._classes
    if bits is not None:        # (most calls: no traversal to set up)
        return bits
    return fill_bottom_up(f, _classes, lambda node: node.children,
                          lambda node: _node_classes(node, [c._classes for c in node.children]))


def is_eventual(f: Formula) -> bool:
    """Syntactic check that ``f`` is equivalent to ``F f`` (a "pure eventuality"):
    ``true``, ``false``, ``F a``, ``&``/``|``/``X``/``G`` of eventual formulas,
    ``a U e`` and ``e M e'`` for eventual ``e``, ``e'``."""
    bits = f._classes
    if bits is None and (f.op == fm.AND or f.op == fm.OR):
        # A junction not met yet (a tableau's state, thousands of them, each of a dozen
        # conjuncts met before): the rule of _node_classes on its operands' classes, the
        # first operand that is not eventual ending it, with no traversal and no entry.
        return all(_class_bits(k) & _EVENTUAL for k in f.children)
    return bool((_class_bits(f) if bits is None else bits) & _EVENTUAL)


def is_universal(f: Formula) -> bool:
    """Syntactic check that ``f`` is equivalent to ``G f`` (a "pure invariant"):
    ``true``, ``false``, ``G a``, ``&``/``|``/``X``/``F`` of universal formulas,
    ``a R u`` and ``u W u'`` for universal ``u``, ``u'``."""
    return bool(_class_bits(f) & _UNIVERSAL)


def is_suspendable(f: Formula) -> bool:
    """Both eventual and universal: ``f ≡ X f``, its truth ignores any finite prefix."""
    return _class_bits(f) & (_EVENTUAL | _UNIVERSAL) == _EVENTUAL | _UNIVERSAL


def holds_suspendable(f: Formula) -> bool:
    """Whether some subformula of ``f`` (``f`` included), other than ``true`` and
    ``false``, is :func:`suspendable <is_suspendable>` (remembered per node, as the
    classes are: the tableau asks it of every formula it builds)."""
    return bool(_class_bits(f) & _HOLDS_SUSPENDABLE)


def is_syntactic_safety(f: Formula) -> bool:
    """NNF ``f`` built from literals with & | X G R W only."""
    return bool(_class_bits(f) & _SAFETY)


def is_syntactic_guarantee(f: Formula) -> bool:
    """NNF ``f`` built from literals with & | X F U M only."""
    return bool(_class_bits(f) & _GUARANTEE)


def is_syntactic_obligation(f: Formula) -> bool:
    """NNF ``f`` is a positive Boolean combination, under X, of safety and guarantee formulas."""
    return bool(_class_bits(f) & _OBLIGATION)


def future_inside_past(f: Formula) -> Formula | None:
    """A past subformula of ``f`` whose operand holds a future operator (``O F a``), or None.

    Such operands are outside what :func:`holds` and the translations handle: a past
    operator must look back on propositional or past formulas."""
    has_future: dict[Formula, bool] = {}
    for node in f.subformulas():  # children first
        below = any(has_future[k] for k in node.children)
        if node.op in fm.PAST_OPS and below:
            return node
        has_future[node] = below or node.op in fm.FUTURE_OPS
    return None
