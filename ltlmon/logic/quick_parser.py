"""A hand-written parser for well-formed formulas: the fast path of :func:`~ltlmon.logic.parser.parse`.

Lark's LALR parser (``grammars/ltl.lark``) cost 7% of the instructions of a translation
of the literature set, and 60 ms to build its tables on a process's first formula.  This
module reads the same language with one regular expression per lexical context and
recursive descent, in about a third of Lark's time (5,000-conjunct chains: 0.01 s, Lark's
0.06 s), and builds the same formula as the grammar's transformer, node for node.

It judges nothing: on any input it does not read cleanly (a syntax error, a reserved
word as an atom, a bound over the limit, an expansion over the size cap) it returns
``None``, and Lark parses the text and reports the error with its position.  The grammar
stays the definition of the language; ``tests/test_quick_parser.py`` checks that the two
parsers agree on every formula of the tests' data, on random formulas printed with every
spelling of every operator, and on random token soups.

The lexical rules follow Lark's contextual lexer: only the terminals the parser can
accept at a point are tried there, in Lark's order (higher priority first, then wider
patterns), and the first that matches wins.  So ``U`` after an operand is *until* but
``Ux`` before one is an atom, ``GFp`` is ``G F p`` and ``X1`` is an atom.
"""

from __future__ import annotations

import re

from . import formula as fm
from .formula import Formula
from .parse_rules import (
    MAX_BOUND,
    RESERVED_ATOMS,
    WINDOWS,
    SemanticError,
    nest_steps,
    unquote,
    window,
)

_WORD_END = r"(?![A-Za-z0-9_.])"
_SPACE = re.compile(r"[ \t\r\n]*")
# Where an operand may start; the groups in Lark's order: priority 3 (constants, past
# letters standing alone), 2 (identifiers), then the rest (no two share a first character).
_OPERAND = re.compile(
    rf"(?P<true>(?i:true){_WORD_END}|1)|(?P<false>(?i:false){_WORD_END}|0)"
    rf"|(?P<Y>Y{_WORD_END})|(?P<Z>Z{_WORD_END})|(?P<O>O{_WORD_END})|(?P<H>H{_WORD_END})"
    r"|(?P<atom>[A-EH-WYZa-z_.][A-Za-z0-9_.]*|[FGX][0-9][A-Za-z0-9_.]*)"
    r'|(?P<string>"(?:[^"\\]|\\.)*")'
    r"|(?P<not>[!~¬])|(?P<X>[X○])|(?P<F>F|<>|◇)|(?P<G>G|\[\]|□)|(?P<lpar>\()")
# After an operand: a binary operator or ')' (the end of the text is checked apart).
_OPERATOR = re.compile(
    r"(?P<implies>-->|->|=>|→|⇒)|(?P<equiv><-->|<->|<=>|↔|⇔)|(?P<or>\|\||\||\\/|∨)"
    r"|(?P<xor>xor|\^|⊕)|(?P<and>&&|&|/\\|∧)"
    r"|(?P<U>U)|(?P<R>[RV])|(?P<W>W)|(?P<M>M)|(?P<S>S)|(?P<T>T)|(?P<rpar>\))")
# Right after X: Spot's strong-next mark, wider than '[]' (G) and '[' (a bound), so tried first.
_STRONG_MARK = re.compile(r"\[[ \t]*![ \t]*\]")
_NUMBER = re.compile(r"[0-9]+")
_RANGE_SEP = re.compile(r"\.\.|:|,")

_BINARY_TEMPORAL = {"U": fm.U, "R": fm.R, "W": fm.W, "M": fm.M, "S": fm.S, "T": fm.T}
_UNARY = {"not": fm.Not, "X": fm.X, "F": fm.F, "G": fm.G, "Y": fm.Y, "Z": fm.Z, "O": fm.O, "H": fm.H}
_TAKES_BOUND = {"X", "Y", *WINDOWS}    # X[n], Y[n] and the windows


class _Refused(Exception):
    """The text is not one this parser reads cleanly: Lark decides."""


