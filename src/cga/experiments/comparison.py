"""The report of a study (issues 12 and 24), made from its run folders.

Each run hands over one final controller, judged after the search the same way for
every method (:func:`cga.experiments.study.judge`): with ``judge_keys`` fresh keys common to
every method of a run index.  Per task and method, over the runs (seeds):

* **judged success**: each run's success probability (the share of the keys in which
  its final controller succeeds in the task's training trials), median and IQR over
  the runs: the primary endpoint;
* **test success** (tasks with hidden test layouts, ``unseen``): each run's mean over
  the keys of the share of 200 hidden test layouts the final controller succeeds in;
* the judged **mean fitness** and the logged **final best fitness** (descriptive: it
  saturates at 180,000, so no conclusion rests on it);
* **search success**: the runs in which some evaluation of the search succeeded, with
  a 95 % Wilson interval, and the exact **evaluations to first success** (the
  evaluation's index): their median ("never" counted, :func:`cga.stats.median_first_success`),
  the **ERT** (:func:`cga.stats.ert`) with a seeded percentile-bootstrap 95 % interval,
  and the fixed-target **ECDF** (``ecdf_<task>.png``);
* against the paper's CGA (``cyclic-ga``), unpaired: **Mann-Whitney U** and **A12** on
  judged success and on test success, **Fisher's exact test** and the odds ratio on
  search success; paired by run index (the methods of a run share its seed and its
  judgement keys): **Wilcoxon signed-rank** and **McNemar**.  Holm's correction over the
  unpaired tests of the study (the family the conclusions use), and apart over the
  paired ones; A12 named by Vargha and Delaney's thresholds (:func:`cga.stats.a12_magnitude`).
  Mann-Whitney and A12 on the final best fitness are reported, raw, outside both families.
* the exact **power** of Fisher's test at the study's runs per cell (:func:`cga.stats.fisher_power`).

Files: ``comparison.csv`` (those numbers, full precision), ``convergence_<task>.png``
(the log's best against evaluations, median and IQR band), ``ecdf_<task>.png``,
``final_fitness.png`` (box plots), ``success.png`` (judged success per run), and
``comparison.md`` (the table, the tests, conclusions in plain words, the settings, the
seeds, the software versions), written last.

:func:`compare` is ``cga compare``: it claims the folder, runs the cells that are not
finished (:func:`cga.experiments.study.evolve_cell`), then writes this report and the front page.
The cells run by run index: run 1 of every task and method, then run 2, and so on, so
that a study stopped early holds the same runs of every method, and the progress bar
has timed every task and method after the first round (its
:class:`cga.progress.Forecast`; the cells' results do not depend on the order).
"""

from __future__ import annotations

import csv
import json
import math
import platform
import time
from collections.abc import Sequence
from concurrent.futures import Executor
from dataclasses import dataclass
from typing import TYPE_CHECKING
from pathlib import Path

import numpy as np

from cga.files import append_line, atomic_write_bytes, atomic_write_text
from cga.experiments.folder import STUDY, claim, holding
from cga.experiments.jobs import Job, gather
from cga.methods.map_elites import report_archives
from cga.methods.registry import PAPER_METHOD
from cga.view.report import csv_table, figure_bytes, markdown_table, pyplot
from cga.experiments.run import layout_slug, write_run_files
from cga.experiments.timing import TIMING_HEADER, cell_line, invocation_line, timed_cells
from cga.stats import (
    SuccessRate,
    a12_magnitude,
    ert,
    ert_interval,
    fisher_exact,
    fisher_power,
    holm,
    mann_whitney,
    mcnemar,
    median_first_success,
    median_iqr,
    success_ecdf,
    vargha_delaney_a12,
    wilcoxon_signed_rank,
)
from cga.experiments.study import (
    JUDGE_KEY,
    Cell,
    CellOutput,
    StudyConfig,
    cell_seed,
    evolve_cell,
    study_cells,
    study_text,
    task_key,
)
from cga.view.frontpage import write_front_page

if TYPE_CHECKING:
    from cga.progress import MakeProgress

__all__ = ["compare", "CellResult", "Comparison", "Row", "read_cell", "rows", "write_report", "CSV_HEADER", "versions",
           "ERT_KEY", "POWER_RATES", "ALPHA"]

