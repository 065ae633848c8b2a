"""How the layout generator's checks filter its draws (docs/model.md item 34).

    python examples/generated_layouts.py [--draws 20000] [--seed 1]

Draws obstacle centres "between the start and the light" as the generator does and
counts, for each draw, the first check that rejects it (cga.world.generator.rejection),
so the share of draws that become layouts, and what the flood fill rejects, can be read.
"""

from __future__ import annotations

import argparse
from collections import Counter

import numpy as np

from cga.world.arena import Obstacle
from cga.world.generator import draw_centres, rejection


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--draws", type=int, default=20_000)
    ap.add_argument("--seed", type=int, default=1)
    args = ap.parse_args()
    rng = np.random.default_rng(np.random.SeedSequence(args.seed))
    reasons: Counter[str] = Counter()
    for _ in range(args.draws):
        reasons[rejection([Obstacle(c).rect for c in draw_centres(rng)]) or "accepted"] += 1
    for reason in ("accepted", "outside", "start", "disc", "sight", "unsolvable"):
        print(f"{reason:>10}: {reasons[reason]:6d} ({reasons[reason] / args.draws:.1%})")


if __name__ == "__main__":
    main()
