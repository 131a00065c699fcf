"""The ``ltlmon`` command line (also ``python -m ltlmon``).

Subcommands: ``compile``, ``check``, ``draw``, ``info``, ``decompose``.
Errors go to stderr as one line (a formula error adds its caret snippet)
with exit code 2; ``check`` exits with 1 when a rule is violated, so it can
gate CI.
"""

from __future__ import annotations

import argparse
import json
import sys
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Sequence, TypeVar

from . import __version__
from .algorithms.decompose import reach_avoid
from .algorithms.hierarchy import classify
from .algorithms.monitor import monitor_automaton
from .algorithms.translate import TYPES, translate
from .automata.explore import DEFAULT_STATE_BUDGET, state_budget
from .errors import LTLError, LTLSyntaxError, TranslationError
from .io import render, to_dot, to_json
from .io.textfile import MAX_FILE, read_lines, read_raw_lines
from .logic.formula import Formula
from .logic.parser import parse
from .runtime.costs import CostModel
from .runtime.spec import load_spec
from .runtime.trace import TraceReport, check_trace

T = TypeVar("T")

FORMATS = ("hoa", "dot", "json", "svg", "png")
STATE_NAMES = """\
State names: each state is named by the formula it still has to satisfy.
In a Büchi automaton (--type buchi or tba) made from a generalised one, the
name ends in a level [k]: how many of the generalised automaton's acceptance
sets the run has visited, in order, since it last accepted.  In a
state-based one (buchi) the top level of a component is the accepting copy
of the state ([1] with one set to count, [0] where every edge is accepting
anyway), so one formula may name two states.  See docs/automata.md."""


class CLIError(LTLError):
    """A usage problem found after argument parsing."""


@dataclass
class Item:
    """One formula to work on, with where it came from (for messages and names)."""

    formula: Formula
    label: str
    where: str | None = None  # "file:line" or "file:line: rule 'name'", for translation errors
    rule: str | None = None  # "spec/rule" for a spec's rule


def _translating(item: Item, build: Callable[[], T]) -> T:
    """``build()``, with a translation error prefixed by where the item's formula came from."""
    try:
        return build()
    except TranslationError as err:
        where = item.where if item.where is not None else f"formula {item.label!r}"
        raise type(err)(f"{where}: cannot translate the formula: {err}") from None


def plural(count: int, word: str) -> str:
    """``1 state``, ``2 states``."""
    return f"{count} {word}{'' if count == 1 else 's'}"


# -- inputs --------------------------------------------------------------------
def _parse_at(text: str, where: str) -> Formula:
    try:
        return parse(text)
    except LTLSyntaxError as err:
        raise CLIError(f"{where}: column {err.column}: {err.message}\n{err.snippet}") from None


def _items(args: argparse.Namespace) -> list[Item]:
    """Formulas from the positional argument (formula or spec), -f and -F."""
    items: list[Item] = []
    if args.input is not None:
        if args.input.endswith(".toml"):
            spec = load_spec(args.input)
            parsed: dict[str, Formula] = {}  # each distinct formula text once
            for r in spec.rules:
                if r.formula not in parsed:
                    parsed[r.formula] = parse(r.formula)
                label = f"{spec.name}/{r.name}"
                items.append(Item(parsed[r.formula], label, r.origin, label))
        else:
            items.append(Item(_parse_at(args.input, "formula"), args.input))
    for text in args.formula or ():
        items.append(Item(_parse_at(text, "formula"), text))
    for path in args.file or ():
        name = "<stdin>" if path == "-" else path
        for number, line in read_lines(path, limit=MAX_FILE):
            text = line.strip()
            if text and not text.startswith("#"):
                items.append(Item(_parse_at(text, f"{name}:{number}"), text, f"{name}:{number}"))
    if not items:
        raise CLIError("no formula given: pass FORMULA, a SPEC.toml, -f FORMULA or -F FILE")
    return items


def _add_inputs(p: argparse.ArgumentParser) -> None:
    p.add_argument("input", nargs="?", help="an LTL formula, or a spec file ending in .toml")
    p.add_argument("-f", "--formula", action="append", metavar="FORMULA", help="a formula (repeatable)")
    p.add_argument("-F", "--file", action="append", metavar="FILE",
                   help="a file with one formula per line ('-' for stdin; # starts a comment)")
    _add_budget(p)


def _add_budget(p: argparse.ArgumentParser) -> None:
    p.add_argument("--max-states", type=_budget_arg, default=DEFAULT_STATE_BUDGET, metavar="N",
                   help=f"the most states one construction may build (default {DEFAULT_STATE_BUDGET}; "
                        "0: no budget)")


def _budget_arg(text: str) -> int | None:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"not a number of states: {text!r}") from None
    if value < 0:
        raise argparse.ArgumentTypeError(f"a state budget is 0 (none) or positive, not {value}")
    return value or None


# -- building --------------------------------------------------------------------
def _build(item: Item, kind: str, jumps: str):
    return _translating(item, lambda: translate(item.formula, kind, jumps=jumps))


