"""What each kind of noise costs a trial (issue 22: "a noisy trial at most 2x a noise-free one").

    python benchmarks/noise.py [--repeats 5]

The ``noisy`` task's trials (configuration 2, 5 repeats) with no noise, with each of its
magnitudes alone (:class:`cga.world.noise.Noise`), and with all of them, on the evolved
programs of ``tests/data/evolved.scm`` (memo off: the compiled evaluator's ``raw``): the
thread CPU time per trial (median of ``--repeats``), its ratio to the noise-free trial's
measured in the same run, the simulated events per trial and the nanoseconds per event.
A noisy trial draws at each opcode, motion or reading, so the exact cycle skip never
fires (more events), and a motor mismatch or speed noise turns straight motions into arcs
(dearer events).  The machine is shared and noisy: read the ratios.
"""

from __future__ import annotations

import argparse
import dataclasses
import statistics
import time
from pathlib import Path

import numpy as np

from cga.machine.programfile import parse_scheme_many
from cga.randomness import draw_keys
from cga.scoring.fast import FastEvaluator
from cga.scoring.fast.evaluator import OUT_FIELDS
from cga.tasks import load_task
from cga.world.noise import Noise

EVOLVED = Path(__file__).parents[1] / "tests" / "data" / "evolved.scm"


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--repeats", type=int, default=5)
    args = ap.parse_args()
    pop = np.stack([p.to_array() for p in parse_scheme_many(EVOLVED.read_text())])
    keys = draw_keys(np.random.default_rng(5), len(pop))
    trials = load_task("noisy").trials()
    full = trials.noise
    variants = {"none": Noise()}
    variants.update({f.name: dataclasses.replace(Noise(), **{f.name: getattr(full, f.name)})
                     for f in dataclasses.fields(Noise) if getattr(full, f.name)})
    variants["all (the noisy task)"] = full
    events = OUT_FIELDS.index("simulated_events")
    print(f"{len(pop)} evolved programs x {trials.count} trials, medians of {args.repeats}\n")
    print("| noise | µs per trial | / no noise | events per trial | ns per event |")
    print("|---|---|---|---|---|")
    base = None
    for name, noise in variants.items():
        evaluator = FastEvaluator(dataclasses.replace(trials, noise=noise))
        evaluator.raw(pop[:2], keys[:2])   # compiled, warm
        times = []
        for _ in range(args.repeats):
            t0 = time.thread_time()
            out = evaluator.raw(pop, keys)
            times.append(time.thread_time() - t0)
        per = statistics.median(times) / (len(pop) * trials.count) * 1e6
        base = per if base is None else base
        count = float(out[..., events].mean())
        print(f"| {name} | {per:.0f} | {per / base:.2f} | {count:.0f} | {per * 1e3 / count:.0f} |")


if __name__ == "__main__":
    main()
