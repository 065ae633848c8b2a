"""The replay page: an evaluation moving in simulated time, in one HTML file (issue 13).

The page is the template ``replay.html`` with ``replay.js`` and the data inlined:
no network, no CDN, it opens from ``file://``.  The data of each track are the
evaluation's motions (end time, exact end pose, motor signs, contact or not)
and the executor's trace (:mod:`cga.machine.trace`: the instruction started at each
time, the sensor readings), as little-endian typed arrays in base64.  Motion
between two events is one closed-form piece (segment, arc or spin), so the page
computes the pose at any time exactly with :func:`cga.world.motion.pose_at`'s
formula rather than sampling.

Times in the data are clock quanta (0.1 ms; ``QUANTA_PER_TICK`` a tick), poses
are units and radians, as in :mod:`cga.world.simulation`.
"""

from __future__ import annotations

import base64
import html
import json
import re
from collections.abc import Sequence
from dataclasses import dataclass
from functools import cache
from importlib.resources import files
from typing import Any

import numpy as np

from cga.machine.assembly import to_text
from cga.controllers.reactive import ReactiveController, Sensing, listing_table
from cga.controllers.reactive_executor import run_reactive
from cga.world.evaluation import MAX_FITNESS, Evaluation, EventKind
from cga.machine.executor import run_program
from cga.machine.program import GENE_LENGTH, N_GENES, Program
from cga.machine.trace import LOOP_BACK, Trace
from cga.scoring.trials import Trials
from cga.world.arena import Arena
from cga.world.noise import Noise
from cga.world.robot import QUANTA_PER_TICK, RobotModel

__all__ = ["Replay", "task_words", "record_replay", "track_data", "replay_page", "tracks_of_page", "tracks_text", "run_title",
           "DATA_ID"]

#: The id of the page's ``<script type="application/json">`` that holds the data.
DATA_ID = "cga-data"
_DATA_OPEN = f'<script type="application/json" id="{DATA_ID}">'
#: The template's slots: ``{{TITLE}}``, ``{{SCRIPT}}``, ``{{DATA}}`` (filled in one pass).
_SLOT = re.compile(r"\{\{(TITLE|SCRIPT|DATA)\}\}")


@dataclass(frozen=True, slots=True)
class Replay:
    """One evaluation with its trace: what a track of the page shows.

    ``task``: for a task's run, the line that names the task and gives its fitness
    (:func:`task_words`), shown in place of Equation (1) of this one trial.
    """

    name: str
    program: Program | ReactiveController
    evaluation: Evaluation
    trace: Trace
    note: str = ""
    task: str = ""


def task_words(name: str, trials: Trials, fitness: float, shown: int = 0) -> str:
    """``task unseen: fitness 126881.5 (mean of 5 trials, Equation (1)); trial 1 of 5 shown``:
    the task's fitness as its run recorded it (the trials' combined), and which trial a track is."""
    how = f"{trials.quantile:g} quantile" if trials.combine == "quantile" else \
        {"mean": "mean", "min": "least"}[trials.combine]
    what = trials.fitness_words
    many = f"{how} of {trials.count} trials, " if trials.count > 1 else ""
    return f"task {name}: fitness {fitness:.1f} ({many}{what}); trial {shown + 1} of {trials.count} shown"


def run_title(arena: Arena, run: int, generation: int) -> str:
    """The title of a run's plots and replay: ``configuration 2, run 1, generation 350``."""
    return f"{arena.name}, run {run}, generation {generation}"


def record_replay(name: str, program: Program | ReactiveController, arena: Arena, robot: RobotModel, key: int,
                  note: str = "", noise: Noise | None = None, walls: bool = False) -> Replay:
    """Run ``program`` with the reference (:mod:`cga.machine.executor`, or for a reactive
    controller :mod:`cga.controllers.reactive_executor`), on a noisy robot with
    ``noise``, tracing it."""
    trace = Trace()
    if isinstance(program, ReactiveController):
        evaluation = run_reactive(program, arena, robot, key, noise=noise, walls=walls, trace=trace)
    else:
        evaluation = run_program(program, arena, robot, key, trace=trace, noise=noise, walls=walls)
    return Replay(name, program, evaluation, trace, note)


def _b64(values: Any, dtype: str) -> str:
    return base64.b64encode(np.asarray(values, dtype=dtype).tobytes()).decode("ascii")


def listing_lines(program: Program | ReactiveController) -> tuple[list[str], list[list[int]]]:
    """``cga decode``'s text as lines, and the line of each (gene, index): index 0-5
    the instructions, :data:`cga.machine.trace.LOOP_BACK` the gene's closing brace; for a
    reactive controller, :func:`cga.controllers.reactive.listing_table`."""
    if isinstance(program, ReactiveController):
        return listing_table(program)
    lines = to_text(program).rstrip("\n").split("\n")
    starts = [i for i, ln in enumerate(lines) if ln.startswith("gene ")]
    assert len(starts) == N_GENES
    table = [[s + 1 + i for i in range(GENE_LENGTH)] + [s + 1 + GENE_LENGTH] for s in starts]
    assert all(lines[row[LOOP_BACK]] == "}" for row in table)
    return lines, table