class _Reader:
    """Recursive descent over one text, one method per precedence level of the grammar
    (prefix operators in a loop: chains thousands deep need no recursion; parentheses that
    deep end in a RecursionError, which leaves the text to Lark)."""

    __slots__ = ("text", "pos", "pending")

    def __init__(self, text: str):
        self.text = text
        self.pos = 0
        self.pending: tuple[str, int] | None = None   # an operator read but not yet used

    def _skip(self) -> None:
        self.pos = _SPACE.match(self.text, self.pos).end()

    def _operator(self) -> str | None:
        """The binary operator or ')' at the cursor (not consumed), None at the end."""
        if self.pending is None:
            self._skip()
            if self.pos == len(self.text):
                return None
            m = _OPERATOR.match(self.text, self.pos)
            if m is None:
                raise _Refused
            self.pending = (m.lastgroup, m.end())
        return self.pending[0]

    def _take(self) -> None:
        self.pos = self.pending[1]
        self.pending = None

    def formula(self) -> Formula:
        left = self.or_expr()
        op = self._operator()
        if op == "implies":
            self._take()
            return fm.Implies(left, self.formula())
        if op == "equiv":
            self._take()
            return fm.Equiv(left, self.formula())
        return left

    def or_expr(self) -> Formula:
        return self._junction("or", self.xor_expr, fm.Or)

    def xor_expr(self) -> Formula:
        left = self.and_expr()
        while self._operator() == "xor":
            self._take()
            left = fm.Xor(left, self.and_expr())
        return left

    def and_expr(self) -> Formula:
        return self._junction("and", self.binary_temporal, fm.And)

    def _junction(self, operator: str, operand, build) -> Formula:
        """A chain of ``operand`` joined by ``operator``, as one n-ary formula (as the grammar's
        ``and_`` and ``or_`` rules build it)."""
        first = operand()
        if self._operator() != operator:
            return first
        items = [first]
        while self._operator() == operator:
            self._take()
            items.append(operand())
        return build(*items)

    def binary_temporal(self) -> Formula:
        left = self.unary()
        build = _BINARY_TEMPORAL.get(self._operator())
        if build is None:
            return left
        self._take()
        return build(left, self.binary_temporal())

    def unary(self) -> Formula:
        """A primary under its prefix operators: the operators are read in a loop and applied
        innermost first, so that ``X X ... X a`` thousands deep needs no recursion."""
        wrappers: list = []
        while True:
            self._skip()
            m = _OPERAND.match(self.text, self.pos)
            if m is None:
                raise _Refused
            kind, self.pos = m.lastgroup, m.end()
            if kind in _UNARY:
                wrappers.append(self._prefix(kind))
                continue
            f = self._primary(kind, m)
            break
        try:
            for wrap in reversed(wrappers):
                f = wrap(f)
        except SemanticError:       # a bound's expansion over the size cap: Lark reports it
            raise _Refused from None
        return f

    def _primary(self, kind: str, m: re.Match) -> Formula:
        if kind == "atom":
            name = m.group()
            if name in RESERVED_ATOMS:
                raise _Refused
            return fm.Atom(name)
        if kind == "true":
            return fm.TRUE
        if kind == "false":
            return fm.FALSE
        if kind == "string":
            return fm.Atom(unquote(m.group()))
        inner = self.formula()      # kind == "lpar"
        if self._operator() != "rpar":
            raise _Refused
        self._take()
        return inner

    def _prefix(self, kind: str):
        """What the unary operator ``kind`` just read does to its operand, with the bound or
        window that follows it, if any."""
        if kind == "not":
            return fm.Not
        self._skip()
        text, pos = self.text, self.pos
        if kind == "X" and text.startswith("[", pos):
            m = _STRONG_MARK.match(text, pos)
            if m is not None:
                self.pos = m.end()
                return fm.X
        # '[]' is G (wider than the '[' of a bound); the lexer tries it first
        if text.startswith("[", pos) and not text.startswith("[]", pos) and kind in _TAKES_BOUND:
            self.pos = pos + 1
            low = self._number()
            if kind == "X" or kind == "Y":
                self._close()
                step = fm.X if kind == "X" else fm.Y
                return lambda f: nest_steps(f, low, step, op=kind)
            self._skip()
            m = _RANGE_SEP.match(text, self.pos)
            if m is None:
                raise _Refused
            self.pos = m.end()
            self._skip()
            high = None if text.startswith("]", self.pos) else self._number()
            self._close()
            if high is not None and high < low:
                raise _Refused
            return lambda f: window(kind, (low, high), f, op=kind)
        return _UNARY[kind]

    def _number(self) -> int:
        self._skip()
        m = _NUMBER.match(self.text, self.pos)
        if m is None:
            raise _Refused
        self.pos = m.end()
        n = int(m.group())
        if n > MAX_BOUND:
            raise _Refused
        return n

    def _close(self) -> None:
        self._skip()
        if not self.text.startswith("]", self.pos):
            raise _Refused
        self.pos += 1


def quick_parse(text: str) -> Formula | None:
    """The formula ``text`` writes, or ``None`` where Lark must judge the text (module
    docstring); never raises on any string."""
    reader = _Reader(text)
    try:
        f = reader.formula()
        if reader._operator() is not None:    # a ')' with no '(' before it
            return None
    except (_Refused, RecursionError):
        return None
    return f
