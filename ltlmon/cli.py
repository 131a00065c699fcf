"""The ``ltlmon`` command line (also ``python -m ltlmon``).

Subcommands: ``compile``, ``check``, ``draw``, ``info``, ``decompose``.
Errors go to stderr with exit code 2; ``check`` exits with 1 when a rule is
violated, so it can gate CI.
"""

from __future__ import annotations

import argparse
import json
import sys
from dataclasses import dataclass
from pathlib import Path
from typing import Sequence

from . import __version__
from .algorithms.decompose import reach_avoid
from .algorithms.hierarchy import classify
from .algorithms.monitor import monitor_automaton
from .algorithms.translate import TYPES, translate
from .errors import LetterError, LTLError, LTLSyntaxError
from .io import render, to_dot, to_json
from .logic.formula import Formula
from .logic.parser import parse
from .runtime.costs import CostModel
from .runtime.spec import load_spec

FORMATS = ("hoa", "dot", "json", "svg", "png")


class CLIError(LTLError):
    """A usage problem found after argument parsing."""


@dataclass
class Item:
    """One formula to work on, with where it came from (for messages and names)."""

    formula: Formula
    label: str


# -- inputs --------------------------------------------------------------------
def _read_lines(path: str) -> tuple[str, list[str]]:
    if path == "-":
        return "<stdin>", sys.stdin.read().splitlines()
    try:
        return path, Path(path).read_text(encoding="utf-8").splitlines()
    except OSError as err:
        raise CLIError(f"cannot read {path}: {err.strerror}") from None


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
            items += [Item(parse(r.formula), f"{spec.name}/{r.name}") for r in spec.rules]
        else:
            items.append(Item(_parse_at(args.input, "formula"), args.input))
    for text in args.formula or ():
        items.append(Item(_parse_at(text, "formula"), text))
    for path in args.file or ():
        name, lines = _read_lines(path)
        for number, line in enumerate(lines, 1):
            text = line.strip()
            if text and not text.startswith("#"):
                items.append(Item(_parse_at(text, f"{name}:{number}"), text))
    if not items:
        raise CLIError("no formula given: pass FORMULA, a SPEC.toml, -f FORMULA or -F FILE")
    return items


def _add_inputs(p: argparse.ArgumentParser) -> None:
    p.add_argument("input", nargs="?", help="an LTL formula, or a spec file ending in .toml")
    p.add_argument("-f", "--formula", action="append", metavar="FORMULA", help="a formula (repeatable)")
    p.add_argument("-F", "--file", action="append", metavar="FILE",
                   help="a file with one formula per line ('-' for stdin; # starts a comment)")


# -- building --------------------------------------------------------------------
def _build(item: Item, kind: str, jumps: str):
    return translate(item.formula, kind, jumps=jumps)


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
    automata = [_build(item, args.type, args.jumps) for item in _items(args)]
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
def _read_trace(path: str) -> list[tuple[int, object]]:
    name, lines = _read_lines(path)
    letters = []
    for number, line in enumerate(lines, 1):
        if not line.strip():
            continue
        try:
            value = json.loads(line)
        except json.JSONDecodeError as err:
            raise CLIError(f"{name}:{number}: invalid JSON at column {err.colno}: {err.msg}") from None
        if isinstance(value, list) and all(isinstance(x, str) for x in value):
            letters.append((number, set(value)))
        elif isinstance(value, dict) and all(isinstance(v, bool) for v in value.values()):
            letters.append((number, value))
        else:
            raise CLIError(f"{name}:{number}: a trace line is a JSON list of true atoms or an object "
                           "atom -> true/false")
    return letters


