"""Does chance saturate a wall task?  Random programs scored on wall-following and wall-coverage.

    python tools/wall_saturation.py --out docs/results/wall-saturation [--programs 22464] [--seed 2026]

Issue 19 asks for wall following that is not saturated: "reward covering the band (distinct
stretches visited while moving); show that random programs no longer reach the maximum".
This scores ``--programs`` random programs (the paper's random initial population, keys
from ``SeedSequence(--seed)``; 22,464 is random search's budget, so the best of them is what
one random-search run finds) on both tasks, the same programs with the same keys, and
writes ``saturation.md`` (the table), ``saturation.json`` (every figure, with the seed) and
``saturation.png`` (each task's fitness as a share of the best there is).
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np

from cga.experiments.study import success_flags
from cga.files import atomic_write_bytes, atomic_write_text
from cga.methods.ga import random_population
from cga.randomness import draw_keys
from cga.scoring.fast import FastEvaluator
from cga.tasks import load_task
from cga.view.report import figure_bytes, pyplot

TASKS = ("wall-following", "wall-coverage")


def measure(programs: int, seed: int) -> dict[str, object]:
    """Each task's figures for ``programs`` random programs from ``seed``."""
    pop_seed, key_seed = np.random.SeedSequence(seed).spawn(2)
    pop = random_population(np.random.default_rng(pop_seed), programs)
    keys = draw_keys(np.random.default_rng(key_seed), programs)
    rows: dict[str, object] = {"seed": seed, "programs": programs, "tasks": {}}
    for name in TASKS:
        trials = load_task(name).trials()
        scores = FastEvaluator(trials)(pop, keys)
        fit = np.asarray(scores.fitness, dtype=np.float64)
        best = trials.best_fitness
        at_best = float(np.mean(fit >= best))
        ok = float(np.mean(success_flags(scores, trials)))
        rows["tasks"][name] = {  # type: ignore[index]
            "fitness": trials.fitness_words, "best_possible": best, "best_found": float(fit.max()),
            "median": float(np.median(fit)), "share_at_best_possible": at_best, "share_succeeding": ok,
            "success_rule": f"trial fitness >= {trials.wall_success:g}",
            # a random-search run of this many programs finds the best possible with this chance
            "random_search_run_reaches_best": 1.0 - (1.0 - at_best) ** programs,
            "shares": (fit / best).tolist(),
        }
    return rows


def table(rows: dict[str, object]) -> str:
    """The Markdown table of :func:`measure`'s figures."""
    lines = [f"{rows['programs']:,} random programs (seed {rows['seed']}), the same programs and keys on both tasks:", "",
             "| task | fitness counts | best possible | best of them | median | at the best possible | succeeding |",
             "|---|---|---|---|---|---|---|"]
    for name, t in rows["tasks"].items():  # type: ignore[attr-defined]
        lines.append(f"| {name} | {t['fitness']} | {t['best_possible']:,.0f} | {t['best_found']:,.0f} | "
                     f"{t['median']:,.0f} | {100 * t['share_at_best_possible']:.2f} % | "
                     f"{100 * t['share_succeeding']:.2f} % ({t['success_rule']}) |")
    return "\n".join(lines) + "\n"


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n", 1)[0])
    ap.add_argument("--out", type=Path, required=True)
    ap.add_argument("--programs", type=int, default=22464)
    ap.add_argument("--seed", type=int, default=2026)
    args = ap.parse_args()
    rows = measure(args.programs, args.seed)
    args.out.mkdir(parents=True, exist_ok=True)
    fig, axes = pyplot().subplots(1, len(TASKS), figsize=(10, 3.6), sharey=True)
    for ax, (name, t) in zip(axes, rows["tasks"].items()):  # type: ignore[attr-defined]
        ax.hist(t["shares"], bins=40, range=(0.0, 1.0), color="C0")
        ax.set_yscale("log")
        ax.set_title(f"{name}: best {t['best_found']:,.0f} of {t['best_possible']:,.0f}")
        ax.set_xlabel("fitness / best possible")
    axes[0].set_ylabel(f"random programs (of {args.programs:,})")
    atomic_write_bytes(args.out / "saturation.png", figure_bytes(fig))
    for t in rows["tasks"].values():  # type: ignore[attr-defined]
        del t["shares"]
    atomic_write_text(args.out / "saturation.json", json.dumps(rows, indent=1) + "\n")
    atomic_write_text(args.out / "saturation.md", table(rows))
    print(table(rows), end="")


if __name__ == "__main__":
    main()
