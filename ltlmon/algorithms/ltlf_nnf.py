"""LTLf formulas as hash-consed NNF nodes, and implication between them.

On finite traces the negation of the strong next ``X a`` is the weak next
``N !a`` ("this is the last position, or ``!a`` holds next"), so the
negation normal form keeps both.  A node is a tuple ``(kind, *args)``; args
are node ids (children are created first, so a child's id is smaller), or
``(bit, positive)`` for a literal.

:meth:`Nodes.implies` decides ``a ⊨ b`` (on every suffix of every finite
trace where ``a`` holds, ``b`` holds) soundly but incompletely, by the
syntactic rules of Somenzi & Bloem (CAV 2000, as in Spot's
``syntactic_implication``) restated for LTLf: strong and weak next are
kept apart (``X a ⊨ N b`` when ``a ⊨ b``, never ``N a ⊨ X b``).  The LTLf
construction uses it to drop obligations that others imply, which is what
keeps ``G(req -> F[0..n] ack)`` at n + 2 states instead of 2^n: a pending
deadline implies every later one.

Bounded operators reach here as chains ``b | X(b | X(...))`` thousands of
nodes deep.  Each node carries its *window* (:class:`Window`, computed from
its children's in constant time), so that two chains are compared on their
bounds in one step instead of by walking them.
"""

from __future__ import annotations

from typing import NamedTuple

from ..logic import formula as fm
from ..logic.formula import Formula

# Node kinds: N is the weak next.
TRUE, FALSE, LIT, AND, OR, X, N, F, G, U, R, W, M = range(13)

# Window kinds: "E" some position of lo..hi exists and has the body, "A" every
# position of lo..hi exists and has it; "e" the trace ends before hi or some
# position of lo..hi has the body, "a" every position of lo..hi that exists has it.
_STRONG, _WEAK = "EA", "ea"
_DEPTH = 400  # structural recursion deeper than this answers "not known" (sound)


class Window(NamedTuple):
    """A bounded chain: ``kinds`` (a subset of "EAea" that describes it: a
    single step ``X^k b`` is both "E" and "A"), positions ``lo..hi``, its body node."""

    kinds: str
    lo: int
    hi: int
    body: int


