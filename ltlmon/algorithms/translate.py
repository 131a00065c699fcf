"""``translate(f, type)``: LTL to any automaton ltlmon builds, as Spot's ``translate``."""

from __future__ import annotations

from ..automata.automaton import Automaton
from ..automata.dfa import DFA
from ..logic.formula import Formula
from .ltlf import minimal_dfa
from .monitor import MonitorAutomaton, monitor_automaton
from .pipeline import TYPES as OMEGA_TYPES
from .pipeline import omega_automaton

TYPES = OMEGA_TYPES + ("monitor", "dfa")


def translate(formula: Formula | str, type: str = "buchi",
              jumps: str = "letter") -> Automaton | MonitorAutomaton | DFA:
    """Translate an LTL formula (text or :class:`Formula`) to an automaton.

    ``type="buchi"``: state-based Büchi automaton (the textbook kind);
    ``type="tba"``: transition-based Büchi automaton (what Spot's
    ``translate(f, "BA")`` returns); ``type="tgba"``: transition-based
    generalised Büchi automaton; ``type="ldba"``: limit-deterministic
    (transition-based) Büchi automaton, with ``jumps="letter"`` (a plain
    Büchi automaton) or ``jumps="epsilon"`` (ε-jumps into the deterministic
    part, see :mod:`ltlmon.algorithms.ldba`); ``type="monitor"``: the minimal
    LTL3 monitor, a :class:`MonitorAutomaton` (Spot's ``translate(f,
    "monitor")`` gives its :meth:`~MonitorAutomaton.safety_automaton`);
    ``type="dfa"``: the minimal complete DFA of the formula under finite-trace
    semantics (LTLf, strong ``X``: what :meth:`ltlmon.Monitor.finish` judges), a
    :class:`~ltlmon.automata.dfa.DFA`.  The
    automaton's atoms are those of the formula as written, in order of
    appearance, even when simplification removes some of them.
    """
    if type == "monitor":
        return monitor_automaton(formula)
    if type == "dfa":
        return minimal_dfa(formula)
    if type not in TYPES:
        raise ValueError(f"unknown automaton type {type!r}; expected one of {', '.join(TYPES)}")
    return omega_automaton(formula, type, jumps)
