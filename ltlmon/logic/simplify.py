"""Sound rewriting of LTL formulas.

:func:`simplify` returns an equivalent formula in negation normal form.  It
rebuilds the formula bottom-up through "smart constructors" that apply local
rules; each rule is an equivalence of LTL (the tests check every one on
random lasso words).  Rules, with ``a``/``b`` arbitrary, ``e`` eventual
(``e ≡ F e``), ``u`` universal (``u ≡ G u``) and ``s`` both:

* constants: ``X true = true``, ``F false = false``, ``a U false = false``,
  ``a U true = true``, ``false U b = b``, ``true U b = F b``, ``a R true = true``,
  ``true R b = b``, ``false R b = G b``, ``a W false = G a``, ``a M true = F a``, ...
* idempotence: ``a & a = a``, ``F F a = F a``, ``G G a = G a``, ``a U a = a``;
* Boolean: ``a & !a = false``, ``a | !a = true``, absorption ``a & (a | b) = a``
  and, more generally, dropping a conjunct implied by another one (the
  implication check is syntactic and conservative);
* temporal: ``F e = e``, ``G u = u``, ``X s = s``, ``F(a & s) = F a & s``,
  ``G(a | s) = G a | s``, ``F(a | F b) = F(a | b)``, ``F(a U b) = F b``,
  ``G(a R b) = G b``, ``G(a W b) = G(a | b)``, ``F(a M b) = F(a & b)``,
  ``a U e = e``, ``a R u = u``, ``u W b = u | b``, ``e M b = e & b``,
  ``GF(a | s) = GF a | s``, ``FG(a & s) = FG a & s``, ``a U b = b`` when ``a`` implies ``b``,
  ``X a & X b = X(a & b)``, ``G a & G b = G(a & b)``, ``F a | F b = F(a | b)``
  (suspendable operands too, and ``F a | e = F(a | e)``: one postponed
  eventuality instead of several, Spot's ``F(G a | GF b)`` for ``FG a | GF b``),
  ``F G a & F G b = F G(a & b)``, ``G F a | G F b = G F(a | b)``,
  ``X a U X b = X(a U b)`` (also for R, W, M), and with a suspendable operand, which is
  its own ``X``, as are ``G X a = X G a`` and ``F X a = X F a``: ``s U X b = X(s U b)``,
  ``X a U s = X(a U s)``, ``s U G X b = X(s U G b)``;
  ``GF(a | X b) = GF(a | b)``, ``FG(a & X b) = FG(a & b)`` (``GF`` distributes over ``|``,
  ``FG`` over ``&``, and ``GF X a = GF a``); ``G(s U u) = s U u`` and ``F(s R e) = s R e``
  (``s U u`` is universal, ``s R e`` eventual).
"""

from __future__ import annotations

from . import formula as fm
from .bounded import Windows, window_implies
from .formula import Formula
from .nnf import Converter, nnf
from .parser import as_formula
from .syntactic import is_eventual, is_suspendable, is_universal


def simplify(f: Formula | str) -> Formula:
    """An equivalent, usually smaller formula in negation normal form."""
    f = as_formula(f)
    return _Simplifier().run(nnf(f))


# Formulas up to this size are small enough for the recursive implication
# rules even when they are bounded chains.
_SHALLOW = 64
_CHAIN_OPS = frozenset({fm.X_OP, fm.AND, fm.OR})


