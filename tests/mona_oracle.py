"""MONA (through ltlf2dfa's LTLf-to-MONA encoding) as an external oracle for
finite-trace LTL (LTLf).  Test-time only: ltlmon itself never imports this.

The pipeline is ltlmon formula → :func:`to_ltlf2dfa` (text in ltlf2dfa's LTLf
syntax, atoms renamed) → ltlf2dfa's own parser and :class:`ltlf2dfa.base.MonaProgram`
(the MONA program, a WS1S formula over the trace positions) → the ``mona``
binary (``mona -w -u -q``, the flags ltlf2dfa uses) → MONA's textual DFA, parsed
here into a :class:`MonaDFA`.  ltlf2dfa's DOT/sympy conversion is not used, and
neither is :func:`ltlf2dfa.ltlf2dfa.to_dfa` (it writes ``automa.mona`` into its own
package directory and turns failures into a silent ``False``).  :func:`mona_dfa` uses
only the LTLf parser; pure-past formulas have their own pipeline, :func:`mona_ppltl_dfa`
(see "Pure-past formulas (PPLTL)" below).

How MONA's DFA relates to LTLf
------------------------------
ltlf2dfa's program declares ``var2 $ where ~ex1 p: p notin $ & p+1 in $; allpos $;``:
``$`` is the set of trace positions ``0 .. n-1`` and, with ``allpos``, MONA's
strings have exactly one letter per trace position; an atom ``a`` becomes the
second-order variable ``A`` (the positions where ``a`` is true) and each letter is
a bit vector over those variables, in the order MONA prints them after "DFA for
formula with free variables:".  LTLf position ``i`` is MONA position ``i``.

MONA's string automata always start with a *dummy* letter: the initial state
(state 0) reads one extra first symbol whose bits are all don't-care ("State 0: X
-> state 1") before the first trace letter.  So a trace ``t_0 .. t_{n-1}`` is run
as ``0 -dummy-> start -t_0-> ... -t_{n-1}->`` and accepted iff the last state is
accepting; :attr:`MonaDFA.start` is the state after the dummy letter (usually 1).
State 0 is normally never re-entered, but MONA minimises its automata with state 0
included, so state 0 can be merged with another state (``false``: one state, a
rejecting self-loop on 0; then ``start == 0``).

The empty trace is the string made of the dummy letter alone: MONA's DFAs do
answer it (``start`` accepting or not), with ``$`` empty, so every ``ex1 .. in $``
is false, every ``all1 .. in $`` true, ``0 in A`` false and ltlf2dfa's weak next
``0 = max($)`` true.  E.g. ``G a``, ``true``, ``!X true`` accept it; ``a``, ``F a``,
``X a``, ``false`` reject it.  LTLf (and :func:`ltlmon.holds_finite`) gives the
empty trace no meaning, so comparisons with ltlmon are on non-empty traces only,
and sizes are compared "up to the empty trace" (:meth:`MonaDFA.minimal_size`).

Pure-past formulas (PPLTL)
--------------------------
:func:`mona_ppltl_dfa` takes an ltlmon formula made of atoms, constants, Boolean
operators and ``Y Z O H S T`` (bounded ``Y[n] O[a..b] H[a..b]`` are already
``Y``/``Z`` chains in ltlmon's formulas) and runs it through ltlf2dfa's *PPLTL*
parser and encoding instead: :func:`to_ppltl` writes it in ltlf2dfa's PPLTL syntax
(``! & | -> <-> Y WY O H S P true false start``; ``P`` is the past release, ``WY`` the
weak yesterday).  By default ``Z`` and ``T`` are rewritten by duality (``Z a = !Y !a``,
``a T b = !(!a S !b)``) and ``xor`` as ``!(a <-> b)``; ``native=True`` writes ltlf2dfa's
own ``WY`` and ``P`` instead (the tests check that both give the same automaton).

A PPLTL formula is evaluated at the **last** position of the trace (ltlf2dfa's
encoding starts at ``max($)``: atom ``a`` is ``max($) in A``, ``Y`` steps to
``max($)-1`` and needs ``max($)>0``, ``S`` quantifies over ``0 .. max($)``), whereas
ltlmon evaluates every formula at position 0, past operators looking back from
there.  So the ltlmon formula with the same language as the PPLTL formula ``f`` is
:func:`at_last_position` ``(f) = F(f & !X true)``: "at the position that has no next
one, f" (``X`` is the strong next).  On the empty trace ``max($)`` does not exist and
MONA's answer is again an artifact; compare sizes up to the empty trace.
"""

