"""Why do some random programs reach the light?  An ablation (see docs/model.md).

    python examples/why_random_programs_reach.py [--programs 22400] [--seed 1]

For each configuration: evaluate random programs made as generation 0 is; among those
that reach the light, count how many hold a light instruction (S1<S3), and re-run
them with every S1<S3 replaced by a plain jump to its false target (the branch stays,
the turn-and-drive toward the brighter beam goes).  Also: how many end exactly in the
light's corner, stopped by the two walls.
"""

from __future__ import annotations

import argparse

import numpy as np

from cga.scoring.fast import FastEvaluator
from cga.methods.ga import random_population
from cga.randomness import draw_keys
from cga.world.arena import load_layout


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--programs", type=int, default=22400)
    ap.add_argument("--seed", type=int, default=1)
    args = ap.parse_args()
    for layout in ("1", "2", "3"):
        rng = np.random.default_rng(np.random.SeedSequence(args.seed, spawn_key=(int(layout), 77)))
        pop = random_population(rng, args.programs)
        keys = draw_keys(rng, len(pop))
        fast = FastEvaluator(load_layout(layout))
        s = fast(pop, keys)
        reached = ~np.isnan(s.time_to_light)
        codes = pop[:, :, 1:]
        has_light = ((codes >> 6) == 0b001).any(axis=(1, 2))
        ablated = pop[reached].copy()
        light = (ablated[:, :, 1:] >> 6) == 0b001
        ablated[:, :, 1:][light] = 0b000111000 | (ablated[:, :, 1:][light] & 0b111)
        s2 = fast(ablated, keys[reached])
        in_corner = (np.hypot(s.x, s.y) < 1e-6) & reached
        print(f"config{layout}: {reached.sum()} of {len(pop)} reached; with a light instruction: "
              f"{has_light[reached].mean():.0%} of those vs {has_light.mean():.0%} of all; "
              f"without the light instruction's turn-and-drive {int((~np.isnan(s2.time_to_light)).sum())} "
              f"of them still reach; {in_corner.sum()} end exactly at (0, 0)")


if __name__ == "__main__":
    main()
