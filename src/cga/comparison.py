"""The report of a study (issue 12, "Statistics", "Plots", "Report"), made from its run folders.

Per task and method, over the runs (seeds):

* **success**: the final best succeeded, with a 95 % Wilson interval
  (:class:`cga.stats.SuccessRate`).  On a light task the final best's own
  evaluation reached the light (within the success radius, ``docs/model.md`` item
  19) in *every* training trial of its evaluation (``best_reached`` of ``log.csv``;
  one trial on the paper's layouts, five on ``unseen``); on wall following it
  followed a wall for :data:`cga.trials.WALL_SUCCESS` of the timer
  (:func:`cga.study.succeeded`);
* **test success** (tasks with hidden test layouts, ``unseen``): the median and IQR
  over the runs of the share of 200 hidden test layouts the final best succeeds in
  (:func:`cga.robustness.assess`);
* the median and IQR of the **final best fitness** (the log's last ``best``);
* the median **evaluations to first success** (the first log row whose best
  succeeded; a run that never did counts as "never", :func:`cga.stats.first_success`);
* against the paper's CGA (``cyclic-ga``) on final fitness: the two-sided
  **Mann-Whitney U** p-value, adjusted by **Holm**'s method over every comparison
  of the study, and the **Vargha-Delaney A12** (the chance that the method's run
  beats a CGA run, ties half).

Files: ``comparison.csv`` (those numbers, full precision), ``convergence_<task>.png``
(the log's best against evaluations, median with an IQR band, per method),
``final_fitness.png`` (box plots), ``success.png`` (success rates with their
intervals), and ``comparison.md`` (the table, conclusions in plain words, the
settings, the seeds, the software versions), written last.
"""

from __future__ import annotations

import csv
import json
import platform
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from cga.files import atomic_write_bytes, atomic_write_text
from cga.methods.registry import PAPER_METHOD
from cga.report import csv_table, figure_bytes, markdown_table, plt
from cga.run import layout_slug
from cga.stats import SuccessRate, holm, mann_whitney, median_first_success, median_iqr, vargha_delaney_a12
from cga.study import Cell, StudyConfig, cell_seed

__all__ = ["CellResult", "Row", "read_cell", "rows", "write_report", "CSV_HEADER", "versions"]

#: Columns of ``comparison.csv``.
CSV_HEADER = ("task", "method", "runs", "successes", "success_rate", "success_low", "success_high",
              "test_success_median", "test_success_q1", "test_success_q3", "fitness_median", "fitness_q1",
              "fitness_q3", "first_success_median", "mann_whitney_p", "holm_p", "a12")


@dataclass(frozen=True, slots=True)
class CellResult:
    """What the report reads of one finished cell."""

    task: str
    method: str
    run: int
    fitness: float
    success: bool
    first_success: int | None
    test_success: float | None
    evaluations: np.ndarray  # the log's column, per step
    best: np.ndarray         # the log's best, per step


def read_cell(folder: Path) -> CellResult:
    """A finished cell's ``run.json`` and ``log.csv``."""
    record = json.loads((folder / "run.json").read_text())
    with open(folder / "log.csv", newline="") as f:
        log = list(csv.DictReader(f))
    return CellResult(record["task"], record["method"], record["run"], float(record["fitness"]),
                      bool(record["success"]), record["first_success"], record["test_success"],
                      np.array([int(r["evaluations"]) for r in log]), np.array([float(r["best"]) for r in log]))


@dataclass(frozen=True, slots=True)
class Row:
    """The statistics of one task and method (a line of ``comparison.csv``)."""

    task: str
    method: str
    success: SuccessRate
    test_success: tuple[float, float, float] | None
    fitness: tuple[float, float, float]
    first_success: float | None
    p: float | None
    holm_p: float | None
    a12: float | None

    def csv(self) -> list[object]:
        def num(v: float | None) -> str:
            return "" if v is None else repr(float(v))

        test = self.test_success or (None, None, None)
        return [self.task, self.method, self.success.trials, self.success.successes, num(self.success.rate),
                num(self.success.low), num(self.success.high), *map(num, test), *map(num, self.fitness),
                "never" if self.first_success is None else num(self.first_success),
                num(self.p), num(self.holm_p), num(self.a12)]


def _groups(results: Sequence[CellResult]) -> dict[tuple[str, str], list[CellResult]]:
    groups: dict[tuple[str, str], list[CellResult]] = {}
    for r in results:
        groups.setdefault((r.task, r.method), []).append(r)
    return groups