from __future__ import annotations

import functools
import importlib.util
import itertools
import re
import shutil
import subprocess
import sys
import tempfile
import threading
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path

from ltlmon.logic import formula as fm
from ltlmon.logic.formula import Formula
from ltlmon.logic.parser import as_formula

#: the flags ltlf2dfa runs MONA with: whole automaton, unrestricted (conventional
#: accept/reject states, no don't-care states), quiet
MONA_FLAGS = ("-w", "-u", "-q")
#: seconds a MONA run may take by default
DEFAULT_TIMEOUT = 30.0
#: prefix of the safe atom names given to ltlf2dfa (ap0, ap1, ...; MONA's AP0, AP1, ...)
ATOM_PREFIX = "ap"
#: most MONA variables :meth:`MonaDFA.minimal_size` enumerates letters for (2**k letters)
MAX_MINIMISE_ATOMS = 16


class MonaError(RuntimeError):
    """MONA (or ltlf2dfa's translation) failed, or printed something this module
    cannot read; the message holds MONA's output."""


class MonaTimeout(MonaError):
    """MONA ran longer than the timeout it was given (and was killed)."""


def mona_available() -> bool:
    """Whether the ``mona`` binary is on PATH and ltlf2dfa is importable."""
    return shutil.which("mona") is not None and importlib.util.find_spec("ltlf2dfa") is not None


# -- ltlmon formula -> ltlf2dfa text ----------------------------------------------------

def atom_renaming(f: Formula | str) -> dict[str, str]:
    """ltlmon atom name → the safe ltlf2dfa name :func:`to_ltlf2dfa` gives it:
    ``ap0, ap1, ...`` by order of first appearance (:meth:`Formula.atoms`).

    Renaming is needed: ltlf2dfa's atoms must match ``[a-z][a-z0-9_]*``, and its lexer
    reads ``true``/``false``/``last`` case-insensitively with priority over atom names,
    so ``last``, ``trueval``, ``falsey``, ``lastly`` do not parse as atoms."""
    return {name: f"{ATOM_PREFIX}{i}" for i, name in enumerate(as_formula(f).atoms())}


