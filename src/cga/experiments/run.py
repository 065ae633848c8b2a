"""One run: the evolution of one layout's or task's run, and its folder (§IV.D, §V).

:func:`evolve_run` does a run anywhere (a worker process, a cluster) and returns
its files as bytes (:class:`RunOutput`); :func:`write_run` writes them atomically,
``run.json`` last; :func:`load_run` reads a finished run back.  A run's folder::

    log.csv              best, mean, min fitness per generation (a line per generation as it runs)
    best_programs.scm    the best chromosome of every generation
    best.scm best.json best.txt       the final best program, stamped with its layout and random key
    best.nqc             it as NQC for the RCX (``cga verify`` checks the translation)
    trajectory.csv trajectory.png     its path (Figures 4-5)
    replay.html          its path in motion, with the program running (``cga view``)
    run.json             the run's record, written last; a task's run keeps the task's
                         fitness (its trials' combined) apart from each trial's figures
                         (``"trials"``: position, least distance, time to the light, fitness)

Seeds: run ``r`` of the layout in slot ``s`` uses ``SeedSequence(seed, spawn_key=(s, r))``.
"""

from __future__ import annotations

import json
from collections.abc import Callable, Sequence
from dataclasses import asdict, dataclass, replace
from pathlib import Path
from typing import Any

import numpy as np

from cga.methods.checkpoint import MANIFEST, Checkpointer, load_checkpoint
from cga.config import to_toml
from cga.kinds.machine_code import best_files, recorded_best
from cga.scoring.evaluator import PooledEvaluator, ReferenceEvaluator, make_evaluator
from cga.experiments.pools import local_pool
from cga.files import append_line, atomic_write_bytes, atomic_write_text, remove_stray_temporaries
from cga.methods.ga import CyclicGA, GenerationRecord
from cga.methods.method import Method
from cga.machine.program import Program
from cga.machine.programfile import FORMAT_VERSION, to_scheme
from cga.experiments.recorded import TASK_FILE, replayed
from cga.view.report import csv_line, csv_table
from cga.tasks.robustness import assess
from cga.experiments.settings import ExperimentConfig
from cga.tasks import Task, load_task
from cga.scoring.trials import Trials
from cga.view.replay import run_title
from cga.world.arena import Arena, layout_slug, load_layout

__all__ = ["RunTask", "RunResult", "RunOutput", "MemoTally", "DEFAULT_TRIALS", "ROBUSTNESS_TRIALS",
           "layout_slug", "run_seed", "LogAppender", "log_csv", "run_identity", "resume", "evolve_run", "write_run",
           "write_run_files", "load_run", "robustness_cells"]

#: Trials a task's run is judged on at its end (``task.json``; :mod:`cga.tasks.robustness`).
DEFAULT_TRIALS = 200


def run_seed(seed: int, slot: int, run: int) -> np.random.SeedSequence:
    """The seed sequence of run ``run`` (1-based) of the layout in ``slot``."""
    return np.random.SeedSequence(seed, spawn_key=(slot, run))


@dataclass(frozen=True, slots=True)
class RunTask:
    """One run to do: picklable, so it can go to another process or machine."""

    layout: str
    slot: int
    run: int
    config: ExperimentConfig
    folder: str
    arena: Arena | None = None  # the layout's arena, as the results folder records it (None: load ``layout``)
    memo: bool = True
    task: Task | None = None  # a task's run: ``layout`` is the task's name, ``arena`` its first trial's

    def trials(self) -> Trials:
        """What each evaluation of this run runs: the task's trials, or the layout's one."""
        if self.task is not None:
            return self.task.trials(self.config.robot)
        return Trials((self.arena or load_layout(self.layout),), self.config.robot)


