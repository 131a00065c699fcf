"""The grammars of ltlmon's input languages (``ltl.lark``: formulas in Spot's syntax).

This top-level folder installs as the package ``ltlmon.grammars`` (see pyproject.toml),
so that :func:`ltlmon.logic.lark_parser.grammar_text` finds the grammar in a wheel.
"""
