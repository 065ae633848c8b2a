"""Issue 21's move into layer folders, before and after, in one run.

    python benchmarks/house.py                 # against the commit before issue 21 (5db1175)
    python benchmarks/house.py --against REV   # against any other commit
    python benchmarks/house.py --old-src DIR   # against a copy of an old src/
    python benchmarks/house.py --no-kernel     # start-up only (no compile)

As in ``benchmarks/exact.py`` (the helpers are ``benchmarks/trees.py``), every
measurement runs in a fresh process with ``PYTHONPATH`` set to the old or to this tree,
alternately (old, new, old, new, ...), and each script finds a module under its name
in either house.  Medians of the repeats, and their ratio old / new, for:

* start-up: wall time of a fresh process for ``cga --help`` and for ``cga decode`` of
  Figure 1's program, and how many modules each loads (``sys.modules``);
* the kernel (``trees.KERNEL``): CPU seconds per evaluation of 64 random programs in
  the paper's three configurations and of 8 of them on the ``noisy`` task's 200
  assessment trials (issue 21 item 3 must not cost speed).

The kernels' result vectors of the two trees must be equal bit for bit, or the
script stops.
"""

from __future__ import annotations

import argparse
import tempfile
from pathlib import Path

from trees import FIGURE1, ROOT, Note, alternate, kernel, old_tree, print_medians, run

#: ``cga ARGS`` as the console script runs it, then the number of modules it loaded.
COMMAND = r"""
import sys
from cga.cli import main
try:
    main(sys.argv[1:])
except SystemExit:
    pass
print(len(sys.modules), file=sys.stderr)
"""


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--against", default="5db1175", help="the old commit (default 5db1175, before issue 21)")
    ap.add_argument("--old-src", type=Path, help="use this copy of an old src/ instead of --against")
    ap.add_argument("--repeats", type=int, default=5, help="alternations of old and new (default 5)")
    ap.add_argument("--no-kernel", action="store_true", help="start-up only")
    args = ap.parse_args()
    digests: dict[str, str] = {}

    def measure(k: str, src: Path, note: Note) -> None:
        for label, cmd in (("cga --help", ["--help"]), ("cga decode figure1.scm", ["decode", str(FIGURE1)])):
            wall, _, err = run(src, ["-c", COMMAND, *cmd])
            note(f"{label} (s)", wall)
            note(f"{label} (modules loaded)", float(err.strip().splitlines()[-1]))
        if not args.no_kernel:
            digests[k] = kernel(src, note)
            if k == "new" and digests["old"] != digests["new"]:
                raise SystemExit("the kernels' results differ between the trees")

    with tempfile.TemporaryDirectory() as tmp:
        old = args.old_src.resolve() if args.old_src else old_tree(args.against, Path(tmp) / "old")
        got = alternate({"old": old, "new": ROOT / "src"}, args.repeats, measure, warm=not args.no_kernel)
    print_medians(got, f"median of {args.repeats}; old = {args.old_src or args.against}, new = this tree"
                       + ("" if args.no_kernel else "; kernel results bit-identical"))


if __name__ == "__main__":
    main()
