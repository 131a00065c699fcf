"""Bad input, as a careless or hostile user gives it (issue 15): each row is an
input, the exit code and a piece of the one-line message, run through the real
``ltlmon`` command (``main(argv)``, with files and standard input as bytes).
Rows for the Python API check the error type and message; the ``ltlmon-rl``
rows run that command in a subprocess."""

from __future__ import annotations

import io
import subprocess
import sys
from pathlib import Path

import pytest

import ltlmon
from ltlmon.automata.guards import MAX_ATOMS
from ltlmon.cli import main

ROOT = Path(__file__).resolve().parents[1]
ZONES = (ROOT / "specs" / "zones.toml").read_text(encoding="utf-8")
EPISODE = (ROOT / "specs" / "zones-episode.toml").read_text(encoding="utf-8")
BOM = b"\xef\xbb\xbf"
WIDE = " & ".join(f"p{i}" for i in range(MAX_ATOMS + 1))  # more atoms than one formula may have
MULTI = b"""name = "multi"
[[rules]]
name = "multi"
formula = '''
G(a ->
  (b | c)
  & (d U
'''
"""
UNDECLARED = b"""name = "multi"
[propositions]
collision = "the ego vehicle touches another"
speeding = "over the limit"
[[rules]]
name = "two-lines"
formula = '''G !collision &
  G !sppeding'''
"""
RESET = b"""name = "reset"
[[rules]]
name = "no-wall"
formula = "G !wall"
"""
HUGE_HOA = 'HOA: v1\nStates: 1000000\nStart: 0\nAP: 1 "a"\nAcceptance: 1 Inf(0)\n--BODY--\nState: 0 {0}\n[0] 0\n--END--\n'


def spec(text: str | bytes) -> bytes:
    return text.encode("utf-8") if isinstance(text, str) else text


def run(tmp_path: Path, monkeypatch, argv: list[str], files: dict[str, bytes], stdin: bytes = b""):
    """``main(argv)`` in ``tmp_path`` with ``files`` written there; (exit code, stdout, stderr)."""
    for name, data in files.items():
        (tmp_path / name).write_bytes(data)
    monkeypatch.chdir(tmp_path)
    monkeypatch.setattr(sys, "stdin", io.TextIOWrapper(io.BytesIO(stdin), encoding="utf-8"))
    out, err = io.StringIO(), io.StringIO()
    monkeypatch.setattr(sys, "stdout", out)
    monkeypatch.setattr(sys, "stderr", err)
    code = main(argv)
    return code, out.getvalue(), err.getvalue()