def cmd_check(args: argparse.Namespace) -> int:
    spec = load_spec(args.spec)
    model = CostModel(spec.rules, missing_as_false=args.missing_as_false)
    trace = _read_trace(args.trace)
    stats = {r.name: {"violations": 0, "cost": 0.0, "first": None} for r in spec.rules}
    verdicts = {}
    for step, (number, letter) in enumerate(trace, 1):
        try:
            result = model.step(letter)
        except LetterError as err:
            raise CLIError(f"{args.trace}:{number}: {err}") from None
        for name in result.violations:
            stats[name]["violations"] += 1
            stats[name]["first"] = stats[name]["first"] or step
        for name, cost in result.costs.items():
            stats[name]["cost"] += cost
        verdicts = result.verdicts
        if args.verbose:
            shown = " ".join(f"{n}={v}" for n, v in result.verdicts.items())
            print(f"step {step}: cost {result.total:g}  {shown}")
    width = max(len(r.name) for r in spec.rules)
    print(f"{'rule':{width}}  {'verdict':9}  {'violations':>10}  {'first':>5}  {'cost':>8}")
    for r in spec.rules:
        s = stats[r.name]
        verdict = str(verdicts.get(r.name, "undecided"))
        first = "-" if s["first"] is None else str(s["first"])
        print(f"{r.name:{width}}  {verdict:9}  {s['violations']:10d}  {first:>5}  {s['cost']:8.3f}")
    violated = [n for n, s in stats.items() if s["violations"]]
    total = sum(s["cost"] for s in stats.values())
    print(f"{len(trace)} steps, total cost {total:g}; "
          + (f"violated: {', '.join(violated)}" if violated else "no rule violated"))
    return 1 if violated else 0


# -- info, decompose -----------------------------------------------------------------
def cmd_info(args: argparse.Namespace) -> int:
    for item in _items(args):
        f = item.formula
        c = classify(f)
        print(f"formula:      {f}")
        print(f"atoms:        {', '.join(f.atoms()) or '(none)'}")
        print(f"size:         {f.size}")
        bound = "" if c.exact else " (upper bound: recurrence/persistence not proved)"
        print(f"class:        {c.name} [{c.letter}]{bound}")
        for kind in ("buchi", "tba", "tgba", "ldba"):
            a = translate(f, kind)
            det = "deterministic" if a.is_deterministic() else "nondeterministic"
            print(f"{kind + ':':13} {a.num_states()} states, {a.num_edges()} edges, {det}, "
                  f"{a.acceptance_name}")
        m = monitor_automaton(f)
        states = m.num_states()
        kinds = ', '.join(sorted({str(v) for v in m.verdicts}))
        print(f"{'monitor:':13} {states} state{'s' if states != 1 else ''} ({kinds})")
        print()
    return 0


def cmd_decompose(args: argparse.Namespace) -> int:
    items = _items(args)
    for item in items:
        sequences = reach_avoid(item.formula, state=args.state, max_sequences=args.max)
        print(f"{item.formula}: {len(sequences)} reach-avoid sequence(s)")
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
                       description="Translate formulas to automata (HOA by default).")
    _add_inputs(p)
    p.add_argument("--type", choices=TYPES, default="buchi", help="automaton type (default buchi)")
    p.add_argument("--jumps", choices=("letter", "epsilon"), default="letter", help="LDBA jump style")
    p.add_argument("--format", choices=FORMATS, help="output format (default from -o's suffix, else hoa)")
    p.add_argument("-o", "--output", metavar="OUT", help="output file (default stdout)")
    p.set_defaults(run=cmd_compile)

    p = sub.add_parser("check", help="run a spec's monitors over a trace",
                       description="Run a spec's monitors over a JSON-lines trace (one list of true atoms "
                                   "or one object atom -> bool per line). Exit code 1 if a rule is violated.")
    p.add_argument("spec", help="spec file (.toml)")
    p.add_argument("trace", help="trace file (.jsonl), '-' for stdin")
    p.add_argument("-v", "--verbose", action="store_true", help="print the verdicts after every step")
    p.add_argument("--missing-as-false", action="store_true",
                   help="atoms missing from an object line are false instead of an error")
    p.set_defaults(run=cmd_check)

    p = sub.add_parser("draw", help="draw an automaton (svg, png or dot)",
                       description="Draw the automaton of one formula with Graphviz.")
    _add_inputs(p)
    p.add_argument("--type", choices=TYPES, default="buchi")
    p.add_argument("--jumps", choices=("letter", "epsilon"), default="letter")
    p.add_argument("--format", choices=("svg", "png", "dot"))
    p.add_argument("-o", "--output", metavar="OUT", help="output file (default stdout)")
    p.set_defaults(run=cmd_draw)

    p = sub.add_parser("info", help="atoms, class and sizes of formulas")
    _add_inputs(p)
    p.set_defaults(run=cmd_info)

    p = sub.add_parser("decompose", help="reach-avoid sequences of a formula's LDBA")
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
