"""LTL to transition-based generalised Büchi automata by tableau expansion.

A state is a set of NNF formulas (their conjunction must hold from here on).
Expanding a state gives *terms* ``(guard, next, postponed)``: on the letters
of ``guard`` the automaton moves to the state ``next``, having postponed the
eventualities (``U``, ``F``, ``M`` subformulas) in ``postponed``.  Each
eventuality owns one acceptance set, made of the edges that do not postpone
it, so an accepting run cannot postpone an eventuality forever (the
construction of Couvreur, FM'99, with Spot's transition-based acceptance).

Successor states drop eventuality-free obligations implied by others
(:meth:`Tableau.without_implied`), and obligations that a ``G``, ``R`` or
``M`` obligation asserts anew at every step (``F p`` beside ``G F p``), so
that ``GF p1 & ... & GF pn`` has one state instead of 2^n.

Two sound reductions happen during expansion: terms with equal ``next`` and
``postponed`` are merged, and a term is removed on the letters where another
term asks for a subset of its obligations while postponing a subset of its
eventualities (any run through the first can use the second instead).

A suspendable conjunct (``GF a``-like, ``s ≡ X s``) that a term fulfils is
deferred into the rest of its attempt, ``X(b & X(c & s))``, until that rest is
read (:meth:`Tableau.defer_suspendable`): ``GF(a <-> X^n a)`` has 2n + 1
states, as Spot's, not 3^n.
"""

from __future__ import annotations

from bisect import bisect_left

from ..automata.automaton import Automaton, Edge, LazyNames, scc_numbers
from ..automata.explore import Exploration
from ..automata.guards import FALSE, TRUE, Alphabet, Guard
from ..errors import TooLarge
from ..logic import formula as fm
from ..logic.formula import Formula, TextMemo
from ..logic.printer import to_spot
from ..logic.simplify import _Simplifier
from ..logic.syntactic import holds_suspendable, is_eventual, is_suspendable, is_syntactic_safety
from .reduce import same_automaton

Obligations = frozenset[Formula]
Term = tuple[Guard, Obligations, Obligations]

_EMPTY: Obligations = frozenset()


def conjuncts(f: Formula) -> Obligations | None:
    """``f`` as a set of conjuncts; None when ``f`` is false."""
    if f is fm.FALSE:
        return None
    if f is fm.TRUE:
        return _EMPTY
    return frozenset(f.children) if f.op == fm.AND else frozenset((f,))


