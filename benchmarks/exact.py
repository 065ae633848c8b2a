"""Issue 22's exact speed-ups, before and after, in one run.

    python benchmarks/exact.py                 # against the commit before them (88e59c8)
    python benchmarks/exact.py --against REV   # against any other commit
    python benchmarks/exact.py --old-src DIR   # against a copy of an old src/ (cp -a: its compiled kernels too)

The old implementation stays runnable (``benchmarks/trees.py``): ``git archive REV src``
is unpacked into a temporary folder (or ``--old-src`` is used), and every measurement
runs in fresh processes with ``PYTHONPATH`` set to the old or to this tree, alternately
(old, new, old, new, ...), each tree with numba's in-tree cache (the kernels are compiled, or
loaded, once before the first measurement).  Medians of the repeats, and their ratio
old / new, for:

* the kernel: CPU seconds per evaluation (this thread) of 64 random programs in the
  paper's three configurations (noise-free), and of the same programs on the
  ``noisy`` task's 200 assessment trials (the robustness column): the tight arc box,
  the early return in ``approach``, numba's ``error_model="numpy"`` and the reused
  light readings act here;
* making the ``unseen`` task's 200 test layouts a second time in one process (the
  per-process layout cache);
* importing ``cga.stats`` and computing a 95 % Wilson interval (scipy imported
  lazily), and ``cga decode`` of a program (no numba, scipy or matplotlib; the old
  ``cga --help`` fails on a ``%`` in a summary), wall time of a fresh process.

The results of the two trees are compared too: the kernel's result vectors must be
equal bit for bit, or the script stops.
"""

from __future__ import annotations

import argparse
import json
import tempfile
from pathlib import Path

from trees import FIGURE1, ROOT, Note, alternate, kernel, old_tree, print_medians, run

LAYOUTS = r"""
import json, time
from cga.tasks import load_task
task = load_task("unseen")
first = task.test_arenas()
t0 = time.perf_counter()
again = task.test_arenas()
print(json.dumps({"layouts": time.perf_counter() - t0, "same": first == again}))
"""

STATS = "import cga.stats; cga.stats.wilson_interval(7, 20)"


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--against", default="88e59c8", help="the old commit (default 88e59c8, before issue 22)")
    ap.add_argument("--old-src", type=Path, help="use this copy of an old src/ instead of --against")
    ap.add_argument("--repeats", type=int, default=3, help="alternations of old and new (default 3)")
    args = ap.parse_args()
    digests: dict[str, str] = {}

    def measure(k: str, src: Path, note: Note) -> None:
        digests[k] = kernel(src, note)
        _, text, _ = run(src, ["-c", LAYOUTS])
        layouts = json.loads(text)
        assert layouts["same"]
        note("unseen's 200 test layouts again (s)", layouts["layouts"])
        note("import cga.stats + a Wilson interval (s)", run(src, ["-c", STATS])[0])
        note("cga decode figure1.scm (s)", run(src, ["-m", "cga.cli", "decode", str(FIGURE1)])[0])
        if k == "new" and digests["old"] != digests["new"]:
            raise SystemExit("the kernels' results differ between the trees")

    with tempfile.TemporaryDirectory() as tmp:
        old = args.old_src.resolve() if args.old_src else old_tree(args.against, Path(tmp) / "old")
        got = alternate({"old": old, "new": ROOT / "src"}, args.repeats, measure)
    print_medians(got, f"median of {args.repeats}; old = {args.old_src or args.against}, new = this tree; "
                       "results bit-identical")


if __name__ == "__main__":
    main()