#: Spawn-key entry of the ERT bootstrap's streams: ``SeedSequence(seed, spawn_key=(ERT_KEY,
#: task_key(task), task_key(method)))`` (:func:`cga.experiments.study.task_key` hashes a folder name).
ERT_KEY = 2400
#: The true success rates whose power the report prints (the issue's 70 % against 30 %).
POWER_RATES = (0.7, 0.3)
#: The level of every test.
ALPHA = 0.05

#: The endpoints compared with the CGA: (name, unpaired test, paired test).
ENDPOINTS = (("judged_success", "mann_whitney", "wilcoxon"), ("search_success", "fisher", "mcnemar"),
             ("test_success", "mann_whitney", "wilcoxon"))

#: Columns of ``comparison.csv``.
CSV_HEADER = ("task", "method", "runs",
              "judged_success_median", "judged_success_q1", "judged_success_q3", "judged_success_mean",
              "test_success_median", "test_success_q1", "test_success_q3",
              "mean_fitness_median", "fitness_median", "fitness_q1", "fitness_q3",
              "search_successes", "search_success_low", "search_success_high", "first_success_median",
              "ert", "ert_low", "ert_high",
              "judged_success_p", "judged_success_holm", "judged_success_a12",
              "judged_success_wilcoxon_p", "judged_success_wilcoxon_holm",
              "search_success_odds_ratio", "search_success_fisher_p", "search_success_holm",
              "search_success_mcnemar_b10", "search_success_mcnemar_b01", "search_success_mcnemar_p",
              "search_success_mcnemar_holm",
              "test_success_p", "test_success_holm", "test_success_a12", "test_success_wilcoxon_p",
              "test_success_wilcoxon_holm", "fitness_p", "fitness_a12")


@dataclass(frozen=True, slots=True)
class CellResult:
    """What the report reads of one finished cell."""

    task: str
    method: str
    run: int
    fitness: float                 # the log's final best (descriptive)
    judged_success: float          # the final controller's success probability over the judgement's keys
    mean_fitness: float            # its mean fitness over them
    test_success: float | None     # its mean share of hidden test trials over them
    first_success: int | None      # the exact evaluation of the search's first success
    budget: int
    evaluations: np.ndarray  # the log's column, per step
    best: np.ndarray         # the log's best, per step

    @property
    def search_success(self) -> bool:
        return self.first_success is not None


def read_cell(folder: Path) -> CellResult:
    """A finished cell's ``run.json`` and ``log.csv``."""
    record = json.loads((folder / "run.json").read_text())
    with open(folder / "log.csv", newline="") as f:
        log = list(csv.DictReader(f))
    return CellResult(record["task"], record["method"], record["run"], float(record["fitness"]),
                      float(record["success_probability"]), float(record["mean_fitness"]), record["test_success"],
                      record["first_success"], int(record["budget"]),
                      np.array([int(r["evaluations"]) for r in log]), np.array([float(r["best"]) for r in log]))


@dataclass(frozen=True, slots=True)
class Comparison:
    """One endpoint of a method against the CGA on one task.

    Attributes:
        p: the unpaired test's p-value (Mann-Whitney, or Fisher for search success).
        holm_p: ``p`` after Holm over the unpaired family.
        effect: A12 (Mann-Whitney), or the odds ratio (Fisher).
        paired_p: the paired test's (Wilcoxon, or McNemar) p-value.
        paired_holm_p: after Holm over the paired family.
        discordant: McNemar's ``(b10, b01)``; None for Wilcoxon.
    """

    p: float
    holm_p: float
    effect: float
    paired_p: float
    paired_holm_p: float
    discordant: tuple[int, int] | None = None


