"""The CGA against random search on the tasks that tell methods apart (issue 11).

For each task (``unseen``, ``trap``, ``noisy``, ``wall-following``) and each of 15
seeds: one CGA run with the paper's settings (64 x 351 = 22,464 evaluations, §IV.D) and one random search
with the same budget (22,464 random programs made as generation 0 is, the best by
training fitness kept).  Both best programs are then judged on 200 trials they were
not scored on (:func:`cga.tasks.robustness.assess`: the hidden test layouts of ``unseen``,
fresh noise of ``noisy``, and for the noise-free ``trap`` and ``wall-following`` their
one trial, which is their training trial).  Wall following succeeds at half the timer
(``cga.scoring.trials.WALL_SUCCESS``); its training fitness is ticks moving along a wall.  The table gives, per method and task, the median test success rate
over the seeds with its IQR, the seeds whose best program succeeds in at least half
of its test trials (with a 95 % Wilson interval), the two-sided Mann-Whitney U
p-value of the test success rates (CGA against random search) and the Vargha-Delaney
A12 (the chance that a CGA seed's rate beats a random-search seed's, ties half).

Seeds: the CGA run of seed ``s`` on task slot ``k`` uses ``SeedSequence(s, spawn_key=(k, 1))``
(as ``cga evolve`` would), random search ``SeedSequence(s, spawn_key=(k, 30000))``;
the assessment uses seed ``s``.  Nothing here is tuned; the settings are the paper's.

    python examples/tasks_cga_vs_random.py OUT_DIR [--seeds 15] [--workers 2]

writes ``OUT_DIR/results.jsonl`` (a line per run, as it finishes), ``OUT_DIR/results.json``
and ``OUT_DIR/table.md`` (it refuses an existing OUT_DIR); ``--skip TASK:METHOD`` leaves
cells out, ``--only-seeds 7,8`` runs only those seeds (to finish a study in parts), and
``--table A.jsonl B.jsonl`` prints the table of the runs of several parts (each run
is the same whichever part ran it).
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import time
from concurrent.futures import ProcessPoolExecutor, as_completed
from pathlib import Path

import numpy as np

from cga.experiments.experiment import run_seed
from cga.scoring.fast import FastEvaluator
from cga.files import atomic_write_text, stdout_closed
from cga.methods.ga import CyclicGA, GAConfig, random_population
from cga.machine.program import Program
from cga.randomness import draw_keys
from cga.tasks.robustness import assess
from cga.stats import SuccessRate, mann_whitney, median_iqr, vargha_delaney_a12
from cga.tasks import load_task

TASKS = ("unseen", "trap", "noisy", "wall-following")
RANDOM_KEY = 30_000


def one(task_name: str, slot: int, seed: int, method: str) -> dict[str, object]:
    task = load_task(task_name)
    trials = task.trials()
    evaluate = FastEvaluator(trials)
    cfg = GAConfig()
    budget = cfg.population * (cfg.generations + 1)
    if method == "cga":
        ga = CyclicGA(cfg, evaluate, run_seed(seed, slot, 1))
        last = ga.run()[-1]
        best, fitness = last.best_program, last.best
    else:
        rng = np.random.default_rng(np.random.SeedSequence(seed, spawn_key=(slot, RANDOM_KEY)))
        best, fitness = None, -np.inf
        for _ in range(budget // cfg.population):
            pop = random_population(rng, cfg.population)
            scores = evaluate(pop, draw_keys(rng, len(pop)))
            i = int(np.argmax(scores.fitness))
            if scores.fitness[i] > fitness:
                best, fitness = pop[i].copy(), float(scores.fitness[i])
    judged = assess(Program.from_array(best), task, trials=200 if task.generator or not task.noise.silent else 1,
                    seed=seed)[0]
    return {"task": task_name, "seed": seed, "method": method, "evaluations": budget,
            "training_fitness": float(fitness), "test_successes": judged.success.successes,
            "test_trials": judged.success.trials, "program": np.asarray(best).tolist()}


def table(results: list[dict[str, object]]) -> str:
    lines = ["| task | method | test success, median (IQR) | seeds with >= 50 % test success (95 % CI) | "
             "training fitness, median | Mann-Whitney p, A12 (CGA vs random) |",
             "|---|---|---|---|---|---|"]
    for task in TASKS:
        rates = {}
        for method in ("cga", "random"):
            rows = [r for r in results if r["task"] == task and r["method"] == method]
            rates[method] = [r["test_successes"] / r["test_trials"] for r in rows]
        if not rates["cga"] or not rates["random"]:
            continue
        p = mann_whitney(rates["cga"], rates["random"])
        a12 = vargha_delaney_a12(rates["cga"], rates["random"])
        for method in ("cga", "random"):
            rows = [r for r in results if r["task"] == task and r["method"] == method]
            med, q1, q3 = median_iqr(rates[method])
            good = SuccessRate.of(sum(x >= 0.5 for x in rates[method]), len(rows))
            fit = median_iqr([r["training_fitness"] for r in rows])[0]
            lines.append(f"| {task} | {'CGA' if method == 'cga' else 'random search'} ({len(rows)} seeds) | "
                         f"{med:.0%} ({q1:.0%}-{q3:.0%}) "
                         f"| {good.text()} | {fit:.1f} | {p:.2g}, {a12:.2f} |")
    return "\n".join(lines) + "\n"


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("out", type=Path, nargs="?")
    ap.add_argument("--seeds", type=int, default=15)
    ap.add_argument("--workers", type=int, default=os.cpu_count() or 1)
    ap.add_argument("--only-seeds", default="", help="comma-separated seeds to run of the --seeds (default: all)")
    ap.add_argument("--skip", default="", help="comma-separated TASK:METHOD cells not to run (e.g. noisy:cga)")
    ap.add_argument("--table", nargs="+", type=Path, metavar="RESULTS.jsonl",
                    help="only write the table of these results files (of runs done before)")
    args = ap.parse_args()
    if args.table:
        rows = [json.loads(line) for f in args.table for line in f.read_text().splitlines() if line.strip()]
        results = list({(r["task"], r["method"], r["seed"]): r for r in rows}.values())  # a cell run twice is the same
        results.sort(key=lambda r: (TASKS.index(r["task"]), r["method"], r["seed"]))
        print(table(results))
        return 0
    if args.out is None:
        ap.error("give OUT_DIR (or --table)")
    if args.out.exists():
        print(f"{args.out} exists; give a new folder", file=sys.stderr)
        return 2
    args.out.mkdir(parents=True)
    # the slowest first (the noisy robot's CGA runs every opcode of its tight loops), so that
    # the workers stay busy to the end; each result is kept as it comes (results.jsonl)
    skip = {tuple(s.split(":")) for s in args.skip.split(",") if s}
    seeds = [int(s) for s in args.only_seeds.split(",") if s] or list(range(1, args.seeds + 1))
    jobs = [(task, slot, seed, method) for slot, task in reversed(list(enumerate(TASKS)))
            for method in ("cga", "random") for seed in seeds if (task, method) not in skip]
    t0 = time.perf_counter()
    results = []
    with ProcessPoolExecutor(args.workers) as pool, open(args.out / "results.jsonl", "a") as log:
        futures = [pool.submit(one, *job) for job in jobs]
        for future in as_completed(futures):
            results.append(future.result())
            log.write(json.dumps(results[-1]) + "\n")
            log.flush()
    results.sort(key=lambda r: (TASKS.index(r["task"]), r["method"], r["seed"]))
    wall = time.perf_counter() - t0
    atomic_write_text(args.out / "results.json", json.dumps({"wall_s": wall, "results": results}, indent=1) + "\n")
    workers = f"{args.workers} worker" + ("s" if args.workers != 1 else "")
    text = table(results) + f"\n{len(jobs)} runs, {wall:.0f} s wall with {workers}.\n"
    atomic_write_text(args.out / "table.md", text)
    print(text)
    return 0


if __name__ == "__main__":
    try:
        status = main()
        sys.stdout.flush()
    except BrokenPipeError:  # the reader of standard output quit (... --table R | head)
        status = stdout_closed()
    raise SystemExit(status)