class Tableau:
    """Expansion of NNF formulas into terms, memoised per formula."""

    def __init__(self, alphabet: Alphabet):
        self.alphabet = alphabet
        self.memo: dict[Formula, list[Term]] = {}
        self.texts = TextMemo()
        self.implication = _Simplifier()
        self.reduced: dict[Obligations, Obligations] = {}
        # per safety obligation x: the obligations y already tested for "y implies x",
        # and those that do (so that a new set costs set intersections, not all pairs)
        self.tested: dict[Formula, set[Formula]] = {}
        self.implied_by: dict[Formula, set[Formula]] = {}
        self.successors: dict[frozenset[Obligations], Formula] = {}
        self.conjunctions: dict[Obligations, Formula] = {}     # (_conjunction's memo)
        self.safety: dict[Formula, bool] = {}
        self.state_memo: dict[Formula, list[Term]] = {}
        self.postponable: dict[Formula, Obligations] = {}
        self.own_next: dict[Formula, Obligations] = {}
        self.deferred: dict[tuple[Obligations, Formula], Obligations] = {}
        self.hidden: dict[Formula, frozenset[Formula]] = {}
        self.contradictions: dict[Obligations, bool] = {}
        self.now_parts: dict[Formula, Obligations] = {}
        # whether any subformula is suspendable: set by _tableau from its formula (None: look)
        self.suspendables: bool | None = None

    def without_implied(self, obligations: Obligations) -> Obligations:
        """Drop obligations without eventualities that another such obligation
        implies (syntactically): ``b | X b`` makes ``b | X(b | X b)`` redundant.

        Restricted to eventuality-free formulas, whose truth needs no
        acceptance condition, so no eventuality ever loses its tracking.  This
        keeps bounded response rules (``G(a -> F[0..k] b)``) linear in k
        instead of exponential.
        """
        cached = self.reduced.get(obligations)
        if cached is not None:
            return cached
        given = obligations
        obligations = _without_reasserted(obligations, self.now_parts)
        safety = self.safety
        safe = []
        for f in obligations:
            is_safe = safety.get(f)
            if is_safe is None:
                is_safe = safety[f] = is_syntactic_safety(f)
            if is_safe:
                safe.append(f)
        dropped: set[Formula] = set()
        if len(safe) > 1:
            implies = self.implication.implies
            members = set(safe)
            tested_of, implied_of = self.tested, self.implied_by
            doubtful = False        # does any obligation have an implier among the others?
            for x in safe:
                tested = tested_of.get(x)
                if tested is None:
                    tested = tested_of[x] = {x}
                    implied_of[x] = set()
                implied_by = implied_of[x]
                if not members <= tested:
                    for y in members - tested:
                        tested.add(y)
                        if implies(y, x):
                            implied_by.add(y)
                if implied_by and not doubtful and not implied_by.isdisjoint(members):
                    doubtful = True
            if doubtful:        # (most sets drop nothing: no order to set up)
                safe.sort(key=self.sort_key)
                position = {f: i for i, f in enumerate(safe)}
                for i, x in enumerate(safe):
                    # x goes if a stronger one stays, or an equivalent one that comes first
                    for y in implied_of[x] & members:
                        if y not in dropped and (position[y] < i or not implies(x, y)):
                            dropped.add(x)
                            break
        result = obligations - dropped if dropped else obligations
        self.reduced[given] = result
        return result

    def contradictory(self, obligations: Obligations) -> bool:
        """:func:`_contradictory`, remembered per set (the products meet the same
        next-step sets again and again; a frozenset keeps its hash)."""
        known = self.contradictions.get(obligations)
        if known is None:
            known = self.contradictions[obligations] = _contradictory(obligations)
        return known

    def sort_key(self, f: Formula) -> str:
        """A deterministic order on formulas (hashes vary between runs): their
        text, rendered once (short texts are kept by the formulas themselves,
        long ones by this tableau: :class:`~ltlmon.logic.formula.TextMemo`)."""
        text = f._text          # (a text in the formula's slot: no traversal to set up)
        return to_spot(f, self.texts) if text is None else text

    def terms(self, f: Formula) -> list[Term]:
        cached = self.memo.get(f)
        if cached is None:
            cached = self.memo[f] = self._expand(f)
        return cached

    def state_terms(self, state: Formula) -> list[Term]:
        """The terms of a state: :meth:`terms`, with each suspendable conjunct deferred
        behind the next step's ``X`` obligations on the terms that fulfil it
        (:meth:`defer_suspendable`)."""
        if self.suspendables is False:
            return self.terms(state)
        cached = self.state_memo.get(state)
        if cached is None:
            cached = self.state_memo[state] = self.defer_suspendable(state, self.terms(state))
        return cached

    def defer_suspendable(self, state: Formula, terms: list[Term]) -> list[Term]:
        """``a & X(b & X c) & s = a & X(b & X(c & s))`` for a suspendable ``s``
        (``s ≡ X s``, as Spot's simplifier writes it), applied to a term's next
        obligations where the state has ``s`` as a conjunct, the term asks for ``s``
        again and postpones none of the eventualities of ``s``: the term fulfils
        them.  Then ``s`` is not expanded again until the ``X`` chain is read
        (``GF(a1 & X(a2 & X a3))`` has 3 states, not 4: an attempt in progress
        starts no other), and the edges meanwhile, which postpone nothing of
        ``s``, are each preceded by an edge that fulfilled ``s``'s eventualities.
        (Deferring ``s`` on the other terms too is not sound: a run could defer
        it for ever, never fulfilling it, on edges that count as fulfilling it.)

        A state that holds a deferred ``s`` (inside its ``X`` obligations, not also
        as a conjunct) postpones the eventualities of ``s`` on every term: fewer
        accepting edges, so no more words; and none fewer, as ``s`` comes back
        as a conjunct after the chain and stays one until fulfilled again.  Then
        the state of ``s`` alone simulates the states of an attempt in progress
        (their edges no longer carry the marks it lacks), so that the reductions
        can drop the attempts where ``s`` waits beside other obligations
        (``F(b1 & F(b2 & F b3)) & GF(a1 & X(a2 & X a3))``: 2n states, as Spot)."""
        parts = conjuncts(state) or _EMPTY
        held = [k for k in parts if k.op != fm.TRUE_OP and is_suspendable(k)]
        waiting = _EMPTY
        for k in parts:
            if k.op == fm.X_OP:
                for s in self._hidden_in(k):
                    if s not in held:
                        waiting = waiting | self._postponable(s)
        held = [s for s in held if any(k.op == fm.X_OP for k in self._own_next(s))]    # deferrable
        if not held and not waiting:
            return terms
        out = []
        changed = False
        for g, n, p in terms:
            for s in held:
                if s in n and not p & self._postponable(s):
                    deferred = self._defer(n, s)
                    if deferred != n:
                        n = deferred
                        changed = True
            if waiting and not waiting <= p:
                p = p | waiting
                changed = True
            out.append((g, n, p))
        return self._normalise(out) if changed else terms

    def _hidden_in(self, x: Formula) -> frozenset[Formula]:
        """The suspendable formulas in the ``X`` chains of ``x`` (an ``X`` formula),
        through the conjuncts of each ``X``'s operand."""
        cached = self.hidden.get(x)
        if cached is None:
            found: set[Formula] = set()
            todo = [x]
            while todo:
                body = todo.pop().children[0]
                for k in body.children if body.op == fm.AND else (body,):
                    if k.op == fm.X_OP:
                        todo.append(k)
                    elif k.op != fm.TRUE_OP and is_suspendable(k):
                        found.add(k)
            cached = self.hidden[x] = frozenset(found)
        return cached

    def _own_next(self, s: Formula) -> Obligations:
        """The next obligations that some term of ``s`` asks for."""
        cached = self.own_next.get(s)
        return self._terms_union(self.own_next, s, 1) if cached is None else cached

    def _postponable(self, s: Formula) -> Obligations:
        """The eventualities that some term of ``s`` postpones."""
        cached = self.postponable.get(s)
        return self._terms_union(self.postponable, s, 2) if cached is None else cached

    def _terms_union(self, cache: dict, s: Formula, field: int) -> Obligations:
        """The union of field ``field`` over the terms of ``s``, stored in ``cache``."""
        union = _EMPTY
        for term in self.terms(s):
            union = union | term[field]
        cache[s] = union
        return union

    def _defer(self, n: Obligations, s: Formula) -> Obligations:
        """``n`` with ``s`` moved into its deepest ``X`` obligation among those that the
        terms of ``s`` itself ask for (the rest of the attempt that fulfils ``s``; ``n``
        itself when there is none).  (Behind the ``X`` obligations of other conjuncts
        the deferred copy is one more state beside the one where ``s`` waits.)"""
        key = (n, s)
        cached = self.deferred.get(key)
        if cached is None:
            rest = n - {s}
            inner = _deepest_next(rest & self._own_next(s), self.sort_key)
            cached = _EMPTY if inner is None else (rest - {inner}) | {self._push(inner, s)}
            self.deferred[key] = cached
        return cached or n      # (never empty when deferred: it holds the X obligation)

    def _push(self, x: Formula, s: Formula) -> Formula:
        """``X y`` with ``s`` conjoined as deep as the ``X`` chain of ``y``'s conjuncts goes."""
        key = self.sort_key
        chain = []             # (an X obligation of the chain, the other conjuncts of its body)
        while x is not None:
            body = conjuncts(x.children[0]) or _EMPTY
            inner = _deepest_next(body, key)
            chain.append((x, body - {inner} if inner is not None else body))
            x = inner
        result = s
        for _, parts in reversed(chain):
            result = fm.X(fm.And(*sorted(parts | {result}, key=key)) if parts else result)
        return result

    # -- expansion rules -----------------------------------------------------
    def _expand(self, f: Formula) -> list[Term]:
        A = self.alphabet
        op, kids = f.op, f.children
        if op == fm.TRUE_OP:
            return [(A.full, _EMPTY, _EMPTY)]
        if op == fm.FALSE_OP:
            return []
        if op == fm.AP:
            return [(A.literal(f.name), _EMPTY, _EMPTY)]
        if op == fm.NOT:
            return [(A.literal(kids[0].name, False), _EMPTY, _EMPTY)]
        if op == fm.AND:
            # The operands with one term (literals, X f, ...) are joined into one term
            # first, then multiplied with the others: the same terms as one product per
            # operand in order (a letter that normalising removes from a term because a
            # smaller term reads it stays removed or the term dies alike in either
            # order: the smaller term dies only on letters or obligations that kill
            # the larger one), though not always in the same order, so the automaton
            # is the same up to the numbering of its states.  The longest term lists
            # come first: most of their terms die against the joined term's guard or
            # the next short list's, where short lists first multiply into dozens of
            # terms that each meet every term of the long one (kr-n n = 4: 8.8M pairs
            # of terms, 90% of them without a common letter, against 0.6M).
            # (on BDD nodes; the sets joined once, not one union per operand)
            memo = self.memo
            full = A.full
            u = full.node
            nexts: list[Obligations] = []
            postponed_sets: list[Obligations] = []
            several = []
            for k in kids:
                terms = memo.get(k)     # (self.terms inlined: a dozen operands a state, 1% of rv-counter's time)
                if terms is None:
                    terms = self.terms(k)
                if len(terms) != 1:
                    if not terms:
                        return []
                    several.append(terms)
                    continue
                g, n, p = terms[0]
                if g is not full:       # (X f's term reads every letter: no conjunction)
                    u = u & g.node
                if n:
                    nexts.append(n)
                if p:
                    postponed_sets.append(p)
            if u == FALSE.node:
                return []
            nxt = _joined(nexts)
            if self.contradictory(nxt):
                return []
            guard, postponed = Guard(u), _joined(postponed_sets)
            result = [(guard, nxt, postponed)]
            several.sort(key=len, reverse=True)        # (stable: the operands' order on ties)
            for terms in several:
                result = self._product(result, terms)
            return result
        if op == fm.OR:
            return self._normalise([t for k in kids for t in self.terms(k)])
        if op == fm.X_OP:
            nxt = conjuncts(kids[0])
            return [] if nxt is None else [(A.full, nxt, _EMPTY)]
        me = frozenset((f,))
        wait = [(A.full, me, _EMPTY)]           # f again at the next step
        postpone = [(A.full, me, me)]           # ... and f is postponed
        if op == fm.F_OP:
            return self._normalise(self.terms(kids[0]) + postpone)
        if op == fm.G_OP:
            return self._product(self.terms(kids[0]), wait)
        a, b = kids
        if op == fm.U_OP:
            return self._normalise(self.terms(b) + self._product(self.terms(a), postpone))
        if op == fm.W_OP:
            return self._normalise(self.terms(b) + self._product(self.terms(a), wait))
        if op == fm.R_OP:
            return self._product(self.terms(b), self._normalise(self.terms(a) + wait))
        if op == fm.M_OP:
            return self._product(self.terms(b), self._normalise(self.terms(a) + postpone))
        raise ValueError(f"formula not in negation normal form: {f}")  # pragma: no cover

    def _product(self, left: list[Term], right: list[Term]) -> list[Term]:
        """The terms of the conjunction of two normalised term lists, normalised."""
        out: list[Term] = []
        empty = FALSE.node
        contradictory = self.contradictory
        for g1, n1, p1 in left:
            u = g1.node     # (BDD nodes for the pairs, a guard for each term kept)
            for g2, n2, p2 in right:
                g = u & g2.node
                if g == empty:
                    continue
                nxt = n1 | n2
                if contradictory(nxt):
                    continue
                out.append((Guard(g), nxt, p1 | p2))
        if len(out) < 2 or _disjoint_universes(left, right):     # (one term: nothing to normalise)
            # Then (n1 ∪ n2, p1 ∪ p2) determines both factors, so no two keys are equal,
            # and one key is below another only if each factor is below the other's:
            # where a factor is strictly below, the normalised factor lists already
            # made the guards disjoint.  Normalising would change nothing (and costs
            # quadratic time: 2^n terms for GF p1 & ... & GF pn).
            return out
        return self._normalise(out)

    @staticmethod
    def _normalise(terms: list[Term]) -> list[Term]:
        """Merge terms with equal obligations, then remove from each term the letters
        of the terms whose obligations are a subset of its own (they dominate it)."""
        # (on BDD nodes, a guard for each term returned: a translation normalises thousands of lists)
        empty = FALSE.node
        grouped: dict[tuple[Obligations, Obligations], object] = {}
        for g, n, p in terms:
            key = (n, p)
            u = grouped.get(key)
            grouped[key] = g.node if u is None else u | g.node
        if len(grouped) < 2:
            return [(Guard(u), n, p) for (n, p), u in grouped.items()]
        keys = list(grouped)
        # a dominating key is strictly smaller (equal keys were merged): look among those only
        size = [len(n) + len(p) for n, p in keys]
        by_size = [keys[i] for i in sorted(range(len(keys)), key=size.__getitem__)]
        sizes = sorted(size)
        # smaller[i]: the letters of the first i keys by size; a key whose letters miss
        # those of every smaller key has nothing dominated (no subset tests, no unions)
        smaller = [empty]
        for k in by_size:
            smaller.append(smaller[-1] | grouped[k])
        out: list[Term] = []
        for key, key_size in zip(keys, size):
            n1, p1 = key
            u = grouped[key]
            below = bisect_left(sizes, key_size)
            if not below or u & smaller[below] == empty:
                out.append((Guard(u), n1, p1))
                continue
            dominated = empty        # one union, then one difference: fewer BDD operations
            for other in by_size[:below]:
                if other[0] <= n1 and other[1] <= p1:
                    dominated = dominated | grouped[other]
            if dominated != empty:
                u = u & ~dominated
            if u != empty:
                out.append((Guard(u), n1, p1))
        return out