@dataclass(frozen=True, slots=True)
class Row:
    """The statistics of one task and method (a line of ``comparison.csv``)."""

    task: str
    method: str
    runs: int
    judged_success: tuple[float, float, float]
    judged_success_mean: float
    test_success: tuple[float, float, float] | None
    mean_fitness: float
    fitness: tuple[float, float, float]
    search_success: SuccessRate
    first_success: float | None
    ert: float
    ert_interval: tuple[float, float]
    versus: dict[str, Comparison]          # endpoint -> its comparison with the CGA (empty for the CGA)
    fitness_test: tuple[float, float] | None  # (Mann-Whitney p, A12) on the final best fitness, raw

    def csv(self) -> list[object]:
        def num(v: float | None) -> str:
            return "" if v is None else repr(float(v))

        def versus(name: str) -> list[str]:
            c = self.versus.get(name)
            if c is None:
                return [""] * (7 if name == "search_success" else 5)
            if name == "search_success":
                assert c.discordant is not None
                return [num(c.effect), num(c.p), num(c.holm_p), str(c.discordant[0]), str(c.discordant[1]),
                        num(c.paired_p), num(c.paired_holm_p)]
            return [num(c.p), num(c.holm_p), num(c.effect), num(c.paired_p), num(c.paired_holm_p)]

        test = self.test_success or (None, None, None)
        s = self.search_success
        return [self.task, self.method, self.runs, *map(num, self.judged_success), num(self.judged_success_mean),
                *map(num, test), num(self.mean_fitness), *map(num, self.fitness), s.successes, num(s.low),
                num(s.high), "never" if self.first_success is None else num(self.first_success),
                num(self.ert), num(self.ert_interval[0]), num(self.ert_interval[1]),
                *versus("judged_success"), *versus("search_success"), *versus("test_success"),
                *map(num, self.fitness_test or (None, None))]


def _groups(results: Sequence[CellResult]) -> dict[tuple[str, str], list[CellResult]]:
    groups: dict[tuple[str, str], list[CellResult]] = {}
    for r in results:
        groups.setdefault((r.task, r.method), []).append(r)
    for rs in groups.values():
        rs.sort(key=lambda r: r.run)
    return groups


def _values(rs: Sequence[CellResult], endpoint: str) -> list[float]:
    if endpoint == "judged_success":
        return [r.judged_success for r in rs]
    if endpoint == "search_success":
        return [float(r.search_success) for r in rs]
    return [float(r.test_success) for r in rs if r.test_success is not None]


def _tests(mine: Sequence[CellResult], paper: Sequence[CellResult], endpoint: str, unpaired: str
           ) -> tuple[float, float, float, tuple[int, int] | None]:
    """(unpaired p, effect, paired p, McNemar's discordant pairs) of one endpoint."""
    a, b = _values(mine, endpoint), _values(paper, endpoint)
    if unpaired == "fisher":
        ratio, p = fisher_exact(int(sum(a)), len(a), int(sum(b)), len(b))
        b10, b01, paired = mcnemar([bool(v) for v in a], [bool(v) for v in b])
        return p, ratio, paired, (b10, b01)
    return mann_whitney(a, b), vargha_delaney_a12(a, b), wilcoxon_signed_rank(a, b), None


def rows(config: StudyConfig, results: Sequence[CellResult]) -> list[Row]:
    """The statistics of every task and method, in the study's order."""
    groups = _groups(results)
    raw: dict[tuple[str, str, str], tuple[float, float, float, tuple[int, int] | None]] = {}
    if PAPER_METHOD in config.methods:
        for task in config.tasks:
            paper = groups[task, PAPER_METHOD]
            for method in config.methods:
                if method == PAPER_METHOD:
                    continue
                for endpoint, unpaired, _ in ENDPOINTS:
                    if endpoint == "test_success" and paper[0].test_success is None:
                        continue
                    raw[task, method, endpoint] = _tests(groups[task, method], paper, endpoint, unpaired)
    unpaired_holm = dict(zip(raw, holm([v[0] for v in raw.values()])))
    paired_holm = dict(zip(raw, holm([v[2] for v in raw.values()])))
    out = []
    for task in config.tasks:
        for method in config.methods:
            rs = groups[task, method]
            tests = [r.test_success for r in rs if r.test_success is not None]
            firsts = [r.first_success for r in rs]
            boot = np.random.default_rng(np.random.SeedSequence(
                config.seed, spawn_key=(ERT_KEY, task_key(task), task_key(method))))
            versus = {endpoint: Comparison(p, unpaired_holm[task, method, endpoint], effect, paired,
                                           paired_holm[task, method, endpoint], discordant)
                      for (t, m, endpoint), (p, effect, paired, discordant) in raw.items()
                      if (t, m) == (task, method)}
            fitness_test = None
            if method != PAPER_METHOD and PAPER_METHOD in config.methods:
                a, b = [r.fitness for r in rs], [r.fitness for r in groups[task, PAPER_METHOD]]
                fitness_test = mann_whitney(a, b), vargha_delaney_a12(a, b)
            judged = [r.judged_success for r in rs]
            out.append(Row(task, method, len(rs), median_iqr(judged), float(np.mean(judged)),
                           median_iqr(tests) if tests else None, float(np.mean([r.mean_fitness for r in rs])),
                           median_iqr(r.fitness for r in rs), SuccessRate.of_flags(r.search_success for r in rs),
                           median_first_success(firsts), ert(firsts, config.budget),
                           ert_interval(firsts, config.budget, boot), versus, fitness_test))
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


