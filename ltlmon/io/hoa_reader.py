"""Reading automata in the Hanoi Omega-Automata format (HOA v1).

Reference: https://adl.github.io/hoaf/.  This is the inverse of
:mod:`ltlmon.io.hoa`: it loads automata written by ltlmon, Spot or Owl as
:class:`~ltlmon.automata.automaton.Automaton` objects.

Supported: streams of automata (``--END--`` after each, ``--ABORT--``
discards the automaton being read), nested ``/* */`` comments, the headers
``HOA: v1``, ``States:``, ``Start:``, ``AP:``, ``Alias:``, ``Acceptance:``,
``acc-name:``, ``tool:``, ``name:`` and ``properties:`` (other headers are
ignored when their name starts with a lowercase letter, rejected otherwise,
as the format asks), explicit edge labels, state labels, implicit labels,
state-based, transition-based and mixed acceptance marks.

ltlmon automata are generalised Büchi automata with one initial state, so
the acceptance condition must be a conjunction of ``Inf(i)`` (or ``t``, or
``f`` for the empty language); its sets are renumbered ``0..k-1`` in order of
first appearance and marks of other sets are dropped.  Alternation, several
initial states, ``Fin``, ``Inf(!i)`` and disjunctions are rejected.  An
automaton without ``Start:`` (empty language) gets an extra initial state
without edges, numbered after the declared ones.

The reserved last atom :data:`~ltlmon.io.hoa.EPSILON_ATOM` written by ltlmon
for ε-jumps is turned back into ε-transitions when the automaton follows
that convention (see :func:`read_hoa_all`).

Every problem is reported as :class:`HOASyntaxError` with the 1-based line
and column of the offending token.  A leading UTF-8 byte-order mark is
ignored.

Resources: the reader keeps one list per state, so what a header or a state
number may make it allocate is capped by the size of the input.  An
automaton may have at most :data:`STATE_SLACK` states more than its text
has characters (every described state takes several), and never more than
:data:`MAX_STATES`: ``States: 1000000`` in a 115-character file is refused
at once rather than building a million empty states.
"""

from __future__ import annotations

import re
from bisect import bisect_right
from collections.abc import Iterator
from dataclasses import dataclass, field

from ..automata.automaton import Automaton, Edge
from ..automata.guards import FALSE, TRUE, Alphabet, Guard
from ..errors import HOASyntaxError, TranslationError
from .hoa import EPSILON_ATOM
from .textfile import strip_bom

# HOA integers are below 2**31.  ltlmon keeps one list per state, so a
# declared state count far beyond anything it can process is refused up front
# instead of running out of memory.
MAX_INT = 2**31 - 1
MAX_STATES = 1_000_000
STATE_SLACK = 1_000  # states beyond one per input character (states that are declared, never described)
# Labels and acceptance conditions are parsed by recursive descent; bounding
# the nesting keeps hostile input away from Python's recursion limit.
MAX_NESTING = 100


def read_hoa(text: str) -> Automaton:
    """Read exactly one automaton in HOA v1 format.

    Raises :class:`HOASyntaxError` if ``text`` holds no automaton or several
    (use :func:`read_hoa_all` for streams), or if it is malformed or outside
    what ltlmon supports.
    """
    text = strip_bom(text)
    found = _Parser(text).stream()
    if len(found) != 1:
        if not found:
            line, column = _position(_line_starts(text), len(text))
            raise HOASyntaxError("no automaton found (expected HOA: v1 ... --END--)", line, column, text)
        start = found[1][0]
        raise HOASyntaxError(f"expected exactly one automaton, found {len(found)} "
                             f"(read_hoa_all reads streams)", start.line, start.column, text)
    return found[0][1]


def read_hoa_all(text: str) -> list[Automaton]:
    """Read every automaton of a stream of concatenated HOA v1 automata.

    Each automaton ends with ``--END--``; one interrupted by ``--ABORT--`` is
    skipped.  Atomic propositions keep their HOA order.  If the last one is
    ``"__epsilon__"`` and the automaton uses it the way :func:`ltlmon.io.hoa.to_hoa`
    does (every edge either requires exactly that atom, an ε-jump, or requires
    it false), those edges become ε-transitions and the atom is dropped;
    otherwise it is an ordinary atom.
    """
    return [aut for _, aut in _Parser(strip_bom(text)).stream()]


