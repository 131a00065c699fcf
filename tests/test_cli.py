"""The ltlmon command line, end to end through subprocess."""

import json
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
ZONES = str(ROOT / "specs" / "zones.toml")


def ltlmon(*args, stdin=None):
    return subprocess.run([sys.executable, "-m", "ltlmon", *args], input=stdin, capture_output=True,
                          cwd=ROOT, timeout=120)


def text(result):
    return result.stdout.decode(), result.stderr.decode()


def test_version_and_help():
    out, _ = text(ltlmon("--version"))
    assert out.startswith("ltlmon ")
    for command in ("compile", "check", "draw", "info", "decompose"):
        result = ltlmon(command, "--help")
        assert result.returncode == 0 and b"usage: ltlmon " + command.encode() in result.stdout


@pytest.mark.parametrize("kind", ["buchi", "tba", "tgba", "ldba", "monitor", "dfa"])
def test_compile_each_type_to_hoa(kind):
    result = ltlmon("compile", "G(a -> F b)", "--type", kind)
    out, err = text(result)
    assert result.returncode == 0, err
    assert out.startswith("HOA: v1") and out.rstrip().endswith("--END--")


def test_compile_formats(tmp_path):
    dot, _ = text(ltlmon("compile", "-f", "a U b", "--format", "dot"))
    assert dot.startswith("digraph ltlmon") and "init -> 0" in dot
    js, _ = text(ltlmon("compile", "-f", "a U b", "--format", "json"))
    doc = json.loads(js)
    assert doc["format"] == "ltlmon-automaton" and doc["atoms"] == ["a", "b"]
    out = tmp_path / "aut.json"
    assert ltlmon("compile", "a U b", "-o", str(out)).returncode == 0
    assert json.loads(out.read_text())["kind"] == "automaton"  # format taken from the suffix


@pytest.mark.skipif(shutil.which("dot") is None, reason="Graphviz's dot is not installed")
@pytest.mark.parametrize("fmt, magic", [("svg", b"<?xml"), ("png", b"\x89PNG")])
def test_compile_and_draw_pictures(tmp_path, fmt, magic):
    out = tmp_path / f"pic.{fmt}"
    result = ltlmon("compile", "(!blue U green) & F yellow", "--type", "monitor", "-o", str(out))
    assert result.returncode == 0, result.stderr
    assert out.read_bytes().startswith(magic)
    drawn = tmp_path / f"drawn.{fmt}"
    assert ltlmon("draw", "GF a", "-o", str(drawn)).returncode == 0
    assert drawn.read_bytes().startswith(magic)


def test_formula_file_and_stdin_give_one_automaton_per_formula(tmp_path):
    f = tmp_path / "f.ltl"
    f.write_text("G a\n\n# a comment\nF b\nG(a -> F b)\n")
    out, _ = text(ltlmon("compile", "-F", str(f)))
    assert out.count("HOA: v1") == 3
    out, _ = text(ltlmon("compile", "-F", "-", stdin=b"a U b\nX c\n"))
    assert out.count("HOA: v1") == 2 and out.count("--END--") == 2


def test_compile_a_spec():
    out, _ = text(ltlmon("compile", ZONES, "--type", "monitor"))
    assert out.count("HOA: v1") == 2
    assert 'name: "monitor for (!blue U green) & F yellow"' in out


def test_check_exit_codes_and_summary(tmp_path):
    good = tmp_path / "good.jsonl"
    good.write_text('[]\n["green"]\n["yellow"]\n')
    result = ltlmon("check", ZONES, str(good))
    out, _ = text(result)
    assert result.returncode == 0
    assert "no rule violated" in out and "satisfied" in out
    bad = tmp_path / "bad.jsonl"
    bad.write_text('["blue"]\n{"wall": true, "blue": false, "green": false, "yellow": false, '
                   '"magenta": false, "goal": false}\n')
    result = ltlmon("check", "-v", ZONES, str(bad))
    out, _ = text(result)
    assert result.returncode == 1
    assert "violated: blue-until-green-then-yellow, no-wall" in out and "step 2:" in out


