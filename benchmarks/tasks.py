"""What one evaluation of each built-in task costs (issue 11, item 7).

    python benchmarks/tasks.py [--programs 128] [--repeats 5] [--tasks hard-maze,medium-maze]

For each built-in task, the compiled evaluator's thread CPU time per evaluation
(all the task's trials) on random programs (generation 0) and on evolved ones
(``tests/data/evolved.scm``, the best programs of a default ``cga reproduce``), memo
off: what the kernel costs.  And, in the same run, the ratio of one evaluation of K
trials to the K trials evaluated one by one (each by a one-trial evaluator of its
arena, with its trial's keys: the same work, bit for bit): the issue asks that K
trials cost at most K times one, and the kernel runs them all in one call.
The last column is each task's evolved-program cost over paper-2's, measured in
turns with it (issue 19: what a study on each task costs against the paper's).
Medians of ``--repeats``; the machine is shared and noisy.
"""

from __future__ import annotations

import argparse
import dataclasses
import statistics
import time
from collections.abc import Callable
from pathlib import Path

import numpy as np

from cga.scoring.fast import FastEvaluator
from cga.methods.ga import random_population
from cga.machine.programfile import parse_scheme_many
from cga.randomness import MASK64, TRIAL_STRIDE, draw_keys
from cga.tasks import BUILTIN_TASKS, load_task

EVOLVED = Path(__file__).parents[1] / "tests" / "data" / "evolved.scm"


def _median(fn: Callable[[], object], repeats: int) -> float:
    """The median of ``repeats`` thread-CPU timings of one call, seconds."""
    times = []
    for _ in range(repeats):
        t0 = time.thread_time()
        fn()
        times.append(time.thread_time() - t0)
    return statistics.median(times)


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--programs", type=int, default=128)
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--tasks", default=",".join(BUILTIN_TASKS), help="built-in tasks, comma-separated (default: all)")
    args = ap.parse_args()
    names = [t for t in args.tasks.split(",") if t]
    unknown = sorted(set(names) - set(BUILTIN_TASKS))
    if unknown:
        ap.error(f"--tasks: not built-in: {', '.join(unknown)}")
    rng = np.random.default_rng(2026)
    evolved = np.stack([p.to_array() for p in parse_scheme_many(EVOLVED.read_text())])
    pops = {"random": random_population(rng, args.programs), "evolved": evolved}
    print("| task | trials | random: µs per evaluation | evolved: µs per evaluation | "
          "K trials in one call / the K one by one, evolved | evolved, / paper-2's |")
    print("|---|---|---|---|---|---|")
    paper = FastEvaluator(load_task("paper-2").trials(), memo=False)
    paper.raw(evolved[:1], draw_keys(rng, 1))
    for name in names:
        trials = load_task(name).trials()
        whole = FastEvaluator(trials, memo=False)
        # trial t alone: a one-trial evaluator of its arena, with trial t's keys (the same work)
        alone = [FastEvaluator(dataclasses.replace(trials, arenas=(a,)), memo=False) for a in trials.arenas]
        cells = []
        for label, pop in pops.items():
            keys = draw_keys(rng, len(pop))
            whole.raw(pop[:1], keys[:1])
            cells.append(_median(lambda: whole.raw(pop, keys), args.repeats) / len(pop) * 1e6)
        keys = draw_keys(rng, len(evolved))
        per_trial = [keys + np.uint64((t * TRIAL_STRIDE) & MASK64) for t in range(trials.count)]  # wraps mod 2**64
        for ev, k in zip(alone, per_trial):
            ev.raw(evolved[:1], k[:1])
        ratios = []  # measured in turns, so that the machine's load falls on both alike
        for _ in range(args.repeats):
            k_trials = _median(lambda: whole.raw(evolved, keys), 1)
            separate = sum(_median(lambda: ev.raw(evolved, k), 1) for ev, k in zip(alone, per_trial))
            ratios.append(k_trials / separate)
        ratio = statistics.median(ratios)
        against = []  # this task's evaluation over paper-2's, in turns (the same programs and keys)
        for _ in range(args.repeats):
            against.append(_median(lambda: whole.raw(evolved, keys), 1) / _median(lambda: paper.raw(evolved, keys), 1))
        print(f"| {name} | {trials.count} | {cells[0]:.0f} | {cells[1]:.0f} | {ratio:.2f} | "
              f"{statistics.median(against):.2f} |", flush=True)


if __name__ == "__main__":
    main()
