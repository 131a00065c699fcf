"""JSON export and import of automata and monitors.

JSON schema (``"format": "ltlmon-automaton"``, ``"version": 1``)::

    {
      "format": "ltlmon-automaton", "version": 1,
      "kind": "automaton" | "monitor" | "dfa",
      "name": str | null,
      "atoms": [str, ...],                      # atom i is bit i of a letter
      "acceptance": {"sets": k, "state_based": bool},   # automata only
      "initial": int,
      "states": [
        {"id": int, "name": str | null,
         "verdict": "undecided" | "satisfied" | "violated",   # monitors only
         "accepting": bool,                                   # DFAs only (finite traces)
         "edges": [{"to": int, "guard": str,               # readable formula
                    "cubes": [[[atom index, bool], ...], ...],   # exact: a sum of products
                    "marks": [int, ...]}],                  # automata only
         "epsilon": [int, ...]}                             # automata with ε-jumps only
      ]
    }

:func:`from_json` reads this back exactly (the cubes are authoritative).
"""

from __future__ import annotations

import json

from ..algorithms.monitor import MonitorAutomaton, Verdict
from ..automata.automaton import Automaton, Edge
from ..automata.dfa import DFA
from ..automata.guards import Alphabet, Guard
from ..errors import JSONFormatError
from .dot import Exportable

FORMAT = "ltlmon-automaton"


def to_json(aut: Exportable) -> str:
    """The automaton or monitor as JSON (schema in the module docstring)."""
    alpha = aut.alphabet

    def edge(guard: int, to: int, marks: int | None) -> dict:
        item = {"to": to, "guard": alpha.to_text(guard),
                "cubes": [[[i, p] for i, p in sorted(cube)] for cube in alpha.cubes(guard)]}
        if marks is not None:
            item["marks"] = [i for i in range(marks.bit_length()) if marks >> i & 1]
        return item

    if isinstance(aut, DFA):
        doc = {"format": FORMAT, "version": 1, "kind": "dfa", "name": aut.formula or None,
               "atoms": list(alpha.atoms), "initial": 0,
               "states": [{"id": q, "name": None, "accepting": bool(a),
                           "edges": [edge(g, t, None) for g, t in aut.delta[q]]}
                          for q, a in enumerate(aut.accepting)]}
    elif isinstance(aut, MonitorAutomaton):
        doc = {"format": FORMAT, "version": 1, "kind": "monitor", "name": aut.formula or None,
               "atoms": list(alpha.atoms), "initial": 0,
               "states": [{"id": q, "name": None, "verdict": str(v),
                           "edges": [edge(g, t, None) for g, t in aut.delta[q]]}
                          for q, v in enumerate(aut.verdicts)]}
    else:
        states = []
        for q in aut.states():
            item = {"id": q, "name": aut.state_names[q] if aut.state_names is not None else None,
                    "edges": [edge(e.guard, e.dst, e.marks) for e in aut.edges[q]]}
            if aut.epsilon is not None:
                item["epsilon"] = list(aut.epsilon[q])
            states.append(item)
        doc = {"format": FORMAT, "version": 1, "kind": "automaton", "name": aut.name,
               "atoms": list(alpha.atoms),
               "acceptance": {"sets": aut.num_sets, "state_based": aut.state_based},
               "initial": aut.initial, "states": states}
    return json.dumps(doc, indent=2, ensure_ascii=False) + "\n"


def from_json(text: str) -> Exportable:
    """Read back what :func:`to_json` wrote."""
    try:
        doc = json.loads(text)
    except json.JSONDecodeError as err:
        raise JSONFormatError(f"invalid JSON at line {err.lineno}, column {err.colno}: {err.msg}") from None
    try:
        if doc.get("format") != FORMAT or doc.get("version") != 1:
            raise JSONFormatError(f"not an {FORMAT} version 1 document")
        alpha = Alphabet(doc["atoms"])
        states = sorted(doc["states"], key=lambda s: s["id"])
        if [s["id"] for s in states] != list(range(len(states))):
            raise JSONFormatError("state ids must be 0, 1, ..., n-1")

        def guard(cubes) -> Guard:
            g = alpha.empty
            for cube in cubes:
                term = alpha.full
                for i, positive in cube:
                    term &= alpha.literal(alpha.atoms[i], bool(positive))
                g |= term
            return g

        if doc["kind"] == "dfa":
            delta = [[(guard(e["cubes"]), int(e["to"])) for e in s["edges"]] for s in states]
            return DFA(alpha, delta, [bool(s["accepting"]) for s in states], doc.get("name") or "")
        if doc["kind"] == "monitor":
            delta = [[(guard(e["cubes"]), int(e["to"])) for e in s["edges"]] for s in states]
            verdicts = [Verdict(s["verdict"]) for s in states]
            return MonitorAutomaton(alpha, delta, verdicts, doc.get("name") or "")
        acceptance = doc["acceptance"]
        edges = []
        for s in states:
            row = []
            for e in s["edges"]:
                marks = 0
                for i in e.get("marks", []):
                    marks |= 1 << int(i)
                row.append(Edge(int(e["to"]), guard(e["cubes"]), marks))
            edges.append(row)
        names = [s.get("name") for s in states]
        epsilon = [list(s.get("epsilon", [])) for s in states] if any("epsilon" in s for s in states) else None
        return Automaton(alpha, edges, initial=int(doc["initial"]), num_sets=int(acceptance["sets"]),
                         state_based=bool(acceptance["state_based"]),
                         state_names=names if any(n is not None for n in names) else None,
                         name=doc.get("name"), epsilon=epsilon)
    except JSONFormatError:
        raise
    except (KeyError, TypeError, ValueError, IndexError, AttributeError) as err:
        raise JSONFormatError(f"malformed {FORMAT} document: {type(err).__name__}: {err}") from None
