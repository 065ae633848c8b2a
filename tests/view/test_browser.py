"""Replay pages and front pages in a real browser: Debian's headless Chromium, driven by
Playwright (issue 13).  Without Chromium or Playwright these tests are skipped, and
``CGA_REQUIRE_TOOLS=1`` (as CI sets it) makes that a failure."""

from __future__ import annotations

import bisect
import math
import os
import re
from dataclasses import replace
from pathlib import Path
from typing import Any

import pytest

from cga.cli import main
from cga.machine.executor import run_program
from cga.machine.program import Program
from cga.experiments.recorded import Recorded, load_recorded
from cga.machine.trace import Trace
from cga.view.replay import listing_lines
from cga.world.robot import QUANTA_PER_TICK
from tests.helpers import asm, require_tool

DATA = Path(__file__).parent.parent / "data"
CHROMIUM_ARGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-background-networking",
                 "--disable-component-update", "--disable-sync", "--no-first-run"]
#: Slider times (fractions of the evaluation) at which the page is checked.
FRACTIONS = (0.03, 0.21, 0.47, 0.74, 0.98)


@pytest.fixture(scope="module")
def browser() -> Any:
    chromium = require_tool("chromium")
    try:
        from playwright.sync_api import sync_playwright
    except ImportError:
        if os.environ.get("CGA_REQUIRE_TOOLS") == "1":
            pytest.fail("playwright is not installed (pip install -e '.[test]'), and CGA_REQUIRE_TOOLS=1")
        pytest.skip("playwright is not installed (pip install -e '.[test]')")
    with sync_playwright() as p:
        b = p.chromium.launch(executable_path=chromium, args=CHROMIUM_ARGS)
        yield b
        b.close()


class Page:
    """A page opened from file://, with its console errors and every request it made."""

    def __init__(self, browser: Any, path: Path) -> None:
        self.errors: list[str] = []
        self.requests: list[str] = []
        self.page = browser.new_page(viewport={"width": 1300, "height": 920})
        self.page.on("console", lambda m: self.errors.append(m.text) if m.type == "error" else None)
        self.page.on("pageerror", lambda e: self.errors.append(str(e)))
        self.page.on("request", lambda r: self.requests.append(r.url))
        self.url = path.resolve().as_uri()
        self.page.goto(self.url)

    def state(self) -> dict[str, Any]:
        return self.page.evaluate("cgaReplay.state()")

    def close(self, shot: Path, files_beside: bool = False) -> None:
        """Save a screenshot; check that nothing went wrong and nothing was fetched (a
        front page, ``files_beside``, may load the images of its own folder)."""
        self.page.screenshot(path=str(shot))
        assert shot.stat().st_size > 1000
        assert self.errors == []
        assert self.requests[0] == self.url
        folder = self.url.rsplit("/", 1)[0] + "/"
        fetched = [u for u in self.requests[1:] if not (files_beside and u.startswith(folder))]
        assert fetched == [], "the page fetched something"
        self.page.close()


def _programs() -> dict[str, Recorded]:
    figure1 = load_recorded(DATA / "figure1.scm", config="2")
    return {
        "figure1": figure1,
        "evolved": load_recorded(DATA / "evolved_config2.json"),
        "halts early": replace(figure1, program=asm(
            "gene 0: repeat (1) {\n OnFwd(OUT_A);\n OnRev(OUT_C);\n Wait(100);\n OnFwd(OUT_C);\n Wait(200);\n}")),
        "never moves": replace(figure1, program=asm("gene 0: forever {\n Wait(20);\n Off(OUT_A);\n}")),
    }


def _write(rec: Recorded, path: Path) -> None:
    from cga.view.replay import record_replay, replay_page

    replay = record_replay(path.stem, rec.program, rec.arena, rec.robot, rec.key)
    path.write_text(replay_page(path.stem, rec.arena, rec.robot, [replay]))


