"""Lark's parser of formulas, from the grammar ``grammars/ltl.lark``: the definition of the
language, and the reporter of every syntax error with its position.

:func:`ltlmon.logic.parser.parse` reads well-formed text with its fast path
(:mod:`ltlmon.logic.quick_parser`) and comes here for the rest; Lark's tables are built on
the first formula that needs them (about 60 ms), not on ``import ltlmon``.
"""

from __future__ import annotations

import functools
from importlib.resources import files
from pathlib import Path

from lark import Lark, Token, Transformer, v_args
from lark.exceptions import UnexpectedCharacters, UnexpectedInput, UnexpectedToken, VisitError

from ..errors import LTLSyntaxError
from . import formula as fm
from .formula import Formula
from .parse_rules import MAX_BOUND, RESERVED_ATOMS, SemanticError, nest_steps, unquote, window

_TOKEN_NAMES = {
    "IDENT": "an atomic proposition", "STRING": "a quoted atomic proposition",
    "TRUE": "'true'", "FALSE": "'false'", "NOT": "'!'", "NEXT": "'X'",
    "EVENTUALLY": "'F'", "ALWAYS": "'G'", "UNTIL": "'U'", "RELEASE": "'R'",
    "WEAK_UNTIL": "'W'", "STRONG_RELEASE": "'M'", "AND": "'&'", "OR": "'|'",
    "XOR": "'xor'", "IMPLIES": "'->'", "EQUIV": "'<->'", "LPAR": "'('",
    "RPAR": "')'", "NUMBER": "a number", "RANGE_SEP": "'..'", "LSQB": "'['",
    "RSQB": "']'", "$END": "end of formula", "STRONG_MARK": "'[!]'",
    "YESTERDAY": "'Y'", "WEAK_YESTERDAY": "'Z'", "ONCE": "'O'", "HISTORICALLY": "'H'", "SINCE": "'S'",
    "TRIGGERED": "'T'",
}
_OPERAND_STARTS = {"IDENT", "STRING", "TRUE", "FALSE", "NOT", "NEXT", "EVENTUALLY", "ALWAYS", "LPAR",
                   "YESTERDAY", "WEAK_YESTERDAY", "ONCE", "HISTORICALLY"}
_BINARY_TOKENS = {"UNTIL", "RELEASE", "WEAK_UNTIL", "STRONG_RELEASE", "AND", "OR", "XOR", "IMPLIES", "EQUIV",
                  "SINCE", "TRIGGERED"}


def _check_bound(tok: Token) -> int:
    n = int(tok)
    if n > MAX_BOUND:
        raise SemanticError(f"bound {n} is larger than the supported maximum {MAX_BOUND}", tok)
    return n