def to_ltlf2dfa(f: Formula | str, renaming: Mapping[str, str] | None = None) -> str:
    """``f`` in ltlf2dfa's LTLf syntax, atoms renamed by ``renaming`` (default
    :func:`atom_renaming`), every operator application parenthesised.

    ltlf2dfa has ``! & | -> <-> X WX F G U R true false last``; ltlmon's ``X`` is the
    strong next, as is ltlf2dfa's ``X``.  The rest is rewritten, with identities that
    hold on finite traces under the quantifier semantics of
    :func:`ltlmon.holds_finite`:  ``a xor b = !(a <-> b)``, ``a W b = (a U b) | G a``,
    ``a M b = b U (a & b)``.  The last two repeat a subformula, so the text can grow
    exponentially in nested ``W``/``M`` (fine for an oracle on small formulas).
    Written iteratively: formulas nested thousands deep are fine here (but see
    :func:`mona_program` for ltlf2dfa's recursive side)."""
    f = as_formula(f)
    names = atom_renaming(f) if renaming is None else renaming
    text: dict[Formula, str] = {}
    for node in f.subformulas():  # post-order, iterative
        op = node.op
        kids = [text[k] for k in node.children]
        if op == fm.TRUE_OP:
            s = "true"
        elif op == fm.FALSE_OP:
            s = "false"
        elif op == fm.AP:
            s = names[node.name]
        elif op == fm.NOT:
            s = f"!({kids[0]})"
        elif op == fm.AND:
            s = "(" + " & ".join(kids) + ")"
        elif op == fm.OR:
            s = "(" + " | ".join(kids) + ")"
        elif op == fm.IMPLIES:
            s = f"({kids[0]} -> {kids[1]})"
        elif op == fm.EQUIV:
            s = f"({kids[0]} <-> {kids[1]})"
        elif op == fm.XOR:
            s = f"!({kids[0]} <-> {kids[1]})"
        elif op == fm.X_OP:
            s = f"X({kids[0]})"
        elif op == fm.F_OP:
            s = f"F({kids[0]})"
        elif op == fm.G_OP:
            s = f"G({kids[0]})"
        elif op == fm.U_OP:
            s = f"({kids[0]} U {kids[1]})"
        elif op == fm.R_OP:
            s = f"({kids[0]} R {kids[1]})"
        elif op == fm.W_OP:
            s = f"(({kids[0]} U {kids[1]}) | G({kids[0]}))"
        elif op == fm.M_OP:
            s = f"({kids[1]} U ({kids[0]} & {kids[1]}))"
        else:  # pragma: no cover - every ltlmon operator is handled above
            raise ValueError(f"unknown operator {op!r}")
        text[node] = s
    return text[f]


def _with_deep_stack(fn, *args):
    """``fn(*args)`` in a thread with a 512 MiB stack and a high recursion limit:
    ltlf2dfa's lark transformer, ``__str__`` and ``to_mona`` recurse a few frames per
    formula level."""
    result: list = []
    error: list[BaseException] = []

    def target() -> None:
        try:
            result.append(fn(*args))
        except BaseException as e:  # noqa: BLE001 - re-raised in the caller's thread
            error.append(e)

    old_limit = sys.getrecursionlimit()
    old_stack = threading.stack_size()
    try:
        sys.setrecursionlimit(max(old_limit, 200_000))
        threading.stack_size(512 * 1024 * 1024)
        worker = threading.Thread(target=target, name="ltlf2dfa")
        worker.start()
    finally:
        threading.stack_size(old_stack)
    worker.join()
    sys.setrecursionlimit(old_limit)
    if error:
        raise error[0]
    return result[0]


@functools.lru_cache(maxsize=1)
def _ltlf_parser():
    from ltlf2dfa.parser.ltlf import LTLfParser  # LTLf only: never the PPLTL parser
    return LTLfParser()


#: the longest first-line comment kept: ltlf2dfa starts its program with ``#<formula>;``
#: and MONA's lexer fails ("token too large, exceeds YYLMAX") on a line of 8191 or more
#: characters, even in a comment
MAX_COMMENT = 200


def _program_from_text(text: str, parser=None) -> str:
    from ltlf2dfa.base import MonaProgram
    program = MonaProgram((parser or _ltlf_parser())(text)).mona_program()
    first, newline, rest = program.partition("\n")
    if first.startswith("#") and len(first) > MAX_COMMENT:
        program = first[:MAX_COMMENT] + " ..." + newline + rest
    return program


def mona_program(f: Formula | str) -> tuple[str, dict[str, str]]:
    """The MONA program ltlf2dfa writes for ``f`` (parsed from :func:`to_ltlf2dfa`'s
    text by ltlf2dfa's LTLf parser), and the renaming MONA variable → ltlmon atom."""
    f = as_formula(f)
    renaming = atom_renaming(f)
    try:
        program = _with_deep_stack(_program_from_text, to_ltlf2dfa(f, renaming))
    except Exception as e:
        raise MonaError(f"ltlf2dfa could not translate {f}: {type(e).__name__}: {e}") from e
    return program, {safe.upper(): name for name, safe in renaming.items()}


