"""Parsing LTL formulas written in Spot's syntax (grammar: ``grammars/ltl.lark``)."""

from __future__ import annotations

import functools
from importlib.resources import files
from pathlib import Path

from lark import Lark, Token, Transformer, v_args
from lark.exceptions import UnexpectedCharacters, UnexpectedInput, UnexpectedToken, VisitError

from ..errors import LTLSyntaxError
from . import formula as fm
from .formula import Formula

# Operator letters that are no atom names (quote them to use them as atoms).  The
# past operators (NuSMV's Y Z O H S T) are operators only when they stand alone.
RESERVED_ATOMS = {"U", "R", "V", "W", "M", "xor", "S", "T", "Y", "Z", "O", "H"}
MAX_BOUND = 10_000
#: the largest formula the parser builds, in nodes written out (:attr:`Formula.size`: a shared
#: subformula counts at each of its occurrences, as in the formula's text, which printing
#: writes and the tableau and progression walk).  Bounded operators are expanded when parsed
#: and nested ones multiply: ``G[0..10000] a`` has 30001 nodes, ``G[0..1000] F[0..1000] a``
#: about 3 million (refused).  A window's size is computed from its bounds before it is built.
MAX_SIZE = 1_000_000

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


class _SemanticError(Exception):
    """Raised inside the transformer; turned into an LTLSyntaxError by parse()."""

    def __init__(self, message: str, token: Token):
        self.message = message
        self.token = token


def _expanded_size(low: int, high: int | None, operand: int) -> int:
    """:attr:`Formula.size` of what :func:`_bounded` builds over an operand of ``operand``
    nodes: ``low`` steps, then ``high - low`` links ``f | X(...)`` (each the operand, a step
    and a junction); ``[low..]``: ``low`` steps over the unbounded operator."""
    if high is None:
        return low + 1 + operand
    return low + operand + (high - low) * (operand + 2)


def _check_size(size: int, what: str, op: Token | None) -> None:
    """Refuse, at the operator ``op``, a formula of more than :data:`MAX_SIZE` nodes."""
    if size > MAX_SIZE and op is not None:
        raise _SemanticError(f"{what} has {size} nodes written out, more than the supported maximum {MAX_SIZE} "
                             "(bounded operators expand into nested steps, and nested ones multiply: use "
                             "smaller bounds)", op)


def _nest_x(f: Formula, n: int, step=fm.X, op: Token | None = None) -> Formula:
    _check_size(n + f.size, f"{op}[{n}]", op)
    for _ in range(n):
        f = step(f)
    return f


def _check_bound(tok: Token) -> int:
    n = int(tok)
    if n > MAX_BOUND:
        raise _SemanticError(f"bound {n} is larger than the supported maximum {MAX_BOUND}", tok)
    return n


@v_args(inline=True)
class _ToFormula(Transformer):
    def atom(self, tok: Token) -> Formula:
        name = str(tok)
        if name in RESERVED_ATOMS:
            raise _SemanticError(
                f"'{name}' is an operator; write \"{name}\" (with quotes) to use it as an atom name", tok)
        return fm.Atom(name)

    def quoted_atom(self, tok: Token) -> Formula:
        body = str(tok)[1:-1]
        out, i = [], 0
        while i < len(body):
            if body[i] == "\\" and i + 1 < len(body):
                i += 1
            out.append(body[i])
            i += 1
        return fm.Atom("".join(out))

    def true(self, _tok: Token) -> Formula:
        return fm.TRUE

    def false(self, _tok: Token) -> Formula:
        return fm.FALSE

    def not_(self, _op, f):
        return fm.Not(f)

    def next(self, _op, *rest):
        return fm.X(rest[-1])

    def next_n(self, op, n, f):
        return _nest_x(f, _check_bound(n), op=op)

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
            raise _SemanticError(f"empty interval [{low}..{high}]: the upper bound is below the lower bound", hi)
        return (low, high)

    def eventually_range(self, op, bounds, f):
        return _bounded(fm.F, fm.Or, bounds, f, op=op)

    def always_range(self, op, bounds, f):
        return _bounded(fm.G, fm.And, bounds, f, op=op)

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
        return _nest_x(f, _check_bound(n), fm.Y, op=op)

    def weak_yesterday(self, _op, f):
        return fm.Z(f)

    def once(self, _op, f):
        return fm.O(f)

    def historically(self, _op, f):
        return fm.H(f)

    def once_range(self, op, bounds, f):
        # some position of the window, which must exist: strong yesterday
        return _bounded(fm.O, fm.Or, bounds, f, fm.Y, op=op)

    def historically_range(self, op, bounds, f):
        # every position of the window that exists: weak yesterday
        return _bounded(fm.H, fm.And, bounds, f, fm.Z, op=op)


def _bounded(unbounded, combine, bounds: tuple[int, int | None], f: Formula, step=fm.X,
             op: Token | None = None) -> Formula:
    """``F[n..m] f`` is ``X^n (f | X(f | ... X f))`` with m-n nested X; ``G`` with ``&``.
    Past windows step back instead: ``O[n..m] f`` with ``Y``, ``H[n..m] f`` with ``Z``.
    Refused at the operator ``op``, before anything is built, above :data:`MAX_SIZE` nodes."""
    low, high = bounds
    _check_size(_expanded_size(low, high, f.size), f"{op}[{low}..{'' if high is None else high}]", op)
    if high is None:
        return _nest_x(unbounded(f), low, step)
    body = f
    for _ in range(high - low):
        body = combine(f, step(body))
    return _nest_x(body, low, step)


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


def parse(text: str) -> Formula:
    """Parse an LTL formula in Spot's syntax.

    Raises :class:`ltlmon.LTLSyntaxError` with the position of the problem on
    malformed input.
    """
    if isinstance(text, Formula):
        return text
    if not isinstance(text, str):
        raise TypeError(f"parse() expects a string, not {type(text).__name__}")
    if not text.strip():
        raise LTLSyntaxError("empty formula", text, 1, 1)
    try:
        f = _parser().parse(text)
    except _SemanticError as err:
        raise LTLSyntaxError(err.message, text, err.token.line, err.token.column) from None
    except VisitError as err:  # pragma: no cover - transformer errors are _SemanticError
        if isinstance(err.orig_exc, _SemanticError):
            tok = err.orig_exc.token
            raise LTLSyntaxError(err.orig_exc.message, text, tok.line, tok.column) from None
        raise
    except UnexpectedInput as err:
        raise _explain(err, text) from None
    if f.size > MAX_SIZE:   # windows within the cap joined by other operators: the whole formula
        raise LTLSyntaxError(f"the formula has {f.size} nodes written out, more than the supported maximum "
                             f"{MAX_SIZE} (bounded operators expand into nested steps: use smaller bounds)",
                             text, 1, 1)
    return f


def as_formula(f: Formula | str) -> Formula:
    """``f`` as a :class:`Formula`: text is parsed, a formula is returned as it is.

    Every function of ltlmon that takes a formula accepts its text too, through this.
    """
    if isinstance(f, Formula):
        return f
    if isinstance(f, str):
        return parse(f)
    raise TypeError(f"expected a formula or its text, not {type(f).__name__}")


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
