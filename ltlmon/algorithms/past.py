"""Past-time operators: a deterministic observer beside the future automaton.

A past subformula's truth at a position depends on the letters up to that
position only.  So every construction handles a formula with past operators
the same way (Havelund & Rosu's runtime algorithm, used as an automaton):

1. :func:`abstract_past` replaces each maximal past subformula (``O req`` in
   ``G(grant -> O req)``) by a fresh proposition named by its text; what is
   left is a future formula over the formula's atoms and the fresh ones.
2. The *observer* (:func:`observer`) is a complete deterministic Moore machine
   over the formula's own atoms whose state is the truth of every past
   subformula at the last position read (the initial state: nothing read yet),
   computed by the one-step recurrences ``O a = a | Y O a``, ``a S b = b | (a
   & Y(a S b))`` and their duals; its output is the truth of the fresh
   propositions at that position.  It is Moore-minimised on that output, so
   ``O[0..n] a`` costs n + 2 observer states ("steps since the last a").
3. The future formula's automaton, built over the atoms and then the fresh
   ones, runs in product with the observer (:func:`omega_product`,
   :func:`moore_product`): on each letter the observer moves first and the
   future automaton reads the letter with the fresh propositions set to the
   observer's new output.  The product is exact, because the fresh values are
   functions of the prefix; the constructions above it (pruning, the LTL3
   monitor's subsets, minimisation) see an ordinary automaton over the atoms.

Past operators must look back on propositional or past formulas (``O(F a)``
is refused): the observer cannot know a future value.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass, field

from ..automata.automaton import Automaton, Edge
from ..automata.explore import Exploration
from ..automata.guards import FALSE, TRUE, Alphabet, Guard
from ..errors import TranslationError
from ..logic import formula as fm
from ..logic.formula import Formula
from ..logic.syntactic import future_inside_past
from .minimize import minimize_moore, quotient

_BOOLEAN = {fm.AND, fm.OR, fm.NOT, fm.XOR, fm.IMPLIES, fm.EQUIV, fm.AP, fm.TRUE_OP, fm.FALSE_OP}


@dataclass
class PastAbstraction:
    """``formula`` with its maximal past subformulas ``pasts`` replaced by fresh
    atoms: ``future`` is over ``extended`` (``alphabet``'s atoms, then one fresh
    atom per past subformula, in the order of ``pasts``)."""

    formula: Formula
    future: Formula
    alphabet: Alphabet
    extended: Alphabet
    pasts: list[Formula]
    _observer: tuple | None = field(default=None, repr=False)


def abstract_past(f: Formula, alphabet: Alphabet | None = None) -> PastAbstraction:
    """The abstraction of ``f`` (which has past operators), over ``alphabet``
    (default: ``f``'s atoms)."""
    bad = future_inside_past(f)
    if bad is not None:
        raise TranslationError(f"a future operator inside the past operator of {bad}: past operators "
                               "must look back on propositional or past formulas")
    alphabet = alphabet or Alphabet(f.atoms())
    taken = set(alphabet.atoms)
    pasts = _maximal_pasts(f)
    fresh: dict[Formula, Formula] = {}
    for node in pasts:
        name = str(node)
        while name in taken:  # an atom already named like the formula
            name += "'"
        taken.add(name)
        fresh[node] = fm.Atom(name)
    replaced: dict[Formula, Formula] = dict(fresh)
    for node in f.subformulas():  # children first; nothing below a maximal past node is needed
        if node in replaced or any(k not in replaced for k in node.children):
            continue
        replaced[node] = fm.rebuild(node, [replaced[k] for k in node.children]) if node.children else node
    future = replaced[f]
    extended = Alphabet(alphabet.atoms + tuple(fresh[p].name for p in pasts))
    return PastAbstraction(f, future, alphabet, extended, pasts)


def _maximal_pasts(f: Formula) -> list[Formula]:
    """The past subformulas of ``f`` that no other past subformula contains, in
    order of first appearance."""
    out: list[Formula] = []
    seen: set[Formula] = set()
    stack = [f]
    while stack:
        node = stack.pop()
        if node in seen:
            continue
        seen.add(node)
        if node.op in fm.PAST_OPS:
            out.append(node)
        else:
            stack.extend(reversed(node.children))
    return out


def observer(abstraction: PastAbstraction) -> tuple[list[list[tuple[Guard, int]]], list[tuple | None]]:
    """The minimal observer of ``abstraction``'s past subformulas: ``(delta,
    outputs)``, state 0 initial (output None, never re-entered), ``outputs[q]``
    the truth of each of ``abstraction.pasts`` at the last position read."""
    if abstraction._observer is None:
        abstraction._observer = _observer(tuple(abstraction.pasts), abstraction.alphabet)
    return abstraction._observer


@functools.lru_cache(maxsize=16)  # f and !f share their past subformulas, and the LTLf side too
def _observer(pasts: tuple[Formula, ...], alphabet: Alphabet) -> tuple[list, list]:
    """:func:`observer` of ``pasts`` over ``alphabet``."""
    order: list[Formula] = []  # every subformula of the pasts, children first
    seen: set[Formula] = set()
    for p in pasts:
        for node in p.subformulas():
            if node not in seen:
                seen.add(node)
                order.append(node)
    # What a state remembers of the last position: the values that the next step
    # reads back (each operand of Y and Z, each O H S T node's own value) and the
    # outputs.  A Y or Z node itself is never read back: remembering it too would
    # tell apart states that agree on everything to come (twice the raw states of
    # a window O[0..n] a, all merged again by minimisation).
    operands = {n.children[0] for n in order if n.op in (fm.Y_OP, fm.Z_OP)}
    outputs_of = set(pasts)
    memory = [n for n in order if n in operands or n in outputs_of
              or n.op in (fm.O_OP, fm.H_OP, fm.S_OP, fm.T_OP)]
    program = _compile(order, memory, alphabet)
    where = {n: i for i, n in enumerate(order)}
    remembered = [where[n] for n in memory]
    top = [memory.index(p) for p in pasts]
    states: Exploration[tuple | None] = Exploration([None])
    delta: list[list[tuple[Guard, int]]] = []
    for _, previous in states:
        now = _run(program, previous)
        parts: list[tuple[Guard, list[bool]]] = [(alphabet.full, [])]
        split: dict[tuple, tuple[Guard, Guard]] = {}  # (part, guard) -> letters inside, outside
        for i in remembered:
            g = now[i]
            if type(g) is bool:  # most nodes: a value carried over, no split
                for _, values in parts:
                    values.append(g)
                continue
            refined = []
            for part, values in parts:
                key = (part, g)
                if key not in split:
                    split[key] = (part & g, part & ~g)
                inside, outside = split[key]
                if inside and outside:
                    refined.append((inside, values + [True]))
                    values.append(False)
                    refined.append((outside, values))
                else:
                    values.append(bool(inside))
                    refined.append((part, values))
            parts = refined
        delta.append([(guard, states.number(tuple(values))) for guard, values in parts])
    outputs: list[tuple | None] = [None] + [tuple(v[i] for i in top) for v in states.keys[1:]]
    classes = minimize_moore(delta, [("start",) if o is None else o for o in outputs])
    delta, outputs, _ = quotient(delta, outputs, classes)
    return delta, outputs


# Operations of an observer step, on values: a bool (fixed by the last position)
# or the guard of the letters on which the value holds.
_ATOM, _CONST, _NOT, _AND, _OR, _XOR, _IMPLIES, _EQUIV, _BEFORE, _O, _H, _S, _T = range(13)
_CODES = {fm.NOT: _NOT, fm.AND: _AND, fm.OR: _OR, fm.XOR: _XOR, fm.IMPLIES: _IMPLIES, fm.EQUIV: _EQUIV,
          fm.O_OP: _O, fm.H_OP: _H, fm.S_OP: _S, fm.T_OP: _T}


def _compile(order: list[Formula], memory: list[Formula], alphabet: Alphabet) -> list[tuple]:
    """One instruction per subformula (children first): ``(code, argument, operands,
    memory slot)``; the memory slot is where the previous position's value is read."""
    where = {n: i for i, n in enumerate(order)}
    slot = {n: i for i, n in enumerate(memory)}
    program = []
    for node in order:
        op, kids = node.op, [where[k] for k in node.children]
        if op == fm.AP:
            program.append((_ATOM, alphabet.literal(node.name), kids, -1))
        elif op in (fm.TRUE_OP, fm.FALSE_OP):
            program.append((_CONST, op == fm.TRUE_OP, kids, -1))
        elif op in (fm.Y_OP, fm.Z_OP):  # the operand one position back (Z: true before the first)
            program.append((_BEFORE, op == fm.Z_OP, kids, slot[node.children[0]]))
        elif op in _CODES:
            program.append((_CODES[op], op in (fm.H_OP, fm.T_OP), kids, slot.get(node, -1)))
        else:  # pragma: no cover - abstract_past refused future operators here
            raise TranslationError(f"operator {op!r} inside a past formula")
    return program


def _run(program: list[tuple], previous: tuple | None) -> list:
    """Every subformula's value at the next position, given the memory of the last
    one (None: this is the first position): ``O a = a | Y O a``, ``H a = a & Z H a``,
    ``a S b = b | (a & Y(a S b))``, ``a T b = b & (a | Z(a T b))``."""
    now: list = []
    for code, arg, kids, slot in program:
        if code == _ATOM or code == _CONST:
            v = arg
        elif code == _BEFORE:
            v = arg if previous is None else previous[slot]
        elif code == _NOT:
            a = now[kids[0]]
            v = (not a) if type(a) is bool else ~a
        elif code == _AND:
            v = True
            for k in kids:
                v = _and(v, now[k])
        elif code == _OR:
            v = False
            for k in kids:
                v = _or(v, now[k])
        elif code <= _EQUIV:
            a, b = now[kids[0]], now[kids[1]]
            na, nb = _not(a), _not(b)
            v = (_or(_and(a, nb), _and(na, b)) if code == _XOR else _or(na, b) if code == _IMPLIES
                 else _or(_and(a, b), _and(na, nb)))
        else:
            back = arg if previous is None else previous[slot]  # the node itself, one back
            a, b = now[kids[0]], now[kids[-1]]
            if code == _O:
                v = _or(a, back)
            elif code == _H:
                v = _and(a, back)
            elif code == _S:
                v = _or(b, _and(a, back))
            else:
                v = _and(b, _or(a, back))
        now.append(v)
    return now


Value = bool | Guard  # a value fixed by the last position, or the letters on which it holds


def _fixed(g: Guard) -> Value:
    return True if g == TRUE else False if g == FALSE else g


def _not(a: Value) -> Value:
    return (not a) if type(a) is bool else ~a


def _and(a: Value, b: Value) -> Value:
    if type(a) is bool:
        return b if a else False
    if type(b) is bool:
        return a if b else False
    return _fixed(a & b)


def _or(a: Value, b: Value) -> Value:
    if type(a) is bool:
        return True if a else b
    if type(b) is bool:
        return True if b else a
    return _fixed(a | b)


def _restrict(abstraction: PastAbstraction, guard: Guard, values: tuple, memo: dict) -> Guard:
    """``guard`` (over the extended alphabet) with the fresh atoms set to ``values``:
    a guard over the formula's own atoms."""
    key = (guard, values)
    hit = memo.get(key)
    if hit is None:
        hit = guard
        first = len(abstraction.alphabet.atoms)
        for i, value in enumerate(values):
            hit = hit.cofactor(first + i, value)
        memo[key] = hit
    return hit


def _describe(names: list[str], values: tuple | None) -> str:
    if values is None:
        return "start"
    return ", ".join(f"{p}={int(v)}" for p, v in zip(names, values))


def omega_product(abstraction: PastAbstraction, inner: Automaton) -> Automaton:
    """The automaton of ``abstraction.formula`` from ``inner``, an automaton of its
    future part over ``abstraction.extended``: the product with the observer
    (ε-jumps and the deterministic part of an LDBA carried over; not pruned)."""
    delta, outputs = observer(abstraction)
    memo: dict = {}
    states: Exploration[tuple[int, int]] = Exploration([(0, inner.initial)])
    edges: list[list[Edge]] = []
    jumps: list[list[int]] = []
    for _, (o, q) in states:
        row = []
        for h, o2 in delta[o]:
            values = outputs[o2]
            for e in inner.edges[q]:
                g = _restrict(abstraction, e.guard, values, memo) & h
                if g:
                    row.append(Edge(states.number((o2, e.dst)), g, e.marks))
        edges.append(row)
        if inner.epsilon is not None:
            jumps.append([states.number((o, t)) for t in inner.epsilon[q]])
    inner_names = inner.state_names or [str(q) for q in inner.states()]
    pasts = [a for a in abstraction.extended.atoms[len(abstraction.alphabet.atoms):]]
    names = [f"{inner_names[q]} / {_describe(pasts, outputs[o])}" for o, q in states.keys]
    aut = Automaton(abstraction.alphabet, edges, num_sets=inner.num_sets, state_based=inner.state_based,
                    state_names=names, name=str(abstraction.formula),
                    epsilon=jumps if inner.epsilon is not None else None)
    aut.jumps = inner.jumps
    if inner.deterministic_part is not None:
        aut.deterministic_part = frozenset(i for i, (_, q) in enumerate(states.keys)
                                           if q in inner.deterministic_part)
    return aut


def moore_product(abstraction: PastAbstraction, delta: list[list[tuple[Guard, int]]], outputs: list
                  ) -> tuple[list[list[tuple[Guard, int]]], list]:
    """The deterministic machine ``(delta, outputs)`` of the future part (over
    ``abstraction.extended``, state 0 initial) in product with the observer: a
    machine over the formula's own atoms with the same outputs (not minimised)."""
    obs_delta, obs_outputs = observer(abstraction)
    memo: dict = {}
    states: Exploration[tuple[int, int]] = Exploration([(0, 0)])
    new_delta: list[list[tuple[Guard, int]]] = []
    for _, (o, q) in states:
        targets: dict[tuple[int, int], Guard] = {}
        for h, o2 in obs_delta[o]:
            values = obs_outputs[o2]
            for g, t in delta[q]:
                both = _restrict(abstraction, g, values, memo) & h
                if both:
                    key = (o2, t)
                    targets[key] = targets[key] | both if key in targets else both
        row = sorted(targets.items(), key=lambda item: item[1].some_letter())
        new_delta.append([(g, states.number(key)) for key, g in row])
    return new_delta, [outputs[q] for _, q in states.keys]
