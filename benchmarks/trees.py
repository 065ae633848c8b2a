"""Two trees of ``src/`` in one run: the helpers of ``benchmarks/exact.py``, ``house.py``, ``recorded.py`` and ``suite.py``.

An old implementation stays runnable: ``git archive REV src`` is unpacked into a
temporary folder, and each measurement runs in a fresh process with ``PYTHONPATH``
set to the old tree or to this one.  The scripts run there find a module under the
name it has in either house, before or after issue 21's move into layer folders
(``cga.scoring.fast`` or ``cga.scoring.fast``), so one script measures both.
"""

from __future__ import annotations

import json
import os
import statistics
import subprocess
import sys
import tarfile
import time
from collections.abc import Callable
from io import BytesIO
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
FIGURE1 = ROOT / "tests" / "data" / "figure1.scm"

#: ``find(*names)``: the first of a module's names that exists in the tree.
FIND = r"""
import importlib
def find(*names):
    for name in names:
        try:
            return importlib.import_module(name)
        except ModuleNotFoundError as e:
            if e.name is None or not name.startswith(e.name):
                raise
    raise ModuleNotFoundError(names[0])
"""

#: The kernel: CPU seconds per evaluation (this thread) of 64 random programs in the
#: paper's three configurations (noise-free, memo off), and of 8 of them on the ``noisy``
#: task's 200 assessment trials; and a digest of every result vector.
KERNEL = FIND + r"""
import hashlib, json, statistics, time
import numpy as np
fast = find("cga.scoring.fast", "cga.fast")  # relayer: keep
warm_up = find("cga.scoring.fast.evaluator", "cga.fast.evaluator").warm_up  # relayer: keep
random_population = find("cga.methods.ga", "cga.ga").random_population  # relayer: keep
draw_keys = find("cga.randomness").draw_keys
assessment_trials = find("cga.tasks.robustness", "cga.robustness").assessment_trials  # relayer: keep
load_task = find("cga.tasks").load_task
load_layout = find("cga.world.arena").load_layout
warm_up()
rng = np.random.default_rng(2026)
pop = random_population(rng, 64)
keys = draw_keys(rng, len(pop))
out, digest = {}, hashlib.sha256()
cases = [(f"config {c}", fast.FastEvaluator(load_layout(c), memo=False)) for c in "123"]
cases.append(("noisy, 200 trials", fast.FastEvaluator(assessment_trials(load_task("noisy"), trials=200), memo=False)))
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

#: Compiles (or loads) every kernel of the tree.
WARM_UP = FIND + 'find("cga.scoring.fast.evaluator", "cga.fast.evaluator").warm_up()  # relayer: keep\n'


def unpack(rev: str, where: Path, *paths: str) -> Path:
    """``paths`` of commit ``rev`` (all of its tree if none), unpacked under ``where``; returns ``where``."""
    data = subprocess.run(["git", "-C", str(ROOT), "archive", rev, *paths], check=True, capture_output=True).stdout
    with tarfile.open(fileobj=BytesIO(data)) as tar:
        tar.extractall(where, filter="data")
    return where


def old_tree(rev: str, where: Path) -> Path:
    """``src`` of commit ``rev``, unpacked under ``where``."""
    return unpack(rev, where, "src") / "src"


def tree_env(*paths: Path) -> dict[str, str]:
    """This process's environment with ``paths`` as ``PYTHONPATH``, and numba's in-tree cache
    (no ``NUMBA_CACHE_DIR``), so that each tree keeps its own compiled kernels."""
    env = {k: v for k, v in os.environ.items() if k != "NUMBA_CACHE_DIR"}
    env["PYTHONPATH"] = os.pathsep.join(str(p) for p in paths)
    return env


def run(src: Path, args: list[str]) -> tuple[float, str, str]:
    """``python ARGS`` with ``src`` on the path: wall seconds, stdout, stderr."""
    t0 = time.perf_counter()
    out = subprocess.run([sys.executable, *args], env=tree_env(src), check=True, capture_output=True, text=True)
    return time.perf_counter() - t0, out.stdout, out.stderr


def load_average() -> str:
    """``load average at the end: ...`` (the machine is shared: say how busy it was)."""
    try:
        load = os.getloadavg()
    except OSError:
        return ""
    return f"load average at the end: {load[0]:.1f} {load[1]:.1f} {load[2]:.1f} on {os.cpu_count()} cores"


Note = Callable[[str, float], None]


def alternate(trees: dict[str, Path], repeats: int, measure: Callable[[str, Path, Note], None],
              warm: bool = True) -> dict[str, dict[str, list[float]]]:
    """``measure(name, src, note)`` for each tree, alternately, ``repeats`` times; every
    figure noted, by tree and name.  ``warm``: compile (or load) each tree's kernels first."""
    if warm:
        for k, src in trees.items():
            t, _, _ = run(src, ["-c", WARM_UP])
            print(f"{k}: compiled (or loaded) the kernels in {t:.0f} s", flush=True)
    got: dict[str, dict[str, list[float]]] = {k: {} for k in trees}
    for _ in range(repeats):
        for k, src in trees.items():
            def note(name: str, value: float, k: str = k) -> None:
                got[k].setdefault(name, []).append(value)

            measure(k, src, note)
            print(k, {name: round(v[-1], 6) for name, v in got[k].items()}, flush=True)
    return got


def kernel(src: Path, note: Note) -> str:
    """:data:`KERNEL` in ``src``: notes the µs per evaluation of each case; the results' digest."""
    _, text, _ = run(src, ["-c", KERNEL])
    result = json.loads(text)
    for name, seconds in result["kernel"].items():
        note(f"kernel, {name} (µs per evaluation)", seconds * 1e6)
    return str(result["digest"])


def print_medians(got: dict[str, dict[str, list[float]]], header: str) -> None:
    """The median of each figure of the trees ``old`` and ``new``, and their ratio."""
    print(header)
    for name in got["old"]:
        o, n = statistics.median(got["old"][name]), statistics.median(got["new"][name])
        print(f"{name:48s} old {o:10.4g}  new {n:10.4g}  old/new {o / n:6.2f}x")
    print(load_average())
