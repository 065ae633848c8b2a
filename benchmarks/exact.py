"""Issue 22's exact speed-ups, before and after, in one run.

    python benchmarks/exact.py                 # against the commit before them (88e59c8)
    python benchmarks/exact.py --against REV   # against any other commit
    python benchmarks/exact.py --old-src DIR   # against a copy of an old src/ (cp -a: its compiled kernels too)

The old implementation stays runnable: ``git archive REV src`` is unpacked into a
temporary folder (or ``--old-src`` is used), and every measurement runs in fresh
processes with ``PYTHONPATH`` set to the old or to this tree, alternately (old, new,
old, new, ...), each tree with numba's in-tree cache (the kernels are compiled, or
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
import os
import statistics
import subprocess
import sys
import tarfile
import tempfile
import time
from io import BytesIO
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
FIGURE1 = ROOT / "tests" / "data" / "figure1.scm"

KERNEL = r"""
import hashlib, json, statistics, time
import numpy as np
from cga.fast import FastEvaluator
from cga.fast.evaluator import warm_up
from cga.ga import random_population
from cga.randomness import draw_keys
from cga.robustness import assessment_trials
from cga.tasks import load_task
from cga.world.arena import load_layout
warm_up()
rng = np.random.default_rng(2026)
pop = random_population(rng, 64)
keys = draw_keys(rng, len(pop))
out, digest = {}, hashlib.sha256()
cases = [(f"config {c}", FastEvaluator(load_layout(c), memo=False)) for c in "123"]
cases.append(("noisy, 200 trials", FastEvaluator(assessment_trials(load_task("noisy"), trials=200), memo=False)))
for name, ev in cases:
    n = len(pop) if ev.trials.count == 1 else 8
    raw = ev.raw(pop[:n], keys[:n])
    digest.update(raw.tobytes())
    times = []
    for _ in range(5 if n == len(pop) else 1):
        t0 = time.thread_time()
        ev.raw(pop[:n], keys[:n])
        times.append(time.thread_time() - t0)
    out[name] = statistics.median(times) / n
print(json.dumps({"kernel": out, "digest": digest.hexdigest()}))
"""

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


def _old_tree(rev: str, where: Path) -> Path:
    """``src`` of commit ``rev``, unpacked under ``where``."""
    data = subprocess.run(["git", "-C", str(ROOT), "archive", rev, "src"], check=True, capture_output=True).stdout
    with tarfile.open(fileobj=BytesIO(data)) as tar:
        tar.extractall(where, filter="data")
    return where / "src"


def _run(src: Path, args: list[str]) -> tuple[float, str]:
    env = {k: v for k, v in os.environ.items() if k != "NUMBA_CACHE_DIR"}
    env["PYTHONPATH"] = str(src)
    t0 = time.perf_counter()
    out = subprocess.run([sys.executable, *args], env=env, check=True, capture_output=True, text=True)
    return time.perf_counter() - t0, out.stdout


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--against", default="88e59c8", help="the old commit (default 88e59c8, before issue 22)")
    ap.add_argument("--old-src", type=Path, help="use this copy of an old src/ instead of --against")
    ap.add_argument("--repeats", type=int, default=3, help="alternations of old and new (default 3)")
    args = ap.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        old = args.old_src.resolve() if args.old_src else _old_tree(args.against, Path(tmp) / "old")
        trees = {"old": old, "new": ROOT / "src"}
        for k in trees:
            t, _ = _run(trees[k], ["-c", "from cga.fast.evaluator import warm_up; warm_up()"])
            print(f"{k}: compiled the kernels in {t:.0f} s", flush=True)
        got: dict[str, dict[str, list[float]]] = {k: {} for k in trees}
        digests = {}
        for _ in range(args.repeats):
            for k in trees:
                def note(name: str, value: float) -> None:
                    got[k].setdefault(name, []).append(value)

                _, text = _run(trees[k], ["-c", KERNEL])
                result = json.loads(text)
                digests[k] = result["digest"]
                for name, seconds in result["kernel"].items():
                    note(f"kernel, {name} (µs per evaluation)", seconds * 1e6)
                _, text = _run(trees[k], ["-c", LAYOUTS])
                layouts = json.loads(text)
                assert layouts["same"]
                note("unseen's 200 test layouts again (s)", layouts["layouts"])
                note("import cga.stats + a Wilson interval (s)", _run(trees[k], ["-c", STATS])[0])
                note("cga decode figure1.scm (s)", _run(trees[k], ["-m", "cga.cli", "decode", str(FIGURE1)])[0])
                print(k, {name: round(v[-1], 6) for name, v in got[k].items()}, flush=True)
            if digests["old"] != digests["new"]:
                raise SystemExit("the kernels' results differ between the trees")
        print(f"median of {args.repeats}; old = {args.old_src or args.against}, new = this tree; "
              "results bit-identical")
        for name in got["old"]:
            old, new = statistics.median(got["old"][name]), statistics.median(got["new"][name])
            print(f"{name:48s} old {old:10.4g}  new {new:10.4g}  old/new {old / new:6.2f}x")
    try:
        load = os.getloadavg()
        print(f"load average at the end: {load[0]:.1f} {load[1]:.1f} {load[2]:.1f} on {os.cpu_count()} cores")
    except OSError:
        pass


if __name__ == "__main__":
    main()
