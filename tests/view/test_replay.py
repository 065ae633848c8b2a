"""The replay page's data, without a browser (issue 13)."""

from __future__ import annotations

import json
from pathlib import Path

from cga.machine.program import N_GENES
from cga.experiments.recorded import load_recorded
from cga.machine.trace import LOOP_BACK
from cga.view.replay import listing_lines, record_replay, replay_page, tracks_of_page, tracks_text
from cga.world.arena import Arena

DATA = Path(__file__).parent.parent / "data"


def test_tracks_move_between_pages_unchanged_and_any_title_is_safe() -> None:
    rec = load_recorded(DATA / "evolved_config2.json")
    a = record_replay("a", rec.program, rec.arena, rec.robot, rec.key)
    b = record_replay("b", rec.program, rec.arena, rec.robot, rec.key + 1)
    arena = Arena("{{DATA}} </script><b>", rec.arena.rects)
    one = replay_page("{{SCRIPT}} </script>", arena, rec.robot, [a])
    two = replay_page("both", arena, rec.robot, [tracks_text(one), b])
    assert [t["name"] for t in tracks_of_page(two)] == ["a", "b"]
    assert tracks_of_page(two)[0] == tracks_of_page(one)[0]
    assert tracks_of_page(two)[1] == tracks_of_page(replay_page("b", arena, rec.robot, [b]))[0]
    # The user's names cannot end the data or the script early.
    assert one.count("</script>") == 2 and "<b>" not in one and "&lt;/script&gt;" in one
    start = one.index('id="cga-data">') + len('id="cga-data">')
    data = json.loads(one[start:one.index("</script>", start)])
    assert data["arena"]["name"] == "{{DATA}} </script><b>" and data["arena"]["rects"] == [list(r) for r in arena.rects]


def test_the_listing_lines_are_decodes_and_each_step_has_its_line(figure1) -> None:
    from cga.machine.assembly import to_text

    lines, line_of = listing_lines(figure1)
    assert "\n".join(lines) + "\n" == to_text(figure1)
    assert len(line_of) == N_GENES
    for g, row in enumerate(line_of):
        assert lines[row[0] - 1].startswith(f"gene {g}:") and lines[row[LOOP_BACK]] == "}"


def test_a_reactive_replay_lights_the_action_that_runs() -> None:
    import numpy as np

    from cga.controllers.reactive import ReactiveController, Sensing, listing_table
    from cga.controllers.segments import SEGMENT_PER_STATE
    from cga.world.arena import load_layout
    from cga.world.robot import RobotModel

    genome = SEGMENT_PER_STATE.random(np.random.default_rng(11), 1)[0]
    controller = SEGMENT_PER_STATE.controller(genome)
    replay = record_replay("segments", controller, load_layout(2), RobotModel(), 5)
    lines, line_of = listing_lines(controller)
    assert (lines, line_of) == listing_table(controller)
    for _, state, index in replay.trace.steps:
        assert lines[line_of[state][index]].strip() == "A {}  C {}  {:4d} ticks".format(
            *({-1: "rev", 0: "off", 1: "fwd"}[v] for v in controller.action(state, index)[:2]),
            controller.action(state, index)[2])
    assert {r[1] for r in replay.trace.reads} == {0, 1}  # both sensors read
    track = tracks_of_page(replay_page("r", load_layout(2), RobotModel(), [replay]))[0]
    assert track["where"] == ["state", "action"] and track["listing"] == lines
    table = np.zeros(101 * 101 * 2, dtype=np.int8)
    policy = record_replay("policy", ReactiveController.policy(table + 8, 20), load_layout(2), RobotModel(), 5)
    assert policy.trace.steps and {(s[1], s[2]) for s in policy.trace.steps} <= {(0, 8), (1, 8)}
    assert Sensing.READING == policy.program.sensing


def test_a_page_of_a_maze_draws_its_walls() -> None:
    from cga.world.arena import load_layout
    from cga.world.robot import RobotModel

    rec = load_recorded(DATA / "evolved_config2.json")
    maze = load_layout("hard-maze")
    page = replay_page("maze", maze, RobotModel(), [record_replay("a", rec.program, maze, RobotModel(), 1)])
    start = page.index('id="cga-data">') + len('id="cga-data">')
    data = json.loads(page[start:page.index("</script>", start)])
    assert data["arena"]["walls"] == [[list(c) for c in corners] for corners in maze.wall_corners]
    assert len(data["arena"]["walls"]) == len(maze.segments) and data["arena"]["rects"] == []
    # the paper's layouts have none, and their pages keep the bytes they had
    plain = replay_page("p", rec.arena, rec.robot, [record_replay("a", rec.program, rec.arena, rec.robot, 1)])
    assert '"walls"' not in plain


def test_a_page_of_the_cue_tmaze_draws_each_variants_light_and_goal() -> None:
    from cga.tasks import load_task

    rec = load_recorded(DATA / "evolved_config2.json")
    trials = load_task("cue-tmaze").trials()
    left, right = trials.arenas[0], trials.arenas[1]
    assert (left.light, right.light) == ((0.0, 0.0), (300.0, 0.0))
    for arena in (left, right):
        page = replay_page("cue", arena, trials.robot, [record_replay("a", rec.program, arena, trials.robot, 1)])
        start = page.index('id="cga-data">') + len('id="cga-data">')
        data = json.loads(page[start:page.index("</script>", start)])
        assert data["arena"]["light"] == list(arena.light) and data["arena"]["goal"] == list(arena.goal)
        assert arena.goal != arena.light