def _plots(config: StudyConfig, out: Path, groups: dict[tuple[str, str], list[CellResult]]) -> None:
    plt = pyplot()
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
        fig, ax = plt.subplots(figsize=(6.5, 4))
        grid = np.unique(np.geomspace(1, config.budget, 400).round().astype(np.int64))
        for method in config.methods:
            share = success_ecdf([r.first_success for r in groups[task, method]], grid)
            ax.step(grid, share, where="post", lw=1.6, label=method)
        ax.set_xscale("log")
        ax.set_xlim(1, config.budget)
        ax.set_ylim(-0.02, 1.02)
        ax.set_xlabel("evaluations (log scale)")
        ax.set_ylabel("share of runs that have succeeded")
        ax.set_title(f"{task}: first success, {config.runs} runs a method, seed {config.seed}")
        ax.legend(fontsize=8)
        atomic_write_bytes(out / f"ecdf_{layout_slug(task)}.png", figure_bytes(fig))
    n = len(config.tasks)
    for name, label, value in (("final_fitness.png", "final best fitness (log.csv)", lambda r: r.fitness),
                               ("success.png", f"judged success ({config.judge_keys} keys a run)",
                                lambda r: r.judged_success)):
        fig, axes = plt.subplots(1, n, figsize=(3.2 * n + 1, 4), squeeze=False)
        for ax, task in zip(axes[0], config.tasks):
            data = [[value(r) for r in groups[task, m]] for m in config.methods]
            ax.boxplot(data)
            for i, ys in enumerate(data, start=1):
                ax.plot(np.full(len(ys), i), ys, "o", ms=3, alpha=0.5, color="k")
            ax.set_xticks(range(1, len(config.methods) + 1), config.methods, rotation=30, fontsize=7)
            ax.set_title(task, fontsize=9)
        axes[0][0].set_ylabel(label)
        atomic_write_bytes(out / name, figure_bytes(fig))


def _g(v: float | None, digits: int = 2) -> str:
    if v is None or (isinstance(v, float) and math.isnan(v)):
        return "-"
    if math.isinf(v):
        return "inf"
    return f"{v:.{digits}g}" if v < 1 else f"{v:.{digits}f}"


def _count(v: float) -> str:
    """An evaluation count: whole, or ``inf``."""
    return "inf" if math.isinf(v) else f"{v:.0f}"


def _effect(endpoint: str, c: Comparison) -> str:
    if endpoint == "search_success":
        return f"odds ratio {_g(c.effect)}"
    return f"A12={c.effect:.2f}, {a12_magnitude(c.effect)}"


#: What each endpoint says in words.
_WORDS = {"judged_success": "judged success", "search_success": "search success", "test_success": "test success"}


def _conclusions(config: StudyConfig, table: Sequence[Row]) -> list[str]:
    """Plain sentences from the numbers, one per task and method, resting on the unpaired
    tests after Holm (never on the saturated final fitness)."""
    by = {(r.task, r.method): r for r in table}
    lines = []
    for task in config.tasks:
        paper = by.get((task, PAPER_METHOD))
        for method in config.methods:
            row = by[task, method]
            what = (f"{method} on {task}: judged success median {row.judged_success[0]:.0%}, "
                    f"search success {row.search_success.successes}/{row.runs}")
            if paper is None or method == PAPER_METHOD:
                lines.append(f"- {what}.")
                continue
            parts = []
            for endpoint, _, _ in ENDPOINTS:
                c = row.versus.get(endpoint)
                if c is None:
                    continue
                if c.holm_p <= ALPHA:
                    higher = row.search_success.rate > paper.search_success.rate if endpoint == "search_success" \
                        else c.effect > 0.5
                    verdict = f"{'higher' if higher else 'lower'} {_WORDS[endpoint]} than the CGA"
                else:
                    verdict = f"no difference in {_WORDS[endpoint]} shown"
                parts.append(f"{verdict} (p={_g(c.holm_p)} after Holm, {_effect(endpoint, c)})")
            lines.append(f"- {what} (the CGA: {paper.judged_success[0]:.0%}, "
                         f"{paper.search_success.successes}/{paper.runs}); " + "; ".join(parts) + ".")
    return lines


