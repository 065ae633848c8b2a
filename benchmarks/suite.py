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
import os
import statistics
import subprocess
import sys
import tarfile
import tempfile
import time
from io import BytesIO
from pathlib import Path

from trees import ROOT, WARM_UP, load_average

#: The test files whose time issue 22's suite changes act on (forked commands from a warm
#: parent, test_cli's commands forked, kills that stop in a write instead of slowed writes).
DEFAULT_FILES = ("tests/test_cli.py", "tests/tasks/test_robustness.py", "tests/methods/test_checkpoint.py",
                 "tests/experiments/test_folder.py", "tests/experiments/test_study.py")


def old_checkout(rev: str, where: Path) -> Path:
    """The tree of commit ``rev`` (the tests read the README, docs and examples too), unpacked under ``where``."""
    data = subprocess.run(["git", "-C", str(ROOT), "archive", rev], check=True, capture_output=True).stdout
    with tarfile.open(fileobj=BytesIO(data)) as tar:
        tar.extractall(where, filter="data")
    return where


def pytest_seconds(root: Path, test_file: str) -> float:
    """Wall seconds of ``pytest -q TEST_FILE`` in ``root`` with ``root/src`` on the path; fails if a test fails."""
    env = {k: v for k, v in os.environ.items() if k != "NUMBA_CACHE_DIR"}
    env["PYTHONPATH"] = f"{root / 'src'}{os.pathsep}{root}"
    t0 = time.perf_counter()
    done = subprocess.run([sys.executable, "-m", "pytest", "-q", "-p", "no:cacheprovider", "-o", "addopts=",
                           test_file], cwd=root, env=env, capture_output=True, text=True)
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
    with tempfile.TemporaryDirectory() as tmp:
        trees = {"old": old_checkout(args.against, Path(tmp) / "old"), "new": ROOT}
        for name, root in trees.items():
            env = {k: v for k, v in os.environ.items() if k != "NUMBA_CACHE_DIR"}
            env["PYTHONPATH"] = str(root / "src")
            t0 = time.perf_counter()
            subprocess.run([sys.executable, "-c", WARM_UP], env=env, check=True, capture_output=True)
            print(f"{name}: compiled (or loaded) the kernels in {time.perf_counter() - t0:.0f} s", flush=True)
        got: dict[str, dict[str, list[float]]] = {k: {f: [] for f in args.files} for k in trees}
        for _ in range(args.repeats):
            for name, root in trees.items():
                for f in args.files:
                    got[name][f].append(pytest_seconds(root, f))
                print(name, {f: round(v[-1], 1) for f, v in got[name].items()}, flush=True)
    print(f"median of {args.repeats}; old = {args.against}, new = this tree; wall seconds, one process each")
    total = {k: 0.0 for k in trees}
    for f in args.files:
        o, n = statistics.median(got["old"][f]), statistics.median(got["new"][f])
        total["old"] += o
        total["new"] += n
        print(f"{f:44s} old {o:7.1f}  new {n:7.1f}  old/new {o / n:5.2f}x")
    print(f"{'together':44s} old {total['old']:7.1f}  new {total['new']:7.1f}  old/new {total['old'] / total['new']:5.2f}x")
    print(load_average())


if __name__ == "__main__":
    main()