# -- tokens ------------------------------------------------------------------

@dataclass(frozen=True, slots=True)
class _Token:
    kind: str  # HEADER, IDENT, BOOL, INT, STRING, ANAME, PUNCT, BODY, END, ABORT, EOF
    value: object  # header name without ':', identifier, int, decoded string, punctuation
    line: int
    column: int
    text: str  # the token as written, for messages


_TOKEN = re.compile(r"""
    (?P<ws>[ \t\r\n]+)
  | (?P<sep>--(?:BODY|END|ABORT)--)
  | (?P<int>[0-9]+)
  | (?P<name>[A-Za-z_][0-9A-Za-z_.-]*)(?P<colon>:)?
  | (?P<aname>@[0-9A-Za-z_-]+)
  | (?P<string>"(?:[^"\\]|\\.)*")
  | (?P<punct>[\[\](){}!&|])
""", re.VERBOSE | re.DOTALL)
# Dots are not in the spec's IDENTIFIER, but "HOA: v1.1" and Spot's
# "spot.highlight.edges:" use them; accepting them costs nothing.
_SEPARATORS = {"--BODY--": "BODY", "--END--": "END", "--ABORT--": "ABORT"}


def _line_starts(text: str) -> list[int]:
    return [0] + [m.end() for m in re.finditer("\n", text)]


def _position(starts: list[int], offset: int) -> tuple[int, int]:
    line = bisect_right(starts, offset)
    return line, offset - starts[line - 1] + 1


def _tokenize(text: str) -> Iterator[_Token]:
    """The tokens of ``text``, ending with an EOF token forever."""
    starts = _line_starts(text)
    pos, n = 0, len(text)

    def error(message: str, offset: int) -> HOASyntaxError:
        return HOASyntaxError(message, *_position(starts, offset), text)

    while pos < n:
        if text.startswith("/*", pos):  # comments nest: /*a/*b*/c*/ is one comment
            depth, i = 1, pos + 2
            while depth:
                opening, closing = text.find("/*", i), text.find("*/", i)
                if closing < 0:
                    raise error("unterminated comment", pos)
                if 0 <= opening < closing:
                    depth, i = depth + 1, opening + 2
                else:
                    depth, i = depth - 1, closing + 2
            pos = i
            continue
        m = _TOKEN.match(text, pos)
        if m is None:
            if text[pos] == '"':
                raise error("unterminated string", pos)
            raise error(f"unexpected character {text[pos]!r}", pos)
        kind, raw = m.lastgroup, m.group()
        if kind == "colon":  # lastgroup is the last group that matched
            kind = "header"
        line, column = _position(starts, pos)
        pos = m.end()
        if kind == "ws":
            continue
        if kind == "sep":
            yield _Token(_SEPARATORS[raw], raw, line, column, raw)
        elif kind == "int":
            value = int(raw)
            if value > MAX_INT:
                raise error(f"integer {raw} is too large (HOA integers are below 2^31)", m.start())
            yield _Token("INT", value, line, column, raw)
        elif kind == "header":
            yield _Token("HEADER", raw[:-1], line, column, raw)
        elif kind == "name":
            yield _Token("BOOL" if raw in ("t", "f") else "IDENT", raw, line, column, raw)
        elif kind == "aname":
            yield _Token("ANAME", raw, line, column, raw)
        elif kind == "string":
            yield _Token("STRING", re.sub(r"\\(.)", r"\1", raw[1:-1], flags=re.DOTALL), line, column, raw)
        else:
            yield _Token("PUNCT", raw, line, column, raw)
    line, column = _position(starts, n)
    while True:
        yield _Token("EOF", None, line, column, "")


def _describe(tok: _Token) -> str:
    if tok.kind == "EOF":
        return "the end of the input"
    text = tok.text if len(tok.text) <= 40 else tok.text[:37] + "..."
    return text if tok.kind == "HEADER" else f"'{text}'"


# -- parsed pieces --------------------------------------------------------------

class _Aborted(Exception):
    """The automaton being read was interrupted by --ABORT--."""


_FALSE = None  # the acceptance condition f, as a list of Inf sets


@dataclass
class _Header:
    states: int | None = None
    start: _Token | None = None
    atoms: list[str] = field(default_factory=list)
    ap_tok: _Token | None = None
    aliases: list[tuple[_Token, tuple]] = field(default_factory=list)
    num_sets: int = 0
    acceptance: tuple | None = None
    acc_name: str | None = None
    name: str | None = None
    properties: set[str] = field(default_factory=set)