def _markdown(config: StudyConfig, out: Path, table: Sequence[Row]) -> str:
    header = ["task", "method", f"judged success ({config.judge_keys} keys), median (IQR)",
              "test success, median (IQR)", "judged mean fitness", "final best fitness, median (IQR)",
              "search success (95 % Wilson)", "first success, median", "ERT (95 % bootstrap)"]
    body = []
    for r in table:
        test = "-" if r.test_success is None else "{:.0%} ({:.0%}-{:.0%})".format(*r.test_success)
        body.append([r.task, r.method, "{:.0%} ({:.0%}-{:.0%})".format(*r.judged_success), test,
                     f"{r.mean_fitness:.1f}", "{:.1f} ({:.1f}-{:.1f})".format(*r.fitness), r.search_success.cell(),
                     "never" if r.first_success is None else f"{r.first_success:.0f}",
                     f"{_count(r.ert)} ({_count(r.ert_interval[0])}-{_count(r.ert_interval[1])})"])
    tests_header = ["task", "method", "endpoint", "test", "p", "p (Holm)", "effect", "paired test", "paired p",
                    "paired p (Holm)"]
    tests_body = []
    for r in table:
        for endpoint, unpaired, paired in ENDPOINTS:
            c = r.versus.get(endpoint)
            if c is None:
                continue
            pair = f"McNemar ({c.discordant[0]} vs {c.discordant[1]} discordant)" if c.discordant else "Wilcoxon"
            tests_body.append([r.task, r.method, _WORDS[endpoint], "Fisher" if unpaired == "fisher" else
                               "Mann-Whitney", _g(c.p), _g(c.holm_p), _effect(endpoint, c), pair, _g(c.paired_p),
                               _g(c.paired_holm_p)])
        if r.fitness_test is not None:
            tests_body.append([r.task, r.method, "final best fitness (descriptive)", "Mann-Whitney",
                               _g(r.fitness_test[0]), "-", f"A12={r.fitness_test[1]:.2f}", "-", "-", "-"])
    seeds = "\n".join(f"- {task}: run r has `SeedSequence({config.seed}, spawn_key=("
                      f"{cell_seed(config.seed, task, 1).spawn_key[0]}, r))`, r = 1..{config.runs}; its "
                      f"judgement keys `SeedSequence({config.seed}, spawn_key=("
                      f"{cell_seed(config.seed, task, 1).spawn_key[0]}, r, {JUDGE_KEY}, 0))`" for task in config.tasks)
    soft = ", ".join(f"{k} {v}" for k, v in versions().items())
    power = fisher_power(*POWER_RATES, config.runs, ALPHA)
    return "\n".join([
        f"# Comparison: {', '.join(config.methods)} on {', '.join(config.tasks)}", "",
        f"{config.runs} runs per task and method, {config.budget} evaluations each, seed {config.seed}; "
        f"each run's final controller judged with {config.judge_keys} fresh keys.", "",
        markdown_table(header, body).rstrip("\n"), "",
        "**Final controller**: what each method hands over, the best of its last step: the best of the last "
        "generation (the GAs), the best so far (random search, CMA-ES, NEAT), the parent (the (1+lambda) ES). "
        f"**Judged success** (the primary endpoint): after the search, the final controller is evaluated with "
        f"{config.judge_keys} fresh keys, the same for every method of a run index, on the task's training trials; "
        "a run's value is the share of keys in which it succeeds (on a light task: reaches the light, within the "
        "success radius, in every trial of the evaluation; on wall following: follows a wall for half the "
        "timer; on wall coverage: moves in all 40 stretches of the band, a lap). **Judged mean fitness**: its mean fitness over those keys (mean over runs). **Test success**: "
        "per key, the share of 200 hidden test layouts it succeeds in; a run's value is the mean over the keys. "
        "**Final best fitness**: the log's last best, which saturates at the task's best (180,000 on a light "
        "task, the timer's 25,000 ticks on wall following, 40 stretches on wall coverage); descriptive only. "
        "**Search success**: some evaluation of the search succeeded; **first success**: the exact index of "
        "that evaluation (a run that never succeeded counts as never); **ERT**: mean first success of the "
        "successful runs + (1 - p) / p x the budget, p the share of successful runs (inf: none), with a "
        "percentile bootstrap interval of 2000 resamples of the runs (seeded from the study's seed).", "",
        "## Tests against the CGA (cyclic-ga)", "",
        markdown_table(tests_header, tests_body).rstrip("\n") if tests_body else "(no CGA in this study)", "",
        "Unpaired: Mann-Whitney U (two-sided) with the Vargha-Delaney A12 (the chance that a run of the method "
        "beats a CGA run, ties half; in words by Vargha and Delaney's thresholds: negligible below 0.56, small "
        "from 0.56, medium from 0.64, large from 0.71, mirrored below 0.5), and Fisher's exact test with the "
        "sample odds ratio for search success; Holm's correction over all the unpaired tests above (the "
        "conclusions use these). Paired by run index (the methods of a run share its seed and its judgement "
        "keys): Wilcoxon signed-rank and McNemar's exact test, Holm's correction over the paired tests apart. "
        "The final best fitness test is raw and outside both families. "
        f"Power: Fisher's exact test (two-sided, alpha {ALPHA}) with {config.runs} runs a method detects "
        f"{POWER_RATES[0]:.0%} against {POWER_RATES[1]:.0%} search success with probability {power:.2f} "
        "(exact).", "",
        "## Conclusions", "", *_conclusions(config, table), "",
        "![judged success](success.png) ![final fitness](final_fitness.png)", "",
        *[f"![first success on {t}](ecdf_{layout_slug(t)}.png) ![convergence on {t}](convergence_{layout_slug(t)}.png)"
          for t in config.tasks], "",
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
    _plots(config, out, _groups(results))
    atomic_write_text(out / "comparison.csv", csv_table(list(CSV_HEADER), [r.csv() for r in table]))
    path = out / "comparison.md"
    atomic_write_text(path, _markdown(config, out, table) + _archives(out, cells))
    return path


def _archives(out: Path, cells: Sequence[Cell]) -> str:
    """The report's section on MAP-Elites' archives (:func:`cga.methods.map_elites.report_archives`), if any."""
    runs = [(c.task_name, c.task.trials(), Path(c.folder)) for c in cells if c.method == "map-elites"]
    if not runs:
        return ""

    return "\n".join(report_archives(out, runs))


@holding
def compare(config: StudyConfig, out: Path, workers: int = 1,
            progress: MakeProgress | None = None,
            executor: Executor | None = None, resume: bool = False, memo: bool = True) -> Path:
    """Run the study into ``out`` (claimed first: a new folder, or with ``resume`` an
    unfinished study with the same settings), then write the report; returns the
    report's path (``comparison.md``).

    Raises:
        InputError: before anything is written, when ``out`` may not hold this study.
    """
    t0 = time.monotonic()
    text = study_text(config)
    taken = claim(Path(out), STUDY, text, resume=resume)
    taken.take()
    out = taken.folder
    atomic_write_text(out / "study.toml", text)
    cells = study_cells(config, out, memo)
    # (run 1 of every task and method first, then run 2, ...: stable, so task by task and method by method within a run)
    todo = sorted((c for c in cells if not (Path(c.folder) / "run.json").exists()), key=lambda c: c.run)
    timing = out / "timing.csv"
    if not timing.exists():
        append_line(timing, TIMING_HEADER)
    bar = None
    if progress:
        forecast = None
        if executor is None:  # (a cluster runs as many at once as it has workers, unknown here)
            from cga.progress import Forecast

            forecast = Forecast([f"{c.task_name}/{c.method}" for c in todo], [config.budget] * len(todo), workers,
                                "method" if len(config.tasks) == 1 else "task-method pair")
            for kind, wall_s in timed_cells(timing):  # a resumed study's finished cells
                forecast.timed(kind, config.budget, wall_s)
        bar = progress(config.budget * len(todo), len(todo), forecast=forecast)

    def on_done(i: int, result: CellOutput) -> None:
        cell = todo[i]
        Path(cell.folder).mkdir(parents=True, exist_ok=True)
        write_run_files(Path(cell.folder), result.files)
        append_line(timing, cell_line(cell.task_name, cell.method, cell.run, result.wall_s))
        if bar is not None:
            bar.finished(i, result.wall_s)

    gather([Job(evolve_cell, (c,), config.budget) for c in todo], executor, bar.advance if bar else (lambda n: None),
           on_done, workers=workers)
    report = write_report(config, out, cells)
    write_front_page(out)  # the report's tables and plots, a link to every cell's replay
    append_line(timing, invocation_line(time.monotonic() - t0))
    return report
