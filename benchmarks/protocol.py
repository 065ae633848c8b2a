"""What the paper's protocol costs, piece by piece, and what each speed-up buys.

    python benchmarks/protocol.py               # kernel, memo, fixed costs, one evolve (~3 min)
    python benchmarks/protocol.py --protocol    # also `cga reproduce` at 1 and 2 workers (~2 min more)
    python benchmarks/protocol.py --jobs        # also each run and baseline of the protocol on its own (~40 s)

Every comparison is a ratio of two ways measured in this one run on the same work
(memo on / off, threads / processes / one worker); times are medians of repeats,
CPU time of this thread for the kernel (the machine is shared and noisy), wall time
for whole commands.  Prints:

* the kernel's cost of one evaluation in µs and its rate in simulated events per
  second, for random (generation 0) and evolved (generation 350, seed 1, run 1)
  populations of each configuration;
* one GA run per configuration with the exact memo on and off: its hit rate and the
  speed-up (the runs are checked equal);
* fixed costs: importing the package (and matplotlib), loading the compiled kernel
  from numba's cache in a fresh process, one trajectory PNG, one fitness plot;
* one ``evolve_run`` of configuration 2 with 1 worker, 2 threads and 2 processes;
* with ``--protocol``: ``cga reproduce`` (15 runs + 3 x 22,400 random programs) at
  1 and 2 workers, wall time;
* with ``--jobs``: the CPU time of each of the protocol's 15 runs (with its memo hit
  rate) and 3 random baselines, one after another in this process.
"""

from __future__ import annotations

import argparse
import statistics
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable
from pathlib import Path

import numpy as np

from cga.scoring.evaluator import PooledEvaluator
from cga.experiments.pools import local_pool
from cga.experiments.experiment import ExperimentConfig, RunTask, evolve_run, random_baseline, run_seed
from cga.scoring.fast import FastEvaluator
from cga.scoring.fast.evaluator import OUT_FIELDS, warm_up
from cga.methods.ga import CyclicGA, GAConfig, random_population
from cga.randomness import draw_keys
from cga.world.arena import load_layout
from cga.world.robot import RobotModel

EVENTS = OUT_FIELDS.index("simulated_events")


def _median(fn: Callable[[], object], repeats: int, clock: Callable[[], float] = time.perf_counter) -> float:
    times = []
    for _ in range(repeats):
        t0 = clock()
        fn()
        times.append(clock() - t0)
    return statistics.median(times)


def _fresh(code: str) -> float:
    """Seconds a fresh interpreter takes to run ``code`` (median of 3)."""
    return _median(lambda: subprocess.run([sys.executable, "-c", code], check=True), 3)


def kernel() -> None:
    rng = np.random.default_rng(2026)
    for layout in ("1", "2", "3"):
        arena = load_layout(layout)
        evaluator = FastEvaluator(arena, memo=False)
        ga = CyclicGA(GAConfig(), evaluator, run_seed(1, int(layout) - 1, 1))
        ga.run()
        for label, pop in (("random", random_population(rng, 640)), ("evolved", ga.population)):
            keys = draw_keys(rng, len(pop))
            out = evaluator.raw(pop, keys)[:, 0]
            t = _median(lambda: evaluator.raw(pop, keys), 5, time.thread_time)
            print(f"kernel, config{layout}, {label:7s}: {t / len(pop) * 1e6:7.1f} µs per evaluation, "
                  f"{out[:, EVENTS].sum() / t / 1e6:5.1f} M simulated events/s", flush=True)


def memo() -> None:
    for layout in ("1", "2", "3"):
        arena = load_layout(layout)
        times, results = {}, {}
        for on in (True, False):
            def run() -> None:
                evaluator = FastEvaluator(arena, memo=on)
                ga = CyclicGA(GAConfig(), evaluator, run_seed(1, int(layout) - 1, 1))
                results[on] = ([(r.best, r.mean) for r in ga.run()], evaluator.memo)
            times[on] = _median(run, 3, time.thread_time)
        assert results[True][0] == results[False][0], "the memo changed a result"
        m = results[True][1]
        assert m is not None
        print(f"memo, config{layout}: {m.hits / m.lookups:5.1%} of {m.lookups} evaluations found; "
              f"GA run {times[False]:.2f} s without, {times[True]:.2f} s with: {times[False] / times[True]:.2f}x",
              flush=True)


