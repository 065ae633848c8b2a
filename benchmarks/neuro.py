"""The neuroevolution methods (CMA-ES, NEAT and their recurrent forms) on the paper's configurations: time and result of one run.

    python benchmarks/neuro.py [--layouts 1,2,3] [--seed 1] [--budget 22464] [--timer 25000]

For each method with its default settings and each configuration, one run with
the seed of ``cga reproduce``'s run 1 there (:func:`cga.experiments.experiment.run_seed`):
the seconds spent in the method (ask and tell: cma or neat-python, and the
tabulation of every network into its policy table, or for the recurrent methods the
packing of every network) against those in the compiled reactive evaluator, the evaluations, the steps, the final best fitness and whether
the final best reaches the light.  With a budget smaller than the paper's, the
last column scales the run's seconds to 22,464 evaluations (the method's steps
cost the same from step to step; the evaluator's cost grows as programs get
better and drive longer, so read it as a lower bound).  OpenBLAS runs one thread
unless ``OPENBLAS_NUM_THREADS`` says otherwise (see below).
"""

from __future__ import annotations

import argparse
import os
import time
from collections.abc import Callable
from typing import Any

# cma's eigendecomposition of a 26 x 26 matrix takes 30 ms with OpenBLAS's threads on
# a busy 2-core machine, 2 ms with one thread: the workers of a study want one.
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import numpy as np

from cga.controllers.reactive import Sensing
from cga.experiments.experiment import run_seed
from cga.scoring.fast.evaluator import ReactiveEvaluator
from cga.methods.cma_es import CMAESConfig, CMAESMethod, cma_es, networks, recurrent_cma_es
from cga.methods.method import PAPER_BUDGET
from cga.methods.neat_method import NEATConfig, NEATMethod, RecurrentNEATConfig, neat_method, recurrent_neat_method
from cga.world.arena import load_layout
from cga.world.robot import RobotModel

#: Each method: its factory, its default settings, what its controllers read.
METHODS: dict[str, tuple[Callable[[Any, np.random.SeedSequence, int], CMAESMethod | NEATMethod], Any, Sensing]] = {
    "cma-es": (cma_es, CMAESConfig(), Sensing.READING),
    "neat": (neat_method, NEATConfig(), Sensing.READING),
    "cma-es-recurrent": (recurrent_cma_es, CMAESConfig(), Sensing.RECURRENT),
    "neat-recurrent": (recurrent_neat_method, RecurrentNEATConfig(), Sensing.RECURRENT),
}


def _networks(method: CMAESMethod | NEATMethod, batch: np.ndarray) -> np.ndarray | None:
    """The packed networks beside a recurrent method's decoded batch (None for a policy)."""
    if isinstance(method, CMAESMethod) and method.recurrent:
        return networks(method.config, batch)
    return batch if isinstance(method, NEATMethod) and not method.feed_forward else None


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--layouts", default="1,2,3")
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument("--budget", type=int, default=PAPER_BUDGET)
    parser.add_argument("--timer", type=float, default=25000.0)
    args = parser.parse_args()
    print("method         config  evaluations  steps  method_s  evaluator_s  best  reached  full_budget_s")
    for layout in [int(x) for x in args.layouts.split(",")]:
        robot = RobotModel(timer_ticks=args.timer)
        seed = run_seed(args.seed, layout - 1, 1)
        for name, (factory, settings, sensing) in METHODS.items():
            reactive = ReactiveEvaluator(load_layout(layout), sensing, robot)
            method = factory(settings, seed, args.budget)
            in_method = in_evaluator = 0.0
            while not method.done:
                t0 = time.perf_counter()
                batch, keys = method.ask()
                actions, lengths = method.decode(batch)
                nets = _networks(method, batch)
                t1 = time.perf_counter()
                scores = reactive(actions, lengths, keys, nets)
                t2 = time.perf_counter()
                method.tell(scores)
                in_method += (t1 - t0) + (time.perf_counter() - t2)
                in_evaluator += t2 - t1
            last = method.history[-1]
            scale = PAPER_BUDGET / method.evaluations
            print(f"{name:14s} {layout:6d} {method.evaluations:12d} {len(method.history):6d} {in_method:9.1f} "
                  f"{in_evaluator:12.1f} {last.best:6.1f} {int(not np.isnan(last.best_time_to_light)):8d} "
                  f"{(in_method + in_evaluator) * scale:14.0f}")


if __name__ == "__main__":
    main()