def _emit(data: str | bytes, out: str | None) -> None:
    if out is None or out == "-":
        if isinstance(data, bytes):
            sys.stdout.buffer.write(data)
            sys.stdout.buffer.flush()
        else:
            sys.stdout.write(data)
        return
    try:
        if isinstance(data, bytes):
            Path(out).write_bytes(data)
        else:
            Path(out).write_text(data, encoding="utf-8")
    except OSError as err:
        raise CLIError(f"cannot write {out}: {err.strerror}") from None


def _export(automata: list, fmt: str) -> str | bytes:
    if fmt in ("svg", "png"):
        if len(automata) != 1:
            raise CLIError(f"{fmt} output holds one automaton; got {len(automata)} (use --format hoa, dot or json)")
        return render(to_dot(automata[0]), fmt)
    if fmt in ("hoa", "dot"):
        return "".join(a.to_str(fmt) for a in automata)
    docs = [json.loads(to_json(a)) for a in automata]
    return json.dumps(docs[0] if len(docs) == 1 else docs, indent=2, ensure_ascii=False) + "\n"


def cmd_compile(args: argparse.Namespace) -> int:
    fmt = args.format or _format_from_name(args.output) or "hoa"
    built: dict[Formula, object] = {}  # a spec's rules often share formulas: translate each once
    automata = []
    for item in _items(args):
        if item.formula not in built:
            built[item.formula] = _build(item, args.type, args.jumps)
        automata.append(built[item.formula])
    _emit(_export(automata, fmt), args.output)
    return 0


def _format_from_name(path: str | None) -> str | None:
    if path is None:
        return None
    suffix = Path(path).suffix.lstrip(".").lower()
    return suffix if suffix in FORMATS else None


def cmd_draw(args: argparse.Namespace) -> int:
    fmt = args.format or _format_from_name(args.output) or "svg"
    if fmt not in ("svg", "png", "dot"):
        raise CLIError(f"draw writes svg, png or dot, not {fmt}")
    items = _items(args)
    if len(items) != 1:
        raise CLIError(f"draw takes one formula; got {len(items)}")
    aut = _build(items[0], args.type, args.jumps)
    if fmt == "png" and args.output in (None, "-") and sys.stdout.isatty():
        raise CLIError("refusing to write PNG to a terminal; use -o FILE.png")
    _emit(_export([aut], fmt), args.output)
    return 0


# -- check -------------------------------------------------------------------------
def cmd_check(args: argparse.Namespace) -> int:
    spec = load_spec(args.spec)
    # letters may name the spec's atoms (declared propositions included) and nothing else
    model = CostModel(spec.rules, missing_as_false=args.missing_as_false, propositions=spec.atoms)
    source = "<stdin>" if args.trace == "-" else args.trace

    def show(step, result):
        shown = " ".join(f"{n}={v}" for n, v in result.verdicts.items())
        print(f"step {step}: cost {result.total:g}  {shown}")

    lines = read_raw_lines(args.trace, "the trace")
    report = check_trace(model, lines, source, show if args.verbose else None)
    _print_report(report)
    return 1 if report.violated else 0


def _print_report(report: TraceReport) -> None:
    width = max(len("rule"), *(len(r.rule.name) for r in report.rules))
    print(f"{'rule':{width}}  {'violations':>10}  {'first':>7}  {'last':>7}  {'cost':>9}  verdict")
    restarted = at_end = False
    for r in report.rules:
        first = "-" if r.first is None else str(r.first)
        last = "-" if r.last is None else str(r.last)
        if r.charged_at_end:
            first, last, at_end = (first if r.first else "end"), "end", True
        mark = ""
        if r.restarted:
            mark, restarted = f" (since the restart after step {r.last})", True
        print(f"{r.rule.name:{width}}  {r.violations:10d}  {first:>7}  {last:>7}  {r.cost:9.3f}  "
              f"{r.verdict}{mark}")
    violated = report.violated
    print(f"{plural(report.steps, 'step')}, total cost {report.total_cost:g}; "
          + (f"violated: {', '.join(violated)}" if violated else "no rule violated"))
    if restarted:
        print('A rule with on_violation = "reset" restarts after each violation, so it can be violated '
              "again: 'violations' counts them all, 'verdict' judges the steps since the last restart.")
    if at_end:
        print('"end": the finite trace violates the rule (at_end = "charge", finite-trace semantics) '
              "and nothing was charged for it before.")


# -- info, decompose -----------------------------------------------------------------
def cmd_info(args: argparse.Namespace) -> int:
    described: dict[Formula, str] = {}  # each distinct formula is translated once
    for item in _items(args):
        if item.formula not in described:
            described[item.formula] = _translating(item, lambda: _describe(item.formula))
        if item.rule is not None:
            print(f"rule:         {item.rule}")
        print(described[item.formula])
    return 0


