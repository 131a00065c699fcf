"""ltlmon: LTL formulas to automata and runtime monitors.

Everything a user needs is importable from here::

    import ltlmon
    f = ltlmon.parse("G(request -> F grant)")
    aut = ltlmon.translate(f, "tba")          # "buchi", "tba", "tgba", "ldba", "monitor", "dfa"
    print(aut.to_str("hoa"))                  # or "dot", "json"; aut.save("a.hoa")
    m = ltlmon.monitor("G !crash")            # a running LTL3 monitor
    m.step({"crash"})                         # Verdict.VIOLATED

The package is layered, each layer importing only those before it:
``logic`` (formulas) → ``automata`` (automaton types) → ``algorithms``
(constructions) → ``io`` (HOA, DOT, JSON) → ``runtime`` (monitors, costs,
specs) → ``cli``.  See docs/architecture.md.
"""

from .algorithms.decompose import ReachAvoid, reach_avoid
from .algorithms.hierarchy import Classification, classify
from .algorithms.monitor import MonitorAutomaton, Verdict, monitor_automaton, monitor_from_automaton
from .algorithms.translate import translate
from .automata.automaton import Automaton, Edge
from .automata.dfa import DFA
from .automata.explore import DEFAULT_STATE_BUDGET, state_budget
from .automata.guards import Alphabet
from .errors import (
    EmptyTraceError,
    HOASyntaxError,
    JSONFormatError,
    LetterError,
    LTLError,
    LTLSyntaxError,
    NoFiniteOutputError,
    PositionedError,
    RenderError,
    SpecError,
    TooLarge,
    TranslationError,
)
from .io import from_json, read_hoa, read_hoa_all, render
from .io.textfile import read_text
from .logic.formula import Formula
from .logic.nnf import negate, nnf
from .logic.parser import as_formula, parse
from .logic.semantics import holds, holds_finite
from .logic.simplify import simplify
from .runtime.costs import CostModel, CostStep, Rule, VectorCostModel
from .runtime.letters import LetterEncoder
from .runtime.bank import MonitorBank
from .runtime.monitor import VERDICT_CODES, Monitor, monitor
from .runtime.spec import Spec, load_spec, parse_spec

__version__ = "0.1.0"
__all__ = [
    # formulas
    "Formula", "parse", "as_formula", "simplify", "nnf", "negate", "holds", "holds_finite",
    # automata and constructions
    "Alphabet", "Automaton", "Edge", "DFA", "MonitorAutomaton", "Verdict", "translate", "monitor_automaton",
    "monitor_from_automaton", "classify", "Classification", "reach_avoid", "ReachAvoid", "state_budget",
    "DEFAULT_STATE_BUDGET",
    # input and output
    "read_hoa", "read_hoa_all", "from_json", "render", "read_text",
    # run time
    "monitor", "Monitor", "MonitorBank", "LetterEncoder", "VERDICT_CODES", "Rule", "CostModel",
    "CostStep", "VectorCostModel", "Spec", "load_spec", "parse_spec",
    # errors
    "LTLError", "PositionedError", "LTLSyntaxError", "HOASyntaxError", "SpecError", "TranslationError",
    "TooLarge", "JSONFormatError", "RenderError", "LetterError", "EmptyTraceError", "NoFiniteOutputError",
    "__version__",
]
