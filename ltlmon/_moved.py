"""The module names of ltlmon's former flat layout, as aliases of the modules' new homes.

Until the layout by layer, every module sat directly in ``ltlmon/``.  Code
written against those names (``from ltlmon.costs import Rule``) and objects
pickled by them keep working: ltlmon-rl models saved before safe loading
existed carry their rules pickled as ``ltlmon.costs.Rule``, and
``--unsafe-load`` unpickles them.  Importing an old name warns
(DeprecationWarning) and gives the module that now holds the code.

Not aliased: ``monitor``, ``translate``, ``simplify``, ``nnf`` and
``classify`` name public functions of ``ltlmon`` now, and importing a
submodule of that name would replace the function; use their new paths
(``ltlmon.algorithms.monitor``, ...).
"""

from __future__ import annotations

import importlib
import importlib.abc
import importlib.util
import sys
import warnings

MOVED = {
    "ltlmon.formula": "ltlmon.logic.formula",
    "ltlmon.printer": "ltlmon.logic.printer",
    "ltlmon.parser": "ltlmon.logic.parser",
    "ltlmon.semantics": "ltlmon.logic.semantics",
    "ltlmon.classes": "ltlmon.logic.syntactic",
    "ltlmon.guards": "ltlmon.automata.guards",
    "ltlmon.automaton": "ltlmon.automata.automaton",
    "ltlmon.tableau": "ltlmon.algorithms.tableau",
    "ltlmon.reduce": "ltlmon.algorithms.reduce",
    "ltlmon.degeneralize": "ltlmon.algorithms.degeneralize",
    "ltlmon.product": "ltlmon.algorithms.product",
    "ltlmon.powerset": "ltlmon.algorithms.powerset",
    "ltlmon.minimize": "ltlmon.algorithms.minimize",
    "ltlmon.wdba": "ltlmon.algorithms.wdba",
    "ltlmon.ldba": "ltlmon.algorithms.ldba",
    "ltlmon.ltlf": "ltlmon.algorithms.ltlf",
    "ltlmon.decompose": "ltlmon.algorithms.decompose",
    "ltlmon.hoa": "ltlmon.io.hoa",
    "ltlmon.hoa_reader": "ltlmon.io.hoa_reader",
    "ltlmon.export": "ltlmon.io.dot",
    "ltlmon.costs": "ltlmon.runtime.costs",
    "ltlmon.spec": "ltlmon.runtime.spec",
}


class _Aliases(importlib.abc.MetaPathFinder, importlib.abc.Loader):
    """Resolves an old name to the module at its new path (the same object)."""

    def find_spec(self, name, path=None, target=None):
        if name not in MOVED:
            return None
        return importlib.util.spec_from_loader(name, self)

    def create_module(self, spec):
        warnings.warn(f"{spec.name} is now {MOVED[spec.name]}; import it from there or use the names "
                      "of ltlmon itself", DeprecationWarning, stacklevel=2)
        module = importlib.import_module(MOVED[spec.name])
        self._spec = module.__spec__
        return module

    def exec_module(self, module):
        # the import system has just pointed __spec__ at the alias: the module keeps its own
        module.__spec__ = self._spec


def install() -> None:
    """Put the alias finder at the end of ``sys.meta_path`` (once)."""
    if not any(isinstance(f, _Aliases) for f in sys.meta_path):
        sys.meta_path.append(_Aliases())