def _pose_at(rec: Recorded, ticks: int) -> tuple[float, float, float]:
    """The pose at ``ticks``, from the executor itself: the same run with the timer there."""
    ev = run_program(rec.program, rec.arena, replace(rec.robot, timer_ticks=float(ticks)), rec.key)
    return ev.x, ev.y, ev.heading_deg


def _robot_pixels(page: Any, color: str) -> tuple[float, float, int]:
    """The centroid and count of the canvas pixels of exactly the robot's colour."""
    return tuple(page.evaluate("""(hex) => {
        const c = document.getElementById("arena"), g = c.getContext("2d");
        const d = g.getImageData(0, 0, c.width, c.height).data;
        const r = parseInt(hex.slice(1, 3), 16), gg = parseInt(hex.slice(3, 5), 16), b = parseInt(hex.slice(5, 7), 16);
        let sx = 0, sy = 0, n = 0;
        for (let i = 0; i < d.length; i += 4) {
            if (d[i] === r && d[i + 1] === gg && d[i + 2] === b) { const p = i / 4; sx += p % c.width; sy += Math.floor(p / c.width); n++; }
        }
        return [sx / Math.max(n, 1), sy / Math.max(n, 1), n];
    }""", color))


@pytest.mark.parametrize("name", list(_programs()))
def test_the_drawn_pose_and_the_running_instruction_are_the_executors(browser, tmp_path, name) -> None:
    rec = _programs()[name]
    path = tmp_path / f"{name.replace(' ', '_')}.html"
    _write(rec, path)
    trace = Trace()
    full = run_program(rec.program, rec.arena, rec.robot, rec.key, trace=trace)
    step_times = [s[0] for s in trace.steps]
    _, line_of = listing_lines(rec.program)
    page = Page(browser, path)
    assert page.state()["end_s"] == pytest.approx(full.elapsed_s, abs=1e-12)
    for k, fraction in enumerate(FRACTIONS):
        ticks = max(1, round(full.time_ticks * fraction))
        page.page.evaluate(f"cgaReplay.seek({ticks / 100!r})")
        got = page.state()
        x, y, heading = _pose_at(rec, ticks)
        assert got["q"] == ticks * QUANTA_PER_TICK
        assert got["x"] == pytest.approx(x, abs=1e-9) and got["y"] == pytest.approx(y, abs=1e-9), (name, ticks)
        assert (got["heading_deg"] - heading + 180.0) % 360.0 - 180.0 == pytest.approx(0.0, abs=1e-7)
        assert got["fitness"] == pytest.approx(180000.0 - x * x - y * y, abs=1e-6)
        # The instruction the executor started last, at or before this time, is the one lit.
        gene, index = trace.steps[bisect.bisect_right(step_times, ticks * QUANTA_PER_TICK) - 1][1:]
        assert (got["gene"], got["index"]) == (gene, index)
        lit = page.page.evaluate("[...document.querySelectorAll('#listing span')].findIndex(s => s.classList.contains('on'))")
        assert lit == (line_of[gene][index] if gene < len(line_of) else -1)
        if k in (1, 3):  # the canvas shows the robot there: its pixels' centroid is the marker's
            cx, cy, n = _robot_pixels(page.page, page.page.evaluate("cgaReplay.colors[0]"))
            px, py = page.page.evaluate(f"cgaReplay.toCanvas({x!r}, {y!r})")
            th = math.radians(heading)
            # The marker is a triangle whose centroid lies 1.6 px behind the pose, along the heading.
            assert n > 40
            assert math.hypot(cx - (px - 1.6 * math.cos(th)), cy - (py + 1.6 * math.sin(th))) < 1.0
    page.close(tmp_path / "replay.png")


