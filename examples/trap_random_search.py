"""Random search in the trap versus configuration 2 (docs/model.md item 35).

    python examples/trap_random_search.py [--programs 22400] [--seeds 1,2,3]

For each seed, the random baseline of ``cga reproduce`` (the same random programs
and random keys, made as generation 0 is, as the baseline of the layout in slot 1,
which is configuration 2 in the default protocol) is evaluated in configuration 2
and in the trap with the fast evaluator.  The same programs meet both layouts, so
the two counts are a paired comparison.
"""

from __future__ import annotations

import argparse

from cga.experiments.experiment import ExperimentConfig, random_baseline


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--programs", type=int, default=22_400)
    ap.add_argument("--seeds", default="1,2,3")
    args = ap.parse_args()
    print("| seed | layout | programs | best fitness | best min distance | reached the light |")
    print("|---|---|---|---|---|---|")
    for seed in (int(s) for s in args.seeds.split(",")):
        config = ExperimentConfig(seed=seed, baseline_programs=args.programs)
        for layout in ("2", "trap"):
            b = random_baseline(layout, 1, config)
            print(f"| {seed} | {layout} | {b.programs} | {b.best:.1f} | {b.best_min_distance:.2f} | {b.reached} |",
                  flush=True)


if __name__ == "__main__":
    main()