def run_mona(program: str, timeout: float = DEFAULT_TIMEOUT) -> str:
    """MONA's standard output for a MONA program, run as ``mona -w -u -q`` in a
    temporary directory.  :class:`MonaTimeout` after ``timeout`` seconds (MONA is
    killed), :class:`MonaError` on a non-zero exit status."""
    mona = shutil.which("mona")
    if mona is None:
        raise MonaError("the mona binary is not on PATH (Debian: apt-get install mona)")
    with tempfile.TemporaryDirectory(prefix="ltlmon-mona-") as tmp:
        path = Path(tmp) / "formula.mona"
        path.write_text(program, encoding="utf-8")
        try:
            done = subprocess.run([mona, *MONA_FLAGS, str(path)], capture_output=True, text=True,
                                  timeout=timeout, cwd=tmp)
        except subprocess.TimeoutExpired as e:
            raise MonaTimeout(f"MONA ran past its {timeout} s timeout") from e
    if done.returncode != 0:
        raise MonaError(f"MONA exited with status {done.returncode}:\n{done.stdout}{done.stderr}")
    return done.stdout


# -- MONA's textual DFA ---------------------------------------------------------------

_FREE = re.compile(r"^DFA for formula with free variables:(.*)$", re.M)
_INITIAL = re.compile(r"^Initial state: (\d+)\s*$", re.M)
_ACCEPTING = re.compile(r"^Accepting states:(.*)$", re.M)
_COUNT = re.compile(r"^Automaton has (\d+) states? and", re.M)
_TRANSITION = re.compile(r"^State (\d+): ([01X]*) -> state (\d+)\s*$")