def fixed_costs() -> None:
    print(f"fixed: python -c 'import cga.experiments.experiment' {_fresh('import cga.experiments.experiment'):.2f} s wall; "
          f"python -c 'pass' {_fresh('pass'):.2f} s", flush=True)
    load = _fresh("from cga.scoring.fast.evaluator import warm_up; warm_up()") - _fresh("import cga.scoring.fast.evaluator")
    print(f"fixed: loading the compiled kernel from the cache {load:.2f} s per process", flush=True)
    from cga.machine.executor import run_program
    from cga.machine.program import Program
    from cga.view.report import plot_fitness, render_trajectory

    arena = load_layout(2)
    ga = CyclicGA(GAConfig(generations=30), FastEvaluator(arena), run_seed(1, 1, 1))
    history = ga.run()
    evaluation = run_program(Program.from_array(history[-1].best_program), arena, None, history[-1].best_key,
                             record=True)
    png = _median(lambda: render_trajectory(evaluation, arena, RobotModel(), "t"), 5)
    with tempfile.TemporaryDirectory() as d:
        fit = _median(lambda: plot_fitness([np.array([r.best for r in history])] * 5, Path(d) / "f.png", "t"), 5)
    print(f"fixed: one trajectory PNG {png:.3f} s, one fitness plot {fit:.3f} s", flush=True)


def one_evolve() -> None:
    cfg = ExperimentConfig(baseline_programs=0, checkpoint_every=0)
    arena = load_layout(2)

    def ga_with(evaluate) -> None:  # type: ignore[no-untyped-def]
        CyclicGA(cfg.ga, evaluate, run_seed(1, 1, 1)).run()

    one = _median(lambda: ga_with(FastEvaluator(arena)), 3)
    threads = _median(lambda: ga_with(FastEvaluator(arena, threads=2)), 3)
    with local_pool(2) as pool:
        procs = _median(lambda: ga_with(PooledEvaluator(FastEvaluator(arena), pool, parts=8)), 3)
    print(f"one evolve (config 2, 350 generations, memo on): 1 worker {one:.2f} s, 2 threads {threads:.2f} s "
          f"({one / threads:.2f}x), 2 processes {procs:.2f} s ({one / procs:.2f}x) wall", flush=True)
    with tempfile.TemporaryDirectory() as d:
        t0 = time.perf_counter()
        evolve_run(RunTask("2", 1, 1, cfg, str(Path(d) / "r")))
        print(f"one evolve_run with its files (trajectory, plot, replay): {time.perf_counter() - t0:.2f} s", flush=True)


def jobs() -> None:
    cfg = ExperimentConfig()
    for slot, layout in enumerate(("1", "2", "3")):
        times, rates = [], []
        for run in range(1, cfg.runs + 1):
            with tempfile.TemporaryDirectory() as d:
                t0 = time.thread_time()
                out = evolve_run(RunTask(layout, slot, run, cfg, str(Path(d) / "r")))
                times.append(time.thread_time() - t0)
                rates.append(out.memo_hits / out.evaluations)
        t0 = time.thread_time()
        random_baseline(layout, slot, cfg)
        baseline = time.thread_time() - t0
        print(f"jobs, config{layout}: runs {' '.join(f'{t:.2f}' for t in times)} s (sum {sum(times):.1f} s), "
              f"memo {' '.join(f'{r:.0%}' for r in rates)}; random baseline {baseline:.2f} s", flush=True)


def protocol() -> None:
    for workers in (1, 2):
        with tempfile.TemporaryDirectory() as out:
            t0 = time.perf_counter()
            subprocess.run([sys.executable, "-m", "cga.cli", "reproduce", "--out", str(Path(out) / "r"),
                            "--workers", str(workers), "--quiet"], check=True, capture_output=True)
            print(f"protocol: cga reproduce, {workers} worker(s): {time.perf_counter() - t0:.1f} s wall", flush=True)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--protocol", action="store_true", help="also time the full reproduce protocol")
    ap.add_argument("--jobs", action="store_true", help="also time each run and baseline of the protocol")
    args = ap.parse_args()
    warm_up()
    kernel()
    memo()
    fixed_costs()
    one_evolve()
    if args.jobs:
        jobs()
    if args.protocol:
        protocol()


if __name__ == "__main__":
    main()