def test_a_reactive_controllers_replay_shows_the_reference_runners_pose_and_action(browser, tmp_path) -> None:
    import numpy as np

    from cga.controllers.reactive_executor import run_reactive
    from cga.controllers.segments import SEGMENT_PER_STATE
    from cga.view.replay import record_replay, replay_page
    from cga.world.arena import load_layout
    from cga.world.robot import RobotModel

    arena, robot, key = load_layout(2), RobotModel(), 3
    controller = SEGMENT_PER_STATE.controller(SEGMENT_PER_STATE.random(np.random.default_rng(12), 1)[0])
    replay = record_replay("segments", controller, arena, robot, key)
    path = tmp_path / "reactive.html"
    path.write_text(replay_page("segments", arena, robot, [replay]))
    step_times = [s[0] for s in replay.trace.steps]
    _, line_of = listing_lines(controller)
    page = Page(browser, path)
    for fraction in FRACTIONS:
        ticks = max(1, round(replay.evaluation.time_ticks * fraction))
        page.page.evaluate(f"cgaReplay.seek({ticks / 100!r})")
        got = page.state()
        at = run_reactive(controller, arena, replace(robot, timer_ticks=float(ticks)), key)
        assert got["x"] == pytest.approx(at.x, abs=1e-9) and got["y"] == pytest.approx(at.y, abs=1e-9), ticks
        state, index = replay.trace.steps[bisect.bisect_right(step_times, ticks * QUANTA_PER_TICK) - 1][1:]
        assert (got["gene"], got["index"]) == (state, index)
        lit = page.page.evaluate("[...document.querySelectorAll('#listing span')].findIndex(s => s.classList.contains('on'))")
        assert lit == line_of[state][index]
        assert page.page.inner_text("#ro-ins") == f"state {state}, action {index}"
    page.close(tmp_path / "reactive.png")


def test_play_advances_time_at_the_chosen_speed_and_pause_stops_it(browser, tmp_path) -> None:
    rec = _programs()["evolved"]
    path = tmp_path / "evolved.html"
    _write(rec, path)
    page = Page(browser, path)
    # The page's clock read between two readings of the wall clock: the wall time between
    # the page's two readings lies between the inner and the outer difference, whatever
    # pause (the browser's garbage collector, a loaded machine) falls between the calls.
    clock = "(() => { const a = performance.now(); const t = cgaReplay.state().now_s; return [a, t, performance.now()]; })()"
    for speed in (1, 10, 100):
        page.page.evaluate(f"cgaReplay.seek(5); cgaReplay.setSpeed({speed}); cgaReplay.play()")
        before0, t0, after0 = page.page.evaluate(clock)
        drawn0 = page.state()["t_s"]
        page.page.wait_for_timeout(400)
        before1, t1, after1 = page.page.evaluate(clock)
        inner, outer = (before1 - after0) / 1000.0, (after1 - before0) / 1000.0
        assert inner > 0.3 and speed * inner * (1 - 1e-9) <= t1 - t0 <= speed * outer * (1 + 1e-9), (speed, t1 - t0)
        assert page.state()["t_s"] > drawn0  # frames were drawn while playing
        page.page.evaluate("cgaReplay.pause()")
    paused = page.state()
    page.page.wait_for_timeout(300)
    assert page.state()["now_s"] == paused["now_s"] and not page.state()["playing"]
    # The keyboard: space plays and pauses, the arrows step a second.
    page.page.evaluate("cgaReplay.seek(20)")
    page.page.keyboard.press("ArrowRight")
    assert page.state()["t_s"] == pytest.approx(21.0)
    page.page.keyboard.press("ArrowLeft")
    page.page.keyboard.press("ArrowLeft")
    assert page.state()["t_s"] == pytest.approx(19.0)
    page.page.keyboard.press(" ")
    assert page.state()["playing"]
    page.page.keyboard.press(" ")
    assert not page.state()["playing"]
    # The slider moves time too.
    page.page.locator("#slider").fill("42")
    assert page.state()["t_s"] == pytest.approx(42.0)
    page.close(tmp_path / "play.png")