@dataclass(frozen=True)
class MonaDFA:
    """MONA's DFA for an LTLf formula, as MONA printed it.

    ``variables`` are MONA's free variables and ``atoms`` the ltlmon atoms they stand
    for, in the same order: the bit ``i`` of a transition label is ``atoms[i]``, ``X``
    is don't-care.  ``initial`` is MONA's initial state (always 0), which reads the
    dummy letter and goes to ``start``; see the module docstring.  An atom of the
    formula that MONA does not list (none seen so far) does not matter to the DFA."""

    formula: Formula
    atoms: tuple[str, ...]
    variables: tuple[str, ...]
    num_states: int                       # as MONA reports it, state 0 included
    initial: int
    accepting: frozenset[int]
    transitions: Mapping[int, tuple[tuple[str, int], ...]]
    start: int
    output: str = field(repr=False)       # MONA's raw output

    # -- running traces --
    def step(self, state: int, letter: Iterable[str] | Mapping[str, bool]) -> int:
        """The successor of ``state`` on ``letter`` (the set of true atoms, or a
        mapping atom → bool); atoms outside :attr:`atoms` are ignored."""
        true = _letter_set(letter)
        return self._step_bits(state, tuple(a in true for a in self.atoms))

    def _step_bits(self, state: int, bits: tuple[bool, ...]) -> int:
        for label, target in self.transitions[state]:
            if all(c == "X" or (c == "1") == b for c, b in zip(label, bits)):
                return target
        raise MonaError(f"MONA's state {state} has no transition for {bits}")  # pragma: no cover

    def run(self, trace: Sequence[Iterable[str] | Mapping[str, bool]]) -> int:
        """The state after the dummy letter and ``trace``."""
        state = self.start
        for letter in trace:
            state = self.step(state, letter)
        return state

    def accepts(self, trace: Sequence[Iterable[str] | Mapping[str, bool]]) -> bool:
        """Whether MONA's DFA accepts ``trace`` (a list of letters, each the set of
        true atoms).  Agrees with :func:`ltlmon.holds_finite` on non-empty traces; the
        empty trace gets MONA's answer (``start`` accepting?), which LTLf leaves
        undefined."""
        return self.run(trace) in self.accepting

    @property
    def accepts_empty(self) -> bool:
        """MONA's answer for the empty trace (an artifact of the encoding)."""
        return self.start in self.accepting

    # -- states --
    def _successors(self, state: int) -> set[int]:
        return {target for _, target in self.transitions[state]}

    def reachable_states(self) -> frozenset[int]:
        """The states some trace (the empty one included) ends in: ``start`` and all
        reachable from it.  State 0 is among them only when MONA merged it with one."""
        return self._closure({self.start})

    def nonempty_reachable_states(self) -> frozenset[int]:
        """The states some non-empty trace ends in."""
        return self._closure(self._successors(self.start))

    @property
    def num_states_nonempty_reachable(self) -> int:
        """How many states non-empty traces reach (``start`` counts only if re-entered)."""
        return len(self.nonempty_reachable_states())

    def _closure(self, seeds: set[int]) -> frozenset[int]:
        seen, todo = set(seeds), list(seeds)
        while todo:
            for t in self._successors(todo.pop()):
                if t not in seen:
                    seen.add(t)
                    todo.append(t)
        return frozenset(seen)

    # -- sizes --
    def minimal_size(self, empty: bool | None = None) -> int:
        """States of the minimal complete DFA (a rejecting sink counts) over traces,
        one letter per position, with no dummy letter, for the language
        ``{t non-empty : accepts(t)}``, plus the empty trace when ``empty`` is True,
        or when ``empty`` is None and MONA accepts it (MONA's own language).

        Built with a fresh initial state that moves like ``start`` and accepts iff
        ``empty``, over the states that non-empty traces reach, minimised by
        partition refinement over all ``2**len(atoms)`` letters."""
        if len(self.variables) > MAX_MINIMISE_ATOMS:
            raise ValueError(f"{len(self.variables)} variables: too many letters to enumerate")
        if empty is None:
            empty = self.accepts_empty
        letters = list(itertools.product((False, True), repeat=len(self.variables)))
        fresh = -1
        states = [fresh, *sorted(self.nonempty_reachable_states())]

        def succ(q: int, bits) -> int:
            return self._step_bits(self.start if q == fresh else q, bits)

        table = {q: tuple(succ(q, bits) for bits in letters) for q in states}
        accept = {q: (empty if q == fresh else q in self.accepting) for q in states}
        block = {q: int(accept[q]) for q in states}
        count = len(set(block.values()))
        while True:
            signature = {q: (block[q], tuple(block[t] for t in table[q])) for q in states}
            numbering: dict = {}
            block = {q: numbering.setdefault(signature[q], len(numbering)) for q in states}
            if len(numbering) == count:
                return count
            count = len(numbering)

    def minimal_size_ignoring_empty_trace(self) -> int:
        """The size of the minimal complete DFA of the LTLf language (non-empty
        traces only) when the empty trace may be accepted or rejected at will:
        ``min(minimal_size(empty=False), minimal_size(empty=True))``.

        Two DFAs that agree on every non-empty trace are "equal up to the empty-trace
        state": only their initial state's acceptance can differ, and that only
        matters for the empty trace if the initial state is never re-entered.  For a
        non-empty ``u`` the residual ``u⁻¹L`` does not depend on whether ``ε ∈ L``, so
        the two minimal DFAs share the states reached by non-empty traces and differ
        only in whether the initial state is one of those (then this count) or an
        extra one (count + 1).  This is the number to compare with any LTLf DFA
        (ltlmon's included) whatever it does with the empty trace; MONA's own
        :attr:`num_states` is ``minimal_size()`` plus its dummy state 0 (unless MONA
        merged state 0 with another, e.g. a rejecting sink)."""
        return min(self.minimal_size(empty=False), self.minimal_size(empty=True))


def _letter_set(letter: Iterable[str] | Mapping[str, bool]) -> frozenset[str]:
    if isinstance(letter, Mapping):
        return frozenset(name for name, value in letter.items() if value)
    if isinstance(letter, str):
        raise TypeError(f"a letter is a set of atom names, not the string {letter!r}")
    return frozenset(letter)


