"""Writing automata in the Hanoi Omega-Automata format (HOA v1).

Reference: https://adl.github.io/hoaf/.  Labels are explicit Boolean
formulas over atom indices; acceptance sets are numbered from 0.

HOA has no ε-transitions.  An automaton with ε-jumps (an LDBA built with
``jumps="epsilon"``) gets one extra, last atomic proposition
:data:`EPSILON_ATOM`: an edge labelled with that atom alone is an ε-jump,
and every ordinary edge requires it to be false.  (Owl marks ε-jumps in its
own way; tools that do not know the convention read an automaton over one
more atom.)

A :class:`~ltlmon.automata.dfa.DFA` (finite traces) is written as Spot writes
finite automata: state-based ``Inf(0)`` acceptance whose marked states
``{0}`` are the accepting ones, to be read as a finite automaton (a finite
trace is accepted when it ends in a marked state); it is complete and
deterministic, and its name says ``(finite traces)``.
"""

from __future__ import annotations

from ..algorithms.monitor import MonitorAutomaton
from ..automata.automaton import Automaton
from ..automata.dfa import DFA

EPSILON_ATOM = "__epsilon__"


def _quote(text: str) -> str:
    return '"' + text.replace("\\", "\\\\").replace('"', '\\"') + '"'


def _marks(marks: int) -> str:
    sets = [str(i) for i in range(marks.bit_length()) if marks >> i & 1]
    return " {" + " ".join(sets) + "}" if sets else ""


def to_hoa(aut: Automaton | MonitorAutomaton) -> str:
    """Render ``aut`` as HOA v1 text (ending with a newline).  A monitor is
    written as its :meth:`~MonitorAutomaton.safety_automaton` (Spot's convention)."""
    if isinstance(aut, MonitorAutomaton):
        aut = aut.safety_automaton()
    if isinstance(aut, DFA):
        return _dfa_to_hoa(aut)
    alpha = aut.alphabet
    eps = aut.epsilon if aut.epsilon is not None and any(aut.epsilon) else None
    if eps is not None and EPSILON_ATOM in alpha.atoms:
        raise ValueError(f"atom name {EPSILON_ATOM!r} is reserved for ε-jumps in HOA output")
    atoms = list(alpha.atoms) + ([EPSILON_ATOM] if eps is not None else [])
    lines = ["HOA: v1"]
    if aut.name:
        lines.append(f"name: {_quote(aut.name)}")
    lines.append(f"States: {aut.num_states()}")
    lines.append(f"Start: {aut.initial}")
    lines.append(" ".join([f"AP: {len(atoms)}"] + [_quote(a) for a in atoms]))
    lines.append(f"acc-name: {aut.acceptance_name}")
    k = aut.num_sets
    condition = "&".join(f"Inf({i})" for i in range(k)) if k else "t"
    lines.append(f"Acceptance: {k} {condition}")
    props = ["trans-labels", "explicit-labels", "state-acc" if aut.state_based else "trans-acc"]
    if aut.is_deterministic():
        props.append("deterministic")
    elif aut.deterministic_part is not None:
        props.append("semi-deterministic")
    if aut.is_complete():
        props.append("complete")
    lines.append("properties: " + " ".join(props))
    lines.append("--BODY--")
    for q, out in enumerate(aut.edges):
        header = f"State: {q}"
        if aut.state_names is not None:
            header += " " + _quote(aut.state_names[q])
        if aut.state_based:
            header += _marks(aut.state_marks(q))
        lines.append(header)
        for e in out:
            label = alpha.to_text(e.guard, style="hoa")
            if eps is not None:
                k = len(alpha.atoms)
                label = f"!{k}" if label == "t" else f"({label})&!{k}"
            marks = "" if aut.state_based else _marks(e.marks)
            lines.append(f"[{label}] {e.dst}{marks}")
        for t in eps[q] if eps is not None else ():
            lines.append(f"[{len(alpha.atoms)}] {t}")
    lines.append("--END--")
    return "\n".join(lines) + "\n"


def _dfa_to_hoa(dfa: DFA) -> str:
    alpha = dfa.alphabet
    lines = ["HOA: v1"]
    if dfa.formula:
        lines.append(f"name: {_quote(f'DFA for {dfa.formula} (finite traces)')}")
    lines += [f"States: {dfa.num_states()}", "Start: 0",
              " ".join([f"AP: {len(alpha.atoms)}"] + [_quote(a) for a in alpha.atoms]),
              "acc-name: Buchi", "Acceptance: 1 Inf(0)",
              "properties: trans-labels explicit-labels state-acc deterministic complete", "--BODY--"]
    for q, row in enumerate(dfa.delta):
        lines.append(f"State: {q}" + (" {0}" if dfa.accepting[q] else ""))
        for guard, t in row:
            lines.append(f"[{alpha.to_text(guard, style='hoa')}] {t}")
    lines.append("--END--")
    return "\n".join(lines) + "\n"
