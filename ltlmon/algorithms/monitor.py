"""LTL3 monitors: the minimal deterministic Moore machine of a formula's verdicts.

For a finite prefix ``u`` the LTL3 verdict (Bauer, Leucker & Schallhart,
TOSEM 2011) is ``violated`` when no infinite extension of ``u`` satisfies the
formula, ``satisfied`` when every extension does, ``undecided`` otherwise.

Construction: Büchi automata for ``f`` and ``!f`` with every state of empty
language removed (so a set of states is non-empty exactly when some
extension is accepted), each subset-constructed, their product labelled with
the verdict, then Moore-minimised.  The machine reports every verdict at the
earliest possible step, and has the fewest states of any machine that does.

With ``finite=True`` each state also says whether the finite trace read so
far satisfies the formula under finite-trace LTL (LTLf, :mod:`ltlmon.algorithms.ltlf`):
the product of the LTL3 monitor with the LTLf DFA, Moore-minimised for the
pair of outputs.  That machine can have more states than the LTL3 one (it
must tell apart prefixes with the same LTL3 verdict but different LTLf ones).
"""

from __future__ import annotations

from dataclasses import dataclass
from enum import Enum

from ..automata.automaton import Automaton, Edge, Writable
from ..automata.explore import Exploration
from ..automata.guards import FALSE, Alphabet, Guard
from ..automata.moore import MooreMachine
from ..logic.formula import Formula, Not
from ..logic.parser import as_formula
from .collector import collector_paused
from .ltlf import ltlf_dfa
from .minimize import minimize_moore, quotient
from .pipeline import omega_automaton
from .powerset import split_letters, subset_construction
from .reduce import prune


class Verdict(str, Enum):
    """An LTL3 verdict; compares equal to its string value."""

    UNDECIDED = "undecided"
    SATISFIED = "satisfied"
    VIOLATED = "violated"

    def __str__(self) -> str:
        return self.value

    @property
    def final(self) -> bool:
        """Satisfied and violated are final: no extension changes them."""
        return self is not Verdict.UNDECIDED


@dataclass
class MonitorAutomaton(MooreMachine, Writable):
    """The LTL3 monitor: a :class:`MooreMachine` whose outputs are the verdicts.

    ``delta[q]`` lists ``(guard, successor)`` pairs with disjoint guards
    covering every letter; ``verdicts[q]`` (the machine's ``outputs``) is the
    verdict after reaching ``q``.  State 0 is the initial state (the verdict
    of the empty prefix).

    ``finite`` (None unless built with ``monitor_automaton(f, finite=True)``):
    ``finite[q]`` is whether every non-empty finite trace reaching ``q``
    satisfies the formula under LTLf.  LTLf gives the empty trace no verdict,
    so ``finite[0]`` speaks only for the non-empty traces that return to state
    0 (its value was chosen to keep the machine smallest).
    """

    formula: str = ""
    finite: list[bool] | None = None

    @property
    def verdicts(self) -> list[Verdict]:
        """The verdict of each state (the machine's outputs)."""
        return self.outputs

    def ltl3(self) -> MonitorAutomaton:
        """The minimal machine of the LTL3 verdicts alone (``self`` when it has
        no LTLf output): what a pure LTL3 user, its sizes and HOA, should see."""
        if self.finite is None:
            return self
        return _quotient(self.alphabet, self.delta, self.verdicts,
                         minimize_moore(self.delta, self.verdicts), self.formula)

    def safety_automaton(self):
        """The words none of whose prefixes is violated, as an :class:`Automaton`
        with trivial acceptance: the violated sink is dropped (Spot's monitor
        convention).  Built from :meth:`ltl3`."""
        if self.finite is not None:
            return self.ltl3().safety_automaton()
        keep = [q for q, v in enumerate(self.verdicts) if v is not Verdict.VIOLATED]
        if not keep:
            return Automaton(self.alphabet, [[]], num_sets=0, state_names=["violated"])
        number = {q: i for i, q in enumerate(keep)}
        edges = [[Edge(number[t], g) for g, t in self.delta[q] if t in number] for q in keep]
        names = [f"{q}: {self.verdicts[q]}" for q in keep]
        return Automaton(self.alphabet, edges, num_sets=0, state_names=names,
                         name=f"monitor for {self.formula}" if self.formula else None)

    def to_hoa(self) -> str:
        """HOA of :meth:`safety_automaton` (every remaining state accepting): ``to_str("hoa")``."""
        return self.to_str("hoa")