def parse_mona_output(output: str, formula: Formula, variable_atoms: Mapping[str, str]) -> MonaDFA:
    """A :class:`MonaDFA` from MONA's ``-w`` output; ``variable_atoms`` maps MONA's
    variable names to ltlmon atom names."""
    def need(pattern: re.Pattern, what: str) -> re.Match:
        match = pattern.search(output)
        if match is None:
            raise MonaError(f"no {what} in MONA's output:\n{output}")
        return match

    variables = tuple(need(_FREE, "free-variable line").group(1).split())
    unknown = [v for v in variables if v not in variable_atoms]
    if unknown:
        raise MonaError(f"MONA's free variables {unknown} are not atoms of {formula}")
    initial = int(need(_INITIAL, "initial state").group(1))
    accepting = frozenset(int(s) for s in need(_ACCEPTING, "accepting states").group(1).split())
    num_states = int(need(_COUNT, "state count").group(1))
    lines = output.splitlines()
    try:
        first = lines.index("Transitions:") + 1
    except ValueError:
        raise MonaError(f"no transitions in MONA's output:\n{output}") from None
    transitions: dict[int, list[tuple[str, int]]] = {}
    for line in lines[first:]:
        match = _TRANSITION.match(line)
        if match is None:
            break
        label = match.group(2)
        if len(label) != len(variables):
            raise MonaError(f"transition label {label!r} does not have one bit per variable {variables}")
        transitions.setdefault(int(match.group(1)), []).append((label, int(match.group(3))))
    if sorted(transitions) != list(range(num_states)):
        raise MonaError(f"MONA reported {num_states} states but listed transitions for {sorted(transitions)}")
    if initial != 0 or len({target for _, target in transitions[initial]}) != 1:
        raise MonaError(f"MONA's initial state {initial} does not read a dummy letter:\n{output}")
    start = transitions[initial][0][1]
    return MonaDFA(formula=formula, atoms=tuple(variable_atoms[v] for v in variables), variables=variables,
                   num_states=num_states, initial=initial, accepting=accepting,
                   transitions={q: tuple(ts) for q, ts in transitions.items()}, start=start, output=output)


def mona_dfa(f: Formula | str, timeout: float = DEFAULT_TIMEOUT) -> MonaDFA:
    """MONA's minimal DFA for the LTLf formula ``f`` (an ltlmon formula or text),
    through ltlf2dfa's MONA encoding.  :class:`MonaTimeout` if MONA runs longer than
    ``timeout`` seconds, :class:`MonaError` if ltlf2dfa or MONA fails."""
    f = as_formula(f)
    program, variable_atoms = mona_program(f)
    return parse_mona_output(run_mona(program, timeout), f, variable_atoms)


# -- pure-past formulas (PPLTL) ---------------------------------------------------------

#: the operators :func:`to_ppltl` accepts (besides atoms and constants)
PPLTL_OPS = frozenset({fm.NOT, fm.AND, fm.OR, fm.IMPLIES, fm.EQUIV, fm.XOR,
                       fm.Y_OP, fm.Z_OP, fm.O_OP, fm.H_OP, fm.S_OP, fm.T_OP})


def is_pure_past(f: Formula | str) -> bool:
    """Whether ``f`` has no future operator (atoms, constants, Boolean and past ones)."""
    return all(n.op in PPLTL_OPS or not n.children for n in as_formula(f).subformulas())


def at_last_position(f: Formula | str) -> Formula:
    """``F(f & !X true)``: the ltlmon (LTLf) formula that says what the PPLTL formula
    ``f`` says, "f holds at the last position of the trace" (see the module)."""
    return fm.F(fm.And(as_formula(f), fm.Not(fm.X(fm.TRUE))))


