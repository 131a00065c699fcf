"""What compiling the compiler's modules with Cython would buy: a trial, not a build option.

Usage: python benchmarks/cython_trial.py [--out DIR] [--repeats 5] [--keep]

Copies this tree's ``ltlmon/`` and ``grammars/`` into ``DIR`` (default: a temporary
folder), compiles :data:`MODULES` there with Cython as they are (pure Python source, no
type declarations: ``annotation_typing`` off, so the annotations change nothing), then
times the same work on both trees, alternating fresh processes, the least of
``--repeats`` counting: the literature pass of ``benchmarks/literature.py`` per type
beside Spot's, and :data:`LARGE` (genltl formulas at the edge of the 2 s limit of
``benchmarks/compiler_scaling.py``).  Needs Cython (``pip install cython``), a C
compiler and Spot; ltlmon itself never needs any of them.

Left out of :data:`MODULES`: ``logic/quick_parser.py``, which hands formulas nested too
deep for Python's recursion limit to Lark by catching ``RecursionError``: compiled
functions call each other without Python frames, so no ``RecursionError`` comes and deep
nesting overflows the C stack instead (a segmentation fault, found by its test).  For the
same reason a compiled tree translates the 5000-deep ``a U (a U ...)`` of
``tests/test_translate.py`` where the Python tree refuses it with a ``TranslationError``:
shipping compiled modules would need a depth limit of its own first.
"""

from __future__ import annotations

import argparse
import json
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent

#: the modules compiled: the tableau, simplifier, reductions and what they call most
MODULES = [
    "algorithms/tableau.py", "algorithms/reduce.py", "algorithms/powerset.py", "algorithms/product.py",
    "algorithms/wdba.py", "algorithms/minimize.py", "algorithms/containment.py",
    "algorithms/degeneralize.py", "algorithms/pipeline.py", "logic/simplify.py", "logic/formula.py",
    "logic/nnf.py", "logic/traversal.py", "logic/syntactic.py", "automata/automaton.py",
    "automata/guards.py", "automata/explore.py",
]
#: (genltl family, n): formulas near the 2 s limit of compiler_scaling.py
LARGE = [("rv-counter", 12), ("kr-n", 4), ("ms-phi-h", 13)]

_BUILD = """
import sys
from Cython.Build import cythonize
from setuptools import setup
setup(ext_modules=cythonize(sys.argv[1:], quiet=True,
                            compiler_directives={"language_level": 3, "annotation_typing": False}),
      script_args=["build_ext", "--inplace"])
"""

_LARGE = """
import sys, time
sys.path.insert(0, {benchmarks!r})
from compiler_scaling import pattern
import ltlmon
text = pattern(sys.argv[1], int(sys.argv[2]))
ltlmon.translate("a U b")
t0 = time.perf_counter()
states = ltlmon.translate(text, "tgba").num_states()
print(time.perf_counter() - t0, states)
"""


def build(out: Path) -> None:
    """A copy of this tree's package in ``out``, :data:`MODULES` compiled in place."""
    for folder in ("ltlmon", "grammars"):
        shutil.copytree(ROOT / folder, out / folder, ignore=shutil.ignore_patterns("__pycache__", "*.so"))
    sources = [f"ltlmon/{m}" for m in MODULES]
    subprocess.run([sys.executable, "-c", _BUILD, *sources], cwd=out, check=True, capture_output=True)


def _run(tree: Path, args: list[str]) -> str:
    env = {"PYTHONPATH": str(tree), "PATH": "/usr/bin:/bin", "PYTHONHASHSEED": "0"}
    return subprocess.run([sys.executable, *args], env=env, check=True, capture_output=True, text=True,
                          cwd=tempfile.gettempdir()).stdout


def literature_pass(tree: Path, tool: str, kind: str) -> float:
    out = _run(tree, [str(ROOT / "benchmarks" / "literature.py"), "--one-pass", tool, kind])
    return json.loads(out)["seconds"]


def large(tree: Path, family: str, n: int) -> tuple[float, int]:
    seconds, states = _run(tree, ["-c", _LARGE.format(benchmarks=str(ROOT / "benchmarks")), family, str(n)]).split()
    return float(seconds), int(states)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--out", type=Path, help="folder for the compiled copy (default: a temporary one)")
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--keep", action="store_true", help="keep the compiled copy")
    args = ap.parse_args()
    out = args.out or Path(tempfile.mkdtemp(prefix="ltlmon-cython-"))
    out.mkdir(parents=True, exist_ok=True)
    try:
        build(out)
        trees = {"python": ROOT, "cython": out}
        print(f"{len(MODULES)} modules compiled in {out}; least of {args.repeats} alternating fresh processes")
        print(f"{'literature':12} {'python':>8} {'cython':>8} {'spot':>8}  python/spot  cython/spot")
        for kind in ("tgba", "tba", "buchi"):
            least = {name: float("inf") for name in (*trees, "spot")}
            for _ in range(args.repeats):
                for name, tree in trees.items():
                    least[name] = min(least[name], literature_pass(tree, "ltlmon", kind))
                least["spot"] = min(least["spot"], literature_pass(ROOT, "spot", kind))
            spot = least["spot"]
            print(f"{kind:12} {least['python']:8.3f} {least['cython']:8.3f} {spot:8.3f}  "
                  f"{least['python'] / spot:11.1f}  {least['cython'] / spot:11.1f}")
        print(f"\n{'tgba of':16} {'states':>6} {'python':>8} {'cython':>8}")
        for family, n in LARGE:
            best = {name: float("inf") for name in trees}
            for _ in range(args.repeats):
                for name, tree in trees.items():
                    seconds, states = large(tree, family, n)
                    best[name] = min(best[name], seconds)
            print(f"{family + ' ' + str(n):16} {states:6d} {best['python']:8.3f} {best['cython']:8.3f}")
    finally:
        if not args.keep and args.out is None:
            shutil.rmtree(out, ignore_errors=True)


if __name__ == "__main__":
    main()
