"""CMA-ES's policies read at each decision against their tables (issue 24, "the study in half the time").

    python benchmarks/policies.py [--layout 2] [--seed 1] [--budget 22464] [--repeats 3]

One CMA-ES run (the study's settings, the seed of its run 1 on the layout): each step's
batch is scored both ways, alternately, in one process, and the two results must be equal
bit for bit (the run stops with an error if not):

* **table**: each network tabulated over the 20,402 readings (NumPy) and turned into the
  evaluator's arrays (:func:`cga.methods.cma_es.decode`), then the kernel runs the tables;
* **read**: each network packed once (:func:`cga.methods.cma_es.policies`) and read by the
  kernel at a state's first visit (:meth:`cga.scoring.fast.evaluator.ReactiveEvaluator.raw_policies`);
  a network the kernel cannot decide runs from its table.

It prints the thread CPU time per evaluation of each (median over the steps of the
per-step times, then the median over ``--repeats`` runs of the whole comparison), their
ratio, and the share of networks handed back to their tables.  The machine is shared and
noisy: quote the medians and the ratio.
"""

from __future__ import annotations

import argparse
import os
import statistics
import time

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")  # as benchmarks/neuro.py: cma's eigendecomposition

import numpy as np

from cga.controllers.reactive import Sensing
from cga.experiments.experiment import run_seed
from cga.methods.cma_es import CMAESConfig, cma_es, decode, policies
from cga.methods.method import PAPER_BUDGET
from cga.scoring.fast.evaluator import ReactiveEvaluator
from cga.world.arena import load_layout


def _one_run(layout: int, seed: int, budget: int) -> tuple[list[float], list[float], int, int]:
    """Per-step seconds per evaluation, table and read, and the networks handed back and scored."""
    settings = CMAESConfig()
    method = cma_es(settings, run_seed(seed, layout - 1, 1), budget)
    evaluator = ReactiveEvaluator(load_layout(layout), Sensing.READING)
    evaluator.raw(*decode(settings, np.zeros((1, 26))), np.zeros(1, dtype=np.uint64))   # compile or load the kernel
    table_s: list[float] = []
    read_s: list[float] = []
    handed = scored = 0
    while not method.done:
        batch, keys = method.ask()
        t0 = time.thread_time()
        arrays = decode(settings, batch)
        want = evaluator.raw(*arrays, keys)
        t1 = time.thread_time()
        nets, usable, period = policies(settings, batch)
        rows: list[int] = []

        def tables(r: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
            rows.extend(r.tolist())
            return decode(settings, batch[r])

        got = evaluator.raw_policies(nets, usable, period, keys, tables)
        t2 = time.thread_time()
        if not np.array_equal(got, want):
            raise SystemExit("the policies read at each decision differ from their tables")
        table_s.append((t1 - t0) / len(batch))
        read_s.append((t2 - t1) / len(batch))
        handed += len(rows)
        scored += len(batch)
        method.tell(evaluator(*arrays, keys))   # (outside the timed parts)
    return table_s, read_s, handed, scored


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--layout", type=int, default=2)
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument("--budget", type=int, default=PAPER_BUDGET)
    parser.add_argument("--repeats", type=int, default=3)
    args = parser.parse_args()
    tables, reads, ratios = [], [], []
    for _ in range(args.repeats):
        table_s, read_s, handed, scored = _one_run(args.layout, args.seed, args.budget)
        tables.append(statistics.median(table_s))
        reads.append(statistics.median(read_s))
        ratios.append(tables[-1] / reads[-1])
    print(f"CMA-ES on configuration {args.layout}, seed {args.seed}, {scored} evaluations, "
          f"{args.repeats} repeats (thread CPU time per evaluation, medians)")
    print("| table | read at each decision | table / read | handed back to their tables |")
    print("|---|---|---|---|")
    print(f"| {statistics.median(tables) * 1e6:,.0f} µs | {statistics.median(reads) * 1e6:,.0f} µs | "
          f"{statistics.median(ratios):.1f}x | {handed} of {scored} |")


if __name__ == "__main__":
    main()
