"""An experiment's settings: :class:`ExperimentConfig` and ``settings.toml`` (§IV.D).

The configuration of ``cga reproduce`` (and of a sweep's points): the seed at the top,
runs per configuration, the layouts or tasks, the evaluator, the random baseline, and
the GA's and the robot's parameters; every default is the paper's.  It is read from
TOML with unknown keys rejected (:func:`load_settings`) and written back as
``settings.toml`` in every experiment folder.  It sits below the experiment
machinery (:mod:`cga.experiments.run`, :mod:`cga.experiments.baseline`, :mod:`cga.experiments.summary`,
:mod:`cga.experiments.recorded`, :mod:`cga.experiments.folder`) that all read it.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

from cga.config import build, load_toml
from cga.scoring.evaluator import EVALUATORS
from cga.methods.ga import GAConfig
from cga.world.arena import layout_slug
from cga.world.robot import RobotModel

__all__ = ["ExperimentConfig", "load_settings", "replace_config"]


@dataclass(frozen=True, slots=True)
class ExperimentConfig:
    """Everything that defines an experiment; the defaults are the paper's.

    Attributes:
        seed: the one seed at the top.
        runs: runs per configuration (§IV.D: 5).
        layouts: built-in layout numbers (``"1"``) or layout file paths.
        tasks: built-in task names or task files (:mod:`cga.tasks`), run after the
            layouts (the paper's tasks ``paper-1`` .. ``paper-3`` are the layouts
            ``"1"`` .. ``"3"``, and the command line gives them as such).
        evaluator: ``"fast"`` or ``"reference"``.
        baseline_programs: random programs evaluated per configuration (0: none).
        checkpoint_every: a checkpoint every this many generations (0: none);
            50 generations are a few seconds' work.
        job_timeout_s: a run or baseline on a local worker process that takes
            longer is stopped with an error (0: no limit); a paper run takes ~10 s.
        ga: the GA's parameters.
        robot: the robot's physical constants.
    """

    seed: int = 1
    runs: int = 5
    layouts: tuple[str, ...] = ("1", "2", "3")
    tasks: tuple[str, ...] = field(default=(), metadata={"omit_default": True})
    evaluator: str = "fast"
    baseline_programs: int = 22_400
    checkpoint_every: int = 50
    job_timeout_s: float = 3600.0
    ga: GAConfig = field(default_factory=GAConfig)
    robot: RobotModel = field(default_factory=RobotModel)

    def __post_init__(self) -> None:
        if not 0 <= self.seed < 2**128:
            raise ValueError("seed must be a whole number from 0 to 2**128 - 1")
        if not 1 <= self.runs <= 100_000:
            raise ValueError("runs must be between 1 and 100,000")
        if len(self.layouts) + len(self.tasks) > 1000:
            raise ValueError("at most 1000 layouts and tasks")
        if not self.layouts and not self.tasks:
            raise ValueError("layouts must name at least one layout (or tasks a task)")
        folders: dict[str, str] = {}
        for layout in (*self.layouts, *self.tasks):
            slug = layout_slug(layout)
            if slug in folders:
                raise ValueError(f"layouts {folders[slug]!r} and {layout!r} would share the folder {slug!r}; "
                                 "give each layout once, and layout files distinct names")
            folders[slug] = layout
        if self.evaluator not in EVALUATORS:
            raise ValueError(f"evaluator must be one of {', '.join(EVALUATORS)}")
        if not 0 <= self.baseline_programs <= 10**9:
            raise ValueError("baseline_programs must be between 0 and 10**9")
        if not 0 <= self.checkpoint_every <= 10_000_000:
            raise ValueError("checkpoint_every must be between 0 and 10,000,000")
        if not self.job_timeout_s >= 0:
            raise ValueError("job_timeout_s must not be negative")


def load_settings(path: str | Path) -> ExperimentConfig:
    """Read an experiment configuration (TOML; unknown keys rejected)."""
    return build(ExperimentConfig, load_toml(path), str(path))


def replace_config(config: ExperimentConfig, **changes: Any) -> ExperimentConfig:
    """A copy with some top-level fields and GA fields changed (``generations=...``)."""
    ga_fields = {k: changes.pop(k) for k in list(changes) if k in GAConfig.__dataclass_fields__}
    if ga_fields:
        changes["ga"] = replace(config.ga, **ga_fields)
    return replace(config, **changes)
