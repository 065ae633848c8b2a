"""Issue 22's suite time: test files of an old commit and of this tree, in one run.

    python benchmarks/suite.py                        # the files the kill and fork changes touched, against ea726bb
    python benchmarks/suite.py --against REV FILE...  # any test files, against any commit

The old commit's tree is unpacked into a temporary folder (``git archive``); each test file then runs with ``pytest`` in a fresh
process, in one process (no xdist), with the tree's own ``src`` on the path, the old tree
and this one alternately (old, new, old, new, ...).  Each tree's kernels are compiled, or
loaded, before the first measurement.  It prints the median wall seconds of each file in
each tree and their ratio old / new, and fails if a file's tests fail in either tree.

The machine is shared and its speed drifts by a fifth within minutes (the whole suite
took 5:16 and 6:12 on the same code an hour apart), so the ratio of two trees measured in
turn is what to quote, not a suite's wall time.
"""

from __future__ import annotations

import argparse
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from trees import ROOT, Note, alternate, print_medians, tree_env, unpack

#: The test files whose time issue 22's suite changes act on (forked commands from a warm
#: parent, test_cli's commands forked, kills that stop in a write instead of slowed writes).
DEFAULT_FILES = ("tests/test_cli.py", "tests/tasks/test_robustness.py", "tests/methods/test_checkpoint.py",
                 "tests/experiments/test_folder.py", "tests/experiments/test_study.py")


def pytest_seconds(root: Path, test_file: str) -> float:
    """Wall seconds of ``pytest -q TEST_FILE`` in ``root`` with ``root/src`` on the path; fails if a test fails."""
    t0 = time.perf_counter()
    done = subprocess.run([sys.executable, "-m", "pytest", "-q", "-p", "no:cacheprovider", "-o", "addopts=",
                           test_file], cwd=root, env=tree_env(root / "src", root), capture_output=True, text=True)
    seconds = time.perf_counter() - t0
    if done.returncode != 0:
        raise SystemExit(f"{root}: {test_file} failed:\n{done.stdout[-3000:]}")
    return seconds


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("files", nargs="*", default=list(DEFAULT_FILES), help="test files (default: the changed ones)")
    ap.add_argument("--against", default="ea726bb", help="the old commit (default ea726bb, before these changes)")
    ap.add_argument("--repeats", type=int, default=3, help="alternations of old and new (default 3)")
    args = ap.parse_args()

    def measure(_: str, src: Path, note: Note) -> None:
        for f in args.files:
            note(f, pytest_seconds(src.parent, f))

    with tempfile.TemporaryDirectory() as tmp:
        old = unpack(args.against, Path(tmp) / "old")  # the whole tree: the tests read the README, docs, examples
        got = alternate({"old": old / "src", "new": ROOT / "src"}, args.repeats, measure)
    print_medians(got, f"median of {args.repeats}; old = {args.against}, new = this tree; wall seconds of "
                       "pytest, one process each")
    old_s, new_s = (sum(statistics.median(v) for v in got[k].values()) for k in ("old", "new"))
    print(f"{'together (the sum of the medians)':48s} old {old_s:10.4g}  new {new_s:10.4g}  old/new {old_s / new_s:6.2f}x")


if __name__ == "__main__":
    main()
