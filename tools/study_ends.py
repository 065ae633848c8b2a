"""Where the gradient leads: the end points of a study's final controllers and of random programs.

    python tools/study_ends.py STUDY_FOLDER TASK --out ends.png [--random 2000] [--seed 2026]

Draws the task's first arena, the end points of ``--random`` random programs (grey; the
paper's random initial population, keys from ``SeedSequence(--seed)``), and the end point of
every study cell's final controller on its recorded key (one marker per method: filled where
that trial reached the light, open where not).  Issue 19 asks to "show where the gradient
leads (the best of a failed CGA run, where random programs end)": on the hard maze the
objective's dead end is where the points gather.  Prints one line per method: how many of
its runs end in each tenth of the distance to the light.
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

from cga.experiments.recorded import load_recorded, replayed
from cga.methods.ga import random_population
from cga.randomness import draw_keys
from cga.scoring.fast import FastEvaluator
from cga.tasks import load_task
from cga.view.report import draw_arena, figure_bytes, pyplot
from cga.files import atomic_write_bytes

MARKERS = "os^Dvp*hX"


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n", 1)[0])
    ap.add_argument("study", type=Path)
    ap.add_argument("task")
    ap.add_argument("--out", type=Path, required=True)
    ap.add_argument("--random", type=int, default=2000)
    ap.add_argument("--seed", type=int, default=2026)
    args = ap.parse_args()
    task = load_task(args.task)
    trials = task.trials()
    arena = trials.arenas[0]
    fig, ax = pyplot().subplots(figsize=(6.5, 6.5))
    draw_arena(ax, arena, trials.robot)
    pop_seed, key_seed = np.random.SeedSequence(args.seed).spawn(2)
    pop = random_population(np.random.default_rng(pop_seed), args.random)
    keys = draw_keys(np.random.default_rng(key_seed), args.random)
    out = FastEvaluator(trials).raw(pop, keys)[:, 0]
    ax.scatter(out[:, 0], out[:, 1], s=4, color="0.6", alpha=0.5, lw=0, label=f"{args.random} random programs")
    folder = args.study / args.task
    methods = sorted(p.name for p in folder.iterdir() if p.is_dir())
    for i, (marker, method) in enumerate(zip(MARKERS, methods)):
        colour = f"C{i}"
        ends, reached = [], []
        for cell in sorted((folder / method).glob("run-*")):
            rec = load_recorded(cell)
            run = replayed(rec.program, rec.trials, rec.key).runs[0]
            ends.append((run.x, run.y))
            reached.append(run.reached)
        if not ends:
            continue
        pts = np.array(ends)
        ok = np.array(reached)
        label = f"{method}: {len(pts)} final controllers ({int(ok.sum())} reached)"
        ax.scatter(pts[~ok, 0], pts[~ok, 1], s=40, marker=marker, facecolors="none", edgecolors=colour, lw=1.2,
                   label=label)
        ax.scatter(pts[ok, 0], pts[ok, 1], s=40, marker=marker, color=colour, label=None if (~ok).any() else label)
        tenths = np.bincount(np.minimum((np.hypot(pts[:, 0], pts[:, 1]) / 30.0).astype(int), 14), minlength=15)
        print(f"{method}: {int(ok.sum())}/{len(pts)} reached; ends by distance to the light, 30-unit bins: "
              + " ".join(str(int(n)) for n in tenths))
    far = np.hypot(out[:, 0], out[:, 1])
    print(f"random programs: median end {np.median(far):.1f} units from the light, "
          f"{int((far <= trials.robot.success_radius).sum())} of {len(far)} end within the radius")
    ax.set_title(f"{args.task}: where runs end\n(grey: random programs; markers: each run's final controller)")
    ax.legend(loc="lower right", fontsize=7, framealpha=0.9)
    atomic_write_bytes(args.out, figure_bytes(fig))


if __name__ == "__main__":
    main()