@pytest.mark.parametrize("trace, words", [
    ('[]\n{oops\n', "bad.jsonl:2: invalid JSON"),
    ('[]\n3\n', "bad.jsonl:2: a trace line is a JSON list"),
    ('["wall", "magenta"]\n', None),  # "magenta" is declared, and no rule reads it: ignored
    ('["wall", "lava"]\n', "bad.jsonl:1: unknown atom 'lava'"),  # declared nowhere: an error
    ('{"wall": true}\n', "bad.jsonl:1: missing atoms"),
])
def test_check_bad_traces(tmp_path, trace, words):
    bad = tmp_path / "bad.jsonl"
    bad.write_text(trace)
    result = ltlmon("check", ZONES, str(bad))
    _, err = text(result)
    if words is None:
        assert result.returncode == 1  # "wall" is violated
    else:
        assert result.returncode == 2 and words in err and "Traceback" not in err


@pytest.mark.parametrize("args, words", [
    (("compile", "G(a -> (b"), "column 10: missing ')'"),
    (("compile", "--type", "dra", "a"), "invalid choice: 'dra'"),
    (("compile",), "no formula given"),
    (("check", str(ROOT / "absent.toml"), "x.jsonl"), "cannot read the spec"),
    (("draw", "-f", "a", "-f", "b", "--format", "dot"), "draw takes one formula"),
    (("compile", "-f", "a", "-f", "b", "--format", "svg"), "svg output holds one automaton"),
    (("compile", "-F", "/nonexistent/file.ltl"), "/nonexistent/file.ltl: cannot read the file"),
])
def test_bad_input_exits_2_with_a_message_and_no_traceback(args, words):
    result = ltlmon(*args)
    _, err = text(result)
    assert result.returncode == 2
    assert words in err and "Traceback" not in err


def test_syntax_error_in_a_formula_file_names_the_line(tmp_path):
    f = tmp_path / "f.ltl"
    f.write_text("G a\nF (b\n")
    _, err = text(ltlmon("compile", "-F", str(f)))
    assert f"{f}:2: column" in err


def test_info_and_decompose():
    out, _ = text(ltlmon("info", "G(a -> F b)"))
    assert "class:        recurrence [R]" in out and "monitor:      1 state (undecided)" in out
    out, _ = text(ltlmon("info", ZONES))
    assert out.count("formula:") == 2 and "class:        safety [S]" in out
    out, _ = text(ltlmon("decompose", "(!blue U green) & F yellow", "--max", "1"))
    assert "reach green & yellow, avoid blue & !green" in out and "loop 2." in out


def test_rules_sharing_a_formula_are_each_named_and_compiled(tmp_path):
    spec = tmp_path / "shared.toml"
    spec.write_text('[[rules]]\nname = "a"\nformula = "G !hit"\n[[rules]]\nname = "b"\nformula = "G !hit"\n'
                    'weight = 2.0\n')
    out, _ = text(ltlmon("info", str(spec)))
    assert "rule:         shared/a\nformula:      G !hit" in out and "rule:         shared/b\nformula:      G !hit" in out
    out, _ = text(ltlmon("compile", str(spec), "--type", "monitor"))
    assert out.count("HOA: v1") == 2


def test_readme_example_runs():
    readme = (ROOT / "README.md").read_text()
    block = readme.split("## 30-second example", 1)[1].split("```python", 1)[1].split("```", 1)[0]
    namespace = {}
    exec(compile(block, "README.md", "exec"), namespace)
    assert namespace["step"].costs == {"no-collision": 0.0, "zones": 0.5}
    assert str(namespace["m"].verdict) == "violated"


def test_demo_runs():
    import os

    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    result = subprocess.run([sys.executable, "examples/demo.py"], capture_output=True, cwd=ROOT, timeout=300, env=env)
    assert result.returncode == 0, result.stderr.decode()
    out = result.stdout.decode()
    assert "step 2: ['blue']  cost 1" in out and "HOA: v1" in out