def _next_depth(x: Formula) -> int:
    """How deep the chains of ``X`` obligations from ``x`` (an ``X`` formula) go
    through conjuncts."""
    deepest = 0
    todo = [(x, 1)]
    while todo:
        x, depth = todo.pop()
        deepest = max(deepest, depth)
        body = x.children[0]
        todo.extend((k, depth + 1) for k in (body.children if body.op == fm.AND else (body,)) if k.op == fm.X_OP)
    return deepest


def _deepest_next(obligations: Obligations, key) -> Formula | None:
    """The ``X`` obligation with the deepest chain (the first by text among those)."""
    nexts = [f for f in obligations if f.op == fm.X_OP]
    if not nexts:
        return None
    return min(nexts, key=lambda f: (-_next_depth(f), key(f)))


def _universe(terms: list[Term]) -> set[Formula]:
    """Every obligation that occurs in ``terms``."""
    seen: set[Formula] = set()
    for _, n, p in terms:
        seen |= n
        seen |= p
    return seen


def _disjoint_universes(left: list[Term], right: list[Term]) -> bool:
    """Do no two terms, one of each list, share an obligation?  (One set of the right
    list's, the left terms' sets tested against it: the first overlap ends it.)"""
    seen = _universe(right)
    return all(seen.isdisjoint(n) and seen.isdisjoint(p) for _, n, p in left)