@v_args(inline=True)
class _ToFormula(Transformer):
    def atom(self, tok: Token) -> Formula:
        name = str(tok)
        if name in RESERVED_ATOMS:
            raise SemanticError(
                f"'{name}' is an operator; write \"{name}\" (with quotes) to use it as an atom name", tok)
        return fm.Atom(name)

    def quoted_atom(self, tok: Token) -> Formula:
        return fm.Atom(unquote(str(tok)))

    def true(self, _tok: Token) -> Formula:
        return fm.TRUE

    def false(self, _tok: Token) -> Formula:
        return fm.FALSE

    def not_(self, _op, f):
        return fm.Not(f)

    def next(self, _op, *rest):
        return fm.X(rest[-1])

    def next_n(self, op, n, f):
        return nest_steps(f, _check_bound(n), op=op)

    def eventually(self, _op, f):
        return fm.F(f)

    def always(self, _op, f):
        return fm.G(f)

    def range(self, lo, _sep, hi=None):
        low = _check_bound(lo)
        if hi is None:
            return (low, None)
        high = _check_bound(hi)
        if high < low:
            raise SemanticError(f"empty interval [{low}..{high}]: the upper bound is below the lower bound", hi)
        return (low, high)

    def eventually_range(self, op, bounds, f):
        return window("F", bounds, f, op=op)

    def always_range(self, op, bounds, f):
        return window("G", bounds, f, op=op)

    def and_(self, *items):
        return fm.And(*items[::2])  # operands at even positions, '&' tokens between

    def or_(self, *items):
        return fm.Or(*items[::2])

    def xor(self, a, _op, b):
        return fm.Xor(a, b)

    def implies(self, a, _op, b):
        return fm.Implies(a, b)

    def equiv(self, a, _op, b):
        return fm.Equiv(a, b)

    def until(self, a, _op, b):
        return fm.U(a, b)

    def release(self, a, _op, b):
        return fm.R(a, b)

    def weak_until(self, a, _op, b):
        return fm.W(a, b)

    def strong_release(self, a, _op, b):
        return fm.M(a, b)

    def since(self, a, _op, b):
        return fm.S(a, b)

    def triggered(self, a, _op, b):
        return fm.T(a, b)

    def yesterday(self, _op, f):
        return fm.Y(f)

    def yesterday_n(self, op, n, f):
        return nest_steps(f, _check_bound(n), fm.Y, op=op)

    def weak_yesterday(self, _op, f):
        return fm.Z(f)

    def once(self, _op, f):
        return fm.O(f)

    def historically(self, _op, f):
        return fm.H(f)

    def once_range(self, op, bounds, f):
        return window("O", bounds, f, op=op)

    def historically_range(self, op, bounds, f):
        return window("H", bounds, f, op=op)


def grammar_text() -> str:
    """The Lark grammar of formulas, ``grammars/ltl.lark`` at the top of the repository.

    A source tree has it two folders above this file, and that copy wins: a
    checkout (or git worktree) whose code runs through another tree's editable
    install must still parse with its own grammar.  A wheel ships it as the
    package data of ``ltlmon.grammars`` (see pyproject.toml).
    """
    beside = Path(__file__).resolve().parents[2] / "grammars" / "ltl.lark"
    if beside.is_file():
        return beside.read_text(encoding="utf-8")
    return files("ltlmon.grammars").joinpath("ltl.lark").read_text(encoding="utf-8")


@functools.lru_cache(maxsize=1)
def _parser() -> Lark:
    grammar = grammar_text()
    return Lark(grammar, parser="lalr", lexer="contextual", transformer=_ToFormula(),
                propagate_positions=False, maybe_placeholders=False)


def lark_parse(text: str) -> Formula:
    """``text`` parsed by Lark from ``grammars/ltl.lark``, the definition of the language:
    what :func:`parse` falls back on wherever the fast path declines
    (:mod:`ltlmon.logic.quick_parser`), and what reports every syntax error."""
    try:
        return _parser().parse(text)
    except SemanticError as err:
        raise LTLSyntaxError(err.message, text, err.token.line, err.token.column) from None
    except VisitError as err:  # pragma: no cover - transformer errors are SemanticError
        if isinstance(err.orig_exc, SemanticError):
            tok = err.orig_exc.token
            raise LTLSyntaxError(err.orig_exc.message, text, tok.line, tok.column) from None
        raise
    except UnexpectedInput as err:
        raise _explain(err, text) from None


def _position(text: str, offset: int) -> tuple[int, int]:
    line = text.count("\n", 0, offset) + 1
    column = offset - (text.rfind("\n", 0, offset) + 1) + 1
    return line, column


def _tokens_before(text: str, offset: int) -> list[Token]:
    """The tokens of ``text[:offset]``, as far as they can be lexed."""
    toks: list[Token] = []
    try:
        for tok in _parser().lex(text[:offset]):
            toks.append(tok)
    except UnexpectedInput:
        pass
    return toks


def _unclosed_paren(text: str) -> int | None:
    """Offset of the first '(' left open, ignoring quoted atoms."""
    stack: list[int] = []
    in_string = escaped = False
    for i, ch in enumerate(text):
        if in_string:
            if escaped:
                escaped = False
            elif ch == "\\":
                escaped = True
            elif ch == '"':
                in_string = False
        elif ch == '"':
            in_string = True
        elif ch == "(":
            stack.append(i)
        elif ch == ")" and stack:
            stack.pop()
    return stack[0] if stack else None