class Nodes:
    """Hash-consed LTLf NNF nodes with strong (``X``) and weak (``N``) next."""

    def __init__(self) -> None:
        self.nodes: list[tuple] = []
        self.ids: dict[tuple, int] = {}
        self.windows: list[Window | None] = []
        self.support: list[int] = []  # the atoms a node reads, as a bitmask
        self._implied: dict[tuple[int, int], bool] = {}
        self.true = self.add((TRUE,))
        self.false = self.add((FALSE,))

    def add(self, node: tuple) -> int:
        i = self.ids.get(node)
        if i is None:
            i = self.ids[node] = len(self.nodes)
            self.nodes.append(node)
            self.windows.append(self._window_of(node))
            if node[0] == LIT:
                self.support.append(node[1])
            else:
                mask = 0
                for k in node[1:]:
                    mask |= self.support[k]
                self.support.append(mask)
        return i

    def junction(self, kind: int, parts: list[int]) -> int:
        """``AND`` or ``OR`` of ``parts``, flattened, with units and zeros folded."""
        unit, zero = (self.true, self.false) if kind == AND else (self.false, self.true)
        flat: list[int] = []
        for p in parts:
            node = self.nodes[p]
            if p == zero:
                return zero
            if p == unit:
                continue
            flat.extend(node[1:] if node[0] == kind else (p,))
        flat = sorted(set(flat))
        if not flat:
            return unit
        return flat[0] if len(flat) == 1 else self.add((kind, *flat))

    def convert(self, f: Formula, bit: dict[str, int]) -> int:
        """The NNF node of ``f`` (iterative: bounded operators nest deeply)."""
        pos: dict[Formula, int] = {}
        neg: dict[Formula, int] = {}
        add = self.add

        def AND_(*parts: int) -> int:
            return self.junction(AND, list(parts))

        def OR_(*parts: int) -> int:
            return self.junction(OR, list(parts))

        for node in f.subformulas():  # children first
            op, kids = node.op, node.children
            p = [pos[k] for k in kids]
            n = [neg[k] for k in kids]
            if op == fm.TRUE_OP:
                pos[node], neg[node] = self.true, self.false
            elif op == fm.FALSE_OP:
                pos[node], neg[node] = self.false, self.true
            elif op == fm.AP:
                pos[node], neg[node] = add((LIT, bit[node.name], True)), add((LIT, bit[node.name], False))
            elif op == fm.NOT:
                pos[node], neg[node] = n[0], p[0]
            elif op == fm.AND:
                pos[node], neg[node] = AND_(*p), OR_(*n)
            elif op == fm.OR:
                pos[node], neg[node] = OR_(*p), AND_(*n)
            elif op == fm.IMPLIES:
                pos[node], neg[node] = OR_(n[0], p[1]), AND_(p[0], n[1])
            elif op in (fm.EQUIV, fm.XOR):
                same, differ = OR_(AND_(p[0], p[1]), AND_(n[0], n[1])), OR_(AND_(p[0], n[1]), AND_(n[0], p[1]))
                pos[node], neg[node] = (same, differ) if op == fm.EQUIV else (differ, same)
            elif op == fm.X_OP:  # the negation of a strong next is a weak next
                pos[node], neg[node] = add((X, p[0])), add((N, n[0]))
            elif op == fm.F_OP:
                pos[node], neg[node] = add((F, p[0])), add((G, n[0]))
            elif op == fm.G_OP:
                pos[node], neg[node] = add((G, p[0])), add((F, n[0]))
            else:  # U R W M, each dual to another on finite traces as on infinite ones
                kind, dual = {fm.U_OP: (U, R), fm.R_OP: (R, U), fm.W_OP: (W, M), fm.M_OP: (M, W)}[op]
                pos[node], neg[node] = add((kind, p[0], p[1])), add((dual, n[0], n[1]))
        return pos[f]

    # -- windows ---------------------------------------------------------------------
    def _window_of(self, node: tuple) -> Window | None:
        kind = node[0]
        if kind in (X, N):
            inner = self.windows[node[1]]
            keep = _STRONG if kind == X else _WEAK
            kinds = "" if inner is None else "".join(k for k in inner.kinds if k in keep)
            if not kinds:  # a single step: "E" and "A" (or "e" and "a") at once
                return Window(keep, 1, 1, node[1])
            return Window(kinds, inner.lo + 1, inner.hi + 1, inner.body)
        if kind in (OR, AND):
            # b | X(chain of b from 1) is the chain of b from 0 (b itself may be a
            # junction of the same kind, flattened into this one).
            args = node[1:]
            wanted = "Ee" if kind == OR else "Aa"
            for nxt in args:
                w = self.windows[nxt]
                if w is None or w.lo != 1 or self.nodes[nxt][0] not in (X, N):
                    continue
                kinds = "".join(k for k in w.kinds if k in wanted)
                if not kinds:
                    continue
                body = self.nodes[w.body]
                flat = body[1:] if body[0] == kind else (w.body,)
                if set(args) == {nxt, *flat} and nxt not in flat:
                    return Window(kinds, 0, w.hi, w.body)
        return None

    # -- implication -----------------------------------------------------------------
    def implies(self, a: int, b: int) -> bool:
        """Whether ``a ⊨ b`` is known (sound, incomplete; see the module)."""
        return self._implies(a, b, 0)

    def _implies(self, a: int, b: int, depth: int) -> bool:
        if a == b or b == self.true or a == self.false:
            return True
        if a == self.true or b == self.false:
            return False
        if not self.support[a] & self.support[b] and self.support[a] and self.support[b]:
            return False  # no atom in common: only an unsatisfiable a or a valid b (not known here)
        key = (a, b)
        hit = self._implied.get(key)
        if hit is not None:
            return hit
        if depth > _DEPTH:
            return False  # not memoised: a shallower query may still prove it
        self._implied[key] = False  # a cycle of queries proves nothing
        result = self._decide(a, b, depth + 1)
        self._implied[key] = result
        return result

    def _decide(self, a: int, b: int, depth: int) -> bool:
        imp = self._implies
        na, nb = self.nodes[a], self.nodes[b]
        ka, kb = na[0], nb[0]
        wa, wb = self.windows[a], self.windows[b]
        if wa is not None and wb is not None:
            # Two chains: their bounds decide (walking them instead would cost their
            # depth per query, quadratic over a construction).
            return self._by_windows(a, b, wa, wb, depth)
        if kb == AND:
            return all(imp(a, x, depth) for x in nb[1:])
        if ka == OR:
            return all(imp(x, b, depth) for x in na[1:])
        if ka == AND and any(imp(x, b, depth) for x in na[1:]):
            return True
        if kb == OR and any(imp(a, x, depth) for x in nb[1:]):
            return True
        if wa is not None or wb is not None:
            if self._by_windows(a, b, wa, wb, depth):
                return True
        if ka == LIT and kb == LIT:
            return False  # distinct literals
        return self._temporal(a, b, na, nb, depth)

    def _temporal(self, a: int, b: int, na: tuple, nb: tuple, depth: int) -> bool:
        imp = self._implies
        ka, kb = na[0], nb[0]
        # what b follows from
        if kb == F and (imp(a, nb[1], depth) or ka == F and imp(na[1], nb[1], depth)
                        or ka in (U, M) and imp(na[2] if ka == U else na[1], nb[1], depth)
                        or ka == X and imp(na[1], b, depth)):
            return True
        if kb == G and ka == G and imp(na[1], nb[1], depth):
            return True
        if kb in (U, W) and (imp(a, nb[2], depth) or ka in (U, W) and (kb == W or ka == U)
                             and imp(na[1], nb[1], depth) and imp(na[2], nb[2], depth)):
            return True
        if kb == W and ka == G and imp(na[1], nb[1], depth):
            return True
        if kb in (R, M) and (imp(a, nb[1], depth) and imp(a, nb[2], depth)
                             or ka in (R, M) and (kb == R or ka == M)
                             and imp(na[1], nb[1], depth) and imp(na[2], nb[2], depth)):
            return True
        if kb == R and ka == G and imp(na[1], nb[2], depth):
            return True
        if kb in (X, N) and ka in (X, N) and (kb == N or ka == X) and imp(na[1], nb[1], depth):
            return True
        if kb == N and ka == G and imp(a, nb[1], depth):  # G a holds at the next position, if any
            return True
        # what a gives
        if ka == G and imp(na[1], b, depth):
            return True
        if ka in (U, W) and imp(na[1], b, depth) and imp(na[2], b, depth):
            return True
        if ka in (R, M) and imp(na[2], b, depth):
            return True
        return False

    def _by_windows(self, a: int, b: int, wa: Window | None, wb: Window | None, depth: int) -> bool:
        # A node that is no chain holds at position 0, which always exists: every kind at once.
        wa = wa or Window("EAea", 0, 0, a)
        wb = wb or Window("EAea", 0, 0, b)
        if wa.body != wb.body and not self._implies(wa.body, wb.body, depth):
            return False
        inside = wb.lo <= wa.lo and wa.hi <= wb.hi  # a's positions among b's
        covers = wa.lo <= wb.lo and wb.hi <= wa.hi  # b's positions among a's
        meet = wa.lo <= wb.hi and wb.lo <= wa.hi
        for ka in wa.kinds:
            for kb in wb.kinds:
                if kb in "Ee" and (ka in "Ee" and inside and (ka == "E" or kb == "e")
                                   or ka in "Aa" and meet and (ka == "A" or kb == "e")):
                    return True
                if kb in "Aa" and ka in "Aa" and covers and (ka == "A" or kb == "a"):
                    return True
        return False