def _without_reasserted(obligations: Obligations, now_of: dict[Formula, Obligations]) -> Obligations:
    """Drop each obligation φ that is a conjunct of the part ``b`` that some
    ``G b``, ``a R b`` or ``a M b`` of the set must hold *now*.

    Such a formula's terms are those of ``b`` times others, and the product of
    φ's terms with themselves normalises to φ's terms (the cross terms are
    dominated), so the set with and without φ has the same terms: the two
    states are identical, not merely equivalent.  ``now_of``: each formula's
    ``b`` as a set of conjuncts (empty for other formulas), filled as met."""
    reasserted: set[Formula] | None = None
    for f in obligations:
        now = now_of.get(f)
        if now is None:
            now = now_of[f] = (conjuncts(f.children[-1]) or _EMPTY) if f.op in _REASSERTING else _EMPTY
        if now:
            if reasserted is None:
                reasserted = set(now)
            else:
                reasserted.update(now)
    if reasserted is None:
        return obligations
    reasserted &= obligations
    return obligations - reasserted if reasserted else obligations


_REASSERTING = frozenset((fm.G_OP, fm.R_OP, fm.M_OP))


def _joined(sets: list[Obligations]) -> Obligations:
    """The union of ``sets``, built once."""
    if not sets:
        return _EMPTY
    return sets[0] if len(sets) == 1 else sets[0].union(*sets[1:])