@collector_paused
def monitor_automaton(formula: Formula | str, *, finite: bool = False) -> MonitorAutomaton:
    """The minimal LTL3 monitor of ``formula``.

    ``finite=True``: the minimal machine for the pair (LTL3 verdict, LTLf
    verdict of the trace read so far), see :class:`MonitorAutomaton`.
    """
    f = as_formula(formula)
    alphabet = Alphabet(f.atoms())
    positive = omega_automaton(f, "tgba")  # pruned: no state has an empty language
    negative = omega_automaton(Not(f), "tgba")
    # Both automata use the atoms of f in the same order.
    assert positive.atoms == negative.atoms == alphabet.atoms
    start = (frozenset(_live_initial(positive)), frozenset(_live_initial(negative)))
    states = Exploration([start])
    # A prefix u that reaches the subset P of the positive automaton has the
    # residual language L(P) = u^-1 L(f); one that reaches the subset N of the
    # negative automaton has its complement L(N).  Either subset alone thus
    # fixes every later verdict: a pair sharing its P or its N with a known
    # pair is that state.  Where one side is deterministic this keeps the
    # other side's subsets from multiplying (G(req -> F[0..n] ack): n + 2
    # pairs instead of 2^n).  The minimal machine is the same.
    by_pos: dict[frozenset[int], int] = {start[0]: 0}
    by_neg: dict[frozenset[int], int] = {start[1]: 0}

    def state(p: frozenset[int], n: frozenset[int]) -> int:
        i = by_pos.get(p)
        if i is None:
            i = by_neg.get(n)
        if i is None:
            i = states.number((p, n))
        by_pos.setdefault(p, i)
        by_neg.setdefault(n, i)
        return i

    delta: list[list[tuple[Guard, int]]] = []
    for _, (pos, neg) in states:
        # Targets grouped by guard, so that letters are split once per distinct
        # guard (a subset of many counter states has few distinct guards).
        targets: dict[Guard, tuple[set[int], set[int]]] = {}
        for side, aut, subset in ((0, positive, pos), (1, negative, neg)):
            for q in sorted(subset):
                for e in aut.edges[q]:
                    targets.setdefault(e.guard, (set(), set()))[side].add(e.dst)
        guards = list(targets)
        successors: dict[int, Guard] = {}
        for part, members in split_letters(guards, alphabet.full):
            p = frozenset().union(*(targets[guards[m]][0] for m in members))
            n = frozenset().union(*(targets[guards[m]][1] for m in members))
            j = state(p, n)
            successors[j] = successors.get(j, FALSE) | part
        delta.append([(guard, j) for j, guard in successors.items()])
    verdicts = [_verdict(p, n) for p, n in states.keys]
    classes = minimize_moore(delta, verdicts)
    machine = _quotient(alphabet, delta, verdicts, classes, str(f))
    return _with_finite_output(machine, f) if finite else machine


