"""Speed of the evaluators, as ratios measured in one run on the same programs.

    python benchmarks/evaluate.py              # evaluators only (a few minutes)
    python benchmarks/evaluate.py --protocol   # also the full reproduce protocol, 1 worker and all cores

Prints, for random generation-0 populations and evolved generation-350
populations (evolved here with the fast evaluator, seed 1, one run per
configuration): evaluations per second of the reference and the fast evaluator
(median of repeats), their ratio, the fast evaluator with cycle skipping off,
and the compile cost (cold, into an empty cache, and warm, from the cache).
The machine is shared and noisy: the figures are medians and the ratio is what
to quote.
"""

from __future__ import annotations

import argparse
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from cga.scoring.evaluator import ReferenceEvaluator
from cga.experiments.experiment import run_seed
from cga.scoring.fast import FastEvaluator
from cga.scoring.fast.evaluator import warm_up
from cga.methods.ga import CyclicGA, GAConfig, random_population
from cga.randomness import draw_keys
from cga.world.arena import load_layout


def _rate(fn, n: int, repeats: int) -> float:  # type: ignore[no-untyped-def]
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return n / statistics.median(times)


def _compile_cost() -> tuple[float, float]:
    code = "from cga.scoring.fast.evaluator import warm_up; print(warm_up())"
    with tempfile.TemporaryDirectory() as cache:
        env = {**os.environ, "NUMBA_CACHE_DIR": cache}
        cold = float(subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True, check=True).stdout)
        warm = float(subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True, check=True).stdout)
    return cold, warm


def _evolved(layout: str) -> np.ndarray:
    arena = load_layout(layout)
    ga = CyclicGA(GAConfig(), FastEvaluator(arena), run_seed(1, int(layout) - 1, 1))
    ga.run()
    return ga.population


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--protocol", action="store_true", help="also time the full reproduce protocol")
    ap.add_argument("--reference-programs", type=int, default=24,
                    help="programs per population the (slow) reference runs (default 24)")
    args = ap.parse_args()

    cold, warm = _compile_cost()
    print(f"compile: {cold:.1f} s cold (empty cache), {warm:.2f} s warm (from the on-disk cache)")
    warm_up()
    rng = np.random.default_rng(2026)
    rows = []
    for kind in ("generation 0 (random)", "generation 350 (evolved)"):
        for layout in ("1", "2", "3"):
            arena = load_layout(layout)
            pop = random_population(rng, 64) if kind.startswith("generation 0") else _evolved(layout)
            keys = draw_keys(rng, len(pop))
            sub, subkeys = pop[: args.reference_programs], keys[: args.reference_programs]
            ref = ReferenceEvaluator(arena)
            fast = FastEvaluator(arena)
            r_ref = _rate(lambda: ref(sub, subkeys), len(sub), 1 if kind.endswith("(evolved)") else 3)
            r_fast = _rate(lambda: fast.raw(sub, subkeys), len(sub), 7)
            r_noskip = _rate(lambda: fast.raw(sub, subkeys, skip_cycles=False), len(sub), 3)
            r_full = _rate(lambda: fast.raw(pop, keys), len(pop), 7)
            rows.append((kind, layout, r_ref, r_fast, r_noskip, r_full))
            print(f"{kind:26s} config{layout}: reference {r_ref:8.1f}/s  fast {r_fast:9.1f}/s  "
                  f"ratio {r_fast / r_ref:7.1f}x  (fast without cycle skipping {r_noskip:8.1f}/s; "
                  f"whole population {r_full:8.1f}/s)", flush=True)
    for kind in ("generation 0 (random)", "generation 350 (evolved)"):
        ratios = [r[3] / r[2] for r in rows if r[0] == kind]
        print(f"median ratio fast/reference, {kind}: {statistics.median(ratios):.1f}x")

    if args.protocol:
        for workers in (1, os.cpu_count() or 1):
            with tempfile.TemporaryDirectory() as out:
                t0 = time.perf_counter()
                subprocess.run([sys.executable, "-m", "cga.cli", "reproduce", "--out", str(Path(out) / "r"),
                                "--workers", str(workers), "--quiet"], check=True, capture_output=True)
                print(f"full reproduce protocol (15 runs + 3 x 22,400 random), {workers} worker(s): "
                      f"{time.perf_counter() - t0:.1f} s wall", flush=True)


if __name__ == "__main__":
    main()