def _contradictory(obligations: Obligations) -> bool:
    """Does ``obligations`` hold ``false``, or an atom beside its negation?"""
    if fm.FALSE in obligations:
        return True
    negation = fm.NOT
    for f in obligations:
        if f.op == negation and f.children[0] in obligations:
            return True
    return False


def _successor(obligation_sets: list[Obligations], tab: Tableau) -> Formula:
    """The state formula ``∨_i ∧ N_i`` in a canonical form (memoised: the merged
    variant asks for the same disjunctions over and over)."""
    memo_key = frozenset(obligation_sets)
    state = tab.successors.get(memo_key)
    if state is None:
        conj = {_conjunction(n, tab) for n in memo_key}
        if len(conj) > 1:       # (a key renders the whole state's text: not for one conjunction)
            conj = sorted(conj, key=tab.sort_key)
        state = tab.successors[memo_key] = fm.Or(*conj)
    return state


def _conjunction(obligations: Obligations, tab: Tableau) -> Formula:
    """The state formula ``∧ N`` of one obligation set, less its implied obligations, in
    a canonical order (memoised per set: both variants meet the same sets again)."""
    state = tab.conjunctions.get(obligations)
    if state is None:
        state = tab.conjunctions[obligations] = fm.And(*sorted(tab.without_implied(obligations), key=tab.sort_key))
    return state


