"""A comparison study: methods x tasks x runs, a run folder per cell (issue 12, "The study").

The paper closes with comparing the multi-loop CGA "to other learning methods"
(§VII); ``cga compare STUDY.toml`` does that.  A study file (TOML, unknown keys
rejected)::

    seed = 1                     # the one seed at the top
    runs = 15                    # seeds per cell
    budget = 22464               # evaluations per run, the same for every method (64 x 351)
    methods = ["cyclic-ga", "random-search", "one-plus-lambda"]   # required: names of cga.methods.registry
    tasks = ["paper-2", "unseen"]              # required: built-in task names or task files
    evaluator = "fast"
    checkpoint_every = 50        # a checkpoint every this many steps of a method (0: none)
    judge_keys = 20              # fresh keys the final controller of each run is judged with

    [settings.one-plus-lambda]   # optional: a method's settings (unknown keys rejected)
    children = 63

``methods`` and ``tasks`` are required (an empty file, or ``/dev/null``, never starts
a default study of 135 runs); the other keys have the defaults of :class:`StudyConfig`.
A method's key that the budget sets (the GA's ``generations``) may be given only with
the value the budget gives it, as the study's own ``study.toml`` records it, so a study
resumes from its record too (``cga compare OUT/study.toml --out OUT --resume``; a task
file is named from the study file's folder, so a study of task files resumes from the
file it began with, or from a record whose task files sit beside it).

(A method's settings sit under ``settings``, not ``methods``: TOML cannot hold both
``methods = [...]`` and a table ``[methods.NAME]``.)

The folder::

    OUT/
      cga-folder.json          kind "study", the settings' hash (cga.experiments.folder); written first
      study.toml               the study as run: its keys and every method's resolved settings
      <task>/<method>/run-01/  one cell: log.csv, best.*, trajectory, replay.html, search.json,
                               run.json (last); a checkpoint while it is unfinished
      comparison.csv, comparison.md, convergence_<task>.png, final_fitness.png, success.png
      index.html               the front page: the report's tables and plots, a link to every
                               cell's replay (cga.view.frontpage); written last
      timing.csv               wall time of each cell and of each invocation: the one file
                               that differs between machines and after a resume

``index.html`` is written last, after the report; it marks the study finished (a
finished study is never overwritten; ``--resume`` continues an unfinished one, and
finished cells are not redone).  Each cell's folder holds ``task.toml``, the task as
it ran with its layout's content, so that ``cga simulate``, ``verify``, ``view``,
``export`` and ``robustness`` replay the cell from its folder alone.

Judgement (issue 24): every method hands over one final controller, the best of its
last step (its record's ``best_program``: see :func:`evolve_cell`); after the search
it is judged the same way for every method: evaluated with ``judge_keys`` fresh keys
on the task's trials (and, on a task with hidden test layouts, on those with each
key), the same keys for every method of a run index (:func:`judge_keys`).  Its
success probability (the share of keys in which it succeeds) and its mean fitness
over the keys are the run's result; ``run.json`` holds the keys and every outcome,
so the judgement replays exactly.  "Ever succeeded during the search" and the
evaluation of the first success stay as search measures, counted exactly: the
1-based index of the first evaluation of the search that succeeded (``search.json``).

Fairness: every method gets the study's budget.  Run ``r`` of task ``t`` uses
``SeedSequence(seed, spawn_key=(task_key(t), r))`` for every method, where
:func:`task_key` is a number made from the task's folder name alone: so the seed
depends neither on the method nor on the order of methods or tasks in the file, and
the methods meet common random numbers (with the same seed, the GA's generation 0
is random search's first batch and the (1+lambda) ES's first step).
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
import math
import time
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from cga.methods.checkpoint import Checkpointer
from cga.config import build, load_toml, to_toml
from cga.kinds.kind import ControllerKind
from cga.errors import InputError
from cga.scoring.evaluator import EVALUATORS
from cga.files import atomic_write_text
from cga.experiments.folder import STUDY
from cga.methods.ga import Evaluate, GenerationRecord, Scores
from cga.methods import PAPER_BUDGET, run
from cga.methods.method import Reporting
from cga.methods.registry import method_entry, method_settings
from cga.machine.programfile import FORMAT_VERSION
from cga.randomness import draw_keys
from cga.experiments.recorded import TASK_FILE
from cga.experiments.run import LogAppender, layout_slug, log_csv, resume
from cga.tasks import Task, load_task
from cga.tasks.task import BUILTIN_TASKS
from cga.scoring.trials import Trials
from cga.view.replay import run_title

__all__ = ["STUDY", "StudyConfig", "Cell", "CellOutput", "Judgement", "load_study", "quick", "task_key",
           "cell_seed", "judge_keys", "judge", "success_flags", "study_text", "evolve_cell", "study_cells",
           "succeeded", "QUICK_RUNS", "QUICK_BUDGET", "QUICK_MAX_BUDGET", "QUICK_JUDGE_KEYS", "JUDGE_KEY",
           "SEARCH_FILE"]

#: ``--quick``: runs per cell, the evaluation budget of a run (two GA generations of 64)
#: and the keys of the judgement.
QUICK_RUNS = 2
QUICK_BUDGET = 128
QUICK_JUDGE_KEYS = 4
#: ``--quick`` takes the smallest budget from :data:`QUICK_BUDGET` up to this that every
#: method can spend exactly (a GA whose population does not divide 128).
QUICK_MAX_BUDGET = 4096

#: The spawn-key entry of the judgement's keys (:func:`judge_keys`).
JUDGE_KEY = 24

#: A cell's file of the search's exact first success (written the moment it happens,
#: so that a resumed cell knows it; the same bytes at the end).
SEARCH_FILE = "search.json"


@dataclass(frozen=True, slots=True)
class StudyConfig:
    """A study; the defaults are the issue's (15 runs, the paper's budget).

    Attributes:
        seed: the one seed at the top.
        runs: runs (seeds) per task and method.
        budget: evaluations of every run (default 22,464 = 64 x 351, §IV.B).
        methods: names of :data:`cga.methods.registry.METHODS`.
        tasks: built-in task names or task files (:mod:`cga.tasks`).
        evaluator: ``"fast"`` or ``"reference"``.
        checkpoint_every: a checkpoint every this many steps of a method (0: none).
        judge_keys: fresh keys each run's final controller is judged with after the
            search (default 20: a success probability to 5 %; ``docs/model.md``).
        settings: method name -> its settings (a dataclass of the registry); a
            method not named here has its defaults.
        folder: the folder task files are found from: the study file's (not a key
            of the file; "" is the working directory).
    """

    seed: int = 1
    runs: int = 15
    budget: int = PAPER_BUDGET
    methods: tuple[str, ...] = ("cyclic-ga", "random-search", "one-plus-lambda")
    tasks: tuple[str, ...] = ("paper-1", "paper-2", "paper-3")
    evaluator: str = "fast"
    checkpoint_every: int = 50
    judge_keys: int = 20
    settings: Mapping[str, Any] = field(default_factory=dict)
    folder: str = field(default="", compare=False)

    def task_path(self, task: str) -> str:
        """Where task ``task`` is read from: a built-in name as it is, a task file
        relative to :attr:`folder` (the study file's)."""
        if task in BUILTIN_TASKS or Path(task).is_absolute():
            return task
        return str(Path(self.folder) / task)

    def __post_init__(self) -> None:
        if not 0 <= self.seed < 2**128:
            raise ValueError("seed must be a whole number from 0 to 2**128 - 1")
        if not 1 <= self.runs <= 10_000:
            raise ValueError("runs must be between 1 and 10,000")
        if not 1 <= self.budget <= 10_000_000_000:
            raise ValueError("budget must be between 1 and 10,000,000,000")
        if not self.methods or len(set(self.methods)) != len(self.methods):
            raise ValueError("methods must name at least one method, each once")
        for name in self.methods:
            try:
                method_entry(name)
            except ValueError as exc:
                raise ValueError(f"methods: {exc}") from None
        if not self.tasks or len({layout_slug(t) for t in self.tasks}) != len(self.tasks):
            raise ValueError("tasks must name at least one task, each once (task files with distinct names)")
        if self.evaluator not in EVALUATORS:
            raise ValueError(f"evaluator must be one of {', '.join(EVALUATORS)}")
        if not 0 <= self.checkpoint_every <= 10_000_000:
            raise ValueError("checkpoint_every must be between 0 and 10,000,000")
        if not 1 <= self.judge_keys <= 10_000:
            raise ValueError("judge_keys must be between 1 and 10,000")
        for name in self.settings:
            if name not in self.methods:
                raise ValueError(f"settings: {name!r} is not one of the study's methods")

    def method_settings(self, name: str) -> Any:
        """The settings of method ``name``: the study's table, or the method's defaults."""
        return self.settings.get(name) or method_entry(name).settings()


def load_study(path: str | Path) -> StudyConfig:
    """Read a study file (TOML; unknown keys rejected; ``methods`` and ``tasks``
    required; every method's settings and the budget checked against each method,
    every task loaded).

    Raises:
        InputError: naming the file and the key.
    """
    where = str(path)
    data = load_toml(path)
    if "folder" in data:
        raise InputError(where, "key 'folder'", "unknown key (task files are found from the study file's folder)")
    tables = data.pop("settings", {})
    if not isinstance(tables, dict):
        raise InputError(where, "key 'settings'", "expected a table of method settings ([settings.NAME])")
    base = build(StudyConfig, data, where)
    for key, example in (("methods", '["cyclic-ga", "random-search"]'), ("tasks", '["paper-2", "unseen"]')):
        if key not in data:  # an empty file (or /dev/null) never starts the whole default study
            raise InputError(where, f"key {key!r}", f"missing: a study file names its {key} ({key} = {example})")
    settings: dict[str, Any] = {}
    for name, table in tables.items():
        if name not in base.methods:
            raise InputError(where, f"key 'settings.{name}'", f"not one of the study's methods "
                                                              f"({', '.join(base.methods)})")
        if not isinstance(table, dict):
            raise InputError(where, f"key 'settings.{name}'", "expected a table")
        settings[name] = _settings_table(name, table, base.budget, where)
    config = dataclasses.replace(base, settings=settings, folder=str(Path(path).parent))
    check(config, where)
    return config


def _settings_table(name: str, table: dict[str, Any], budget: int, where: str) -> Any:
    """Method ``name``'s settings from its table.  A key that the study's budget sets
    (the GA's generations) may be given only with the value the budget gives it, as the
    study's own ``study.toml`` records it: so a study resumes from its record."""
    entry = method_entry(name)
    given = {k: v for k, v in table.items() if k in entry.budget_keys}
    settings = method_settings(name, {k: v for k, v in table.items() if k not in given}, where, f"settings.{name}.")
    for key, value in given.items():
        try:
            resolved = getattr(entry.with_budget(settings, budget), key)
        except ValueError as exc:
            raise InputError(where, "key 'budget'", f"{name}: {exc}") from None
        if resolved != value:
            raise InputError(where, f"key 'settings.{name}.{key}'", f"set by the study's budget (key 'budget'), the "
                                                                    f"same for every method: {budget} evaluations "
                                                                    f"make it {resolved!r}, not {value!r}")
    return settings


def check(config: StudyConfig, where: str) -> None:
    """Each method can spend the budget, and each task loads (a bad one: InputError)."""
    for name in config.methods:
        missing = method_entry(name).missing()
        if missing:
            raise InputError(where, "key 'methods'", f"{name} needs the package {', '.join(missing)}, which is not "
                                                     f"installed (pip install -e '.[{method_entry(name).extra}]')")
        try:
            method_entry(name).with_budget(config.method_settings(name), config.budget)
        except ValueError as exc:
            raise InputError(where, "key 'budget'", f"{name}: {exc}") from None
    for task in config.tasks:
        if task not in BUILTIN_TASKS and not Path(config.task_path(task)).is_file():
            raise InputError(where, "key 'tasks'", f"{task!r}: no such task file beside the study file (built-in "
                                                   f"tasks: {', '.join(BUILTIN_TASKS)})")
        load_task(config.task_path(task))  # a bad task file: its own line, naming it


def quick(config: StudyConfig, where: str = "<study>") -> StudyConfig:
    """``--quick``: the same study with :data:`QUICK_RUNS` runs of :data:`QUICK_BUDGET`
    evaluations, judged with :data:`QUICK_JUDGE_KEYS` keys (for tests and a first look;
    its numbers say nothing); or of the smallest budget above :data:`QUICK_BUDGET`, at
    most :data:`QUICK_MAX_BUDGET`, that every method can spend exactly (a GA of
    population 50: 150 evaluations, three generations).

    Raises:
        InputError: naming ``where`` (the study file): no such budget.
    """
    def fits(budget: int) -> bool:
        try:
            for name in config.methods:
                method_entry(name).with_budget(config.method_settings(name), budget)
        except ValueError:
            return False
        return True

    budget = next((b for b in range(QUICK_BUDGET, QUICK_MAX_BUDGET + 1) if fits(b)), None)
    if budget is None:
        reasons = []
        for name in config.methods:
            try:
                method_entry(name).with_budget(config.method_settings(name), QUICK_MAX_BUDGET)
            except ValueError as exc:
                reasons.append(f"{name}: {exc}")
        raise InputError(where, "key 'settings'", f"--quick: no budget from {QUICK_BUDGET} to {QUICK_MAX_BUDGET} "
                                                  f"evaluations suits every method ({'; '.join(reasons)})")
    return dataclasses.replace(config, runs=min(config.runs, QUICK_RUNS), budget=budget,
                               judge_keys=min(config.judge_keys, QUICK_JUDGE_KEYS))


#: The top-level keys of a study (all but ``settings``), as a dataclass :func:`cga.config.to_toml` writes.
_TopLevel = dataclasses.make_dataclass(
    "_TopLevel", [(f.name, f.type) for f in dataclasses.fields(StudyConfig) if f.name not in ("settings", "folder")],
    frozen=True)


def study_text(config: StudyConfig) -> str:
    """The study as run (``study.toml``, hashed into the folder's marker): its keys,
    every method's resolved settings (the budget applied) and every task's content,
    so a changed task file or method default is never mixed into a study begun before."""
    top = {f.name: getattr(config, f.name) for f in dataclasses.fields(config) if f.name not in ("settings", "folder")}
    lines = ["# The study as run, a record (cga compare takes the study file itself: a method's resolved",
             "# settings below hold keys, like the GA's generations, that the study's budget sets)",
             to_toml(_TopLevel(**top)).rstrip("\n")]
    for name in config.methods:
        resolved = method_entry(name).with_budget(config.method_settings(name), config.budget)
        lines += ["", f"# {name}: its settings with the study's budget", to_toml(resolved, f"settings.{name}").rstrip("\n")]
    for task in config.tasks:
        lines += ["", f"# task {task!r} as run", "# " + to_toml(load_task(config.task_path(task))).rstrip("\n").replace("\n", "\n# ")]
    return "\n".join(lines) + "\n"


def task_key(task: str) -> int:
    """The spawn-key entry of a task: the first 4 bytes of the SHA-256 of its folder
    name (``paper-2``, a task file's stem), so it depends on the task alone."""
    return int.from_bytes(hashlib.sha256(layout_slug(task).encode()).digest()[:4], "big")


def cell_seed(seed: int, task: str, run: int) -> np.random.SeedSequence:
    """The seed sequence of run ``run`` (1-based) of ``task``, for every method alike."""
    return np.random.SeedSequence(seed, spawn_key=(task_key(task), run))


def judge_keys(seed: int, task: str, run: int, count: int) -> np.ndarray:
    """The ``count`` keys (uint64) that judge the final controller of run ``run`` of
    ``task``, for every method alike: drawn from ``SeedSequence(seed, spawn_key=(task_key(task),
    run, JUDGE_KEY, 0))``.  Its four words never meet a method's streams, whose spawn keys
    are ``(task_key, run, g)``: three words, or four with a last word of at least 1 for a
    step ``g >= 2**32`` (:func:`cga.methods.ga.generation_rng`)."""
    sequence = np.random.SeedSequence(seed, spawn_key=(task_key(task), run, JUDGE_KEY, 0))
    return draw_keys(np.random.default_rng(sequence), count)


def success_flags(scores: Scores, trials: Trials) -> np.ndarray:
    """Per evaluation of a batch, did it succeed: on a light task, reach the light (within
    the success radius, ``docs/model.md`` item 19) in every trial of the evaluation (a time
    to the light that is not NaN); on wall following, follow a wall for
    :data:`cga.scoring.trials.WALL_SUCCESS` of the timer (its fitness, ticks), or, wall
    coverage, move in every stretch of the band (:attr:`cga.scoring.trials.Trials.wall_success`)."""
    if trials.walls:
        return np.asarray(scores.fitness, dtype=np.float64) >= trials.wall_success
    return ~np.isnan(np.asarray(scores.time_to_light, dtype=np.float64))


def succeeded(record: GenerationRecord | Mapping[str, Any], trials: Trials) -> bool:
    """Did a step's best succeed (:func:`success_flags` of its evaluation)."""
    best = float(record.best if isinstance(record, GenerationRecord) else record["best"])
    if isinstance(record, GenerationRecord):
        ttl = record.best_time_to_light
    else:
        ttl = 0.0 if int(record["best_reached"]) else math.nan
    nan = np.array([math.nan])
    scores = Scores(np.array([best]), nan, np.array([ttl]), nan, nan)
    return bool(success_flags(scores, trials)[0])


@dataclass(frozen=True, slots=True)
class Judgement:
    """A final controller judged after the search (the run's result).

    Attributes:
        keys: the keys it was evaluated with (:func:`judge_keys`).
        success: per key, did it succeed in the task's trials (:func:`success_flags`).
        fitness: per key, its fitness (the task's, Equation (1) on a light task).
        test_success: per key, the share of the task's hidden test trials in which it
            succeeds (:meth:`cga.kinds.kind.ControllerKind.test_success` with the
            key as its seed); None for a task without them.
    """

    keys: tuple[int, ...]
    success: tuple[bool, ...]
    fitness: tuple[float, ...]
    test_success: tuple[float, ...] | None

    @property
    def success_probability(self) -> float:
        """The share of keys in which it succeeded."""
        return sum(self.success) / len(self.success)

    @property
    def mean_fitness(self) -> float:
        """Its mean fitness over the keys."""
        return math.fsum(self.fitness) / len(self.fitness)

    @property
    def mean_test_success(self) -> float | None:
        """Its mean share of hidden test trials over the keys (None: no such trials)."""
        return None if self.test_success is None else math.fsum(self.test_success) / len(self.test_success)

    def record(self) -> dict[str, Any]:
        """The JSON object of ``run.json``'s ``"judgement"``."""
        return {"keys": list(self.keys), "success": list(self.success), "fitness": list(self.fitness),
                "test_success": None if self.test_success is None else list(self.test_success)}


def judge(kind: ControllerKind, controller: np.ndarray, task: Task, trials: Trials, keys: np.ndarray,
          evaluator: str = "fast") -> Judgement:
    """Judge one final ``controller`` of ``kind`` with ``keys``: one evaluation on the
    task's ``trials`` per key, by the kind's own evaluator (so any registered method's
    controller is judged alike), and per key the share of the hidden test trials."""
    batch = np.repeat(np.asarray(controller)[None], len(keys), axis=0)
    keys = np.asarray(keys, dtype=np.uint64)
    scores = kind.evaluator(trials, evaluator=evaluator, memo=False)(batch, keys)
    tests = kind.test_success(controller, task, trials.robot, [int(k) for k in keys])
    return Judgement(tuple(int(k) for k in keys), tuple(bool(v) for v in success_flags(scores, trials)),
                     tuple(float(f) for f in scores.fitness), None if tests is None else tuple(tests))


class _FirstSuccess:
    """The evaluator of a search, counting: the 1-based index of its first evaluation
    that succeeded (:func:`success_flags`), or None.  It is written to ``folder`` /
    :data:`SEARCH_FILE` the moment it is found (before any checkpoint of that step), so a
    resumed run reads it back; a run is deterministic, so a value found after the
    checkpoint it resumes from is found again, the same."""

    def __init__(self, evaluate: Evaluate, trials: Trials, folder: Path) -> None:
        self.evaluate = evaluate
        self.trials = trials
        self.path = folder / SEARCH_FILE
        self.done = 0
        self.first: int | None = None
        if self.path.is_file():
            self.first = json.loads(self.path.read_text())["first_success"]

    def text(self) -> str:
        return json.dumps({"first_success": self.first}) + "\n"

    def __call__(self, batch: np.ndarray, keys: np.ndarray) -> Scores:
        scores = self.evaluate(batch, keys)
        if self.first is None:
            hits = np.flatnonzero(success_flags(scores, self.trials))
            if hits.size:
                self.first = self.done + int(hits[0]) + 1
                self.path.parent.mkdir(parents=True, exist_ok=True)
                atomic_write_text(self.path, self.text())
        self.done += len(keys)
        return scores


@dataclass(frozen=True, slots=True)
class Cell:
    """One run of one method on one task: picklable, for a worker process or a cluster."""

    task_name: str
    task: Task
    method: str
    settings: Any
    run: int
    seed: int
    budget: int
    evaluator: str
    checkpoint_every: int
    folder: str
    memo: bool = True
    judge_keys: int = 20

    @property
    def where(self) -> str:
        """``<task>/<method>/run-NN``, the cell's folder inside the study."""
        return f"{layout_slug(self.task_name)}/{self.method}/run-{self.run:02d}"


@dataclass(frozen=True, slots=True)
class CellOutput:
    """A finished cell: the bytes of its files, and its wall time (for ``timing.csv`` only)."""

    files: dict[str, bytes]
    wall_s: float


class _Evaluations:
    """Observer: progress counted in evaluations."""

    def __init__(self, tick: Callable[[int], None] | None) -> None:
        self.tick = tick
        self.seen = 0

    def on_generation(self, method: Any, record: GenerationRecord) -> None:
        if self.tick is not None:
            self.tick(record.evaluations - self.seen)
        self.seen = record.evaluations


def evolve_cell(cell: Cell, tick: Callable[[int], None] | None = None) -> CellOutput:
    """Do one cell (resuming from its checkpoint if it has one); return its files.

    The final controller is the best of the method's last step (its record's
    ``best_program``): for the GAs the best of the last generation, for random search,
    CMA-ES and NEAT the best so far, for the (1+lambda) ES its parent
    (``docs/model.md``).  It is scored again by its kind's reference implementation
    with the key it was scored with (a difference beyond 1e-6 stops the run loudly),
    then judged (:func:`judge`) with the run's :func:`judge_keys`.
    """
    t0 = time.monotonic()
    entry = method_entry(cell.method)
    seed = cell_seed(cell.seed, cell.task_name, cell.run)
    method = entry.factory(cell.settings, seed, cell.budget)
    trials = cell.task.trials()
    kind = entry.controller_kind(cell.settings)
    folder = Path(cell.folder)
    identity = to_toml(cell.task) + f"\n# cell: {cell.where}, seed {cell.seed}, budget {cell.budget}\n" + \
        to_toml(entry.with_budget(cell.settings, cell.budget))
    log = LogAppender(folder)
    progress = _Evaluations(tick)
    if resume(folder, method, identity, log):
        progress.on_generation(method, method.history[-1])
    evaluate = _FirstSuccess(kind.evaluator(trials, evaluator=cell.evaluator, memo=cell.memo), trials, folder)
    evaluate.done = method.history[-1].evaluations if method.history else 0
    history = run(method, evaluate, [progress, Checkpointer(folder, identity, cell.checkpoint_every), log])
    last = history[-1]
    score = kind.reference_fitness(last.best_program, trials, last.best_key)
    if abs(score - last.best) > 1e-6:
        raise RuntimeError(f"{cell.folder}: the {cell.evaluator} evaluator scored the final best {last.best!r} "
                           f"but the reference gives {score!r}")
    verdict = judge(kind, last.best_program, cell.task, trials,
                    judge_keys(cell.seed, cell.task_name, cell.run, cell.judge_keys), cell.evaluator)
    meta = {"seed": cell.seed, "spawn_key": list(seed.spawn_key), "layout": cell.task_name,
            "generation": last.generation, "fitness": last.best, "key": last.best_key}
    files = {"log.csv": log_csv(history).encode(), SEARCH_FILE: evaluate.text().encode()}
    files |= kind.files(last.best_program, meta, trials=trials, key=last.best_key,
                              title=f"{cell.method}: " + run_title(trials.arenas[0], cell.run, last.generation),
                              label=f"{cell.method} run {cell.run}", task=cell.task.name)
    files[TASK_FILE] = to_toml(cell.task).encode()  # the task as it ran, its layout inside: the cell replays alone
    record = {
        "format": "cga-study-run", "version": FORMAT_VERSION, "task": cell.task_name, "method": cell.method,
        "kind": kind.name, "run": cell.run, "seed": cell.seed, "spawn_key": list(seed.spawn_key),
        "budget": cell.budget, "evaluations": last.evaluations, "steps": len(history),
        "final": {"step": last.generation, "rule": "the best of the method's last step"},
        "fitness": last.best, "reference_fitness": score, "final_success": succeeded(last, trials),
        "success_probability": verdict.success_probability, "mean_fitness": verdict.mean_fitness,
        "test_success": verdict.mean_test_success,
        "search_success": evaluate.first is not None, "first_success": evaluate.first,
        "judgement": verdict.record(),
    }
    if isinstance(method, Reporting):   # a search's own results (MAP-Elites: its archive, coverage, QD score)
        record["archive"] = method.summary()
        files |= method.files(trials, title=f"{cell.method}: {cell.where}")
    files["run.json"] = (json.dumps(record, indent=1) + "\n").encode()
    return CellOutput(files, time.monotonic() - t0)


def study_cells(config: StudyConfig, out: Path, memo: bool = True) -> list[Cell]:
    """Every cell of the study, task by task, method by method, run by run."""
    tasks = {name: load_task(config.task_path(name)) for name in config.tasks}
    cells = []
    for name in config.tasks:
        for method in config.methods:
            for r in range(1, config.runs + 1):
                cell = Cell(name, tasks[name], method, config.method_settings(method), r, config.seed,
                            config.budget, config.evaluator, config.checkpoint_every, "", memo, config.judge_keys)
                cells.append(dataclasses.replace(cell, folder=str(out / cell.where)))
    return cells
