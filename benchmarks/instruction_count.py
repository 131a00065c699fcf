"""Count the CPU instructions of the literature pass, for A/B comparisons on a noisy machine.

Usage: python benchmarks/instruction_count.py [--type tgba] [TREE ...]

Wall-clock passes of ``benchmarks/literature.py`` vary by up to 1.6x here with the
machine's load, more than most single changes gain.  Valgrind's instruction count
(``callgrind``, Ir) of the same work is the same to a fraction of a percent whatever
else runs, so two source trees compare in any load.  For each TREE (a source
checkout, put on ``PYTHONPATH``; default: this one) it runs, each in a fresh process
under valgrind with ``PYTHONHASHSEED=0``:

* ``setup``: ``import ltlmon`` and one warm-up translation, as literature.py does
  before it times a pass;
* ``pass``: the same, then every formula of the literature set translated once.

and prints both counts, and the pass's own (``pass - setup``).  Instructions are not
time (cache misses and the BDD library's memory traffic are not counted alike), so a
wall-clock run of literature.py still gives the figures against Spot.  Needs valgrind
(``apt-get install valgrind``); a pass takes about 35 s under it.
"""

from __future__ import annotations

import argparse
import os
import re
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
FORMULAS = ROOT / "tests" / "data" / "literature.ltl"

_CHILD = """
import sys
from ltlmon import translate
kind, path, run = sys.argv[1], sys.argv[2], sys.argv[3] == "pass"
formulas = [line.strip() for line in open(path) if line.strip()]
translate("G(a -> F b)", kind)
if run:
    for text in formulas:
        translate(text, kind)
"""


def instructions(tree: Path, kind: str, what: str) -> int:
    """The instructions (callgrind's Ir) of one child process on ``tree``."""
    with tempfile.TemporaryDirectory() as tmp:
        script = Path(tmp) / "child.py"
        script.write_text(_CHILD)
        env = dict(os.environ, PYTHONPATH=str(tree), PYTHONHASHSEED="0")
        done = subprocess.run(["valgrind", "--tool=callgrind", "--callgrind-out-file=/dev/null", sys.executable,
                               str(script), kind, str(FORMULAS), what],
                              cwd=tmp, env=env, capture_output=True, text=True, check=True)
    found = re.search(r"Collected : (\d+)", done.stderr)
    if found is None:
        raise RuntimeError(f"no instruction count in valgrind's output:\n{done.stderr[-2000:]}")
    return int(found.group(1))


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("trees", nargs="*", type=Path, default=[ROOT], help="source trees to count (default: this one)")
    ap.add_argument("--type", default="tgba", choices=("tgba", "tba", "buchi", "ldba", "monitor"))
    args = ap.parse_args()
    print(f"literature pass ({FORMULAS.name}), type {args.type}, instructions (valgrind callgrind Ir)")
    print(f"{'tree':40} {'setup':>15} {'pass':>15} {'pass - setup':>15}")
    for tree in args.trees:
        setup = instructions(tree.resolve(), args.type, "setup")
        whole = instructions(tree.resolve(), args.type, "pass")
        print(f"{str(tree):40} {setup:15,} {whole:15,} {whole - setup:15,}", flush=True)


if __name__ == "__main__":
    main()
