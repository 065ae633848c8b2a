"""A task is data: where the robot runs, how often, and how its trials become a fitness.

The paper has one task in three layouts (§IV.D): one start pose (§III.B), the
25000-tick timer (§IV.C), Equation (1) at the final position (§IV.B).  Issue 11 asks
for tasks that tell methods apart; this module makes the task a frozen dataclass
read from TOML through :mod:`cga.config` (unknown keys rejected, errors naming the
file and the key), with built-in names (``docs/model.md`` item 36)::

    name = "generalisation"
    description = "optional words"
    # the layout: exactly one of
    layout = "2"                  # a built-in layout (1, 2, 3, trap) or a layout TOML file
    [generator]                   # or seeded unseen layouts (cga.world.generator)
    seed = 11
    count = 5                     # training layouts, all run by every evaluation
    test_count = 200              # hidden test layouts
    # the rest, with their defaults (the paper's)
    starts = [[285.0, 285.0, 225.0]]   # start poses (x, y, heading_deg), units and degrees
    repeats = 1                   # trials of each layout and start pose
    timer_ticks = 25000           # §IV.C (default: the robot model's)
    success_radius = 20.0         # units (docs/model.md item 19; default: the robot model's)
    combine = "mean"              # "mean", "min" or "quantile"
    quantile = 0.1                # only with combine = "quantile"
    fitness = "paper"             # Equation (1), "wall-following" or "wall-coverage" (cga.world.walls)
    layout_text = "..."           # the layout's TOML itself (what load_task records; see below)
    light_test = "paper"          # the light instruction: the paper's turn-and-drive, or "plain"
    # a goal apart from the light, a light that changes, a hold (issue 19; cga.world.scene)
    goals = [[0.0, 0.0]]          # the points fitness and success measure to, one per variant
    lights = [[0.0, 0.0]]         # the light's corner, one per variant (the paper's field mirrored)
    light_out_ticks = 800         # the light goes out at this tick (default: never)
    hold_ticks = 800              # the motors take effect from this tick (default: 0)
    shadows = false               # boxes and walls hide the light (docs/model.md item 94)
    [noise]                       # cga.world.noise.Noise, every magnitude 0 by default
    start_position = 0.0          # start-pose jitter lives here, with the other noise
    # or, instead of the table: noise = "my-robot.toml", the [noise] section of a robot
    # model file that cga calibrate --measurements wrote (issue 23)

A layout file named by a task file is found relative to the task file's folder.
:func:`load_task` records the layout's content as it reads it (``layout_text``, a
built-in's too), so a task is self-contained data: its TOML (:func:`cga.config.to_toml`),
written into a results folder, gives the same arenas from any working directory,
whatever the layout file holds later (:func:`task_from_text`).
The trials of one evaluation are every training layout with every start pose and
every variant (a goal and a light corner: ``goals`` and ``lights``, a list of one
standing for every variant), each run ``repeats`` times; :meth:`Task.trials` gives them to an evaluator as
:class:`cga.scoring.trials.Trials`, which also makes one fitness of them.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path

from cga.config import build, load_toml, parse_toml
from cga.errors import InputError
from cga.files import read_text_file
from cga.scoring.trials import COMBINE, FITNESS_FUNCTIONS, Trials
from cga.world.arena import ARENA_SIZE, START, Arena, builtin_layout, builtin_layout_text, layout_from_text, load_layout
from cga.world.generator import LayoutGenerator
from cga.world.motion import is_blocked
from cga.world.noise import Noise
from cga.world.robot import LIGHT_TESTS, RobotModel
from cga.world.robotfile import load_robot_noise
from cga.world.scene import Scene

__all__ = [
    "Task",
    "BUILTIN_TASKS",
    "MAX_TRIALS",
    "MAX_TEST_TRIALS",
    "FITNESS_FUNCTIONS",
    "COMBINE",
    "load_task",
    "task_from_text",
]

#: The most trials of one evaluation (training layouts x start poses x repeats): each
#: evaluation of a run simulates them all, so more is a mistake, not a plan.
MAX_TRIALS = 10_000
#: The most hidden test trials (test layouts x start poses), each a generated layout.
MAX_TEST_TRIALS = 100_000

#: Names of the tasks that ship with the package (``cga/tasks/builtin/NAME.toml``).
BUILTIN_TASKS = ("paper-1", "paper-2", "paper-3", "trap", "unseen", "noisy", "wall-following", "wall-coverage",
                 # issue 19: tasks that need sensing (docs/model.md items 76-78)
                 "paper-1-starts", "paper-2-starts", "paper-3-starts", "unseen-starts",
                 "paper-1-starts-plain", "paper-2-starts-plain", "paper-3-starts-plain", "unseen-starts-plain",
                 "paper-1-45s", "paper-2-55s", "paper-3-45s", "paper-1-45s-plain", "paper-2-55s-plain",
                 "paper-3-45s-plain", "paper-2-starts-55s-plain",
                 # issue 19: a task that needs memory (docs/model.md item 85)
                 "cue-tmaze",
                 # issue 19: Lehman and Stanley's mazes, walls as segments (docs/model.md item 87)
                 "hard-maze", "medium-maze",
                 # issue 19: boxes and walls that hide the light (docs/model.md item 94)
                 "trap-shadows")

Pose = tuple[float, float, float]


@dataclass(frozen=True, slots=True)
class Task:
    """What one evaluation runs, and how its trials make a fitness.

    Attributes:
        name: shown in reports.
        description: optional words.
        layout: a built-in layout name (``"1"``, ``"config2"``, ``"trap"``) or a
            layout file; exactly one of ``layout`` and ``generator``.
        generator: seeded unseen layouts (training and hidden test sets).
        starts: start poses ``(x, y, heading_deg)``, units and degrees (§III.B).
        repeats: trials of each (layout, start pose), at least 1.
        timer_ticks: the timer, ticks of 10 ms (§IV.C); None: the robot model's.
        success_radius: reaching the light means coming this close, units; None: the robot model's.
        noise: the noise model's magnitudes (all zero: the paper's robot).
        combine: ``"mean"``, ``"min"`` or ``"quantile"`` of the trials' fitnesses.
        quantile: the quantile ``q`` in [0, 1], with ``combine = "quantile"`` only.
        fitness: the fitness function's name (:data:`FITNESS_FUNCTIONS`).
        layout_text: the layout's TOML text, read when the task was loaded; its
            arenas come from it (``layout`` then only names it).  None: read ``layout``.
        goals: the points Equation (1) and success measure to (units), one per variant
            (:attr:`cga.world.scene.Scene.goal`); the paper's: the light at (0, 0).
        lights: the light's corner in each variant (:attr:`cga.world.scene.Scene.light`).
            ``goals`` and ``lights`` hold as many entries as there are variants, or one
            that stands for every variant.
        light_out_ticks: the tick from which the light is out (None: never).
        hold_ticks: until this tick the robot is held (its motors take effect only then).
        shadows: boxes and walls hide the light (:attr:`cga.world.scene.Scene.shadows`);
            the paper's model has no shadows.
        light_test: what the machine code's light instruction does
            (:data:`cga.world.robot.LIGHT_TESTS`): the paper's turn-and-drive (§IV.A) or
            the plain comparison (issue 19); the task's robot carries it.
    """

    name: str
    description: str = ""
    layout: str | None = None
    generator: LayoutGenerator | None = None
    starts: tuple[Pose, ...] = (START,)
    repeats: int = 1
    timer_ticks: int | None = None
    success_radius: float | None = None
    noise: Noise = Noise()
    combine: str = "mean"
    quantile: float | None = None
    fitness: str = "paper"
    layout_text: str | None = field(default=None, metadata={"omit_default": True})
    # a key added later: left out of task.toml at its default, so older files keep their bytes
    light_test: str = field(default="paper", metadata={"omit_default": True})
    goals: tuple[tuple[float, float], ...] = field(default=((0.0, 0.0),), metadata={"omit_default": True})
    lights: tuple[tuple[float, float], ...] = field(default=((0.0, 0.0),), metadata={"omit_default": True})
    light_out_ticks: int | None = field(default=None, metadata={"omit_default": True})
    hold_ticks: int = field(default=0, metadata={"omit_default": True})
    shadows: bool = field(default=False, metadata={"omit_default": True})

    def __post_init__(self) -> None:
        if (self.layout is None) == (self.generator is None):
            raise ValueError("layout or generator: give exactly one of the two")
        if self.layout_text is not None and self.layout is None:
            raise ValueError("layout_text is the text of the layout: give layout too (its name)")
        if not 1 <= len(self.starts) <= 1000:
            raise ValueError("starts must hold 1 to 1000 start poses")
        for x, y, _ in self.starts:
            if not (0.0 <= x <= ARENA_SIZE and 0.0 <= y <= ARENA_SIZE):
                raise ValueError(f"starts: ({x:g}, {y:g}) does not lie inside the {ARENA_SIZE:g} x {ARENA_SIZE:g} arena")
        variants = max(len(self.goals), len(self.lights))
        if not (1 <= variants <= 100 and len(self.goals) in (1, variants) and len(self.lights) in (1, variants)):
            raise ValueError(f"goals and lights: {len(self.goals)} goals and {len(self.lights)} lights; give 1 to 100 "
                             "of each, as many of one as of the other, or one that stands for every variant")
        for gx, gy in self.goals:
            if not (0.0 <= gx <= ARENA_SIZE and 0.0 <= gy <= ARENA_SIZE):
                raise ValueError(f"goals: ({gx:g}, {gy:g}) does not lie inside the {ARENA_SIZE:g} x "
                                 f"{ARENA_SIZE:g} arena")
        for lx, ly in self.lights:
            if lx not in (0.0, ARENA_SIZE) or ly not in (0.0, ARENA_SIZE):
                raise ValueError(f"lights: ({lx:g}, {ly:g}) is not a corner of the {ARENA_SIZE:g} x "
                                 f"{ARENA_SIZE:g} arena")
        if self.light_out_ticks is not None and self.light_out_ticks < 0:
            raise ValueError(f"light_out_ticks must not be negative, got {self.light_out_ticks}")
        if self.hold_ticks < 0:
            raise ValueError(f"hold_ticks must not be negative, got {self.hold_ticks}")
        if not 1 <= self.repeats <= 10_000:
            raise ValueError("repeats must be between 1 and 10,000")
        if self.trials_per_evaluation > MAX_TRIALS:
            layouts = 1 if self.generator is None else self.generator.count
            raise ValueError(f"repeats: {layouts:,} layouts x {len(self.starts):,} starts x {self.repeats:,} repeats "
                             f"make {self.trials_per_evaluation:,} trials per evaluation; a task has at most "
                             f"{MAX_TRIALS:,}")
        if self.generator is not None and self.generator.test_count * len(self.starts) > MAX_TEST_TRIALS:
            raise ValueError(f"generator: {self.generator.test_count:,} test layouts x {len(self.starts):,} starts "
                             f"make {self.generator.test_count * len(self.starts):,} hidden test trials; a task "
                             f"has at most {MAX_TEST_TRIALS:,}")
        timer = self.robot().timer_ticks  # RobotModel checks the timer and the success radius
        if self.hold_ticks >= timer:
            raise ValueError(f"hold_ticks: a hold of {self.hold_ticks} ticks is not shorter than the timer "
                             f"({timer:g} ticks)")
        if self.combine not in COMBINE:
            raise ValueError(f"combine must be one of {', '.join(COMBINE)}")
        if self.combine == "quantile":
            if self.quantile is None or not 0.0 <= self.quantile <= 1.0:
                raise ValueError("quantile: combine = 'quantile' needs a quantile q in [0, 1]")
        elif self.quantile is not None:
            raise ValueError(f"quantile is only for combine = 'quantile', not {self.combine!r}")
        if self.fitness not in FITNESS_FUNCTIONS:
            raise ValueError(f"fitness must be one of {', '.join(FITNESS_FUNCTIONS)}")
        if self.light_test not in LIGHT_TESTS:
            raise ValueError(f"light_test must be one of {', '.join(LIGHT_TESTS)}")

    def robot(self, base: RobotModel | None = None) -> RobotModel:
        """``base`` (default: the paper's robot) with this task's timer, success radius
        and, if not the paper's, light test."""
        base = base or RobotModel()
        if self.light_test != "paper":
            base = dataclasses.replace(base, light_test=self.light_test)
        if self.timer_ticks is not None:
            base = dataclasses.replace(base, timer_ticks=float(self.timer_ticks))
        if self.success_radius is not None:
            base = dataclasses.replace(base, success_radius=float(self.success_radius))
        return base

    def trials(self, robot: RobotModel | None = None, test: bool = False) -> Trials:
        """The trials of one evaluation (the training set; ``test``: the hidden test set)
        for ``robot`` (default: the paper's) with this task's timer and radius."""
        arenas = self.test_arenas() if test else self.arenas()
        if test and not arenas:
            raise ValueError(f"task {self.name!r} has no hidden test layouts: it has one layout, no generator")
        return Trials(tuple(a for a in arenas for _ in range(self.repeats)), self.robot(robot), self.noise,
                      self.fitness, self.combine, self.quantile)

    @property
    def trials_per_evaluation(self) -> int:
        """Trials per evaluation: training layouts x start poses x variants x repeats."""
        layouts = 1 if self.generator is None else self.generator.count
        return layouts * len(self.starts) * len(self.scenes()) * self.repeats

    def scenes(self) -> tuple[Scene, ...]:
        """The variants' scenes (:class:`cga.world.scene.Scene`): the paper's one by default."""
        variants = max(len(self.goals), len(self.lights))
        return tuple(Scene(goal=self.goals[v if len(self.goals) > 1 else 0],
                           light=self.lights[v if len(self.lights) > 1 else 0],
                           light_out_ticks=self.light_out_ticks, hold_ticks=self.hold_ticks, shadows=self.shadows)
                     for v in range(variants))

    def _arenas(self, arenas: tuple[Arena, ...]) -> tuple[Arena, ...]:
        """Each arena with each start pose and each variant's scene, layout by layout.

        Raises:
            ValueError: for a goal inside an obstacle (its message starts with ``goals``).
        """
        scenes = self.scenes()
        for a in arenas:
            for scene in scenes:
                gx, gy = scene.goal
                for x0, y0, x1, y1 in a.rects:
                    if x0 < gx < x1 and y0 < gy < y1:
                        raise ValueError(f"goals: ({gx:g}, {gy:g}) lies inside the obstacle {(x0, y0, x1, y1)} "
                                         f"of layout {a.name!r}")
                for i, segment in enumerate(a.segments):
                    if is_blocked(gx, gy, a.width, a.height, (), (a.slabs[i],)):
                        raise ValueError(f"goals: ({gx:g}, {gy:g}) lies inside wall {i} {segment} of layout {a.name!r}")
        return tuple(dataclasses.replace(a, start=pose, scene=scene) for a in arenas for pose in self.starts
                     for scene in scenes)

    def arenas(self) -> tuple[Arena, ...]:
        """The training arenas, one per (layout, start pose); each trial runs one ``repeats`` times.

        Raises:
            InputError: for a layout file that is missing or wrong.
            ValueError: if an obstacle covers a start pose.
        """
        if self.generator is None:
            assert self.layout is not None
            if self.layout_text is not None:
                return self._arenas((layout_from_text(self.layout_text, self.layout),))
            return self._arenas((load_layout(self.layout),))
        return self._arenas(tuple(Arena.from_layout(layout) for layout in
                                  self.generator.training(self.starts, self.robot().success_radius)))

    def test_arenas(self) -> tuple[Arena, ...]:
        """The hidden test arenas of a generator task (none for a task with one layout)."""
        if self.generator is None:
            return ()
        return self._arenas(tuple(Arena.from_layout(layout) for layout in
                                  self.generator.test(self.starts, self.robot().success_radius)))


def load_task(name_or_path: str | Path) -> Task:
    """A task from a built-in name (``"paper-2"``) or a TOML file, its layout's
    content recorded (``layout_text``; a layout file is found relative to the task file).

    Raises:
        InputError: for a missing or bad file, naming the file and the key.
    """
    text = str(name_or_path)
    if text in BUILTIN_TASKS:
        ref = resources.files("cga.tasks") / "builtin" / f"{text}.toml"
        with resources.as_file(ref) as p:
            data = load_toml(p)
        source, folder = f"{text}.toml", None
    else:
        path = Path(text)
        if not path.is_file():
            raise InputError(text or "''", "", f"no such task file (built-in tasks: {', '.join(BUILTIN_TASKS)})")
        data = load_toml(path)
        source, folder = text, path.parent
    if isinstance(data.get("noise"), str):
        data = {**data, "noise": _robot_noise(data["noise"], source, folder)}
    layout = data.get("layout")
    if isinstance(layout, str) and data.get("layout_text") is None:
        builtin = builtin_layout(layout)
        if builtin is not None:
            data = {**data, "layout_text": builtin_layout_text(builtin)}
        else:
            found = Path(layout) if folder is None or Path(layout).is_absolute() else folder / layout
            if not found.is_file():
                raise InputError(source, "key 'layout'", f"no such layout file {layout!r} "
                                 "(built-in layouts: 1, 2, 3, trap)")

            data = {**data, "layout_text": read_text_file(found)}
    return _checked(data, source)


def _robot_noise(name: str, source: str, folder: Path | None) -> dict[str, float]:
    """``noise = "my-robot.toml"``: the ``[noise]`` section of that robot model file (as
    ``cga calibrate --measurements`` writes it), found relative to the task file; the
    task records the magnitudes themselves, so a results folder does not need the file."""
    found = Path(name) if folder is None or Path(name).is_absolute() else folder / name
    if not found.is_file():
        raise InputError(source, "key 'noise'", f"no such robot model file {name!r} (or give a [noise] table)")
    noise = load_robot_noise(found)
    if noise is None:
        raise InputError(source, "key 'noise'", f"the robot model file {name!r} has no [noise] section "
                                                "(cga calibrate --measurements writes one)")
    return dataclasses.asdict(noise)


def task_from_text(text: str, source: str) -> Task:
    """A task from the TOML ``text`` a results folder recorded (``to_toml`` of a
    loaded task, its layout's content inside); ``source`` names it in errors."""
    data = parse_toml(text, source)
    layout = data.get("layout")
    if isinstance(layout, str) and data.get("layout_text") is None and builtin_layout(layout) is None \
            and not Path(layout).is_file():  # a folder from before tasks recorded their layout, its file gone
        raise InputError(source, "key 'layout'", f"the recorded task lacks its layout's content (layout_text), "
                                                 f"and its layout file {layout!r} is not here")
    return _checked(data, source)


def _checked(data: dict, source: str) -> Task:  # type: ignore[type-arg]
    """The task ``data`` describes, its arenas built once (a bad one: InputError naming ``source``)."""
    task = build(Task, data, source)
    try:
        task.arenas()
    except ValueError as exc:
        if isinstance(exc, InputError):
            raise
        key = "key 'goals'" if str(exc).startswith("goals") else "key 'generator'" if task.generator \
            else "key 'starts'"
        raise InputError(source, key, str(exc)) from None
    return task