@dataclass(frozen=True, slots=True)
class RunResult:
    """What one run gave (``run.json``)."""

    layout: str
    run: int
    seed: int
    spawn_key: tuple[int, ...]
    generations: int
    gen0_best: float
    fitness: float
    x: float
    y: float
    min_distance: float
    reached: bool
    time_to_light_s: float | None
    elapsed_s: float
    best_curve: tuple[float, ...]
    folder: str



class _Ticker:
    """Observer that reports each generation to a progress counter."""

    def __init__(self, tick: Callable[[int], None] | None) -> None:
        self.tick = tick

    def on_generation(self, ga: CyclicGA, record: GenerationRecord) -> None:
        if self.tick is not None:
            self.tick(1)


def log_csv(history: Sequence[GenerationRecord]) -> str:
    """``log.csv``: a row per generation (step) of :meth:`cga.methods.ga.GenerationRecord.row`."""
    rows = [r.row() for r in history]
    return csv_table(list(rows[0]), [list(r.values()) for r in rows])


class LogAppender:
    """Observer that appends each generation's row to the run's ``log.csv`` as it
    comes, one whole line per write (``tail -f`` and ``cga show`` follow a run).

    A kill leaves whole lines; on resume, :meth:`restart` rewrites the file from
    the checkpoint's history, so rows after the checkpoint are not doubled.  The
    finished run's ``log.csv`` is written again, atomically, with the same bytes.
    """

    def __init__(self, folder: Path) -> None:
        self.path = folder / "log.csv"

    def restart(self, history: Sequence[GenerationRecord]) -> None:
        """The log as far as ``history`` goes (none: no file until generation 0)."""
        if history:
            atomic_write_text(self.path, log_csv(history))
        else:
            self.path.unlink(missing_ok=True)

    def on_generation(self, ga: CyclicGA, record: GenerationRecord) -> None:
        row = record.row()
        head = csv_line(row) if len(ga.history) == 1 else ""
        append_line(self.path, head + csv_line(row.values()))


def _best_programs(history: Sequence[GenerationRecord]) -> str:
    return "".join(to_scheme(Program.from_array(r.best_program),
                             {"generation": r.generation, "fitness": r.best, "key": r.best_key})
                   for r in history)


def run_identity(task: RunTask) -> str:
    """What a checkpoint must match: the settings and which run it is."""
    return to_toml(task.config) + f"\n# run: layout {task.layout!r}, slot {task.slot}, run {task.run}\n"


@dataclass(frozen=True, slots=True)
class RunOutput:
    """A finished run: its record and the bytes of every file of its folder.

    Runs compute on any machine and return their files; the client writes them, so
    cluster workers need no shared disk.
    """

    result: RunResult
    files: dict[str, bytes]
    memo_hits: int = 0
    evaluations: int = 0
    robustness: tuple[str, str] | None = None  # robustness_cells of the best, for the summary


def resume(folder: Path, method: CyclicGA | Method, identity: str, log: LogAppender) -> bool:
    """Pick up a run where a kill left it in ``folder``: clear the kill's temporary
    files, load the checkpoint (True if there was one) and rewrite ``log.csv`` to the
    checkpoint's history.  A run that has not started yet starts from nothing."""
    loaded = False
    if folder.is_dir():
        remove_stray_temporaries(folder)
        loaded = load_checkpoint(folder, method, identity)
    log.restart(method.history)
    return loaded


