"""The experiment protocol: configurations x runs x generations (§IV.D, §V).

``cga reproduce`` is 3 obstacle configurations x 5 runs x 350 generations, plus,
for each configuration, 22,400 random programs (the evaluation budget of one run,
64 x 350) to show what evolution adds beyond chance.

Runs are folders::

    OUT/
      cga-folder.json        kind, settings hash, layout files' content (cga.experiments.folder); written first
      settings.toml          the full configuration, seed included
      summary.md, summary.csv             one row per run (like Table 1)
      configurations.md, configurations.csv   CGA vs generation 0 vs random
      fitness_config1.png ...             Figure 3 for each configuration
      index.html             the front page: the tables, the plots, a link to each replay
      config1/replay.html    all runs of configuration 1 replayed together
      config1/run-1/         one run's folder (:mod:`cga.experiments.run`)

Seeds: one seed at the top.  Run ``r`` of the configuration in slot ``s`` uses
``SeedSequence(seed, spawn_key=(s, r))``; the random baseline of slot ``s`` uses
spawn key ``(s, 10000)``.  Every run is therefore independent of the others, and
results are the same whether runs go serially or to worker processes.

This module is the plan: the configuration, which runs a folder still needs, and
doing them.  One run is :mod:`cga.experiments.run`, the random baseline :mod:`cga.experiments.baseline`,
where jobs run :mod:`cga.experiments.jobs`, the tables and plots :mod:`cga.experiments.summary`.
"""

from __future__ import annotations

import math
import os
from collections.abc import Sequence
from concurrent.futures import Executor
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

from cga.experiments.baseline import BASELINE_PARTS, BaselineResult, merge_baselines, random_baseline
from cga.config import to_toml
from cga.files import atomic_write_text, read_text_file
from cga.experiments.folder import MARKER, REPRODUCE, Claim, FolderKind, claim, holding
from cga.experiments.jobs import Job, WorkerFailure, gather
from cga.experiments.run import (
    DEFAULT_TRIALS,
    ROBUSTNESS_TRIALS,
    MemoTally,
    RunOutput,
    RunResult,
    RunTask,
    evolve_run,
    layout_slug,
    load_run,
    robustness_cells,
    run_identity,
    run_seed,
    write_run,
)
from cga.experiments.settings import ExperimentConfig, load_settings, replace_config
from cga.experiments.summary import LAYOUT_COLUMNS, by_layout, layout_row, write_summary
from cga.tasks import Task, load_task, task_from_text
from cga.world.arena import PAPER_LAYOUTS, Arena, builtin_layout, builtin_layout_text, layout_from_text, load_layout

if TYPE_CHECKING:
    from cga.progress import MakeProgress

# The settings (cga.experiments.settings), the names of one run (cga.experiments.run), the baseline (cga.experiments.baseline), the jobs (cga.experiments.jobs) and the
# tables (cga.experiments.summary) are re-exported: they were this module's before it was split.
__all__ = [
    "ExperimentConfig", "Plan", "load_settings", "plan", "open_folder", "claimed_tasks", "plan_claimed", "execute", "reproduce",
    "run_folder_default", "replace_config",
    "RunTask", "RunResult", "RunOutput", "MemoTally", "DEFAULT_TRIALS", "ROBUSTNESS_TRIALS", "layout_slug",
    "run_seed", "run_identity", "evolve_run", "write_run", "load_run", "robustness_cells",
    "BaselineResult", "BASELINE_PARTS", "random_baseline", "merge_baselines",
    "Job", "WorkerFailure", "gather", "LAYOUT_COLUMNS", "by_layout", "layout_row", "write_summary",
]


def open_folder(config: ExperimentConfig, out: Path, kind: FolderKind = REPRODUCE, resume: bool = False,
                look: bool = True, finished_ok: bool = False) -> tuple[Claim, dict[str, Arena]]:
    """Check that ``out`` may hold ``config``'s runs (:func:`cga.experiments.folder.claim`) and load
    every layout, writing nothing; the claim and the arenas, by layout name.

    Layout and task files are read now, except on ``resume``: then the copies the
    folder recorded are used, wherever the command runs from (:func:`claimed_tasks`).
    """
    files: dict[str, str | None] = {}
    for layout in config.layouts:
        builtin = builtin_layout(layout)
        if builtin in PAPER_LAYOUTS:
            continue
        if builtin is not None:
            files[layout] = None if resume else builtin_layout_text(builtin)
        else:
            files[layout] = None if resume or not Path(layout).is_file() else read_text_file(layout)
    tasks = {name: None if resume else to_toml(load_task(name)) for name in config.tasks}
    taken = claim(Path(out), kind, to_toml(config), files, resume=resume, look=look,
                  finished_ok=finished_ok, tasks=tasks)
    arenas = {layout: load_layout(layout) if layout not in files else layout_from_text(taken.marker.layouts[layout], layout)
              for layout in config.layouts}
    return taken, arenas


def claimed_tasks(taken: Claim) -> dict[str, Task]:
    """The tasks a claimed folder runs on, by name: the copies its marker recorded when
    it was started (:func:`cga.experiments.folder.claim`), never the files as they are now."""
    return {name: task_from_text(text, f"{taken.folder / MARKER}: task {name!r}")
            for name, text in taken.marker.tasks.items()}


@dataclass(frozen=True, slots=True)
class Plan:
    """What an experiment folder still needs: its tasks, and the jobs not yet done."""

    config: ExperimentConfig
    out: Path
    tasks: tuple[RunTask, ...]
    todo: tuple[RunTask, ...]
    jobs: tuple[Job, ...]
    arenas: dict[str, Arena] = field(default_factory=dict)


