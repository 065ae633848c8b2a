"""The readable reference executor (``cga.machine.executor``), an old commit's and this tree's, in one run.

    python benchmarks/reference.py                   # against c44a346, before the executor named its enum members
    python benchmarks/reference.py --against REV     # against any other commit

The reference is the specification that the compiled kernel is tested against, and most of
the test suite's time (``tests/scoring/fast/test_evaluator.py``). This runs it, recorded,
on programs like the differential tests' (100 random programs, every other one of the 512
single-instruction programs that loop to the timer, and every third evolved program of
``tests/data/evolved.scm``) in the paper's three layouts, with a 25 s timer, the paper's
light instruction and the plain light test, in a fresh process per tree, the old tree's
``src`` and this one's alternately (``benchmarks/trees.py``). It prints the median wall
seconds of each tree and their ratio, and stops if the two trees' records differ (a digest
of every evaluation's ``repr``, events included).
"""

from __future__ import annotations

import argparse
import json
import tempfile
from pathlib import Path

from trees import ROOT, Note, alternate, old_tree, print_medians, run

SCRIPT = r"""
import hashlib, json, sys, time
from pathlib import Path
import numpy as np
from cga.machine.executor import run_program
from cga.machine.program import Program
from cga.machine.programfile import parse_scheme_many
from cga.methods.ga import random_population
from cga.world.arena import load_layout
from cga.world.robot import RobotModel

rng = np.random.default_rng(19)
programs = [Program.from_array(p) for p in random_population(rng, 100)]
programs += [Program.from_array(np.array([[0] + [c] * 6] * 7)) for c in range(0, 512, 2)]
programs += parse_scheme_many(Path(sys.argv[1]).read_text())[::3]
keys = [int(k) for k in rng.integers(0, 2**63, size=len(programs))]
digest = hashlib.sha256()
t0 = time.perf_counter()
for robot in (RobotModel(timer_ticks=2500.0), RobotModel(timer_ticks=2500.0, light_test="plain")):
    for layout in ("1", "2", "3"):
        arena = load_layout(layout)
        for program, key in zip(programs, keys):
            digest.update(repr(run_program(program, arena, robot, key, record=True)).encode())
print(json.dumps({"seconds": time.perf_counter() - t0, "runs": 6 * len(programs), "digest": digest.hexdigest()}))
"""


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--against", default="c44a346", help="the old commit (default c44a346)")
    ap.add_argument("--repeats", type=int, default=3, help="alternations of old and new (default 3)")
    args = ap.parse_args()
    digests: dict[str, str] = {}
    evolved = str(ROOT / "tests" / "data" / "evolved.scm")

    def measure(k: str, src: Path, note: Note) -> None:
        _, text, _ = run(src, ["-c", SCRIPT, evolved])
        got = json.loads(text)
        note(f"reference, {got['runs']} recorded runs (s)", got["seconds"])
        if digests.setdefault(k, got["digest"]) != got["digest"]:
            raise SystemExit(f"{k}: the records differ from one repeat to the next")
        if k == "new" and digests["old"] != digests["new"]:
            raise SystemExit("the two trees' records differ")

    with tempfile.TemporaryDirectory() as tmp:
        old = old_tree(args.against, Path(tmp) / "old")
        got = alternate({"old": old, "new": ROOT / "src"}, args.repeats, measure, warm=False)
    print_medians(got, f"median of {args.repeats}; old = {args.against}, new = this tree; wall seconds; "
                       "records identical")


if __name__ == "__main__":
    main()
