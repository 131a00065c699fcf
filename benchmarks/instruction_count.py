"""Count the CPU instructions of the literature pass, for A/B comparisons on a noisy machine.

Usage: python benchmarks/instruction_count.py [--type tgba] [--spot] [TREE ...]

Wall-clock passes of ``benchmarks/literature.py`` vary by up to 1.6x here with the
machine's load, more than most single changes gain.  Valgrind's instruction count
(``callgrind``, Ir) of the same work is the same to a fraction of a percent whatever
else runs, so two source trees compare in any load.  For each TREE (a source
checkout, put on ``PYTHONPATH``; default: this one) it runs, each in a fresh process
under valgrind with ``PYTHONHASHSEED=0``:

* ``setup``: ``import ltlmon`` and one warm-up translation, as literature.py does
  before it times a pass;
* ``pass``: the same, then every formula of the literature set translated once.

and prints both counts, and the pass's own (``pass - setup``); with ``--spot``, Spot's
pass first (``spot.translate`` with literature.py's options per type) and each tree's
ratio to it: a proxy, steady under any load, for literature.py's time ratio (on the
thirteenth session's tree 3.2x Spot's instructions where the wall-clock runs gave
2.4-3.2x its time).  Instructions are not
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

from literature import SPOT_OPTIONS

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


# Spot's pass, with benchmarks/literature.py's options for the type (after the pass's arguments)
_SPOT_CHILD = """
import sys
import spot
path, run, options = sys.argv[2], sys.argv[3] == "pass", sys.argv[4:]
formulas = [line.strip() for line in open(path) if line.strip()]
spot.translate("G(a -> F b)", *options)
if run:
    for text in formulas:
        spot.translate(text, *options)
"""


def instructions(tree: Path | None, kind: str, what: str) -> int:
    """The instructions (callgrind's Ir) of one child process on ``tree`` (None: Spot's)."""
    with tempfile.TemporaryDirectory() as tmp:
        script = Path(tmp) / "child.py"
        script.write_text(_CHILD if tree is not None else _SPOT_CHILD)
        env = dict(os.environ, PYTHONHASHSEED="0")
        if tree is not None:
            env["PYTHONPATH"] = str(tree)
        done = subprocess.run(["valgrind", "--tool=callgrind", "--callgrind-out-file=/dev/null", sys.executable,
                               str(script), kind, str(FORMULAS), what, *(SPOT_OPTIONS[kind] if tree is None else ())],
                              cwd=tmp, env=env, capture_output=True, text=True, check=True)
    found = re.search(r"Collected : (\d+)", done.stderr)
    if found is None:
        raise RuntimeError(f"no instruction count in valgrind's output:\n{done.stderr[-2000:]}")
    return int(found.group(1))


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("trees", nargs="*", type=Path, default=[ROOT], help="source trees to count (default: this one)")
    ap.add_argument("--type", default="tgba", choices=("tgba", "tba", "buchi", "ldba", "monitor"))
    ap.add_argument("--spot", action="store_true",
                    help="count Spot's pass too (tgba, tba, buchi; needs spot) and each tree's ratio to it")
    args = ap.parse_args()
    if args.spot and args.type not in SPOT_OPTIONS:
        ap.error(f"--spot: Spot has no pass of type {args.type}")
    print(f"literature pass ({FORMULAS.name}), type {args.type}, instructions (valgrind callgrind Ir)")
    print(f"{'tree':40} {'setup':>15} {'pass':>15} {'pass - setup':>15}")
    reference = None
    if args.spot:
        setup, whole = instructions(None, args.type, "setup"), instructions(None, args.type, "pass")
        reference = whole - setup
        print(f"{'Spot ' + _spot_version():40} {setup:15,} {whole:15,} {reference:15,}", flush=True)
    for tree in args.trees:
        setup = instructions(tree.resolve(), args.type, "setup")
        whole = instructions(tree.resolve(), args.type, "pass")
        ratio = f"   {(whole - setup) / reference:.2f}x Spot's" if reference else ""
        print(f"{tree!s:40} {setup:15,} {whole:15,} {whole - setup:15,}{ratio}", flush=True)


def _spot_version() -> str:
    import spot

    return spot.version()


if __name__ == "__main__":
    main()
