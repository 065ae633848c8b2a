"""Studies' final controllers judged on another task: evolved on the model, run on the robot.

    python tools/transfer.py docs/results/future-work-paper-2 docs/results/noisy-cga-15 --on noisy \\
        --out docs/results/noisy-cga-15/transfer

Issue 23 asks whether programs evolved on a robot that is not the model (``noisy``) are more
robust there than programs evolved on the model.  This takes every cell of the given finished
studies (``cga compare --out``), reads its final controller (``best.json``, machine code or
reactive, :func:`cga.experiments.recorded.load_recorded`) and judges it on the task ``--on``
with :func:`cga.tasks.robustness.assess`: ``--trials`` trials (default 200, the count of
``cga robustness``; on ``noisy`` each trial with its own draws of the noise) with the
assessment key of seed ``run`` (:func:`cga.tasks.robustness.assessment_key`).  So run ``r`` of
every method and every study meets the same trials, and the comparison can be paired by run.

It writes ``transfer.json`` (every cell's successes, with the seeds), ``transfer.md`` (per task
the controllers were evolved on and method: the share of the trials succeeded, median, IQR and
mean over the runs, and the runs that succeed in at least half; then, for each method evolved
on two tasks, the two tested against each other: Wilcoxon's signed-rank test paired by run and
Mann-Whitney's U with Vargha and Delaney's A12, Holm's correction over every test of the file,
``cga.stats``) and ``transfer.png`` (every run's share, by method and the task it was evolved
on).  It refuses (exit 2, one line) a folder that is not a finished study and an ``--out`` that
exists.
"""

from __future__ import annotations

import argparse
import itertools
import json
import sys
import tomllib
from pathlib import Path
from typing import Any

import numpy as np

from cga.errors import InputError
from cga.experiments.recorded import load_recorded
from cga.files import atomic_write_bytes, atomic_write_text
from cga.stats import a12_magnitude, holm, mann_whitney, median_iqr, vargha_delaney_a12, wilcoxon_signed_rank
from cga.tasks import load_task
from cga.tasks.robustness import assess


def _refuse(message: str) -> None:
    """One line on standard error, exit status 2 (bad input)."""
    sys.stderr.write(f"transfer: {message}\n")
    raise SystemExit(2)


def measure(studies: list[Path], on: str, trials: int) -> dict[str, Any]:
    """Every cell of ``studies`` judged on task ``on``: ``{"on", "trials", "cells": [...]}``,
    a cell ``{"study", "evolved_on", "method", "run", "seed", "successes", "trials"}``
    (``seed``: the assessment's seed, the run index)."""
    try:
        task = load_task(on)
    except InputError as error:
        _refuse(str(error))
    cells = []
    for study in studies:
        if not (study / "study.toml").is_file() or not (study / "comparison.md").is_file():
            _refuse(f"{study}: not a finished study folder (no study.toml or comparison.md)")
        config = tomllib.loads((study / "study.toml").read_text(encoding="utf-8"))
        # the study's own order of tasks and methods, the order of its report
        for evolved_on, method in itertools.product(config["tasks"], config["methods"]):
            for folder in sorted((study / evolved_on / method).glob("run-*")):
                run = int(json.loads((folder / "run.json").read_text(encoding="utf-8"))["run"])
                judged = assess(load_recorded(folder).program, task, trials=trials, seed=run)[0]
                cells.append({"study": str(study), "evolved_on": evolved_on, "method": method, "run": run,
                              "seed": run, "successes": judged.success.successes,
                              "trials": judged.success.trials})
    if not cells:
        _refuse(f"no cell in {', '.join(map(str, studies))}")
    return {"on": on, "trials": trials, "cells": cells}


def _groups(rows: dict[str, Any]) -> dict[tuple[str, str], dict[int, float]]:
    """Each (task evolved on, method)'s share of trials succeeded, by run."""
    groups: dict[tuple[str, str], dict[int, float]] = {}
    for c in rows["cells"]:
        groups.setdefault((c["evolved_on"], c["method"]), {})[c["run"]] = c["successes"] / c["trials"]
    return groups


def tests(rows: dict[str, Any]) -> list[dict[str, Any]]:
    """For each method evolved on two tasks, the two tested against each other (paired on the
    runs both have), Holm's correction over all of them."""
    groups = _groups(rows)
    found: list[dict[str, Any]] = []
    for method in dict.fromkeys(m for _, m in groups):
        tasks = [t for t, m in groups if m == method]
        for a, b in itertools.combinations(tasks, 2):
            ga, gb = groups[(a, method)], groups[(b, method)]
            runs = sorted(set(ga) & set(gb))
            va, vb = [ga[r] for r in runs], [gb[r] for r in runs]
            found.append({"method": method, "a": a, "b": b, "runs": len(runs),
                          "wilcoxon_p": wilcoxon_signed_rank(va, vb),
                          "mann_whitney_p": mann_whitney(list(ga.values()), list(gb.values())),
                          "a12": vargha_delaney_a12(list(ga.values()), list(gb.values()))})
    adjusted = holm([float(t[key]) for t in found for key in ("wilcoxon_p", "mann_whitney_p")])
    for i, t in enumerate(found):
        t["wilcoxon_holm"], t["mann_whitney_holm"] = adjusted[2 * i], adjusted[2 * i + 1]
    return found


