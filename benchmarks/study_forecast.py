"""How well a study's progress bar foresees the time left, replayed from a study's ``timing.csv``.

    python benchmarks/study_forecast.py docs/results/unseen-starts-plain/timing.csv [--workers 2] [--order runs]

Replays the study's cells (its tasks' and methods' order from the ``study.toml`` beside
``timing.csv``), in ``cga compare``'s order (``--order``), on ``--workers`` workers that each take the next cell when free,
each cell taking the wall time ``timing.csv`` records and counting its evaluations
evenly over it.  At each tenth of the replayed study it prints the true time left, the
bar's :class:`cga.progress.Forecast` (each method's cost from its finished cells) and
the rate of evaluations alone (what the bar showed before: evaluations left over
evaluations done per second, unsmoothed).  A replay, not a run: the cells' times are
the study's own, so the figures say how each estimate reads those times.
"""

from __future__ import annotations

import argparse
import csv
import heapq
import tomllib
from pathlib import Path

from tqdm import tqdm

from cga.progress import Forecast


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("timing", type=Path)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--budget", type=int, default=22464, help="evaluations a cell")
    ap.add_argument("--order", choices=("runs", "cells"), default="runs",
                    help="runs: run 1 of every task and method, then run 2, ... (cga compare's); "
                         "cells: task by task, method by method, run by run (its order before)")
    args = ap.parse_args()
    rows = [r for r in csv.DictReader(args.timing.open()) if r["what"] == "cell"]
    # the study's own order of tasks and methods, from the study.toml beside timing.csv
    study = tomllib.loads((args.timing.parent / "study.toml").read_text())
    task, method = {t: i for i, t in enumerate(study["tasks"])}, {m: i for i, m in enumerate(study["methods"])}
    cell = {"runs": lambda r: (int(r["run"]), task[r["task"]], method[r["method"]]),
            "cells": lambda r: (task[r["task"]], method[r["method"]], int(r["run"]))}[args.order]
    order = sorted(rows, key=cell)
    walls = [float(r["wall_s"]) for r in order]
    kinds = [f"{r['task']}/{r['method']}" for r in order]
    # the schedule: each worker takes the next cell when free
    free = [(0.0, w) for w in range(args.workers)]
    spans = []
    for wall in walls:
        start, w = heapq.heappop(free)
        spans.append((start, start + wall))
        heapq.heappush(free, (start + wall, w))
    end = max(e for _, e in spans)
    total = args.budget * len(walls)
    print(f"{len(walls)} cells, {args.workers} workers: {tqdm.format_interval(end)} in all")
    print("elapsed | true left | forecast (by method) | rate of evaluations")
    for tenth in range(1, 10):
        now = end * tenth / 10
        forecast = Forecast(kinds, [args.budget] * len(walls), args.workers)
        done = 0.0
        for j, (start, stop) in enumerate(spans):
            if stop <= now:
                forecast.finished(j, stop - start)
                done += args.budget
            elif start < now:
                done += args.budget * (now - start) / (stop - start)
        words = forecast.words(int(done)) or "(no cell finished)"
        rate = (total - done) / (done / now)
        print(f"{tqdm.format_interval(now):>7} | {tqdm.format_interval(end - now):>9} | {words} | "
              f"~{tqdm.format_interval(rate)} left")


if __name__ == "__main__":
    main()
