"""What the compiled evaluator gains on reactive controllers (issue 12).

    python benchmarks/reactive.py [--controllers 64] [--repeats 5] [--layout 2]

For each reactive controller kind (the single-loop CGA's open loop, a segment per
sensor state, a tabulated policy over the whole reading), random controllers of it
(generation 0 of its method; for the policy, random tables) are run by the reference
runner (:func:`cga.controllers.reactive_executor.run_reactive`) and by the kernel
(:class:`cga.scoring.fast.evaluator.ReactiveEvaluator`), alternately in one process; the
table gives each one's thread CPU time per evaluation and the median of the
per-repeat ratios.  The machine is shared and noisy: medians of ``--repeats``.
"""

from __future__ import annotations

import argparse
import statistics
import time

import numpy as np

from cga.controllers.reactive import Sensing, policy_arrays
from cga.controllers.segments import SEGMENT_PER_STATE, SINGLE_LOOP
from cga.scoring.evaluator import ReactiveReferenceEvaluator
from cga.scoring.fast.evaluator import ReactiveEvaluator
from cga.randomness import draw_keys
from cga.world.arena import load_layout


def _seconds(call: object) -> float:
    t0 = time.thread_time()
    call()  # type: ignore[operator]
    return time.thread_time() - t0


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--controllers", type=int, default=64)
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--layout", default="2")
    args = ap.parse_args()
    rng = np.random.default_rng(2026)
    arena = load_layout(args.layout)
    n = args.controllers
    kinds = {
        "single-loop (16 genes, no sensors)": (Sensing.NONE, SINGLE_LOOP.decode(SINGLE_LOOP.random(rng, n))),
        "segment per state (4 x 4 genes)": (Sensing.BRIGHTER, SEGMENT_PER_STATE.decode(SEGMENT_PER_STATE.random(rng, n))),
        "policy table (20,402 states, 20 ticks)": (Sensing.READING, policy_arrays(rng.integers(0, 9, (n, 20402)), 20)),
    }
    print("| controller | reference: ms per evaluation | kernel: ms per evaluation | reference / kernel |")
    print("|---|---|---|---|")
    for label, (sensing, (actions, lengths)) in kinds.items():
        keys = draw_keys(rng, n)
        fast, ref = ReactiveEvaluator(arena, sensing), ReactiveReferenceEvaluator(arena, sensing)
        fast(actions[:1], lengths[:1], keys[:1])  # compile or load
        t_ref, t_fast, ratios = [], [], []
        for _ in range(args.repeats):
            r = _seconds(lambda: ref(actions, lengths, keys))
            f = _seconds(lambda: fast(actions, lengths, keys))
            t_ref.append(r)
            t_fast.append(f)
            ratios.append(r / f)
        print(f"| {label} | {statistics.median(t_ref) / n * 1e3:.2f} | {statistics.median(t_fast) / n * 1e3:.3f} | "
              f"{statistics.median(ratios):.0f} |", flush=True)


if __name__ == "__main__":
    main()