def to_ppltl(f: Formula | str, renaming: Mapping[str, str] | None = None, native: bool = False) -> str:
    """The pure-past ``f`` in ltlf2dfa's PPLTL syntax, atoms renamed by ``renaming``
    (default :func:`atom_renaming`), every operator application and operand
    parenthesised (ltlf2dfa's PPLTL grammar puts ``S`` below ``P`` and binds ``S``'s
    right operand as a unary formula: parentheses make all of that moot).

    ``native=False`` (default): ``Z a`` as ``!Y !a`` and ``a T b`` as ``!(!a S !b)``;
    ``native=True``: ltlf2dfa's ``WY a`` and ``a P b``.  ``a xor b`` is ``!(a <-> b)``.
    ValueError for a formula with a future operator.  Iterative, like :func:`to_ltlf2dfa`."""
    f = as_formula(f)
    names = atom_renaming(f) if renaming is None else renaming
    text: dict[Formula, str] = {}
    for node in f.subformulas():  # post-order
        op = node.op
        k = [text[c] for c in node.children]
        if op == fm.TRUE_OP:
            s = "true"
        elif op == fm.FALSE_OP:
            s = "false"
        elif op == fm.AP:
            s = names[node.name]
        elif op == fm.NOT:
            s = f"!({k[0]})"
        elif op == fm.AND:
            s = "(" + " & ".join(f"({x})" for x in k) + ")"
        elif op == fm.OR:
            s = "(" + " | ".join(f"({x})" for x in k) + ")"
        elif op == fm.IMPLIES:
            s = f"(({k[0]}) -> ({k[1]}))"
        elif op == fm.EQUIV:
            s = f"(({k[0]}) <-> ({k[1]}))"
        elif op == fm.XOR:
            s = f"!(({k[0]}) <-> ({k[1]}))"
        elif op == fm.Y_OP:
            s = f"Y({k[0]})"
        elif op == fm.Z_OP:
            s = f"WY({k[0]})" if native else f"!(Y(!({k[0]})))"
        elif op == fm.O_OP:
            s = f"O({k[0]})"
        elif op == fm.H_OP:
            s = f"H({k[0]})"
        elif op == fm.S_OP:
            s = f"(({k[0]}) S ({k[1]}))"
        elif op == fm.T_OP:
            s = f"(({k[0]}) P ({k[1]}))" if native else f"!((!({k[0]})) S (!({k[1]})))"
        else:
            raise ValueError(f"not a pure-past formula: {op!r} in {f}")
        text[node] = s
    return text[f]


@functools.lru_cache(maxsize=1)
def _ppltl_parser():
    from ltlf2dfa.parser.ppltl import PPLTLParser
    return PPLTLParser()


def mona_ppltl_program(f: Formula | str, native: bool = False) -> tuple[str, dict[str, str]]:
    """The MONA program ltlf2dfa writes for the pure-past ``f`` (parsed from
    :func:`to_ppltl`'s text by ltlf2dfa's PPLTL parser), and the renaming MONA
    variable → ltlmon atom."""
    f = as_formula(f)
    renaming = atom_renaming(f)
    text = to_ppltl(f, renaming, native)
    try:
        program = _with_deep_stack(_program_from_text, text, _ppltl_parser())
    except Exception as e:
        raise MonaError(f"ltlf2dfa could not translate {f}: {type(e).__name__}: {e}") from e
    return program, {safe.upper(): name for name, safe in renaming.items()}


def mona_ppltl_dfa(f: Formula | str, timeout: float = DEFAULT_TIMEOUT, native: bool = False) -> MonaDFA:
    """MONA's minimal DFA for the pure-past formula ``f`` read as PPLTL: it accepts
    the traces at whose *last* position ``f`` holds, the language of
    :func:`at_last_position` ``(f)`` in ltlmon (the DFA's :attr:`MonaDFA.formula` is
    ``f`` itself).  Errors as :func:`mona_dfa`; ValueError for a future operator."""
    f = as_formula(f)
    program, variable_atoms = mona_ppltl_program(f, native)
    return parse_mona_output(run_mona(program, timeout), f, variable_atoms)