def evolve_run(task: RunTask, tick: Callable[[int], None] | None = None, workers: int = 1) -> RunOutput:
    """Do one run; return its record and its files (``write_run`` writes them).

    With ``workers > 1`` the individuals of each generation are spread over that
    many threads (the fast evaluator, whose kernel releases the GIL, and whose memo
    then stays in this process) or local processes (the reference evaluator); worth
    it for a single run; for many runs, spreading the runs is better.  The results
    do not depend on ``workers``.

    The final best program's trajectory is recorded with the reference executor
    (the specification), with the key the GA scored it with; a difference from
    the GA's score beyond 1e-6 stops the run loudly.
    """
    cfg = task.config
    trials = task.trials()
    arena = trials.arenas[0]
    seed = run_seed(cfg.seed, task.slot, task.run)
    folder = Path(task.folder)
    identity = run_identity(task)
    log = LogAppender(folder)
    observers = [_Ticker(tick), Checkpointer(folder, identity, cfg.checkpoint_every), log]
    threads = workers if cfg.evaluator == "fast" else 1
    evaluate = make_evaluator(cfg.evaluator, trials, memo=task.memo, threads=threads)
    if threads > 1:
        workers = 1

    def run(ga: CyclicGA) -> list[GenerationRecord]:
        if resume(folder, ga, identity, log) and tick is not None:
            tick(len(ga.history))
        return ga.run()

    if workers > 1:
        with local_pool(workers) as pool:
            history = run(CyclicGA(cfg.ga, PooledEvaluator(evaluate, pool, parts=4 * workers), seed, observers))
    else:
        history = run(CyclicGA(cfg.ga, evaluate, seed, observers))
    last = history[-1]
    program = Program.from_array(last.best_program)
    evaluation, trace = recorded_best(program, trials, last.best_key)
    score = evaluation.fitness if task.task is None else float(
        ReferenceEvaluator(trials)(last.best_program[None], np.array([last.best_key], dtype=np.uint64)).fitness[0])
    if abs(score - last.best) > 1e-6:
        raise RuntimeError(
            f"{task.folder}: the {cfg.evaluator} evaluator scored the final best {last.best!r} but the "
            f"reference executor gives {score!r}"
        )
    meta = {"seed": cfg.seed, "spawn_key": list(seed.spawn_key), "layout": task.layout,
            "generation": last.generation, "fitness": last.best, "key": last.best_key}
    files = {"log.csv": log_csv(history).encode(), "best_programs.scm": _best_programs(history).encode()}
    files |= best_files(program, meta, trials, evaluation, trace, run_title(arena, task.run, last.generation),
                        f"run {task.run}", task.task.name if task.task is not None else "")
    if task.task is not None:
        files[TASK_FILE] = to_toml(task.task).encode()
        files["task.json"] = (json.dumps(_task_record(task.task, program, cfg, score), indent=1) + "\n").encode()
    result = RunResult(
        layout=task.layout, run=task.run, seed=cfg.seed, spawn_key=tuple(seed.spawn_key),
        generations=last.generation, gen0_best=history[0].best, fitness=score,
        x=evaluation.x, y=evaluation.y, min_distance=evaluation.min_distance,
        reached=evaluation.reached, time_to_light_s=evaluation.time_to_light_s,
        elapsed_s=evaluation.elapsed_s, best_curve=tuple(r.best for r in history),
        folder=task.folder,
    )
    # The folder is where the record lies, not part of it: the same run in two
    # folders gives the same bytes.
    record = {"format": "cga-run", "version": FORMAT_VERSION, **asdict(result)}
    del record["folder"]
    if task.task is not None:  # the task's fitness, and each trial's own figures beside it (never mixed)
        record = {k: v for k, v in record.items() if k not in _TRIAL_FIGURES}
        record["trials"] = _trial_figures(program, trials, last.best_key)
    files["run.json"] = (json.dumps(record, indent=1) + "\n").encode()
    memo = getattr(evaluate, "memo", None)
    return RunOutput(result, files, memo.hits if memo is not None else 0, last.evaluations,
                     robustness_cells(program, arena, cfg))


#: What one trial gave, kept per trial in a task's ``run.json`` (``"trials"``).
_TRIAL_FIGURES = ("x", "y", "min_distance", "reached", "time_to_light_s", "elapsed_s")


def _trial_figures(program: Program, trials: Trials, key: int) -> list[dict[str, Any]]:
    """Each trial's figures (the reference executor's, with the trial's key) and its fitness and success."""
    done = replayed(program, trials, key)
    return [{"trial": t + 1, **{k: getattr(r, k) for k in _TRIAL_FIGURES}, "fitness": f, "success": ok}
            for t, (r, f, ok) in enumerate(zip(done.runs, done.trial_fitness, done.success))]