def rows(config: StudyConfig, results: Sequence[CellResult]) -> list[Row]:
    """The statistics of every task and method, in the study's order."""
    groups = _groups(results)
    raw: dict[tuple[str, str], tuple[float, float]] = {}
    for task in config.tasks:
        if PAPER_METHOD not in config.methods:
            break
        paper = [r.fitness for r in groups[task, PAPER_METHOD]]
        for method in config.methods:
            if method != PAPER_METHOD:
                mine = [r.fitness for r in groups[task, method]]
                raw[task, method] = mann_whitney(mine, paper), vargha_delaney_a12(mine, paper)
    adjusted = dict(zip(raw, holm([p for p, _ in raw.values()])))
    out = []
    for task in config.tasks:
        for method in config.methods:
            rs = groups[task, method]
            tests = [r.test_success for r in rs if r.test_success is not None]
            p, a12 = raw.get((task, method), (None, None))
            out.append(Row(task, method, SuccessRate.of_flags(r.success for r in rs),
                           median_iqr(tests) if tests else None, median_iqr(r.fitness for r in rs),
                           median_first_success(r.first_success for r in rs), p, adjusted.get((task, method)), a12))
    return out


def versions() -> dict[str, str]:
    """Python and the libraries a study uses (``not installed`` for optional ones)."""
    from importlib import metadata

    found = {"python": platform.python_version()}
    for name in ("numpy", "numba", "scipy", "matplotlib", "cma", "neat-python"):
        try:
            found[name] = metadata.version(name)
        except metadata.PackageNotFoundError:
            found[name] = "not installed"
    return found


def _curve(rs: Sequence[CellResult]) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """The grid of evaluations (the union of the runs'), and the median, q1 and q3 of
    the runs' best at each point (a run's best at e: its last row logged by e)."""
    grid = np.unique(np.concatenate([r.evaluations for r in rs]))
    grid = grid[grid >= max(r.evaluations[0] for r in rs)]
    values = np.array([r.best[np.searchsorted(r.evaluations, grid, side="right") - 1] for r in rs])
    q1, med, q3 = np.quantile(values, [0.25, 0.5, 0.75], axis=0)
    return grid, med, q1, q3


def _plots(config: StudyConfig, out: Path, groups: dict[tuple[str, str], list[CellResult]],
           table: Sequence[Row]) -> None:
    for task in config.tasks:
        fig, ax = plt.subplots(figsize=(6.5, 4))
        for method in config.methods:
            grid, med, q1, q3 = _curve(groups[task, method])
            ax.plot(grid, med, lw=1.6, label=method)
            ax.fill_between(grid, q1, q3, alpha=0.25)
        ax.set_xlabel("evaluations")
        ax.set_ylabel("best fitness (log.csv)")
        ax.set_title(f"{task}: median and IQR of {config.runs} runs, seed {config.seed}")
        ax.legend(fontsize=8)
        atomic_write_bytes(out / f"convergence_{layout_slug(task)}.png", figure_bytes(fig))
    n = len(config.tasks)
    fig, axes = plt.subplots(1, n, figsize=(3.2 * n + 1, 4), squeeze=False)
    for ax, task in zip(axes[0], config.tasks):
        ax.boxplot([[r.fitness for r in groups[task, m]] for m in config.methods])
        ax.set_xticks(range(1, len(config.methods) + 1), config.methods, rotation=30, fontsize=7)
        ax.set_title(task, fontsize=9)
    axes[0][0].set_ylabel("final best fitness")
    atomic_write_bytes(out / "final_fitness.png", figure_bytes(fig))
    fig, axes = plt.subplots(1, n, figsize=(3.2 * n + 1, 4), squeeze=False)
    by = {(r.task, r.method): r for r in table}
    for ax, task in zip(axes[0], config.tasks):
        rates = [by[task, m].success for m in config.methods]
        x = np.arange(len(rates))
        ax.errorbar(x, [s.rate for s in rates], yerr=[[s.rate - s.low for s in rates], [s.high - s.rate for s in rates]],
                    fmt="o", capsize=4)
        ax.set_xticks(x, config.methods, rotation=30, fontsize=7)
        ax.set_ylim(-0.05, 1.05)
        ax.set_title(task, fontsize=9)
    axes[0][0].set_ylabel("success rate (95 % Wilson)")
    atomic_write_bytes(out / "success.png", figure_bytes(fig))


def _g(v: float | None, digits: int = 2) -> str:
    return "-" if v is None else f"{v:.{digits}g}" if v < 1 else f"{v:.{digits}f}"