def _combine(terms: list[Term], tab: Tableau) -> list[tuple[Guard, Formula, Obligations]]:
    """Per letter and postponed set, one successor: the disjunction of the
    obligations of all terms that read the letter (Couvreur's construction
    with "exprop", as in Spot).  Guards of the result are disjoint per
    postponed set."""
    by_postponed: dict[Obligations, list[tuple[Guard, Obligations]]] = {}
    for g, n, p in terms:
        by_postponed.setdefault(p, []).append((g, n))
    out = []
    empty = FALSE.node
    for p, group in by_postponed.items():
        parts: list[tuple[object, tuple[int, ...]]] = [(TRUE.node, ())]    # (BDD nodes)
        for i, (g, _) in enumerate(group):
            u = g.node
            outside_u = ~u
            split = []
            for part, members in parts:
                inside = part & u
                if inside != empty:
                    split.append((inside, members + (i,)))
                if inside != part:      # (else nothing of the part is outside)
                    split.append((part & outside_u, members))
            parts = split
        for part, members in parts:
            if members:
                out.append((Guard(part), _successor([group[i][1] for i in members], tab), p))
    return out


def _separate(terms: list[Term], tab: Tableau) -> list[tuple[Guard, Formula, Obligations]]:
    """One edge per term, to the conjunction of its obligations (no one-set disjunction
    to build, as :func:`_successor` would)."""
    return [(g, _conjunction(n, tab), p) for g, n, p in terms]


def tableau_tgba(f: Formula, alphabet: Alphabet | None = None, merge_successors: bool = True,
                 limit: int | None = None) -> Automaton:
    """The (unreduced) TGBA of an NNF formula ``f``; states are formulas.

    With ``merge_successors`` the terms that read the same letter and postpone
    the same eventualities lead to one state, the disjunction of their
    obligations; without it every term has its own edge.  Neither is always
    smaller, so :func:`ltlmon.translate` builds both and keeps the smaller
    (:func:`tableau_variants`).  More than ``limit`` states raise
    :class:`~ltlmon.errors.TooLarge`.
    """
    return _tableau(f, alphabet, merge_successors, limit)[0]


