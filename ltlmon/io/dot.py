"""Graphviz DOT text, and pictures through Graphviz.

States are circles (double circles for accepting states of state-based
automata), an arrow from nowhere marks the initial state, guards are
simplified Boolean formulas over atom names, acceptance marks are written
``{0,1}`` after the guard (or in bold for Büchi), ε-jumps are dashed, and
monitor states are coloured by verdict (green satisfied, red violated, grey
undecided); a DFA's accepting states are double circles.
"""

from __future__ import annotations

from typing import Union

from ..algorithms.monitor import MonitorAutomaton, Verdict
from ..automata.automaton import Automaton
from ..automata.dfa import DFA
from ..errors import RenderError

Exportable = Union[Automaton, MonitorAutomaton, DFA]
VERDICT_COLOURS = {Verdict.SATISFIED: "#b7e4c7", Verdict.VIOLATED: "#f4a6a6", Verdict.UNDECIDED: "#e9ecef"}


def _dot_string(text: str) -> str:
    return '"' + text.replace("\\", "\\\\").replace('"', '\\"').replace("\n", "\\n") + '"'


def _marks_text(marks: int) -> str:
    return "{" + ",".join(str(i) for i in range(marks.bit_length()) if marks >> i & 1) + "}"


def to_dot(aut: Exportable) -> str:
    """Graphviz DOT text for an automaton or a monitor."""
    lines = ["digraph ltlmon {", "  rankdir=LR;", '  node [shape=circle, fontname="Helvetica"];',
             '  edge [fontname="Helvetica"];']
    if isinstance(aut, Automaton):
        name = aut.name
    elif isinstance(aut, DFA):
        name = f"DFA for {aut.formula} (finite traces)" if aut.formula else None
    else:
        name = f"monitor for {aut.formula}"
    if name:
        lines.append(f"  label={_dot_string(name)}; labelloc=t;")
    lines.append('  init [shape=none, label="", width=0];')
    alpha = aut.alphabet
    if isinstance(aut, DFA):
        for q, accepting in enumerate(aut.accepting):
            shape = ", shape=doublecircle" if accepting else ""
            lines.append(f"  {q} [label={_dot_string(str(q))}{shape}];")
        lines.append("  init -> 0;")
        for q, row in enumerate(aut.delta):
            for guard, t in row:
                lines.append(f"  {q} -> {t} [label={_dot_string(alpha.to_text(guard))}];")
    elif isinstance(aut, MonitorAutomaton):
        for q, verdict in enumerate(aut.verdicts):
            label = _dot_string(f"{q}\n{verdict}")
            lines.append(f'  {q} [label={label}, style=filled, fillcolor="{VERDICT_COLOURS[verdict]}"];')
        lines.append("  init -> 0;")
        for q, row in enumerate(aut.delta):
            for guard, t in row:
                lines.append(f"  {q} -> {t} [label={_dot_string(alpha.to_text(guard))}];")
    else:
        for q in aut.states():
            label = str(q)
            if aut.state_names is not None:
                label += "\n" + aut.state_names[q]
            shape = ""
            if aut.state_based and aut.num_sets and aut.is_accepting_state(q):
                shape = ", shape=doublecircle"
            lines.append(f"  {q} [label={_dot_string(label)}{shape}];")
        lines.append(f"  init -> {aut.initial};")
        for q, out in enumerate(aut.edges):
            for e in out:
                text = alpha.to_text(e.guard)
                style = ""
                if e.marks and not aut.state_based:
                    text += " " + _marks_text(e.marks)
                    style = ", penwidth=2"
                lines.append(f"  {q} -> {e.dst} [label={_dot_string(text)}{style}];")
            for t in aut.epsilon[q] if aut.epsilon is not None else ():
                lines.append(f'  {q} -> {t} [label="ε", style=dashed];')
    lines.append("}")
    return "\n".join(lines) + "\n"


def render(dot: str, format: str = "svg") -> bytes:
    """Render DOT text to ``"svg"`` or ``"png"`` bytes with the ``graphviz``
    package and the ``dot`` program."""
    if format not in ("svg", "png"):
        raise ValueError(f"unknown picture format {format!r}; expected svg or png")
    try:
        import graphviz
    except ImportError:
        raise RenderError("drawing needs the Python package 'graphviz' (pip install 'ltlmon[draw]')") from None
    try:
        return graphviz.Source(dot).pipe(format=format)
    except graphviz.ExecutableNotFound:
        raise RenderError("drawing needs Graphviz's 'dot' program (on Debian: apt-get install graphviz)") from None
    except graphviz.CalledProcessError as err:
        raise RenderError(f"dot failed: {err.stderr.decode(errors='replace').strip()}") from None
