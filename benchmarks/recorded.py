"""The differential tests' two sides, before and after, in one run (issue 22: the suite's time).

    python benchmarks/recorded.py                  # against cf0060d (before the change)
    python benchmarks/recorded.py --against REV    # against any other commit

``tests/scoring/fast/test_evaluator.py`` runs each program twice with its events recorded:
in the compiled kernel (``FastEvaluator.run(record=True)``, the kernel's event rows turned
into :class:`cga.world.evaluation.Event` records) and in the readable reference
(``run_program(record=True)``), and compares them.  This measures both, per program, as
that test runs them: the 200 random programs and 25 evolved ones of its plain-light case
in configuration 2 with the 2,500-tick timer, old and new trees alternately in fresh
processes (``benchmarks/trees.py``), CPU seconds of this thread, medians of the repeats.
The events of both sides and both trees are compared by digest: the script stops if
they differ.
"""

from __future__ import annotations

import argparse
import json
import tempfile
from pathlib import Path

from trees import ROOT, Note, alternate, old_tree, print_medians, run

SIDES = r"""
import hashlib, json, sys, time
from pathlib import Path
import numpy as np
from cga.machine.executor import run_program
from cga.machine.program import Program
from cga.machine.programfile import parse_scheme_many
from cga.methods.ga import random_population
from cga.randomness import draw_keys
from cga.scoring.fast import FastEvaluator
from cga.world.arena import load_layout
from cga.world.robot import RobotModel
robot = RobotModel(timer_ticks=2500.0, light_test="plain")
evolved = parse_scheme_many((Path(sys.argv[1]) / "tests" / "data" / "evolved.scm").read_text())
rng = np.random.default_rng(19)
programs = [Program.from_array(p) for p in random_population(rng, 200)] + evolved[1::6]
keys = [int(k) for k in draw_keys(rng, len(programs))]
arena = load_layout("2")
fast = FastEvaluator(arena, robot)
fast.run(programs[0], keys[0], record=True)
out, digests = {}, {}
for name, side in (("kernel", lambda p, k: fast.run(p, k, record=True)),
                   ("reference", lambda p, k: run_program(p, arena, robot, k, record=True))):
    t0 = time.thread_time()
    records = [side(p, k) for p, k in zip(programs, keys)]
    out[name] = (time.thread_time() - t0) / len(programs)
    digests[name] = hashlib.sha256(repr(records).encode()).hexdigest()
print(json.dumps({"seconds": out, "digests": digests, "events": sum(len(r.events) for r in records)}))
"""


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--against", default="cf0060d", help="the old commit (default cf0060d, before the change)")
    ap.add_argument("--repeats", type=int, default=3, help="alternations of old and new (default 3)")
    args = ap.parse_args()
    digests: dict[str, dict[str, str]] = {}

    def measure(k: str, src: Path, note: Note) -> None:
        _, text, _ = run(src, ["-c", SIDES, str(ROOT)])
        result = json.loads(text)
        if len(set(result["digests"].values())) != 1:
            raise SystemExit(f"{k}: the kernel's records differ from the reference's")
        digests[k] = result["digests"]
        if "old" in digests and "new" in digests and digests["old"] != digests["new"]:
            raise SystemExit("the records differ between the trees")
        for side, seconds in result["seconds"].items():
            note(f"{side}, recorded run (ms per program)", seconds * 1e3)
        note("both sides (ms per program)", sum(result["seconds"].values()) * 1e3)

    with tempfile.TemporaryDirectory() as tmp:
        old = old_tree(args.against, Path(tmp) / "old")
        got = alternate({"old": old, "new": ROOT / "src"}, args.repeats, measure)
    print_medians(got, f"median of {args.repeats}; old = {args.against}, new = this tree; "
                       "225 programs in configuration 2, plain light test, 2,500-tick timer; records equal")


if __name__ == "__main__":
    main()