def plan(config: ExperimentConfig, out: Path, kind: FolderKind = REPRODUCE, resume: bool = False,
         memo: bool = True) -> Plan:
    """Check the folder (before writing anything), then :func:`plan_claimed`."""
    return plan_claimed(config, *open_folder(config, out, kind, resume), memo=memo)


def plan_claimed(config: ExperimentConfig, taken: Claim, arenas: dict[str, Arena], memo: bool = True) -> Plan:
    """Take the checked folder (its marker first), write ``settings.toml``, and list
    the work left to do (``memo``: :attr:`RunTask.memo` of its runs)."""
    out = taken.folder
    taken.take()
    atomic_write_text(out / "settings.toml", to_toml(config))
    recorded = claimed_tasks(taken)
    loaded = {name: recorded[name] for name in config.tasks}
    entries: list[tuple[str, Arena, Task | None]] = [(layout, arenas[layout], None) for layout in config.layouts]
    entries += [(name, task.arenas()[0], task) for name, task in loaded.items()]
    tasks = tuple(
        RunTask(name, slot, run, config, str(out / layout_slug(name) / f"run-{run}"), arena, memo, task)
        for slot, (name, arena, task) in enumerate(entries)
        for run in range(1, config.runs + 1)
    )
    todo = tuple(t for t in tasks if not (Path(t.folder) / "run.json").exists())
    jobs = [Job(evolve_run, (t,), config.ga.generations + 1, f"run {t.run} of layout {t.layout} ({t.folder})")
            for t in todo]
    if config.baseline_programs:
        batches = math.ceil(config.baseline_programs / 64)
        parts = min(BASELINE_PARTS, batches)
        jobs += [Job(random_baseline, (name, slot, config, arena, (i, parts), task),
                     (i + 1) * batches // parts - i * batches // parts)
                 for slot, (name, arena, task) in enumerate(entries) for i in range(parts)]
    arenas = {**arenas, **{name: arena for name, arena, task in entries if task is not None}}
    return Plan(config, out, tasks, todo, tuple(jobs), arenas)


def execute(plans: Sequence[Plan], workers: int = 1,
            progress: MakeProgress | None = None,
            executor: Executor | None = None,
            tally: MemoTally | None = None) -> list[tuple[list[RunResult], list[BaselineResult]]]:
    """Do the jobs of several plans together, write each run as it finishes, then the
    summaries; ``tally`` counts what the memo found in the runs done now."""
    jobs = [j for p in plans for j in p.jobs]
    owner = [(k, i) for k, p in enumerate(plans) for i in range(len(p.jobs))]
    tick = progress(sum(j.units for j in jobs), sum(len(p.todo) for p in plans)).advance if progress else (lambda n: None)

    robustness: dict[str, tuple[str, str]] = {}

    def on_done(i: int, result: Any) -> None:
        k, j = owner[i]
        if j < len(plans[k].todo):
            folder = Path(plans[k].todo[j].folder)
            write_run(folder, result)
            if result.robustness is not None:
                robustness[str(folder)] = result.robustness
            if tally is not None:
                tally.add(result)

    limits = [p.config.job_timeout_s for p in plans if p.config.job_timeout_s > 0]
    results = gather(jobs, executor, tick, on_done, workers=workers, timeout=max(limits) if limits else None)
    out = []
    for k, p in enumerate(plans):
        mine = [r for (kk, _), r in zip(owner, results) if kk == k]
        runs = [load_run(Path(t.folder) / "run.json") for t in p.tasks]
        baselines = merge_baselines(mine[len(p.todo):])
        write_summary(p.out, p.config, runs, baselines, p.arenas, robustness)
        out.append((runs, baselines))
    return out


@holding
def reproduce(config: ExperimentConfig, out: Path, workers: int = 1,
              progress: MakeProgress | None = None,
              executor: Executor | None = None, resume: bool = False, memo: bool = True,
              tally: MemoTally | None = None) -> tuple[list[RunResult], list[BaselineResult]]:
    """The paper's protocol: every layout x every run, plus the random baselines.

    Runs already finished in ``out`` (their ``run.json`` exists) are loaded, not
    redone: since every run has its own seed, the results are the same.

    Args:
        config: the experiment.
        out: the results folder.
        workers: local processes (1: in this process).
        progress: ``progress(total_units, runs)`` makes the progress counter (:class:`cga.progress.Progress`).
        executor: any ``concurrent.futures.Executor`` (a Dask cluster's) instead of
            local processes.
        resume: ``out`` must be an unfinished experiment; its recorded layouts are used.
        memo: let the fast evaluator reuse exact results (:mod:`cga.scoring.fast.memo`);
            the results are the same either way.
        tally: counts what the memo found (:class:`MemoTally`).

    Raises:
        InputError: before anything is written, when ``out`` is not empty and not an
            unfinished experiment with these settings and layouts
            (:func:`cga.experiments.folder.claim`).
    """
    return execute([plan(config, out, REPRODUCE, resume, memo)], workers, progress, executor, tally)[0]


def run_folder_default(root: Path, seed: int, what: str) -> Path:
    """``results/<what>-seed<seed>-<UTC time>-<process id>``: a fresh folder name.

    The time has one-second resolution; the process id tells apart the commands
    started in the same second (no two running processes share one), so default
    names never collide on one machine.
    """
    import datetime as dt

    stamp = dt.datetime.now(dt.timezone.utc).strftime("%Y%m%dT%H%M%SZ")
    return root / f"{what}-seed{seed}-{stamp}-{os.getpid()}"