# (argv, files, stdin, exit code, words in stderr (exit 2) or stdout)
ROWS = {
    # silent wrong answers: an unknown atom is an error naming the line, the atom and a close match
    "typo in a list line": (["check", "s.toml", "t.jsonl"], {"s.toml": spec(ZONES), "t.jsonl": b'[]\n\n["grene"]\n'},
                            b"", 2, "t.jsonl:3: unknown atom 'grene' (did you mean 'green'?)"),
    "typo with --missing-as-false": (["check", "--missing-as-false", "s.toml", "t.jsonl"],
                                     {"s.toml": spec(ZONES), "t.jsonl": b'{"wal": true}\n'}, b"", 2,
                                     "t.jsonl:1: unknown atom 'wal' (did you mean 'wall'?)"),
    "typo in an object line": (["check", "s.toml", "-"], {"s.toml": spec(ZONES)},
                               b'{"blue": false, "green": false, "yellow": false, "wal": false}\n', 2,
                               "<stdin>:1: unknown atom 'wal' (did you mean 'wall'?)"),
    "declared, unused atom": (["check", "s.toml", "t.jsonl"], {"s.toml": spec(ZONES), "t.jsonl": b'["magenta"]\n'},
                              b"", 0, "no rule violated"),
    "atom of no spec without [propositions]": (["check", "s.toml", "t.jsonl"],
                                               {"s.toml": RESET, "t.jsonl": b'["walll"]\n'}, b"", 2,
                                               "t.jsonl:1: unknown atom 'walll' (did you mean 'wall'?)"),
    "duplicate key": (["check", "s.toml", "t.jsonl"], {"s.toml": RESET, "t.jsonl": b'{"wall": true, "wall": false}\n'},
                      b"", 2, "t.jsonl:1: atom 'wall' appears twice"),
    "not a letter": (["check", "s.toml", "t.jsonl"], {"s.toml": RESET, "t.jsonl": b"NaN\n"}, b"", 2,
                     "t.jsonl:1: a trace line is a JSON list"),
    "JSON nested too deeply": (["check", "s.toml", "t.jsonl"], {"s.toml": RESET, "t.jsonl": b"[" * 100_000 + b"\n"},
                               b"", 2, "t.jsonl:1: invalid letter: JSON nested too deeply"),
    "line of 2 MiB": (["check", "s.toml", "t.jsonl"], {"s.toml": RESET, "t.jsonl": b"[]\n" + b" " * (2 << 20)},
                      b"", 2, "t.jsonl:2: line longer than 1048576 bytes"),
    "trace is a directory": (["check", "s.toml", "."], {"s.toml": RESET}, b"", 2, ".: cannot read the trace"),
    "trace missing": (["check", "s.toml", "absent.jsonl"], {"s.toml": RESET}, b"", 2,
                      "absent.jsonl: cannot read the trace: No such file"),
    "empty trace": (["check", "s.toml", "-"], {"s.toml": RESET}, b"", 0, "0 steps, total cost 0; no rule violated"),
    # encodings: non-UTF-8 is one positioned line; a byte-order mark is accepted
    "Latin-1 trace": (["check", "s.toml", "t.jsonl"], {"s.toml": RESET, "t.jsonl": b'[]\n["caf\xe9"]\n'}, b"", 2,
                      "t.jsonl:2: not UTF-8: byte 0xe9 at column 6"),
    "Latin-1 trace on stdin": (["check", "s.toml", "-"], {"s.toml": RESET}, b'["\xff"]\n', 2,
                               "<stdin>:1: not UTF-8: byte 0xff"),
    "BOM trace": (["check", "s.toml", "t.jsonl"], {"s.toml": RESET, "t.jsonl": BOM + b'["wall"]\n'}, b"", 1,
                  "violated: no-wall"),
    "Latin-1 spec": (["check", "s.toml", "-"], {"s.toml": b'name = "r"\n[[rules]]\nname = "caf\xe9"\nformula = "G a"\n'},
                     b"", 2, "s.toml:3: not UTF-8: byte 0xe9 at column 12"),
    "BOM spec": (["info", "s.toml"], {"s.toml": BOM + RESET}, b"", 0, "rule:         reset/no-wall"),
    "Latin-1 formula file": (["compile", "-F", "f.ltl"], {"f.ltl": b"G a\nF \xe9\n"}, b"", 2,
                             "f.ltl:2: not UTF-8: byte 0xe9 at column 3"),
    "BOM formula file": (["compile", "-F", "f.ltl"], {"f.ltl": BOM + b"G a\n"}, b"", 0, "HOA: v1"),
    "BOM formulas on stdin": (["compile", "-F", "-"], {}, BOM + b"G a\r\nF b\r\n", 0, 'name: "F b"'),
    # specs: translation errors and multi-line formulas are positioned
    "too many atoms: check": (["check", "s.toml", "-"],
                              {"s.toml": spec(f'name = "w"\n[[rules]]\nname = "wide"\nformula = "G({WIDE})"\n')},
                              b"", 2, f"s.toml:4: rule 'wide': cannot translate the formula: {MAX_ATOMS + 1} atomic propositions"),
    "too many atoms: compile": (["compile", "s.toml"],
                                {"s.toml": spec(f'name = "w"\n[[rules]]\nname = "wide"\n\nformula = "G({WIDE})"\n')},
                                b"", 2, "s.toml:5: rule 'wide': cannot translate the formula"),
    "too many atoms: formula file": (["info", "-F", "f.ltl"], {"f.ltl": spec(f"G a\nG({WIDE})\n")}, b"", 2,
                                     f"f.ltl:2: cannot translate the formula: {MAX_ATOMS + 1} atomic propositions"),
    "syntax error in a multi-line formula": (["info", "s.toml"], {"s.toml": MULTI}, b"", 2,
                                             "s.toml:7: rule 'multi': formula line 3, column 9: missing ')'"),
    "undeclared atom in a multi-line formula": (["info", "s.toml"], {"s.toml": UNDECLARED}, b"", 2,
                                                "s.toml:8: rule 'two-lines': formula line 2, column 6: proposition "
                                                "'sppeding' is not declared in [propositions] (did you mean "
                                                "'speeding'?)"),
    # check's table: a reset rule's verdict is explained, with its count and first violation
    "reset after a violation": (["check", "s.toml", "-"], {"s.toml": RESET}, b'[]\n["wall"]\n[]\n["wall"]\n[]\n', 1,
                                "2        2        4      2.000  undecided (since the restart after step 4)"),
    "reset explained": (["check", "s.toml", "-"], {"s.toml": RESET}, b'["wall"]\n', 1,
                        'A rule with on_violation = "reset" restarts after each violation'),
    "end-of-trace charge": (["check", "s.toml", "-"], {"s.toml": spec(EPISODE)}, b'["green"]\n[]\n', 1,
                            '"end": the finite trace violates the rule'),
    # resource bounds (issue 39): refused before anything large is allocated
    "nested bounds past the size cap": (["compile", "G[0..10000] F[0..10000] a"], {}, b"", 2,
                                        "column 1: G[0..10000] has 300060001 nodes written out, more than the "
                                        "supported maximum 1000000"),
    "inner bound past the size cap": (["info", "X[3] F[0..100] G[0..10000] a"], {}, b"", 2,
                                      "column 6: F[0..100] has 3030301 nodes written out"),
    "windows joined past the size cap": (["info", "G[0..1000] F[0..300] a | G[0..1000] F[0..300] b"], {}, b"", 2,
                                         "column 1: the formula has 1807803 nodes written out"),
    "spec over 1 MiB": (["check", "s.toml", "-"], {"s.toml": b"#\n" * (1 << 20)}, b"", 2,
                        "s.toml:524289: the spec is larger than 1048576 bytes"),
    "spec over 1 MiB on stdin": (["check", "-", "t.jsonl"], {"t.jsonl": b"[]\n"}, b" " * ((1 << 20) + 1), 2,
                                 "-:1: the spec is larger than 1048576 bytes"),
    "formula file over 1 MiB": (["info", "-F", "f.ltl"], {"f.ltl": b"G a\n" + (b"#" * 600_000 + b"\n") * 2}, b"",
                                2, "f.ltl:3: the file is larger than 1048576 bytes"),
    # info: rule names, singular counts
    "info names rules": (["info", "s.toml"], {"s.toml": RESET}, b"", 0,
                         "rule:         reset/no-wall\nformula:      G !wall"),
    "info says 1 state": (["info", "G !wall"], {}, b"", 0, "buchi:        1 state, 1 edge, deterministic"),
}