def _task_record(task: Task, program: Program, config: ExperimentConfig, training: float) -> dict[str, Any]:
    """``task.json`` of a task's run: the training fitness, and the final best judged
    on trials it was not scored on (:func:`cga.tasks.robustness.assess`: the hidden test
    layouts of a generator task, fresh noise of any other)."""
    trials = min(DEFAULT_TRIALS, len(task.test_arenas())) if task.generator is not None else DEFAULT_TRIALS
    judged = assess(program, task, config.robot, trials, seed=config.seed, evaluator=config.evaluator)[0]
    return {"format": "cga-task-run", "version": FORMAT_VERSION, "task": task.name,
            "trials_per_evaluation": task.trials_per_evaluation, "training_fitness": training,
            "test": judged.summary()}


@dataclass
class MemoTally:
    """How many evaluations of the runs done in this call the memo found, for the
    console only: it depends on ``--no-memo`` and on where a resume began, so no
    results folder records it."""

    hits: int = 0
    evaluations: int = 0

    def add(self, output: RunOutput) -> None:
        """Count one finished run."""
        self.hits += output.memo_hits
        self.evaluations += output.evaluations

    def line(self) -> str | None:
        """The console line, or None when the memo found nothing."""
        if not self.hits:
            return None
        return (f"memo: {self.hits} of {self.evaluations} evaluations ({self.hits / self.evaluations:.0%}) "
                "reused exactly, not simulated")


def write_run_files(folder: Path, files: dict[str, bytes]) -> None:
    """Write a run's files atomically; its checkpoints, no longer needed, go; then
    ``run.json``, the finished mark, last (a kill before it leaves a run that starts
    again and gives the same bytes, never a finished folder with checkpoints)."""
    for name, data in files.items():
        if name != "run.json":
            atomic_write_bytes(folder / name, data)
    for p in [folder / MANIFEST, *folder.glob("checkpoint-*.npz")]:
        p.unlink(missing_ok=True)
    atomic_write_bytes(folder / "run.json", files["run.json"])


def write_run(folder: Path, output: RunOutput) -> RunResult:
    """:func:`write_run_files` of a run; its record, with the folder it lies in."""
    write_run_files(folder, output.files)
    return replace(output.result, folder=str(folder))


def load_run(path: Path) -> RunResult:
    data = json.loads(path.read_text())
    data.pop("format", None)
    data.pop("version", None)
    trials = data.pop("trials", None)
    if trials:  # a task's run: the summary's position columns are its trial 1's
        data |= {k: trials[0][k] for k in _TRIAL_FIGURES}
    data["spawn_key"] = tuple(data["spawn_key"])
    data["best_curve"] = tuple(data["best_curve"])
    return RunResult(**data, folder=str(path.parent))




#: Trials of the robustness columns of ``summary.md`` (issue 11, item 6).
ROBUSTNESS_TRIALS = 200


def robustness_cells(program: Program, own: Arena, config: ExperimentConfig) -> tuple[str, str]:
    """A best program under the ``noisy`` task in its own layout ``own``, and on the
    ``unseen`` task's hidden test layouts: successes of :data:`ROBUSTNESS_TRIALS`
    with the 95 % Wilson interval (:mod:`cga.tasks.robustness`, seeded with the experiment's
    seed).  A run's worker computes them as the run ends (:attr:`RunOutput.robustness`);
    the summary computes those of runs finished before, with the same result."""
    noisy, unseen = (assess(program, load_task(name), config.robot, ROBUSTNESS_TRIALS, config.seed, layout,
                            config.evaluator)[0].success.cell()
                     for name, layout in (("noisy", own), ("unseen", None)))
    return noisy, unseen


