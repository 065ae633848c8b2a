"""Networks read at each decision against their tables (issue 24, "the study in half the time").

    python benchmarks/policies.py [--method cma-es|neat] [--layout 2] [--seed 1] [--budget 22464] [--repeats 3]

One run of CMA-ES or of feed-forward NEAT (the study's settings, the seed of its run 1 on
the layout): each step's batch is scored both ways, alternately, in one process, and the
two results must be equal bit for bit (the run stops with an error if not):

* **table**: each network tabulated over the 20,402 readings (NumPy) and turned into the
  evaluator's arrays (:func:`cga.methods.cma_es.decode`, :func:`cga.methods.neat_method.decode`),
  then the kernel runs the tables;
* **read**: each network packed once (:func:`cga.methods.cma_es.policies`; NEAT's batch is
  packed already, :func:`cga.methods.neat_method.policies` bounds each one's error) and read
  by the kernel at a state's first visit
  (:meth:`cga.scoring.fast.evaluator.ReactiveEvaluator.raw_policies`); a network the kernel
  cannot decide runs from its table.

It prints the thread CPU time per evaluation of each (median over the steps of the
per-step times, then the median over ``--repeats`` runs of the whole comparison), their
ratio, and the share of networks handed back to their tables; for NEAT also the time
``ask`` takes per evaluation (the library's networks built and packed), which both ways
share.  The machine is shared and noisy: quote the medians and the ratio.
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
from cga.methods import cma_es, neat_method
from cga.methods.method import PAPER_BUDGET
from cga.scoring.fast.evaluator import ReactiveEvaluator
from cga.world.arena import load_layout


def _one_run(name: str, layout: int, seed: int, budget: int) -> tuple[list[float], list[float], list[float], int, int]:
    """Per-step seconds per evaluation of ask, table and read, and the networks handed back and scored."""
    if name == "neat":
        settings: object = neat_method.NEATConfig()
        method = neat_method.neat_method(settings, run_seed(seed, layout - 1, 1), budget)   # type: ignore[arg-type]
        decode, policies = neat_method.decode, neat_method.policies
    else:
        settings = cma_es.CMAESConfig()
        method = cma_es.cma_es(settings, run_seed(seed, layout - 1, 1), budget)   # type: ignore[arg-type, assignment]
        decode, policies = cma_es.decode, cma_es.policies   # type: ignore[assignment]
    evaluator = ReactiveEvaluator(load_layout(layout), Sensing.READING)
    evaluator.raw(*cma_es.decode(cma_es.CMAESConfig(), np.zeros((1, 26))), np.zeros(1, dtype=np.uint64))  # compile
    ask_s: list[float] = []
    table_s: list[float] = []
    read_s: list[float] = []
    handed = scored = 0
    while not method.done:
        t0 = time.thread_time()
        batch, keys = method.ask()
        t1 = time.thread_time()
        arrays = decode(settings, batch)   # type: ignore[arg-type]
        want = evaluator.raw(*arrays, keys)
        t2 = time.thread_time()
        read = policies(settings, batch)   # type: ignore[arg-type]
        assert read is not None
        rows: list[int] = []

        def tables(r: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
            rows.extend(r.tolist())
            return decode(settings, batch[r])   # type: ignore[arg-type]

        got = evaluator.raw_policies(*read, keys, tables)
        t3 = time.thread_time()
        if not np.array_equal(got, want):
            raise SystemExit("the policies read at each decision differ from their tables")
        ask_s.append((t1 - t0) / len(batch))
        table_s.append((t2 - t1) / len(batch))
        read_s.append((t3 - t2) / len(batch))
        handed += len(rows)
        scored += len(batch)
        method.tell(evaluator(*arrays, keys))   # (outside the timed parts)
    return ask_s, table_s, read_s, handed, scored


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--method", choices=("cma-es", "neat"), default="cma-es")
    parser.add_argument("--layout", type=int, default=2)
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument("--budget", type=int, default=PAPER_BUDGET)
    parser.add_argument("--repeats", type=int, default=3)
    args = parser.parse_args()
    asks, tables, reads, ratios = [], [], [], []
    for _ in range(args.repeats):
        ask_s, table_s, read_s, handed, scored = _one_run(args.method, args.layout, args.seed, args.budget)
        asks.append(statistics.median(ask_s))
        tables.append(statistics.median(table_s))
        reads.append(statistics.median(read_s))
        ratios.append(tables[-1] / reads[-1])
    name = {"cma-es": "CMA-ES", "neat": "NEAT"}[args.method]
    print(f"{name} on configuration {args.layout}, seed {args.seed}, {scored} evaluations, "
          f"{args.repeats} repeats (thread CPU time per evaluation, medians)")
    print("| ask | table | read at each decision | table / read | handed back to their tables |")
    print("|---|---|---|---|---|")
    print(f"| {statistics.median(asks) * 1e6:,.0f} µs | {statistics.median(tables) * 1e6:,.0f} µs | "
          f"{statistics.median(reads) * 1e6:,.0f} µs | {statistics.median(ratios):.1f}x | {handed} of {scored} |")


if __name__ == "__main__":
    main()