@dataclass
class _State:
    tok: _Token
    label: int | None
    name: str | None
    marks: int
    edges: list[tuple[Guard | None, int, int, _Token]]  # (guard or None, dst, edge marks, first token)


# Headers that may occur at most once (HOA: is handled separately).
_ONCE = {"States", "AP", "Acceptance", "acc-name", "tool", "name"}


class _Parser:
    """Recursive-descent parser over the token stream of one HOA text."""

    def __init__(self, text: str):
        self.text = text
        self.max_states = min(MAX_STATES, len(text) + STATE_SLACK)
        self._tokens = _tokenize(text)
        self._peeked: _Token | None = None
        self._inside = False  # --ABORT-- only means something inside an automaton

    # -- token access ---------------------------------------------------------
    def peek(self) -> _Token:
        if self._peeked is None:
            self._peeked = next(self._tokens)
        if self._inside and self._peeked.kind == "ABORT":
            self._peeked = None
            raise _Aborted
        return self._peeked

    def next(self) -> _Token:
        tok = self.peek()
        self._peeked = None
        return tok

    def at(self, kind: str, value: object = None) -> bool:
        tok = self.peek()
        return tok.kind == kind and (value is None or tok.value == value)

    def expect(self, kind: str, what: str, value: object = None) -> _Token:
        if not self.at(kind, value):
            tok = self.peek()
            raise self.error(f"expected {what}, found {_describe(tok)}", tok)
        return self.next()

    def error(self, message: str, tok: _Token) -> HOASyntaxError:
        return HOASyntaxError(message, tok.line, tok.column, self.text)

    # -- stream -------------------------------------------------------------------
    def stream(self) -> list[tuple[_Token, Automaton]]:
        """All complete automata, each with its HOA: token."""
        found = []
        while True:
            tok = self.peek()
            if tok.kind == "EOF":
                return found
            if tok.kind == "ABORT":  # nothing left to abort between automata
                self.next()
                continue
            if not (tok.kind == "HEADER" and tok.value == "HOA"):
                raise self.error(f"expected HOA: at the start of an automaton, found {_describe(tok)}", tok)
            self._inside = True
            try:
                found.append((tok, self.automaton()))
            except _Aborted:
                pass
            finally:
                self._inside = False

    def automaton(self) -> Automaton:
        header = self.header()
        tables, full, base = self.atom_tables(header)
        aliases = self.evaluate_aliases(header, tables, full)
        sets = self.acceptance_sets(header)
        states = self.body(header, tables, full, aliases, sets)
        return self.build(header, states, sets, base)

    # -- header -------------------------------------------------------------------
    def header(self) -> _Header:
        self.expect("HEADER", "HOA:", "HOA")
        version = self.expect("IDENT", "a format version such as v1 after HOA:")
        if not (version.value == "v1" or str(version.value).startswith("v1.")):
            raise self.error(f"unsupported HOA version {version.value} (this reader knows v1)", version)
        h, seen = _Header(), set()
        while self.at("HEADER"):
            tok = self.next()
            name = tok.value
            if name in _ONCE:
                if name in seen:
                    raise self.error(f"{name}: may occur only once", tok)
                seen.add(name)
            if name == "States":
                number = self.expect("INT", "a number of states after States:")
                h.states = number.value
                if h.states > self.max_states:
                    raise self.error(self.too_many(h.states), number)
            elif name == "Start":
                self.start(h, tok)
            elif name == "AP":
                self.ap(h, tok)
            elif name == "Alias":
                alias = self.expect("ANAME", "an alias name (@name) after Alias:")
                h.aliases.append((alias, self.label_expr()))
            elif name == "Acceptance":
                h.num_sets = self.expect("INT", "the number of acceptance sets after Acceptance:").value
                h.acceptance = self.acc_or(h.num_sets, 0)
            elif name == "acc-name":
                h.acc_name = str(self.expect("IDENT", "an acceptance name after acc-name:").value)
                while self.peek().kind in ("IDENT", "BOOL", "INT"):
                    self.next()
            elif name == "tool":
                self.expect("STRING", "a tool name (a string) after tool:")
                if self.at("STRING"):
                    self.next()
            elif name == "name":
                h.name = self.expect("STRING", "a string after name:").value
            elif name == "properties":
                negated = False  # HOA v1.1 writes "!name" for properties known not to hold
                while self.peek().kind in ("IDENT", "BOOL") or self.at("PUNCT", "!"):
                    prop = self.next()
                    if prop.kind == "PUNCT":
                        negated = True
                        continue
                    if not negated:
                        h.properties.add(str(prop.value))
                    negated = False
            elif name == "HOA":
                raise self.error("missing --BODY-- (a new automaton starts here)", tok)
            elif name == "State":
                raise self.error("missing --BODY-- before the first State:", tok)
            elif name[0].isupper():
                # The format says headers with an uppercase initial change the
                # meaning of the automaton: ignoring one could be wrong.
                raise self.error(f"unsupported header {tok.text} (headers starting with an uppercase "
                                 f"letter must be understood)", tok)
            else:  # lowercase initial: safe to ignore with its arguments
                while self.peek().kind in ("IDENT", "BOOL", "INT", "STRING", "ANAME", "PUNCT"):
                    self.next()
        tok = self.peek()
        if tok.kind == "EOF":
            raise self.error("missing --BODY--", tok)
        if tok.kind != "BODY":
            raise self.error(f"expected a header item or --BODY--, found {_describe(tok)}", tok)
        if h.acceptance is None:
            raise self.error("missing Acceptance: header (it is mandatory)", tok)
        self.next()
        return h

    def start(self, h: _Header, tok: _Token) -> None:
        state = self.expect("INT", "an initial state number after Start:")
        if self.at("PUNCT", "&") or (h.start is not None and h.start.value != state.value):
            where = self.peek() if self.at("PUNCT", "&") else tok
            raise self.error("alternating/multiple initial states are not supported "
                             "(ltlmon automata have exactly one initial state)", where)
        self.check_state(h, state)
        h.start = state

    def ap(self, h: _Header, tok: _Token) -> None:
        count = self.expect("INT", "the number of atomic propositions after AP:")
        names: dict[str, _Token] = {}
        while self.at("STRING"):
            s = self.next()
            if s.value in names:
                raise self.error(f"duplicate atomic proposition {s.text}", s)
            names[s.value] = s
        if len(names) != count.value:
            raise self.error(f"AP: declares {count.value} atomic propositions but names {len(names)}", count)
        h.atoms, h.ap_tok = list(names), tok

    def check_state(self, h: _Header, tok: _Token) -> None:
        if h.states is not None and tok.value >= h.states:
            raise self.error(f"state {tok.value} is out of range (States: {h.states})", tok)
        if tok.value >= self.max_states:
            raise self.error(f"state {tok.value}: {self.too_many(tok.value + 1)}", tok)

    def too_many(self, count: int) -> str:
        if count > MAX_STATES:
            return f"{count} states: ltlmon reads at most {MAX_STATES}"
        return (f"{count} states in a text of {len(self.text)} characters: ltlmon reads at most one state "
                f"per character plus {STATE_SLACK}, here {self.max_states} (a state that is only declared "
                "still costs memory)")

    # -- labels ---------------------------------------------------------------
    # A label is parsed to a small tree and evaluated to a guard (see
    # ltlmon.automata.guards); aliases may precede AP:, so they are evaluated after
    # the header.  Trees: ("const", bool) ("ap", tok) ("alias", tok)
    # ("not", x) ("and", [x...]) ("or", [x...]).
    def label_expr(self, depth: int = 0) -> tuple:
        terms = [self.label_and(depth)]
        while self.at("PUNCT", "|"):
            self.next()
            terms.append(self.label_and(depth))
        return terms[0] if len(terms) == 1 else ("or", terms)

    def label_and(self, depth: int) -> tuple:
        factors = [self.label_factor(depth)]
        while self.at("PUNCT", "&"):
            self.next()
            factors.append(self.label_factor(depth))
        return factors[0] if len(factors) == 1 else ("and", factors)

    def label_factor(self, depth: int) -> tuple:
        tok = self.next()
        if depth > MAX_NESTING:
            raise self.error(f"label nested more than {MAX_NESTING} levels deep", tok)
        if tok.kind == "PUNCT" and tok.value == "!":
            return ("not", self.label_factor(depth + 1))
        if tok.kind == "PUNCT" and tok.value == "(":
            inner = self.label_expr(depth + 1)
            self.expect("PUNCT", "')' in the label", ")")
            return inner
        if tok.kind == "BOOL":
            return ("const", tok.value == "t")
        if tok.kind == "INT":
            return ("ap", tok)
        if tok.kind == "ANAME":
            return ("alias", tok)
        raise self.error(f"expected t, f, an atomic proposition number, an @alias, '!' or '(' "
                         f"in a label, found {_describe(tok)}", tok)

    def label(self) -> tuple:
        self.expect("PUNCT", "'['", "[")
        tree = self.label_expr()
        self.expect("PUNCT", "']' or an operator in the label", "]")
        return tree

    def evaluate(self, tree: tuple, tables: list[Guard], full: Guard, aliases: dict[str, Guard]) -> Guard:
        kind = tree[0]
        if kind == "const":
            return full if tree[1] else FALSE
        if kind == "ap":
            i = tree[1].value
            if i >= len(tables):
                raise self.error(f"atomic proposition {i} is out of range "
                                 f"(AP: declares {len(tables)})", tree[1])
            return tables[i]
        if kind == "alias":
            tok = tree[1]
            if tok.value not in aliases:
                raise self.error(f"undefined alias {tok.value}", tok)
            return aliases[tok.value]
        if kind == "not":
            return full & ~self.evaluate(tree[1], tables, full, aliases)
        values = [self.evaluate(x, tables, full, aliases) for x in tree[1]]
        result = full if kind == "and" else FALSE
        for v in values:
            result = result & v if kind == "and" else result | v
        return result

    def atom_tables(self, h: _Header) -> tuple[list[Guard], Guard, Alphabet]:
        """Guards of the HOA atoms (a trailing ε atom included), the guard
        of every letter, and the alphabet without a trailing ε atom (the one
        of the result if jumps are found)."""
        eps_last = bool(h.atoms) and h.atoms[-1] == EPSILON_ATOM
        base = self.alphabet(h, h.atoms[:-1] if eps_last else h.atoms)
        every = self.alphabet(h, h.atoms) if eps_last else base
        return [every.var(i) for i in range(len(h.atoms))], every.full, base

    def alphabet(self, h: _Header, atoms: list[str]) -> Alphabet:
        try:
            return Alphabet(atoms)
        except TranslationError as err:
            tok = h.ap_tok
            assert tok is not None  # without AP: there are no atoms
            raise self.error(f"cannot read this automaton: {err}", tok) from err

    def evaluate_aliases(self, h: _Header, tables: list[Guard], full: Guard) -> dict[str, int]:
        aliases: dict[str, Guard] = {}
        for tok, tree in h.aliases:
            if tok.value in aliases:
                raise self.error(f"alias {tok.value} is defined twice", tok)
            # Only earlier aliases are visible, as the format requires.
            aliases[tok.value] = self.evaluate(tree, tables, full, aliases)
        return aliases

    # -- acceptance -----------------------------------------------------------
    # Trees: ("const", bool, tok) ("Inf"|"Fin", negated, set, tok)
    # ("and", [x...], tok) ("or", [x...], tok of the first '|').
    def acc_or(self, count: int, depth: int) -> tuple:
        terms, bar = [self.acc_and(count, depth)], None
        while self.at("PUNCT", "|"):
            bar = bar or self.peek()
            self.next()
            terms.append(self.acc_and(count, depth))
        return terms[0] if len(terms) == 1 else ("or", terms, bar)

    def acc_and(self, count: int, depth: int) -> tuple:
        factors = [self.acc_atom(count, depth)]
        while self.at("PUNCT", "&"):
            self.next()
            factors.append(self.acc_atom(count, depth))
        return factors[0] if len(factors) == 1 else ("and", factors, None)

    def acc_atom(self, count: int, depth: int) -> tuple:
        tok = self.next()
        if depth > MAX_NESTING:
            raise self.error(f"acceptance condition nested more than {MAX_NESTING} levels deep", tok)
        if tok.kind == "PUNCT" and tok.value == "(":
            inner = self.acc_or(count, depth + 1)
            self.expect("PUNCT", "')' in the acceptance condition", ")")
            return inner
        if tok.kind == "BOOL":
            return ("const", tok.value == "t", tok)
        if tok.kind == "IDENT" and tok.value in ("Inf", "Fin"):
            self.expect("PUNCT", f"'(' after {tok.value}", "(")
            negated = self.at("PUNCT", "!")
            if negated:
                self.next()
            num = self.expect("INT", "an acceptance set number")
            if num.value >= count:
                raise self.error(f"acceptance set {num.value} is out of range "
                                 f"(Acceptance: declares {count} sets)", num)
            self.expect("PUNCT", "')'", ")")
            return (tok.value, negated, num.value, tok)
        raise self.error(f"expected Inf(...), Fin(...), t, f or '(' in the acceptance condition, "
                         f"found {_describe(tok)}", tok)

    def acceptance_sets(self, h: _Header) -> dict[int, int] | None:
        """HOA set → ltlmon set, in order of appearance; None for ``f``."""
        inf = self.inf_sets(h, h.acceptance)
        if inf is _FALSE:
            return _FALSE
        sets: dict[int, int] = {}
        for s in inf:
            sets.setdefault(s, len(sets))
        return sets

    def inf_sets(self, h: _Header, tree: tuple) -> list[int] | None:
        kind = tree[0]
        if kind == "const":
            return [] if tree[1] else _FALSE
        if kind == "Inf" and not tree[1]:
            return [tree[2]]
        if kind == "and":
            parts = [self.inf_sets(h, x) for x in tree[1]]
            if any(p is _FALSE for p in parts):
                return _FALSE
            return [s for p in parts for s in p]
        tok = tree[-1]
        what = {"Fin": "Fin", "Inf": "Inf(!...)", "or": "a disjunction"}[kind]
        named = f" (acc-name: {h.acc_name})" if h.acc_name else ""
        raise self.error(f"acceptance condition with {what} is not supported{named}: ltlmon handles "
                         f"generalised Büchi acceptance only (a conjunction of Inf(i))", tok)

    def acc_sig(self, h: _Header, sets: dict[int, int] | None) -> int:
        """Marks of an optional ``{...}``, renumbered; sets outside the condition are dropped."""
        if not self.at("PUNCT", "{"):
            return 0
        self.next()
        marks = 0
        while self.at("INT"):
            tok = self.next()
            if tok.value >= h.num_sets:
                raise self.error(f"acceptance set {tok.value} is out of range "
                                 f"(Acceptance: declares {h.num_sets} sets)", tok)
            if sets is not None and tok.value in sets:
                marks |= 1 << sets[tok.value]
        self.expect("PUNCT", "an acceptance set number or '}'", "}")
        return marks

    # -- body -----------------------------------------------------------------
    def body(self, h: _Header, tables: list[Guard], full: Guard, aliases: dict[str, Guard],
             sets: dict[int, int] | None) -> dict[int, _State]:
        states: dict[int, _State] = {}
        while True:
            tok = self.peek()
            if tok.kind == "END":
                self.next()
                return states
            if tok.kind == "HEADER" and tok.value == "State":
                self.next()
                state = self.state(h, tok, tables, full, aliases, sets)
                number = state.tok.value
                if number in states:
                    raise self.error(f"state {number} is described twice", state.tok)
                states[number] = state
            elif tok.kind == "EOF":
                raise self.error("missing --END--", tok)
            elif tok.kind == "HEADER" and tok.value == "HOA":
                raise self.error("missing --END-- (a new automaton starts here)", tok)
            else:
                raise self.error(f"expected State: or --END--, found {_describe(tok)}", tok)

    def state(self, h: _Header, tok: _Token, tables: list[Guard], full: Guard,
              aliases: dict[str, Guard], sets: dict[int, int] | None) -> _State:
        label = self.evaluate(self.label(), tables, full, aliases) if self.at("PUNCT", "[") else None
        number = self.expect("INT", "a state number after State:")
        self.check_state(h, number)
        name = self.next().value if self.at("STRING") else None
        state = _State(number, label, name, self.acc_sig(h, sets), [])
        while self.at("PUNCT", "[") or self.at("INT"):
            first = self.peek()
            if first.kind == "PUNCT" and label is not None:
                raise self.error(f"state {number.value} has a state label, so its edges must not "
                                 f"have labels", first)
            guard = self.evaluate(self.label(), tables, full, aliases) if first.kind == "PUNCT" else None
            dst = self.expect("INT", "a successor state number")
            if self.at("PUNCT", "&"):
                raise self.error("alternating automata are not supported (universal branching "
                                 f"to {dst.value}&...)", self.peek())
            self.check_state(h, dst)
            state.edges.append((guard, dst.value, self.acc_sig(h, sets), first))
        labelled = [g is not None for g, _, _, _ in state.edges]
        if any(labelled) and not all(labelled):
            odd = state.edges[labelled.index(False)][3]
            raise self.error(f"state {number.value} mixes labelled and unlabelled edges", odd)
        if label is None and state.edges and not any(labelled):
            # Implicit labels: the i-th edge is for the letter whose bits are i.
            if len(state.edges) != 1 << len(tables):
                raise self.error(f"state {number.value} has {len(state.edges)} edges with implicit "
                                 f"labels; there must be exactly one per letter, "
                                 f"2^{len(tables)} = {1 << len(tables)}", number)
            state.edges = [(_letter_guard(tables, i), d, m, t) for i, (_, d, m, t) in enumerate(state.edges)]
        elif label is not None:
            state.edges = [(label, d, m, t) for _, d, m, t in state.edges]
        return state

    # -- result ---------------------------------------------------------------
    def build(self, h: _Header, states: dict[int, _State], sets: dict[int, int] | None,
              base: Alphabet) -> Automaton:
        if h.states is not None:
            count = h.states
        else:  # infer the count from every state number mentioned
            mentioned = [q for q in states] + [d for s in states.values() for _, d, _, _ in s.edges]
            if h.start is not None:
                mentioned.append(h.start.value)
            count = max(mentioned, default=-1) + 1
        initial = h.start.value if h.start is not None else count
        total = max(count, initial + 1)  # no Start: a fresh initial state without edges
        edges: list[list[Edge]] = [[] for _ in range(total)]
        jumps = self.follows_epsilon_convention(h, states, base)
        epsilon: list[list[int]] | None = [[] for _ in range(total)] if jumps else None
        eps_table = _epsilon_guard(base)
        state_marked = edge_marked = False
        for q, state in states.items():
            state_marked |= bool(state.marks)
            for guard, dst, marks, _ in state.edges:
                edge_marked |= bool(marks)
                if epsilon is not None and guard == eps_table:
                    epsilon[q].append(dst)  # ε-transitions carry no marks in ltlmon
                    continue
                if epsilon is not None:
                    guard = guard.cofactor(len(base.atoms), False)  # drop the ε atom, required false here
                edges[q].append(Edge(dst, guard, marks | state.marks))
        # Without ε-jumps a trailing ε atom stays an ordinary atom.
        alphabet = base if jumps or len(base.atoms) == len(h.atoms) else self.alphabet(h, h.atoms)
        if edge_marked:
            state_based = False
        elif state_marked:
            state_based = True
        else:  # no marks at all: trust the header's hint
            state_based = "state-acc" in h.properties
        names = None
        if any(s.name is not None for s in states.values()):
            names = [str(q) for q in range(total)]
            for q, s in states.items():
                if s.name is not None:
                    names[q] = s.name
        num_sets = 1 if sets is _FALSE else len(sets)  # f: one set that no edge is in
        return Automaton(alphabet, edges, initial=initial, num_sets=num_sets, state_based=state_based,
                         state_names=names, name=h.name, epsilon=epsilon)

    def follows_epsilon_convention(self, h: _Header, states: dict[int, _State], base: Alphabet) -> bool:
        """Does the automaton follow ltlmon's ε-jump convention (see read_hoa_all)?"""
        if len(base.atoms) == len(h.atoms):  # no trailing ε atom
            return False
        eps_table = _epsilon_guard(base)
        found = False
        for state in states.values():
            for guard, _, marks, _ in state.edges:
                if guard == eps_table and not marks:
                    found = True
                elif guard & eps_table:
                    return False  # the atom is used some other way: keep it as an atom
        return found


def _letter_guard(atoms: list[Guard], v: int) -> Guard:
    """The guard of the single letter ``v`` (bit ``i``: atom ``i``) over ``atoms``."""
    g = TRUE
    for i, atom in enumerate(atoms):
        g &= atom if v >> i & 1 else ~atom
    return g


def _epsilon_guard(base: Alphabet) -> Guard:
    """The label of ε-jumps: the atom after ``base``'s atoms, whatever the others."""
    return base.cube([(len(base.atoms), True)])
