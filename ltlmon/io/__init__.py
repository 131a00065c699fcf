"""Reading and writing automata: HOA v1 (both ways), Graphviz DOT (and
pictures), JSON (both ways).

Importing this package registers the text writers as the formats of
``Automaton.to_str`` / ``MonitorAutomaton.to_str`` (and ``save``).
"""

from ..automata.automaton import register_writer
from .dot import render, to_dot
from .hoa import to_hoa
from .hoa_reader import read_hoa, read_hoa_all
from .json_format import from_json, to_json

register_writer("hoa", to_hoa)
register_writer("dot", to_dot)
register_writer("json", to_json)

__all__ = ["from_json", "read_hoa", "read_hoa_all", "render", "to_dot", "to_hoa", "to_json"]