def tableau_variants(f: Formula, alphabet: Alphabet | None = None, ratio: int = 3,
                     kept_up_to: int | None = None) -> list[Automaton]:
    """The TGBAs of both variants of :func:`tableau_tgba` where they differ, the
    merged one first; only the one with separate successors where they cannot
    differ or where the merged one grows beyond ``ratio`` times its states, or
    beyond both ``kept_up_to`` and its states (a caller that drops a variant larger
    than both says so: ms-phi-h n = 10's merged exploration stopped at 6144 states,
    a third of the translation's time, to be dropped against 2048 separate ones).

    Both explorations share one :class:`Tableau` (its memos): a state's terms
    depend on its formula alone."""
    alphabet = alphabet or Alphabet(f.atoms())      # one alphabet for the tableau and both automata
    tab = Tableau(alphabet)
    separate, shared = _tableau(f, alphabet, False, None, tab)
    if not shared:    # no two terms of a state with the same postponed set read a common letter
        return [separate]
    limit = ratio * max(separate.num_states(), 4)
    if kept_up_to is not None:
        limit = min(limit, max(kept_up_to, separate.num_states()))
    try:
        merged, _ = _tableau(f, alphabet, True, limit, tab)
    except TooLarge:
        return [separate]
    if same_automaton(merged, separate):
        return [separate]
    return [merged, separate]


def _tableau(f: Formula, alphabet: Alphabet | None, merge_successors: bool,
             limit: int | None, tab: Tableau | None = None) -> tuple[Automaton, bool]:
    """:func:`tableau_tgba`, and whether two terms of some state with the same
    postponed set share a letter (where they do not, merging changes nothing).
    ``tab``: a tableau of ``f`` over ``alphabet`` to reuse (its memos)."""
    alphabet = alphabet or Alphabet(f.atoms())
    if tab is None:
        tab = Tableau(alphabet)
    tab.suspendables = holds_suspendable(f)
    if f is fm.FALSE:
        return Automaton(alphabet, [[]], num_sets=0, name=str(f), state_names=["false"]), False
    states = Exploration([f], limit=limit)
    raw_edges: list[list[tuple[int, Guard, Obligations]]] = []
    eventualities: set[Formula] = set()
    shared = False
    for _, state in states:
        out = []
        terms = tab.state_terms(state)
        if not shared:
            shared = _share_letters(terms)
        successors = _combine if merge_successors else _separate
        for guard, nxt, postponed in successors(terms, tab):
            out.append((states.number(nxt), guard, postponed))
            eventualities |= postponed
        raw_edges.append(out)
    sets = {e: k for k, e in enumerate(sorted(eventualities, key=tab.sort_key))}
    full = (1 << len(sets)) - 1
    edges = []
    for out in raw_edges:
        row = []
        for dst, guard, postponed in out:
            pending = 0
            for e in postponed:
                pending |= 1 << sets[e]
            row.append(Edge(dst, guard, full & ~pending))
        edges.append(row)
    if sets:
        _suspend_eventual_states(states.keys, edges, alphabet)
    names = LazyNames(list(states.keys), str)    # (rendered if ever read: HOA output, not a size count)
    return Automaton(alphabet, edges, num_sets=len(sets), name=str(f), state_names=names), shared


def _suspend_eventual_states(formulas: list[Formula], edges: list[list[Edge]], alphabet: Alphabet) -> None:
    """Give each transient state whose formula is eventual (``f ≡ F f``) a self-loop
    on every letter, with no acceptance mark (Spot's tableau does the same for such
    formulas).  The language stays: a run that takes the loop at all takes it finitely
    often (the state is on no other cycle, and an accepting run cannot stay on an
    unmarked loop), so it reads some prefix and then a word of ``f``: ``Σ* L(f) = L(f)``.
    The loop lets simulation merge the copies that wait for ``f``'s eventualities:
    ``(FG a | GF b) & ((FG c & GF d) | ...)`` has one waiting state, not one per disjunct."""
    scc_of = scc_numbers([[e.dst for e in out] for out in edges])
    size = [0] * len(edges)
    for c in scc_of:
        size[c] += 1
    for q, f in enumerate(formulas):
        if size[scc_of[q]] == 1 and all(e.dst != q for e in edges[q]) and f is not fm.TRUE and is_eventual(f):
            edges[q].append(Edge(q, alphabet.full, 0))


def _share_letters(terms: list[Term]) -> bool:
    """Do two of the terms with the same postponed set read a common letter?"""
    seen: dict[Obligations, Guard] = {}
    for g, _, p in terms:
        before = seen.get(p)
        if before is not None and before & g:
            return True
        seen[p] = g if before is None else before | g
    return False