@pytest.mark.parametrize("name", list(ROWS))
def test_bad_input_table(tmp_path, monkeypatch, name):
    argv, files, stdin, expected, words = ROWS[name]
    code, out, err = run(tmp_path, monkeypatch, argv, files, stdin)
    assert code == expected, (out, err)
    if expected == 2:  # one line; a formula error adds the formula's line with a caret under the column
        first, *snippet = err.rstrip("\n").splitlines()
        assert first.startswith("ltlmon: error: ") and words in first, err
        assert len(snippet) in (0, 2) and all(line.startswith("  ") for line in snippet), err
    else:
        assert words in out and not err, (out, err)


@pytest.mark.parametrize("command, words", [
    ("info", "its atoms, size,"),
    ("decompose", "reach-avoid sequences"),
    ("compile", "[k]: how many of the generalised automaton's acceptance"),
    ("draw", "[1] with one set to count"),
    ("check", "An atom the spec does not know is an error"),
])
def test_every_command_has_a_description(capsys, command, words):
    with pytest.raises(SystemExit) as done:
        main([command, "--help"])
    assert done.value.code == 0
    assert words in " ".join(capsys.readouterr().out.split())


@pytest.mark.parametrize("call, error, words", [
    (lambda: ltlmon.CostModel([ltlmon.Rule("r", "G !collision")]).step({"colision"}), ltlmon.LetterError,
     "unknown atom 'colision' (did you mean 'collision'?)"),
    (lambda: ltlmon.CostModel([ltlmon.Rule("r", "G !wall")], missing_as_false=True).step({"wal": True}),
     ltlmon.LetterError, "unknown atom 'wal' (did you mean 'wall'?)"),
    (lambda: ltlmon.Monitor("G !collision").step({"colision"}), ltlmon.LetterError, "did you mean 'collision'?"),
    (lambda: ltlmon.read_hoa(HUGE_HOA), ltlmon.HOASyntaxError,
     "1000000 states in a text of 100 characters: ltlmon reads at most one state per character plus 1000"),
    (lambda: ltlmon.read_hoa("HOA: v1 Acceptance: 0 t --BODY-- State: 0 [t] 99999 --END--"), ltlmon.HOASyntaxError,
     "state 99999: 100000 states in a text of 59 characters"),
    (lambda: ltlmon.parse_spec(f'[[rules]]\nname = "wide"\nformula = "G({WIDE})"\n', "w.toml").rules[0].monitor(),
     ltlmon.TranslationError, f"w.toml:3: rule 'wide': cannot translate the formula: {MAX_ATOMS + 1} atomic propositions"),
])
def test_bad_input_to_the_api(call, error, words):
    with pytest.raises(error) as info:
        call()
    assert words in str(info.value)