def _reactive_where(controller: ReactiveController) -> list[str]:
    """What the rows and columns of a reactive controller's listing are called on the page."""
    if controller.sensing is Sensing.RECURRENT:
        return ["network", "action"]
    return ["bumper", "action"] if controller.sensing is Sensing.READING else ["state", "action"]


def track_data(replay: Replay) -> dict[str, Any]:
    """The JSON object of one track."""
    ev = replay.evaluation
    assert ev.events is not None
    motions = [e for e in ev.events if e.kind != EventKind.BRANCH]
    steps = replay.trace.steps
    reads = replay.trace.reads
    listing, table = listing_lines(replay.program)
    return {
        "name": replay.name,
        "note": replay.note,
        **({"task": replay.task} if replay.task else {}),
        **({} if isinstance(replay.program, Program) else {"where": _reactive_where(replay.program)}),
        "listing": listing,
        "line_of": table,
        "end": round(ev.time_ticks * QUANTA_PER_TICK),
        "motion_t": _b64([round(e.t * QUANTA_PER_TICK) for e in motions], "<i4"),
        "motion_pose": _b64([(e.x, e.y, e.th) for e in motions], "<f8"),
        "motion_state": _b64([(e.a, e.b, int(e.kind == EventKind.CONTACT)) for e in motions], "<i1"),
        "step_t": _b64([s[0] for s in steps], "<i4"),
        "step_at": _b64([(s[1], s[2]) for s in steps], "<u1"),
        "read_t": _b64([r[0] for r in reads], "<i4"),
        "read_value": _b64([(r[1], r[2], r[3]) for r in reads], "<u1"),
        "result": {"fitness": ev.fitness, "x": ev.x, "y": ev.y, "reached": ev.reached,
                   "halted": ev.halted, "elapsed_s": ev.elapsed_s, "time_to_light_s": ev.time_to_light_s,
                   "contacts": ev.contacts, "instructions": ev.instructions},
    }


def _world(arena: Arena, robot: RobotModel) -> dict[str, Any]:
    speed, track, beam, reach = robot.as_tuple()
    world: dict[str, dict[str, Any]] = {
        "arena": {"name": arena.name, "width": arena.width, "height": arena.height,
                  "rects": [list(r) for r in arena.rects], "start": list(arena.start),
                  "light": list(arena.light), "success_radius": robot.success_radius},
        "robot": {"speed": speed, "track": track, "reach": reach, "quanta_per_tick": QUANTA_PER_TICK,
                  "max_fitness": MAX_FITNESS},
    }
    if arena.segments:  # walls as segments (issue 19); a page of the paper's layouts keeps its bytes
        world["arena"]["walls"] = [[list(c) for c in corners] for corners in arena.wall_corners]
    if arena.goal != arena.light:  # a goal apart from the light (issue 19), likewise
        world["arena"]["goal"] = list(arena.goal)
    if arena.scene.shadows:  # boxes and walls hide the light (cga.world.light.in_shadow): drawn
        world["arena"]["shadows"] = True
    return world


@cache
def _template(name: str) -> str:
    return files("cga.view").joinpath(name).read_text(encoding="utf-8")


def _json(value: Any) -> str:
    """Compact JSON that can stand inside a ``<script>`` element (no ``<`` in it)."""
    return json.dumps(value, separators=(",", ":"), allow_nan=False).replace("<", "\\u003c")


def replay_page(title: str, arena: Arena, robot: RobotModel, tracks: Sequence[Replay | str]) -> str:
    """The self-contained HTML page replaying ``tracks`` in one arena: replays, or
    the tracks of other pages as :func:`tracks_text` gives them (not parsed again)."""
    head = _json({**_world(arena, robot), "title": title, "tracks": []})
    assert head.endswith("[]}")
    parts = [t if isinstance(t, str) else _json(track_data(t)) for t in tracks]
    text = head[:-2] + ",".join(parts) + "]}"
    script = _template("replay.js").replace("</", "<\\/")
    fill = {"TITLE": html.escape(title), "SCRIPT": script, "DATA": f"{_DATA_OPEN}{text}</script>"}
    return _SLOT.sub(lambda m: fill[m.group(1)], _template("replay.html"))


def tracks_text(page: str) -> str:
    """The JSON text of the tracks a replay page holds, comma-separated (to put several
    runs' tracks on one page without parsing them): the tracks come last in the data."""
    start = page.index(_DATA_OPEN) + len(_DATA_OPEN)
    data = page[start:page.index("</script>", start)]
    begin = data.index(',"tracks":[') + len(',"tracks":[')
    assert data.endswith("]}")
    return data[begin:-2]


def tracks_of_page(page: str) -> list[dict[str, Any]]:
    """The tracks a replay page holds, parsed."""
    return list(json.loads("[" + tracks_text(page) + "]"))
