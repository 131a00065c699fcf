"""The Manna-Pnueli class of a formula (safety, guarantee, obligation,
recurrence, persistence, reactivity).

Safety, guarantee and obligation are decided exactly with automata:

* safety: the safety closure of L (all words none of whose prefixes is
  violated, read off the LTL3 monitor) is contained in L;
* guarantee: the negation is a safety property;
* obligation: the minimal weak DBA recognises L (checked with products).

Recurrence (a deterministic Büchi automaton exists) and persistence (one
exists for the negation) are recognised when our Büchi automaton of the
formula (of its negation) is deterministic, or syntactically (Černá &
Pelánek); otherwise the answer is "reactivity", which is then an upper
bound rather than a proof.
"""

from __future__ import annotations

from dataclasses import dataclass

from ..automata.automaton import Automaton
from ..logic import formula as fm
from ..logic.formula import Formula, Not
from ..logic.nnf import nnf
from ..logic.parser import as_formula
from ..logic.syntactic import is_syntactic_guarantee, is_syntactic_obligation, is_syntactic_safety
from .monitor import monitor_automaton
from .pipeline import checked_wdba, omega_automaton
from .product import intersection_is_empty

CLASSES = ("safety", "guarantee", "obligation", "recurrence", "persistence", "reactivity")


@dataclass(frozen=True)
class Classification:
    """``name`` is the lowest class of the hierarchy; ``exact`` is False when
    ``name`` is only an upper bound (recurrence/persistence not proved)."""

    name: str
    safety: bool
    guarantee: bool
    exact: bool = True

    @property
    def letter(self) -> str:
        """Spot's one-letter code: S, G, O, R, P, T (B for both safety and guarantee)."""
        if self.safety and self.guarantee:
            return "B"
        return {"safety": "S", "guarantee": "G", "obligation": "O", "recurrence": "R",
                "persistence": "P", "reactivity": "T"}[self.name]


def safety_closure(f: Formula | str) -> Automaton:
    """An automaton (acceptance: every infinite run) for the words none of
    whose finite prefixes violates ``f``."""
    return monitor_automaton(f).safety_automaton()


def is_safety(f: Formula | str) -> bool:
    """Whether ``f`` is a safety property (exact)."""

    f = as_formula(f)
    return intersection_is_empty(safety_closure(f), omega_automaton(Not(f), "tgba"))


def is_obligation(f: Formula | str) -> bool:
    """Whether ``f`` is an obligation property (exact, within the WDBA size limit)."""

    f = as_formula(f)
    return checked_wdba(f) is not None


def classify(f: Formula | str) -> Classification:
    """The Manna-Pnueli class of ``f``."""

    f = as_formula(f)
    safety = is_safety(f)
    guarantee = is_safety(Not(f))
    if safety or guarantee:
        return Classification("safety" if safety else "guarantee", safety, guarantee)
    if is_obligation(f):
        return Classification("obligation", False, False)
    g = nnf(f)
    if omega_automaton(f, "tba").is_deterministic() or _syntactic_recurrence(g):
        return Classification("recurrence", False, False)
    if omega_automaton(Not(f), "tba").is_deterministic() or _syntactic_recurrence(nnf(Not(f))):
        return Classification("persistence", False, False)
    return Classification("reactivity", False, False, exact=False)


def _syntactic_recurrence(f: Formula) -> bool:
    """A sound part of Černá & Pelánek's recurrence grammar: obligations
    closed under & | X G, and U/W with a guarantee on the right."""
    if is_syntactic_obligation(f) or is_syntactic_safety(f) or is_syntactic_guarantee(f):
        return True
    if f.op in (fm.AND, fm.OR, fm.X_OP, fm.G_OP):
        return all(_syntactic_recurrence(k) for k in f.children)
    if f.op in (fm.U_OP, fm.W_OP):  # a U b = b | (a & X(a U b)), b a guarantee
        return _syntactic_recurrence(f.children[0]) and is_syntactic_guarantee(f.children[1])
    return False