def _conclusions(config: StudyConfig, table: Sequence[Row]) -> list[str]:
    """Plain sentences from the numbers, one per task and method."""
    by = {(r.task, r.method): r for r in table}
    lines = []
    for task in config.tasks:
        paper = by.get((task, PAPER_METHOD))
        for method in config.methods:
            row = by[task, method]
            s = row.success
            what = f"{method} succeeds in {s.successes}/{s.trials} runs on {task}"
            if paper is None or method == PAPER_METHOD:
                lines.append(f"- {what}.")
                continue
            assert row.holm_p is not None and row.a12 is not None
            if row.holm_p <= 0.05:
                verdict = ("higher" if row.a12 > 0.5 else "lower") + " final fitness than the CGA"
            else:
                verdict = "no difference in final fitness shown"
            lines.append(f"- {what}, the CGA in {paper.success.successes}/{paper.success.trials}; {verdict} "
                         f"(p={_g(row.holm_p)} after Holm, A12={row.a12:.2f}).")
    return lines


def _markdown(config: StudyConfig, out: Path, table: Sequence[Row]) -> str:
    header = ["task", "method", "success (95 % Wilson)", "test success, median (IQR)",
              "final fitness, median (IQR)", "evaluations to first success, median",
              "Mann-Whitney p vs CGA (Holm)", "A12 vs CGA"]
    body = []
    for r in table:
        test = "-" if r.test_success is None else "{:.0%} ({:.0%}-{:.0%})".format(*r.test_success)
        body.append([r.task, r.method, r.success.cell(), test, "{:.1f} ({:.1f}-{:.1f})".format(*r.fitness),
                     "never" if r.first_success is None else f"{r.first_success:.0f}",
                     "-" if r.p is None else f"{_g(r.p)} ({_g(r.holm_p)})", "-" if r.a12 is None else f"{r.a12:.2f}"])
    seeds = "\n".join(f"- {task}: run r has `SeedSequence({config.seed}, spawn_key=("
                      f"{cell_seed(config.seed, task, 1).spawn_key[0]}, r))`, r = 1..{config.runs}"
                      for task in config.tasks)
    soft = ", ".join(f"{k} {v}" for k, v in versions().items())
    return "\n".join([
        f"# Comparison: {', '.join(config.methods)} on {', '.join(config.tasks)}", "",
        f"{config.runs} runs per task and method, {config.budget} evaluations each, seed {config.seed}.", "",
        markdown_table(header, body).rstrip("\n"), "",
        "Success: on a light task the final best reached the light (within the success radius) in every "
        "training trial of its own evaluation (5 on unseen); on wall following it followed a wall for half "
        "the timer. Test success: the share of 200 hidden test layouts the final best succeeds in. "
        "Evaluations to first success: the first logged step whose best succeeded (a run can succeed "
        "on the way and end with a best that does not, since a best is scored with a fresh key); a run that "
        "never succeeded counts as never. Mann-Whitney U "
        "(two-sided) on final fitness against the CGA (cyclic-ga), Holm's correction over every "
        "comparison here; A12: the chance that a run of the method beats a CGA run (ties half).", "",
        "## Conclusions", "", *_conclusions(config, table), "",
        "![final fitness](final_fitness.png) ![success](success.png)", "",
        *[f"![convergence on {t}](convergence_{layout_slug(t)}.png)" for t in config.tasks], "",
        "## Seeds", "", seeds, "",
        "## Settings (study.toml: the study file's keys and every method's resolved settings)", "",
        "```toml", (out / "study.toml").read_text().rstrip("\n"), "```", "",
        f"## Software\n\n{soft}", "",
        "Wall time: `timing.csv` (each cell and each invocation; it differs between machines and after a "
        "resume, so it is kept out of this file).", ""])


def write_report(config: StudyConfig, out: Path, cells: Sequence[Cell]) -> Path:
    """The report of a study whose cells are all finished; ``comparison.md`` last."""
    results = [read_cell(Path(c.folder)) for c in cells]
    table = rows(config, results)
    _plots(config, out, _groups(results), table)
    atomic_write_text(out / "comparison.csv", csv_table(list(CSV_HEADER), [r.csv() for r in table]))
    path = out / "comparison.md"
    atomic_write_text(path, _markdown(config, out, table) + _archives(out, cells))
    return path


def _archives(out: Path, cells: Sequence[Cell]) -> str:
    """The report's section on MAP-Elites' archives (:func:`cga.methods.map_elites.report_archives`), if any."""
    runs = [(c.task_name, c.task.trials(), Path(c.folder)) for c in cells if c.method == "map-elites"]
    if not runs:
        return ""
    from cga.methods.map_elites import report_archives

    return "\n".join(report_archives(out, runs))