class _Simplifier:
    def __init__(self) -> None:
        self.memo: dict[Formula, Formula] = {}
        self.implications: dict[tuple[Formula, Formula], bool] = {}
        self.junctions: dict[tuple[str, tuple[Formula, ...]], Formula] = {}
        self.negations = Converter()
        self.windows = Windows()

    def negate(self, f: Formula) -> Formula:
        """``!f`` in NNF, memoised for the life of the simplifier."""
        return self.negations.convert(f, True)

    def run(self, f: Formula) -> Formula:
        for node in f.subformulas():
            if node not in self.memo:
                self.memo[node] = self.make(node.op, [self.memo[c] for c in node.children], node)
        return self.memo[f]

    # -- smart constructor -------------------------------------------------
    def make(self, op: str, kids: list[Formula], original: Formula | None = None) -> Formula:
        if op in (fm.TRUE_OP, fm.FALSE_OP, fm.AP):
            return original
        if op == fm.NOT:
            (a,) = kids
            if a is fm.TRUE:
                return fm.FALSE
            if a is fm.FALSE:
                return fm.TRUE
            if a.op == fm.NOT:
                return a.children[0]
            if a.op == fm.AP:
                return fm.Not(a)
            return self.run(self.negate(a))
        if op == fm.AND:
            return self._and(kids)
        if op == fm.OR:
            return self._or(kids)
        if op == fm.X_OP:
            return self._x(kids[0])
        if op == fm.F_OP:
            return self._f(kids[0])
        if op == fm.G_OP:
            return self._g(kids[0])
        if op in (fm.U_OP, fm.R_OP, fm.W_OP, fm.M_OP):
            return self._binary(op, kids[0], kids[1])
        if op in fm.PAST_OPS:
            # past operators stay as written (their operands simplified): the
            # future rules below do not apply to them, and the translations
            # treat each past subformula as one proposition anyway
            return fm.CONSTRUCTORS[op](*kids)
        # ->, <->, xor never survive nnf(); rebuild defensively through nnf.
        return self.run(nnf(fm.CONSTRUCTORS[op](*kids)))

    def _x(self, a: Formula) -> Formula:
        if a is fm.TRUE or a is fm.FALSE:
            return a
        if is_suspendable(a):
            return a
        return fm.X(a)

    def _f(self, a: Formula) -> Formula:
        if is_eventual(a):
            return a
        op, kids = a.op, a.children
        if op == fm.R_OP and is_suspendable(kids[0]) and is_eventual(kids[1]):
            return a  # s R e is eventual: F(s R e) = s R e
        if op == fm.U_OP:
            return self._f(kids[1])
        if op == fm.M_OP:
            return self._f(self._and(list(kids)))
        if op == fm.X_OP and is_universal(kids[0]):
            return self._f(kids[0])  # F X u = X F u = F u
        if op == fm.AND:
            # F(a & s) = F a & s for a suspendable s
            susp = [k for k in kids if is_suspendable(k)]
            if susp:
                rest = [k for k in kids if not is_suspendable(k)]
                return self._and([self._f(self._and(rest))] + susp)
        if op == fm.OR:
            # F(a | F b) = F(a | b)
            inner = [k.children[0] if k.op == fm.F_OP else k for k in kids]
            if inner != list(kids):
                return self._f(self._or(inner))
        if op == fm.G_OP:
            body = kids[0]
            if body.op == fm.X_OP:
                return self._f(self._g(body.children[0]))  # FG X a = FG a
            if body.op == fm.AND and any(k.op == fm.X_OP for k in body.children):
                # FG(a & X b) = FG a & FG X b = FG(a & b)
                return self._f(self._g(self._and([k.children[0] if k.op == fm.X_OP else k
                                                  for k in body.children])))
            if body.op == fm.AND:
                # FG(a & s) = FG a & s
                susp = [k for k in body.children if is_suspendable(k)]
                if susp:
                    rest = [k for k in body.children if not is_suspendable(k)]
                    return self._and([self._f(self._g(self._and(rest)))] + susp)
            if body.op == fm.OR:
                # FG(a | u) = FG a | F u
                univ = [k for k in body.children if is_universal(k)]
                if univ:
                    rest = [k for k in body.children if not is_universal(k)]
                    return self._or([self._f(self._g(self._or(rest)))] + [self._f(u) for u in univ])
        return fm.F(a)

    def _g(self, a: Formula) -> Formula:
        if is_universal(a):
            return a
        op, kids = a.op, a.children
        if op == fm.U_OP and is_suspendable(kids[0]) and is_universal(kids[1]):
            return a  # s U u is universal: G(s U u) = s U u
        if op == fm.R_OP:
            return self._g(kids[1])
        if op == fm.W_OP:
            return self._g(self._or(list(kids)))
        if op == fm.X_OP and is_eventual(kids[0]):
            return self._g(kids[0])  # G X e = X G e = G e
        if op == fm.OR:
            # G(a | s) = G a | s for a suspendable s
            susp = [k for k in kids if is_suspendable(k)]
            if susp:
                rest = [k for k in kids if not is_suspendable(k)]
                return self._or([self._g(self._or(rest))] + susp)
        if op == fm.AND:
            # G(a & G b) = G(a & b);  G(a & e) = G a & G e
            inner = [k.children[0] if k.op == fm.G_OP else k for k in kids]
            event = [k for k in inner if is_eventual(k)]
            if event:
                rest = [k for k in inner if not is_eventual(k)]
                return self._and([self._g(self._and(rest))] + [self._g(e) for e in event])
            if inner != list(kids):
                return self._g(self._and(inner))
        if op == fm.F_OP:
            body = kids[0]
            if body.op == fm.X_OP:
                return self._g(self._f(body.children[0]))  # GF X a = GF a
            if body.op == fm.OR and any(k.op == fm.X_OP for k in body.children):
                # GF(a | X b) = GF a | GF X b = GF(a | b)
                return self._g(self._f(self._or([k.children[0] if k.op == fm.X_OP else k
                                                 for k in body.children])))
            if body.op == fm.OR:
                # GF(a | s) = GF a | s
                susp = [k for k in body.children if is_suspendable(k)]
                if susp:
                    rest = [k for k in body.children if not is_suspendable(k)]
                    return self._or([self._g(self._f(self._or(rest)))] + susp)
            if body.op == fm.AND:
                # GF(a & e) = GF a & G e
                event = [k for k in body.children if is_eventual(k)]
                if event:
                    rest = [k for k in body.children if not is_eventual(k)]
                    return self._and([self._g(self._f(self._and(rest)))] + [self._g(e) for e in event])
        return fm.G(a)

    def _binary(self, op: str, a: Formula, b: Formula) -> Formula:
        T, Fa = fm.TRUE, fm.FALSE
        if op == fm.U_OP:
            if b is T or b is Fa or a is Fa:
                return b
            if a is T:
                return self._f(b)
            if a is b or is_eventual(b) or self.implies(a, b):
                return b
        elif op == fm.R_OP:
            if b is T or b is Fa or a is T:
                return b
            if a is Fa:
                return self._g(b)
            if a is b or is_universal(b) or self.implies(b, a):
                return b
        elif op == fm.W_OP:
            if b is T or a is T:
                return T
            if a is Fa:
                return b
            if b is Fa:
                return self._g(a)
            if a is b or self.implies(a, b):
                return b
            if is_universal(a):
                return self._or([a, b])      # u W b = u | b: u at the start holds for ever
        else:  # M
            if b is Fa or a is Fa:
                return Fa
            if a is T:
                return b
            if b is T:
                return self._f(a)
            if a is b or self.implies(b, a):
                return b
            if is_eventual(a):
                return self._and([a, b])     # e M b = e & b, the dual
        # a U (c | G a) = a W (c | G a) = a W c, and dually a R (c & F a) = a M (c & F a) = a M c
        if op in (fm.U_OP, fm.W_OP):
            rest = self._without(fm.OR, b, self._g(a))
            if rest is not None:
                return self._binary(fm.W_OP, a, rest)
        else:
            rest = self._without(fm.AND, b, self._f(a))
            if rest is not None:
                return self._binary(fm.M_OP, a, rest)
        if a.op == fm.X_OP and b.op == fm.X_OP:
            return self._x(self._binary(op, a.children[0], b.children[0]))
        # X a U X b = X(a U b) where an operand is X of something without being written
        # so: a suspendable s is X s, G X a is X G a, F X a is X F a (R, W, M too):
        # s U X b = X(s U b), s U G X b = X(s U G b)
        if not (is_suspendable(a) and is_suspendable(b)):
            inner_a, inner_b = self._next_of(a), self._next_of(b)
            if inner_a is not None and inner_b is not None:
                return self._x(self._binary(op, inner_a, inner_b))
        return fm.CONSTRUCTORS[op](a, b)

    def _next_of(self, f: Formula) -> Formula | None:
        """``g`` with ``f ≡ X g`` when one is at hand, else None."""
        if f.op == fm.X_OP:
            return f.children[0]
        if is_suspendable(f):
            return f
        if f.op in (fm.G_OP, fm.F_OP) and f.children[0].op == fm.X_OP:
            inner = f.children[0].children[0]
            return self._g(inner) if f.op == fm.G_OP else self._f(inner)
        return None

    def _without(self, op: str, f: Formula, part: Formula) -> Formula | None:
        """``f`` (an ``op`` junction or a single formula) without the operand ``part``,
        or None when ``part`` is not one of its operands."""
        if f is part:
            return fm.FALSE if op == fm.OR else fm.TRUE
        if f.op == op and part in f.children:
            return self._junction(op, [k for k in f.children if k is not part])
        return None

    def _and(self, kids: list[Formula]) -> Formula:
        return self._junction(fm.AND, kids)

    def _or(self, kids: list[Formula]) -> Formula:
        return self._junction(fm.OR, kids)

    def _junction(self, op: str, kids: list[Formula]) -> Formula:
        # memoised: _in_context rebuilds the operands of nested junctions, which for
        # alternating &/| n deep (eil-gsi's) would otherwise take 2^n calls
        key = (op, tuple(kids))
        done = self.junctions.get(key)
        if done is None:
            done = self.junctions[key] = self._build_junction(op, kids)
        return done

    def _build_junction(self, op: str, kids: list[Formula]) -> Formula:
        is_and = op == fm.AND
        unit, zero = (fm.TRUE, fm.FALSE) if is_and else (fm.FALSE, fm.TRUE)
        merge_op = fm.G_OP if is_and else fm.F_OP  # G a & G b, F a | F b
        flat: list[Formula] = []
        for k in kids:
            flat.extend(k.children if k.op == op else (k,))
        flat = self._merge_limits(flat, is_and)
        has_f = any(k.op == fm.F_OP for k in flat)
        items: dict[Formula, None] = {}
        nexts: list[Formula] = []
        merged: list[Formula] = []
        for k in flat:
            if k is zero:
                return zero
            if k is unit:
                continue
            if k.op == fm.X_OP:
                nexts.append(k.children[0])
            elif k.op == merge_op and not (is_and and is_suspendable(k)):
                merged.append(k.children[0])
            elif not is_and and has_f and is_eventual(k):
                merged.append(k)  # e = F e: F a | e = F(a | e), as Spot writes it
            else:
                items[k] = None
        if len(nexts) > 1:
            inner = self._and(nexts) if is_and else self._or(nexts)
            items[self._x(inner)] = None
        elif nexts:
            items[fm.X(nexts[0])] = None
        if len(merged) > 1:
            inner = self._and(merged) if is_and else self._or(merged)
            items[self._g(inner) if is_and else self._f(inner)] = None
        elif merged:
            items[fm.CONSTRUCTORS[merge_op](merged[0])] = None
        parts = self._weaken_pairs(self._in_context(list(items), is_and), is_and)
        if not is_and:
            parts = self._first_exits(parts)
        # Contradictions / tautologies and implied operands.
        keep: list[Formula] = []
        for i, x in enumerate(parts):
            redundant = False
            for j, y in enumerate(parts):
                if i == j:
                    continue
                if is_and:
                    if self.implies(x, self.negate(y)):
                        return fm.FALSE
                    # drop x when y implies it (keep the first of equivalent pairs)
                    if self.implies(y, x) and (j < i or not self.implies(x, y)):
                        redundant = True
                        break
                else:
                    if self.implies(self.negate(x), y):
                        return fm.TRUE
                    if self.implies(x, y) and (j < i or not self.implies(y, x)):
                        redundant = True
                        break
            if not redundant:
                keep.append(x)
        if len(keep) == 1:
            return keep[0]
        return fm.And(*keep) if is_and else fm.Or(*keep)

    def _merge_limits(self, flat: list[Formula], is_and: bool) -> list[Formula]:
        """``F G a & F G b = F G(a & b)`` and ``G F a | G F b = G F(a | b)``: one
        limit obligation instead of n, which the tableau would otherwise guess
        the start of independently (2^n states for ``FG p1 & ... & FG pn``)."""
        outer, inner = (fm.F_OP, fm.G_OP) if is_and else (fm.G_OP, fm.F_OP)
        bodies = [k.children[0].children[0] for k in flat
                  if k.op == outer and k.children[0].op == inner]
        if len(bodies) < 2:
            return flat
        rest = [k for k in flat if not (k.op == outer and k.children[0].op == inner)]
        if is_and:
            limit = self._f(self._g(self._and(bodies)))
        else:
            limit = self._g(self._f(self._or(bodies)))
        junction = fm.AND if is_and else fm.OR
        return rest + (list(limit.children) if limit.op == junction else [limit])

    def _in_context(self, parts: list[Formula], is_and: bool) -> list[Formula]:
        """``a & ((a & b) | c) = a & (b | c)`` and ``a | ((a | b) & c) = a | (b & c)``:
        inside an operand of the dual junction, drop what the siblings already assert."""
        dual = fm.OR if is_and else fm.AND
        known = {p for p in parts if p.op != dual}
        if not known:
            return parts
        out = []
        for p in parts:
            if p.op == dual:
                branches = []
                for branch in p.children:
                    if branch.op == (fm.AND if is_and else fm.OR):
                        rest = [k for k in branch.children if k not in known]
                        branch = self._junction(branch.op, rest)
                    elif branch in known:
                        branch = fm.TRUE if is_and else fm.FALSE
                    branches.append(branch)
                p = self._junction(dual, branches)
            out.append(p)
        return out

    def _weaken_pairs(self, parts: list[Formula], is_and: bool) -> list[Formula]:
        """``(a U b) | G a = a W b``, ``(a M b) | G b = a R b``,
        ``(a W b) & F b = a U b``, ``(a R b) & F a = a M b``."""
        present = set(parts)
        if is_and:
            rules = {fm.W_OP: (fm.F, 1, fm.U), fm.R_OP: (fm.F, 0, fm.M)}
        else:
            rules = {fm.U_OP: (fm.G, 0, fm.W), fm.M_OP: (fm.G, 1, fm.R)}
        used: set[Formula] = set()
        out = []
        for p in parts:
            rule = rules.get(p.op)
            if rule is not None:
                wrap, side, ctor = rule
                partner = wrap(p.children[side])
                if partner in present:
                    used.add(partner)
                    out.append(self._binary(ctor(*p.children).op, *p.children))
                    continue
            out.append(p)
        return [p for p in out if p not in used]

    def _first_exits(self, parts: list[Formula]) -> list[Formula]:
        """``G x | F(!x & e) = x W (!x & e)`` for eventual ``e`` (one or more conjuncts):
        a position where ``!x & e`` holds comes no earlier than the first ``!x``, and ``e``
        holds there too (an eventual formula holds before any position where it holds).
        The W form commits at the first ``!x`` instead of guessing where ``e`` starts."""
        # each G x with !x: the exit an F operand's body must contain
        globally = {p: (p.children[0], self.negate(p.children[0])) for p in parts if p.op == fm.G_OP}
        if not globally:
            return parts
        out, used = [], set()
        for p in parts:
            if p.op == fm.F_OP:
                body = p.children[0]
                conj = body.children if body.op == fm.AND else (body,)
                for g, (x, exit_) in globally.items():
                    if g in used:
                        continue
                    rest = [k for k in conj if k is not exit_]
                    if len(rest) < len(conj) and rest and all(is_eventual(k) for k in rest):
                        used.add(g)
                        p = self._binary(fm.W_OP, x, body)
                        break
            out.append(p)
        return [p for p in out if p not in used]

    # -- syntactic implication ---------------------------------------------
    def implies(self, x: Formula, y: Formula) -> bool:
        """Conservative check that ``x`` implies ``y`` (both in NNF)."""
        key = (x, y)
        cached = self.implications.get(key)
        if cached is None:
            self.implications[key] = False  # guards against cycles
            cached = self._implies(x, y)
            self.implications[key] = cached
        return cached

    def _implies(self, x: Formula, y: Formula) -> bool:
        if x is y or y is fm.TRUE or x is fm.FALSE:
            return True
        if y is fm.FALSE or x is fm.TRUE:
            return False
        if x.size + y.size > _SHALLOW and (x.op in _CHAIN_OPS or y.op in _CHAIN_OPS):
            # Bounded chains (X[n], F[a..b], G[a..b]) are compared by their
            # bounds: the rules below would peel them one X at a time, as
            # deep as the bound.  Small formulas keep the rules below.
            wx = self.windows.of(x) if x.op in _CHAIN_OPS else None
            wy = self.windows.of(y) if y.op in _CHAIN_OPS else None
            if wx is not None and wy is not None:
                return window_implies(wx, wy, self.implies)
            if wy is not None and x.op == fm.G_OP:
                return self.implies(x, wy.body)  # G a holds at every step of the window
            if wx is not None and y.op == fm.F_OP:
                return self.implies(wx.body, y)  # the window's steps are all in F's reach
        xo, yo = x.op, y.op
        xk, yk = x.children, y.children
        # Decompose the right-hand side first where it is exact.
        if yo == fm.AND:
            return all(self.implies(x, k) for k in yk)
        if xo == fm.OR:
            return all(self.implies(k, y) for k in xk)
        if yo == fm.OR and any(self.implies(x, k) for k in yk):
            return True
        if xo == fm.AND and any(self.implies(k, y) for k in xk):
            return True
        if xo == fm.G_OP and self.implies(xk[0], y):
            return True  # G a -> a
        if xo in (fm.R_OP, fm.M_OP) and self.implies(xk[1], y):
            return True  # a R b -> b
        if xo in (fm.U_OP, fm.W_OP) and self.implies(xk[0], y) and self.implies(xk[1], y):
            return True
        if yo == fm.F_OP:
            if self.implies(x, yk[0]):
                return True
            if xo in (fm.F_OP, fm.X_OP) and self.implies(xk[0], y):
                return True
            if xo in (fm.U_OP, fm.M_OP) and self.implies(xk[1], y):
                return True
            return False
        if yo in (fm.U_OP, fm.W_OP):
            if self.implies(x, yk[1]):
                return True
            if yo == fm.W_OP and xo == fm.G_OP and self.implies(xk[0], yk[0]):
                return True
            if xo in (fm.U_OP, fm.W_OP) and (xo == yo or yo == fm.W_OP):
                return self.implies(xk[0], yk[0]) and self.implies(xk[1], yk[1])
            return False
        if yo in (fm.R_OP, fm.M_OP):
            if self.implies(x, fm.And(yk[0], yk[1])):
                return True
            if yo == fm.R_OP and xo == fm.G_OP and self.implies(xk[0], yk[1]):
                return True
            if xo in (fm.R_OP, fm.M_OP) and (xo == yo or yo == fm.R_OP):
                return self.implies(xk[0], yk[0]) and self.implies(xk[1], yk[1])
            return False
        if yo == fm.G_OP:
            return xo == fm.G_OP and self.implies(xk[0], yk[0])
        if yo == fm.X_OP:
            if xo == fm.X_OP:
                return self.implies(xk[0], yk[0])
            return xo == fm.G_OP and self.implies(x, yk[0])
        return False