def table(rows: dict[str, Any]) -> str:
    """The Markdown report of :func:`measure`'s figures and :func:`tests`."""
    n = rows["trials"]
    lines = [f"# Final controllers judged on `{rows['on']}`", "",
             f"Made by `tools/transfer.py`: every cell's final controller on {n} trials of `{rows['on']}`, "
             "run r's trials the same for every method and study (the assessment key of seed r). "
             "Studies: " + ", ".join(f"`{s}`" for s in dict.fromkeys(c['study'] for c in rows['cells'])) + ".", "",
             f"| evolved on | method | runs | share of the {n} trials succeeded: median (IQR) | mean | "
             "runs succeeding in at least half |", "|---|---|---|---|---|---|"]
    for (evolved_on, method), shares in _groups(rows).items():
        v = list(shares.values())
        med, lo, hi = median_iqr(v)
        lines.append(f"| {evolved_on} | {method} | {len(v)} | {100 * med:.1f} % ({100 * lo:.1f}-{100 * hi:.1f} %) | "
                     f"{100 * float(np.mean(v)):.1f} % | {sum(s >= 0.5 for s in v)} |")
    found = tests(rows)
    if found:
        lines += ["", "| method | evolved on | against evolved on | runs paired | Wilcoxon p (Holm) | "
                  "Mann-Whitney p (Holm) | A12 |", "|---|---|---|---|---|---|---|"]
        lines += [f"| {t['method']} | {t['a']} | {t['b']} | {t['runs']} | {t['wilcoxon_p']:.2g} "
                  f"({t['wilcoxon_holm']:.2g}) | {t['mann_whitney_p']:.2g} ({t['mann_whitney_holm']:.2g}) | "
                  f"{t['a12']:.2f}, {a12_magnitude(t['a12'])} |" for t in found]
        lines += ["", "Two-sided tests of the share of trials succeeded; Holm's correction over every test of the "
                  "table. A12 is the chance that a run evolved on the first task beats one evolved on the second "
                  "(ties half)."]
    return "\n".join(lines) + "\n"


def plot(rows: dict[str, Any]) -> bytes:
    """Every run's share of trials succeeded, a column per method, a colour per task evolved on (PNG)."""
    import io

    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    groups = _groups(rows)
    methods = list(dict.fromkeys(m for _, m in groups))
    tasks = list(dict.fromkeys(t for t, _ in groups))
    fig, ax = plt.subplots(figsize=(max(6.0, 0.9 * len(methods) + 2), 4.0))
    width = 0.8 / len(tasks)
    for j, evolved_on in enumerate(tasks):
        label: str | None = f"evolved on {evolved_on}"
        for i, method in enumerate(methods):
            shares = np.array(list(groups.get((evolved_on, method), {}).values()))
            if not shares.size:
                continue
            left = i - 0.4 + width * j
            ax.scatter(left + width * (0.5 + 0.6 * np.linspace(-0.5, 0.5, shares.size)), 100 * shares, s=14,
                       color=f"C{j}", label=label)
            ax.plot([left, left + width], [100 * np.median(shares)] * 2, color=f"C{j}")
            label = None
    ax.set_xticks(range(len(methods)), methods, rotation=30, ha="right")
    ax.set_ylabel(f"trials of {rows['on']} succeeded (%)")
    ax.set_ylim(-3, 103)
    ax.set_title(f"final controllers on {rows['trials']} trials of {rows['on']} (a dot a run, a bar the median)")
    ax.legend(loc="upper right", fontsize=8)
    fig.tight_layout()
    buffer = io.BytesIO()
    fig.savefig(buffer, format="png", dpi=110, metadata={"Software": None})
    plt.close(fig)
    return buffer.getvalue()


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n", 1)[0])
    parser.add_argument("studies", type=Path, nargs="+", help="finished study folders (cga compare --out)")
    parser.add_argument("--on", required=True, help="the task to judge on: a built-in name or a task file")
    parser.add_argument("--trials", type=int, default=200, help="trials per controller (default 200)")
    parser.add_argument("--out", type=Path, required=True, help="a new folder for the report")
    args = parser.parse_args()
    if args.out.exists():
        _refuse(f"--out {args.out}: exists (results are never overwritten)")
    if args.trials < 1:
        _refuse(f"--trials {args.trials}: must be at least 1")
    rows = measure(args.studies, args.on, args.trials)
    args.out.mkdir(parents=True)
    atomic_write_text(args.out / "transfer.json", json.dumps(rows, indent=1) + "\n")
    atomic_write_bytes(args.out / "transfer.png", plot(rows))
    report = table(rows)
    atomic_write_text(args.out / "transfer.md", report)
    sys.stdout.write(report)


if __name__ == "__main__":
    main()