_PSL_STARTS = ("{", "}", ";", "[*", "[=", "[->", "[:", "[+]", "##", "|->", "|=>", "<>->", "[]->")


def _psl_at(text: str, offset: int) -> bool:
    return text.startswith(_PSL_STARTS, offset)


def _describe(tok: Token) -> str:
    if tok.type == "$END":
        return "end of formula"
    # the plain lexer used to look back reads operators as identifiers
    if tok.type == "IDENT" and (tok.value in RESERVED_ATOMS or tok.value.startswith("..")):
        return f"'{tok.value}'"
    if tok.type in ("IDENT", "STRING"):
        return f"atomic proposition {tok.value}"
    return f"'{tok.value}'"


def _expected(expected: set[str]) -> str:
    if expected & _OPERAND_STARTS and not expected & _BINARY_TOKENS:
        return "an operand (atom, constant, '(' or unary operator)"
    if expected & _BINARY_TOKENS:
        return "a binary operator or ')'" if "RPAR" in expected else "a binary operator"
    names = sorted({_TOKEN_NAMES.get(e, e) for e in expected})
    return " or ".join(names) if names else "something else"


def _explain(err: UnexpectedInput, text: str) -> LTLSyntaxError:
    if isinstance(err, UnexpectedCharacters):
        offset = err.pos_in_stream
        ch = text[offset]
        line, column = _position(text, offset)
        if _psl_at(text, offset):
            msg = f"PSL/SERE syntax ('{ch}') is not supported: ltlmon reads LTL formulas only"
        elif ch == '"':
            msg = "unclosed string: the quoted atom has no closing '\"'"
        elif ch == "[":
            msg = "'[' may only follow X, F, G, Y, O or H (as in X[2] a, F[1..3] a or O[0..5] a)"
        elif ch == ")":
            msg = "unmatched ')'"
        elif not ch.isascii():
            msg = f"unexpected character {ch!r} (U+{ord(ch):04X})"
        else:
            msg = f"unexpected character {ch!r}"
        return LTLSyntaxError(msg, text, line, column)

    assert isinstance(err, UnexpectedToken)
    tok = err.token
    if tok.type == "$END":
        offset = len(text.rstrip())
        line, column = _position(text, offset)
        open_at = _unclosed_paren(text)
        if open_at is not None:
            oline, ocol = _position(text, open_at)
            return LTLSyntaxError(f"missing ')' to close the '(' at line {oline}, column {ocol}",
                                  text, line, column)
        before = _tokens_before(text, offset)
        if before:
            last = before[-1]
            return LTLSyntaxError(f"formula ends after {_describe(last)}: missing operand",
                                  text, last.line, last.column)
        return LTLSyntaxError("unexpected end of formula", text, line, column)

    line, column = tok.line, tok.column
    offset = tok.start_pos if tok.start_pos is not None else 0
    if _psl_at(text, offset):
        return LTLSyntaxError(f"PSL/SERE syntax ('{tok.value}') is not supported: ltlmon reads LTL formulas only",
                              text, line, column)
    before = _tokens_before(text, offset)
    prev = before[-1] if before else None
    if prev is not None and prev.type == "IDENT" and prev.value in RESERVED_ATOMS:
        return LTLSyntaxError(f"unexpected operator '{prev.value}': expected an operand",
                              text, prev.line, prev.column)
    if tok.type == "RPAR" and _unclosed_paren(text[:offset]) is None:
        return LTLSyntaxError("unmatched ')'", text, line, column)
    if prev is None:
        msg = f"formula cannot start with {_describe(tok)}: expected {_expected(set(err.expected))}"
    else:
        msg = f"unexpected {_describe(tok)} after {_describe(prev)}: expected {_expected(set(err.expected))}"
    return LTLSyntaxError(msg, text, line, column)
