"""The methods of issue 12 side by side on the paper's task, at the paper's budget.

    python benchmarks/methods.py [--layouts 1,2,3] [--runs 3] [--seed 1] [--budget 22464]

For each method (the paper's cyclic GA, random search, the (1+lambda) ES, all with
their default settings and the same budget) and each configuration: the runs'
final best fitness (median, least), how many runs' final best program reaches
the light, the evaluations each run needed to first log a best program that
reaches it (:func:`cga.stats.first_success`; "never" counted as such), and the
seconds spent in the method's own ask/tell against those in the evaluator.  Run
``r`` of the configuration in slot ``s`` has the seed of ``cga reproduce``'s run
(:func:`cga.experiments.experiment.run_seed`), for every method: the same seeds, so step 0
is the same 64 programs and keys for all three.  A few runs tell nothing about
which method is better (issue 12's study has >= 15 seeds and the statistics);
this is a smoke test of the machinery and a measure of its overhead.
"""

from __future__ import annotations

import argparse
import statistics
import time
from collections.abc import Callable

import numpy as np

from cga.experiments.experiment import run_seed
from cga.scoring.fast import FastEvaluator
from cga.scoring.fast.evaluator import warm_up
from cga.methods.ga import GAConfig, Scores
from cga.methods import (PAPER_BUDGET, CyclicGAMethod, Method, OnePlusLambda, OnePlusLambdaConfig, RandomSearch,
                         RandomSearchConfig, run)
from cga.stats import first_success, median_first_success
from cga.world.arena import load_layout


def _methods(budget: int) -> dict[str, Callable[[np.random.SeedSequence], Method]]:
    generations = budget // 64 - 1
    return {
        "cga": lambda s: CyclicGAMethod(GAConfig(generations=generations), s),
        "random": lambda s: RandomSearch(RandomSearchConfig(budget=budget), s),
        "es": lambda s: OnePlusLambda(OnePlusLambdaConfig(budget=budget), s),
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--layouts", default="1,2,3")
    parser.add_argument("--runs", type=int, default=3)
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument("--budget", type=int, default=PAPER_BUDGET, help="a multiple of 64")
    args = parser.parse_args()
    warm_up()
    print(f"budget {args.budget} evaluations, seed {args.seed}, runs 1..{args.runs}")
    print("| layout | method | final best (median) | final best (least) | reached | first reached (median evaluations) "
          "| method s | evaluator s |")
    print("|---|---|---|---|---|---|---|---|")
    for slot, layout in enumerate(args.layouts.split(",")):
        for name, make in _methods(args.budget).items():
            finals, reached, firsts, own, evaluating = [], 0, [], 0.0, 0.0
            for r in range(1, args.runs + 1):
                inner = FastEvaluator(load_layout(layout))
                spent = [0.0]

                def evaluate(population: np.ndarray, keys: np.ndarray) -> Scores:
                    t0 = time.perf_counter()
                    scores = inner(population, keys)
                    spent[0] += time.perf_counter() - t0
                    return scores

                method = make(run_seed(args.seed, slot, r))
                t0 = time.perf_counter()
                history = run(method, evaluate)
                total = time.perf_counter() - t0
                assert method.evaluations == args.budget
                own += total - spent[0]
                evaluating += spent[0]
                finals.append(history[-1].best)
                reached += not np.isnan(history[-1].best_time_to_light)
                firsts.append(first_success([not np.isnan(h.best_time_to_light) for h in history],
                                            [h.evaluations for h in history]))
            first = median_first_success(firsts)
            print(f"| {layout} | {name} | {statistics.median(finals):.1f} | {min(finals):.1f} | "
                  f"{reached}/{args.runs} | {'never' if first is None else f'{first:.0f}'} | "
                  f"{own:.2f} | {evaluating:.2f} |", flush=True)


if __name__ == "__main__":
    main()
