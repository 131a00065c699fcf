"""Every exception ltlmon raises, in one tree.

::

    LTLError                        root: ``except ltlmon.LTLError`` catches them all
    ├── PositionedError (ValueError)   input text with a position in it
    │   ├── LTLSyntaxError             a formula that does not parse
    │   ├── HOASyntaxError             HOA text that cannot be read
    │   ├── SpecError                  an invalid spec file
    │   └── InputError                 a file that cannot be read as UTF-8 text, or a bad trace line
    ├── TranslationError (ValueError)  a valid formula that cannot be translated
    │   └── TooLarge                   a construction went past its state budget
    ├── JSONFormatError (ValueError)   a JSON document that is not an ltlmon automaton
    ├── RenderError (RuntimeError)     Graphviz missing or failing
    ├── LetterError (ValueError)       a letter a monitor cannot read
    ├── EmptyTraceError (ValueError)   an LTLf verdict asked of the empty trace
    └── NoFiniteOutputError (ValueError)  an LTLf verdict asked of an LTL3-only machine

A :class:`PositionedError` carries ``message`` (what is wrong, without the
position), ``line`` and ``column`` (1-based, or None when unknown),
``snippet`` (the offending line with a caret under the column, or None) and
``source`` (where the text came from: a file name, ``"<string>"``, or None).
Each subclass keeps the wording of its own messages.

:func:`did_you_mean` is the one close-match hint every "unknown name"
message uses.
"""

from __future__ import annotations

import difflib
from collections.abc import Iterable


class LTLError(Exception):
    """Base class of all ltlmon errors."""


class PositionedError(LTLError, ValueError):
    """An error at a position in some input text (see the module docstring)."""

    def __init__(self, message: str, line: int | None = None, column: int | None = None, *,
                 text: str | None = None, source: str | None = None, snippet: str | None = None):
        self.message = message
        self.line = line
        self.column = column
        self.source = source
        if snippet is None and text is not None and line is not None and column is not None:
            snippet = _snippet(text, line, column)
        self.snippet = snippet
        super().__init__(self._render())

    def _render(self) -> str:
        """The text of ``str(error)``: the message, the position, the snippet."""
        where = f"{self.message} (line {self.line}, column {self.column})"
        return where + ("\n" + self.snippet if self.snippet else "")


class LTLSyntaxError(PositionedError):
    """A formula could not be parsed.

    Attributes: ``message`` (what is wrong), ``line`` and ``column`` (1-based
    position of the problem), ``text`` (the whole input) and ``snippet`` (the
    offending line with a caret under the column).
    """

    def __init__(self, message: str, text: str, line: int, column: int, source: str | None = None):
        self.text = text
        super().__init__(message, line, column, text=text, source=source)


class HOASyntaxError(PositionedError):
    """HOA text that cannot be read as an ltlmon automaton.

    Attributes: ``message`` (what is wrong), ``line`` and ``column`` (1-based
    position of the offending token) and ``snippet`` (that line with a caret
    under the column, or ``None`` when the text is not known).
    """

    def __init__(self, message: str, line: int, column: int, text: str | None = None,
                 source: str | None = None):
        super().__init__(message, line, column, text=text, source=source)


class SpecError(PositionedError):
    """A spec file is invalid.  ``file`` (also ``source``), ``line`` (or None),
    ``rule`` (or None); ``column`` and ``snippet`` are None (a formula's
    column is in the message)."""

    def __init__(self, message: str, file: str, line: int | None = None, rule: str | None = None):
        self.file = file
        self.rule = rule
        super().__init__(message, line, None, source=file)

    def _render(self) -> str:
        where = f"{self.file}:{self.line}" if self.line else self.file
        who = f" rule {self.rule!r}:" if self.rule else ""
        return f"{where}:{who} {self.message}"


class InputError(PositionedError):
    """An input file that cannot be read: missing, unreadable, not UTF-8, or (for a
    trace) a line that is not a letter.  Rendered ``source:line: message`` (the
    line when known); ``column`` may point into the line."""

    def __init__(self, message: str, source: str, line: int | None = None, column: int | None = None):
        super().__init__(message, line, column, source=source)

    def _render(self) -> str:
        where = f"{self.source}:{self.line}" if self.line else self.source
        return f"{where}: {self.message}"


class TranslationError(LTLError, ValueError):
    """A formula is valid but cannot be translated (for instance too many atoms)."""


class TooLarge(TranslationError):
    """A construction (the subset construction) exceeded its state budget."""


class JSONFormatError(LTLError, ValueError):
    """A JSON document is not a valid ltlmon automaton."""


class RenderError(LTLError, RuntimeError):
    """Graphviz is missing or failed."""


class LetterError(LTLError, ValueError):
    """A letter names unknown atoms, misses atoms, or is out of range."""


class EmptyTraceError(LTLError, ValueError):
    """``finish`` was asked for the verdict of the empty trace, which LTLf leaves undefined."""


class NoFiniteOutputError(LTLError, ValueError):
    """``finish`` on a monitor whose machine has no LTLf output (an LTL3-only machine)."""


def did_you_mean(name: str, choices: Iterable[str]) -> str:
    """`` (did you mean 'x'?)`` for the closest of ``choices`` to ``name``, or ``""``."""
    close = difflib.get_close_matches(str(name), [str(c) for c in choices], n=1)
    return f" (did you mean {close[0]!r}?)" if close else ""


def _snippet(text: str, line: int, column: int) -> str:
    lines = text.split("\n")  # line numbers count "\n" only
    row = lines[min(line, len(lines)) - 1] if lines else ""
    # Tabs are kept so that the caret lines up in a terminal.
    pad = "".join("\t" if ch == "\t" else " " for ch in row[: column - 1])
    return f"  {row}\n  {pad}^"