def _with_finite_output(machine: MonitorAutomaton, f: Formula) -> MonitorAutomaton:
    """The product of the LTL3 ``machine`` with the LTLf DFA of ``f``, minimised
    for the pair of outputs."""
    dfa, accepting = ltlf_dfa(f, machine.alphabet)
    # Minimise the DFA first (the initial state keeps its own class, having no
    # output yet) so that the product explores fewer pairs.
    dfa_class = minimize_moore(dfa, accepting)
    states = Exploration([(0, dfa_class[0])])
    delta: list[list[tuple[Guard, int]]] = []
    representative = {c: q for q, c in reversed(list(enumerate(dfa_class)))}
    for _, (q3, c) in states:
        pairs: dict[tuple[int, int], Guard] = {}
        for g3, t3 in machine.delta[q3]:
            for g, t in dfa[representative[c]]:
                both = g3 & g
                if both:
                    key = (t3, dfa_class[t])
                    pairs[key] = pairs[key] | both if key in pairs else both
        # numbered by least letter, as a letter-by-letter product would
        row = sorted(pairs.items(), key=lambda item: item[1].some_letter())
        delta.append([(g, states.number(key)) for key, g in row])
    verdicts = [machine.verdicts[q3] for q3, _ in states.keys]
    accept = [accepting[representative[c]] for _, c in states.keys]
    # The initial state's LTLf output is free (no verdict on the empty trace):
    # take whichever value gives the smaller minimal machine.  Any machine
    # right on non-empty traces outputs one of the two there, so this is the
    # minimum over all of them.
    best = None
    for empty in (False, True):
        outputs = [(v, empty if a is None else a) for v, a in zip(verdicts, accept)]
        classes = minimize_moore(delta, outputs)
        if best is None or max(classes) < max(best[0]):
            best = classes, outputs
    classes, outputs = best
    return _quotient(machine.alphabet, delta, verdicts, classes, machine.formula,
                     [a for _, a in outputs])


def _live_initial(aut) -> list[int]:
    """The initial state, unless the automaton is empty (its language is ∅)."""
    return [] if aut.is_empty() else [aut.initial]


def _verdict(pos: frozenset[int], neg: frozenset[int]) -> Verdict:
    if not pos:
        return Verdict.VIOLATED
    if not neg:
        return Verdict.SATISFIED
    return Verdict.UNDECIDED


def _quotient(alphabet, delta, verdicts, classes, text, finite=None) -> MonitorAutomaton:
    new_delta, new_verdicts, representative = quotient(delta, verdicts, classes)
    new_finite = None if finite is None else [bool(finite[q]) for q in representative]
    return MonitorAutomaton(alphabet, new_delta, new_verdicts, text, new_finite)


def monitor_from_automaton(aut) -> MonitorAutomaton:
    """An LTL3-style monitor for the language of any automaton (for example
    one read from HOA written by Spot or Owl).

    ``violated`` is exact and earliest: no accepting run remains possible.
    ``satisfied`` needs the complement language, which is only cheap for
    automata whose acceptance is trivial (every infinite run accepts, as in
    Spot's monitors): for those it is exact too; for other acceptance
    conditions the monitor never says ``satisfied``.
    """
    live = prune(aut) if aut.epsilon is None else aut
    if live.epsilon is not None:
        raise ValueError("monitor_from_automaton does not handle ε-jumps; use a letter-jump automaton")
    empty = live.is_empty()
    start = frozenset() if empty else frozenset((live.initial,))
    sub = subset_construction(live, start=start)
    trivial = live.num_sets == 0
    reaches_empty = _reaches_empty(sub) if trivial else None
    verdicts = []
    for i, subset in enumerate(sub.outputs):
        if not subset:
            verdicts.append(Verdict.VIOLATED)
        elif trivial and not reaches_empty[i]:
            verdicts.append(Verdict.SATISFIED)
        else:
            verdicts.append(Verdict.UNDECIDED)
    classes = minimize_moore(sub.delta, verdicts)
    return _quotient(aut.alphabet, sub.delta, verdicts, classes, aut.name or "")


def _reaches_empty(sub) -> list[bool]:
    """For each subset state, whether the empty subset is reachable from it."""
    preds: dict[int, set[int]] = {}
    for q, row in enumerate(sub.delta):
        for _, t in row:
            preds.setdefault(t, set()).add(q)
    hit = [not s for s in sub.outputs]
    todo = [q for q, h in enumerate(hit) if h]
    while todo:
        t = todo.pop()
        for q in preds.get(t, ()):
            if not hit[q]:
                hit[q] = True
                todo.append(q)
    return hit