def test_a_byte_order_mark_is_accepted_in_hoa_and_spec_text():
    aut = ltlmon.translate("G a")
    assert ltlmon.read_hoa("\ufeff" + aut.to_str("hoa")).num_states() == aut.num_states()
    assert ltlmon.parse_spec("\ufeff" + RESET.decode()).rules[0].name == "no-wall"


def test_the_state_cap_grows_with_the_input():
    # a state declared but never described is legal HOA: allowed while the text could describe it
    body = "".join(f"State: {q}\n[t] {q}\n" for q in range(1500))
    text = f"HOA: v1\nStates: 1500\nStart: 0\nAcceptance: 0 t\n--BODY--\n{body}--END--\n"
    assert ltlmon.read_hoa(text).num_states() == 1500


def rl(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "ltlmon_rl", *args], capture_output=True, cwd=ROOT, timeout=300)


@pytest.mark.parametrize("args, words", [
    (["--algo", "n_stepz=5"], "unknown algorithm option 'n_stepz'; did you mean 'n_steps'"),
    (["--algo", "n_steps=abc"], "algorithm option n_steps: expected a number, not 'abc'"),
    (["--resume"], "has no model.zip or checkpoint to resume from"),
    (["--spec", "SPEC"], "spec.toml:1: not UTF-8: byte 0xe9"),
    (["--out", "FILE"], "not a directory"),
])
def test_bad_input_to_ltlmon_rl_train(tmp_path, args, words):
    pytest.importorskip("stable_baselines3")
    (tmp_path / "spec.toml").write_bytes(b'name = "caf\xe9"\n')
    (tmp_path / "file").write_text("")
    args = [str(tmp_path / "spec.toml") if a == "SPEC" else str(tmp_path / "file") if a == "FILE" else a
            for a in args]
    out = [] if "--out" in args else ["--out", str(tmp_path / "run")]
    result = rl("train", "--env", "gridworld", "--steps", "64", *out, *args)
    err = result.stderr.decode()
    assert result.returncode == 2 and words in err and "Traceback" not in err, err
    assert len(err.strip().splitlines()) == 1, err


# -- resource bounds (issue 39) --------------------------------------------------
def test_the_size_cap_is_computed_from_the_bounds_before_expanding():
    import tracemalloc

    from ltlmon.logic.parser import MAX_SIZE

    assert MAX_SIZE == 1_000_000
    assert ltlmon.parse("G[0..10000] a").size == 30_001              # one window: far below the cap
    assert ltlmon.parse("G[0..3299] F[0..100] a").size == 999_898     # nested, just below it
    with pytest.raises(ltlmon.LTLSyntaxError) as info:
        ltlmon.parse("G[0..3300] F[0..100] a")                          # 1000201 nodes
    assert (info.value.line, info.value.column) == (1, 1) and "1000201 nodes" in info.value.message
    tracemalloc.start()
    with pytest.raises(ltlmon.LTLSyntaxError) as info:
        ltlmon.parse("a & G[0..10000] F[0..10000] b")
    peak = tracemalloc.get_traced_memory()[1]
    tracemalloc.stop()
    assert info.value.column == 5 and "G[0..10000] has 300060001 nodes" in info.value.message
    assert peak < 10 << 20, peak         # the inner window only: about 20000 nodes


def test_the_size_of_a_window_is_what_the_expansion_builds():
    from ltlmon.logic.parse_rules import expanded_size as _expanded_size

    for text in ["a", "a | b", "a & b & c", "X a", "F[0..2] a", "G[1..3] (a | b)"]:
        inner = ltlmon.parse(text).size
        for op in "FG":
            for low, high in [(0, None), (3, None), (0, 0), (2, 2), (0, 5), (4, 9)]:
                window = f"{op}[{low}..{'' if high is None else high}] ({text})"
                assert ltlmon.parse(window).size == _expanded_size(low, high, inner), window
        assert ltlmon.parse(f"X[7] ({text})").size == 7 + inner


@pytest.mark.skipif(not Path("/dev/zero").exists(), reason="no /dev/zero")
@pytest.mark.parametrize("argv, words", [
    (["check", "/dev/zero", "x"], "/dev/zero:1: the spec is larger than 1048576 bytes"),
    (["check", "s.toml", "/dev/zero"], "/dev/zero:1: line longer than 1048576 bytes"),
    (["info", "-F", "/dev/zero"], "/dev/zero:1: the file is larger than 1048576 bytes"),
])
def test_endless_input_is_refused_after_a_bounded_read(tmp_path, monkeypatch, argv, words):
    code, out, err = run(tmp_path, monkeypatch, argv, {"s.toml": RESET})
    assert code == 2 and err.startswith(f"ltlmon: error: {words}") and err.count("\n") == 1, err