def _describe(f: Formula) -> str:
    """``info``'s lines for one formula, and an empty line."""
    c = classify(f)
    bound = "" if c.exact else " (upper bound: recurrence/persistence not proved)"
    lines = [f"formula:      {f}", f"atoms:        {', '.join(f.atoms()) or '(none)'}",
             f"size:         {f.size}", f"class:        {c.name} [{c.letter}]{bound}"]
    for kind in ("buchi", "tba", "tgba", "ldba"):
        a = translate(f, kind)
        det = "deterministic" if a.is_deterministic() else "nondeterministic"
        lines.append(f"{kind + ':':13} {plural(a.num_states(), 'state')}, {plural(a.num_edges(), 'edge')}, "
                     f"{det}, {a.acceptance_name}")
    m = monitor_automaton(f)
    kinds = ', '.join(sorted({str(v) for v in m.verdicts}))
    lines.append(f"{'monitor:':13} {plural(m.num_states(), 'state')} ({kinds})")
    d = translate(f, "dfa")
    lines.append(f"{'dfa:':13} {plural(d.num_states(), 'state')}, {sum(d.accepting)} accepting "
                 "(finite traces, LTLf)")
    return "\n".join(lines) + "\n"


def cmd_decompose(args: argparse.Namespace) -> int:
    items = _items(args)
    for item in items:
        sequences = _translating(
            item, lambda: reach_avoid(item.formula, state=args.state, max_sequences=args.max))
        print(f"{item.formula}: {plural(len(sequences), 'reach-avoid sequence')}")
        for i, seq in enumerate(sequences, 1):
            print(f"sequence {i}:")
            for line in seq.describe():
                print("  " + line)
    return 0


# -- main --------------------------------------------------------------------------
def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="ltlmon", description="LTL formulas to automata and monitors.")
    parser.add_argument("--version", action="version", version=f"ltlmon {__version__}")
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")

    p = sub.add_parser("compile", help="translate formulas to automata or monitors",
                       description="Translate formulas to automata (HOA by default).", epilog=STATE_NAMES,
                       formatter_class=argparse.RawDescriptionHelpFormatter)
    _add_inputs(p)
    p.add_argument("--type", choices=TYPES, default="buchi", help="automaton type (default buchi)")
    p.add_argument("--jumps", choices=("letter", "epsilon"), default="letter", help="LDBA jump style")
    p.add_argument("--format", choices=FORMATS, help="output format (default from -o's suffix, else hoa)")
    p.add_argument("-o", "--output", metavar="OUT", help="output file (default stdout)")
    p.set_defaults(run=cmd_compile)

    p = sub.add_parser("check", help="run a spec's monitors over a trace",
                       description="Run a spec's monitors over a JSON-lines trace (one list of true atoms "
                                   "or one object atom -> bool per line), read one line at a time. An atom "
                                   "the spec does not know is an error. Prints each rule's violations, the "
                                   "steps of the first and last, its cost and its verdict after the last "
                                   "step; rules with at_end = \"charge\" are judged on the whole finite "
                                   "trace at its end. Exit code 1 if a rule is violated, 2 on bad input.")
    p.add_argument("spec", help="spec file (.toml)")
    p.add_argument("trace", help="trace file (.jsonl), '-' for stdin")
    p.add_argument("-v", "--verbose", action="store_true", help="print the verdicts after every step")
    p.add_argument("--missing-as-false", action="store_true",
                   help="atoms missing from an object line are false instead of an error")
    _add_budget(p)
    p.set_defaults(run=cmd_check)

    p = sub.add_parser("draw", help="draw an automaton (svg, png or dot)",
                       description="Draw the automaton of one formula with Graphviz.", epilog=STATE_NAMES,
                       formatter_class=argparse.RawDescriptionHelpFormatter)
    _add_inputs(p)
    p.add_argument("--type", choices=TYPES, default="buchi")
    p.add_argument("--jumps", choices=("letter", "epsilon"), default="letter")
    p.add_argument("--format", choices=("svg", "png", "dot"))
    p.add_argument("-o", "--output", metavar="OUT", help="output file (default stdout)")
    p.set_defaults(run=cmd_draw)

    p = sub.add_parser("info", help="atoms, class and sizes of formulas",
                       description="For each formula (or each rule of a spec, named): its atoms, size, "
                                   "Manna-Pnueli class, and the states, edges, determinism and acceptance "
                                   "of its buchi, tba, tgba and ldba automata, of its LTL3 monitor and "
                                   "of its finite-trace (LTLf) DFA.")
    _add_inputs(p)
    p.set_defaults(run=cmd_info)

    p = sub.add_parser("decompose", help="reach-avoid sequences of a formula's LDBA",
                       description="List the reach-avoid sequences of each formula's limit-deterministic "
                                   "Büchi automaton (as DeepLTL uses them): which propositions to reach, in "
                                   "order, while avoiding others, ending in a loop that is repeated forever.")
    _add_inputs(p)
    p.add_argument("--state", type=int, default=None, help="start state (default initial)")
    p.add_argument("--max", type=int, default=10, help="at most this many sequences (default 10)")
    p.set_defaults(run=cmd_decompose)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the ``ltlmon`` command."""
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        with state_budget(args.max_states):
            return args.run(args)
    except LTLError as err:
        print(f"ltlmon: error: {err}", file=sys.stderr)
        return 2
    except BrokenPipeError:  # e.g. `ltlmon compile ... | head`
        return 0
    except KeyboardInterrupt:
        return 130


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