@pytest.fixture(scope="module")
def results(tmp_path_factory: pytest.TempPathFactory) -> Path:
    out = tmp_path_factory.mktemp("results")
    assert main(["reproduce", "--generations", "3", "--runs", "2", "--population", "16", "--baseline", "64",
                 "--workers", "1", "--quiet", "--out", str(out)]) == 0
    return out


def test_the_front_page_links_every_file_and_each_replay_is_the_runs_trajectory(browser, results, tmp_path) -> None:
    page = Page(browser, results / "index.html")
    links = page.page.evaluate("[...document.querySelectorAll('a[href], img[src]')].map(e => e.href || e.src)")
    page.close(tmp_path / "index.png", files_beside=True)
    targets = [Path(re.sub("^file://", "", u)) for u in links]
    assert targets and all(t.is_file() and results in t.parents for t in targets)
    replays = {t for t in targets if t.name == "replay.html"}
    assert len(replays) == 3 + 6  # one per configuration, one per run
    for run in sorted(results.glob("config*/run-*")):
        rows = (run / "trajectory.csv").read_text().splitlines()[1:]
        moves = [r.split(",") for r in rows if ",branch," not in r]
        view = Page(browser, run / "replay.html")
        for row in (moves[len(moves) // 3], moves[-1]):
            view.page.evaluate(f"cgaReplay.seek({float(row[0])!r})")
            got = view.state()
            assert (got["x"], got["y"]) == (float(row[2]), float(row[3]))  # exactly the recorded pose
        view.close(tmp_path / f"{run.parent.name}-{run.name}.png")
    many = Page(browser, results / "config2" / "replay.html")
    assert len(many.state()["poses"]) == 2
    many.page.evaluate("cgaReplay.select(1)")
    assert many.state()["selected"] == 1
    many.close(tmp_path / "config2.png")


def test_view_makes_the_pages_of_a_folder_from_before(browser, results, tmp_path, capsys) -> None:
    import shutil

    old = tmp_path / "old"
    shutil.copytree(results, old)
    # a folder from before runs wrote pages, or markers (cga view writes no page in a marked
    # folder that is unfinished, which a folder without its front page is)
    for page in [old / "index.html", old / "cga-folder.json", *old.glob("config*/replay.html"),
                 *old.glob("config*/run-*/replay.html")]:
        page.unlink()
    assert main(["view", str(old)]) == 0
    assert (old / "index.html").is_file() and len(list(old.glob("config*/run-*/replay.html"))) == 6
    for name in ["index.html", "config1/replay.html", "config1/run-2/replay.html"]:
        assert (old / name).read_bytes() == (results / name).read_bytes(), name
    Page(browser, old / "index.html").close(tmp_path / "old.png", files_beside=True)


def test_view_of_a_program_file_and_a_run_folder(browser, results, tmp_path, capsys) -> None:
    out = tmp_path / "f1.html"
    assert main(["view", str(DATA / "figure1.scm"), "--config", "3", "-o", str(out)]) == 0
    page = Page(browser, out)
    assert page.page.locator("#listing").inner_text().rstrip("\n") == \
        __import__("cga.machine.assembly", fromlist=["to_text"]).to_text(load_recorded(DATA / "figure1.scm").program).rstrip("\n")
    page.close(tmp_path / "f1.png")
    run = results / "config3" / "run-1"
    assert main(["view", str(run), "-o", str(tmp_path / "run.html")]) == 0
    from cga.view.replay import tracks_of_page

    mine, runs = (tracks_of_page(p.read_text())[0] for p in (tmp_path / "run.html", run / "replay.html"))
    assert {**mine, "name": ""} == {**runs, "name": ""} and mine["motion_pose"]


def test_a_bad_program_for_view_is_one_line_and_exit_2(tmp_path, capsys) -> None:
    bad = tmp_path / "bad.scm"
    bad.write_text("((\"11\"")
    assert main(["view", str(bad), "-o", str(tmp_path / "x.html")]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and str(bad) in err and not (tmp_path / "x.html").exists()
    assert main(["view", str(tmp_path)]) == 2
    assert str(tmp_path) in capsys.readouterr().err


def test_an_evolved_page_is_under_a_megabyte_and_programs_stay_plain_data(tmp_path) -> None:
    rec = _programs()["evolved"]
    path = tmp_path / "evolved.html"
    _write(rec, path)
    ev = run_program(rec.program, rec.arena, rec.robot, rec.key)
    assert ev.timed_out and ev.contacts > 500
    text = path.read_text()
    assert len(text.encode()) < 1 << 20
    assert not re.search(r"(src|href)=\"(https?:)?//", text) and "fetch(" not in text
    assert isinstance(rec.program, Program)


def test_a_shadowed_tasks_replay_shades_where_the_model_hides_the_light(browser, tmp_path) -> None:
    """A trap-shadows cell (issue 19's shadows): the page shades exactly the points from
    which cga.world.light.in_shadow hides the light, checked on a grid of the arena away
    from the edges of boxes and shadows, and says so in its legend; a page without
    shadows shades nothing."""
    from cga.world.light import in_shadow
    from cga.world.motion import is_blocked

    cell = Path(__file__).parents[2] / "docs" / "results" / "trap-shadows" / "trap-shadows" / "cyclic-ga" / "run-01"
    rec = load_recorded(cell)
    assert rec.arena.scene.shadows
    arena = rec.arena
    lx, ly = arena.light
    points, shaded = [], []
    for x in range(8, 300, 9):
        for y in range(8, 300, 9):
            near_edge = any(in_shadow(x + dx, y + dy, lx, ly, arena.rects, arena.slabs) != in_shadow(x, y, lx, ly, arena.rects, arena.slabs)
                            or is_blocked(x + dx, y + dy, 300.0, 300.0, arena.rects, arena.slabs)
                            for dx in (-3, 0, 3) for dy in (-3, 0, 3))
            if not near_edge and math.hypot(x - arena.start[0], y - arena.start[1]) > 25 and math.hypot(x - lx, y - ly) > 25:
                points.append((x, y))
                shaded.append(in_shadow(x, y, lx, ly, arena.rects, arena.slabs))
    assert 50 < sum(shaded) < len(shaded) - 50
    colours = {}
    for name, shadows in (("shadows", True), ("none", False)):
        path = tmp_path / f"{name}.html"
        if shadows:
            assert main(["view", str(cell), "-o", str(path)]) == 0
        else:
            _write(replace(rec, arena=replace(arena, scene=replace(arena.scene, shadows=False))), path)
        page = Page(browser, path)
        colours[name] = page.page.evaluate("""(points) => {
            const c = document.getElementById("arena"), g = c.getContext("2d");
            return points.map(([x, y]) => { const [cx, cy] = cgaReplay.toCanvas(x, y);
                const d = g.getImageData(Math.round(cx), Math.round(cy), 1, 1).data;
                return "#" + [d[0], d[1], d[2]].map(v => v.toString(16).padStart(2, "0")).join(""); });
        }""", points)
        legend = page.page.locator("#legend").inner_text()
        assert ("shadow (the light hidden)" in legend) == shadows
        if shadows:  # this run ends pressed on the wall y = 0, a hair below it: 0.00, not -0.00
            assert run_program(rec.program, arena, rec.robot, rec.key).y < 0.0 and "ending at (0.12, 0.00)" in page.page.locator("#ro-final").inner_text()
        page.close(tmp_path / f"{name}.png")
    assert [c for c, s in zip(colours["shadows"], shaded) if s] == ["#dcdce8"] * sum(shaded)
    assert [c for c, s in zip(colours["shadows"], shaded) if not s] == ["#ffffff"] * (len(shaded) - sum(shaded))
    assert colours["none"] == ["#ffffff"] * len(points)
