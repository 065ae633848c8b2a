"""Front pages of results folders: every link resolves (issue 13; the browser tests
open them too)."""

from __future__ import annotations

import json
import re
from pathlib import Path

import pytest

from cga.cli import main
from cga.experiments.sweep import load_sweep, run_sweep
from cga.view.replay import tracks_of_page


def _links(page: Path) -> list[Path]:
    targets = re.findall(r'(?:href|src)="([^"]+)"', page.read_text())
    assert targets and not [t for t in targets if ":" in t or t.startswith("/")], "links must be relative"
    return [page.parent / t for t in targets]


def test_an_evolve_folder_gets_a_front_page_and_a_replay(tmp_path, capsys) -> None:
    out = tmp_path / "run"
    assert main(["evolve", "--config", "3", "--generations", "2", "--population", "8", "--workers", "1",
                 "--quiet", "--out", str(out)]) == 0
    links = _links(out / "index.html")
    assert {p.name for p in links} >= {"replay.html", "trajectory.png", "best.txt"}
    assert all(p.is_file() for p in links)
    page = (out / "index.html").read_bytes()
    (out / "index.html").unlink()   # the front page is what marks the folder finished: now it is not
    before = {p: p.read_bytes() for p in out.rglob("*") if p.is_file()}
    assert main(["view", str(out)]) == 2   # cga view never writes in an unfinished folder ...
    assert "cga evolve --resume" in capsys.readouterr().err
    assert {p: p.read_bytes() for p in out.rglob("*") if p.is_file()} == before
    assert main(["evolve", "--resume", str(out), "--quiet"]) == 0   # ... its own command finishes it
    assert (out / "index.html").read_bytes() == page
    capsys.readouterr()
    stamp = (out / "index.html").stat().st_mtime_ns, (out / "index.html").stat().st_ino
    assert main(["view", str(out)]) == 0   # a finished folder: its pages are shown, none rewritten
    assert "nothing changed" in capsys.readouterr().out
    assert ((out / "index.html").stat().st_mtime_ns, (out / "index.html").stat().st_ino) == stamp


def test_view_of_an_unfinished_experiment_writes_nothing_and_names_the_resume(tmp_path, capsys) -> None:
    """A front page written in an unfinished folder would mark it finished before it is, so a
    resume could not finish it: cga view refuses there, naming the resume, and changes no byte."""
    out = tmp_path / "exp"
    assert main(["reproduce", "--generations", "1", "--runs", "1", "--layouts", "2", "--population", "8",
                 "--baseline", "0", "--workers", "1", "--quiet", "--out", str(out)]) == 0
    for page in (out / "index.html", out / "config2" / "run-1" / "replay.html"):
        page.unlink()   # as a kill between the summary and the pages leaves it
    before = {p: p.read_bytes() for p in out.rglob("*") if p.is_file()}
    capsys.readouterr()
    for target in (out, out / "config2" / "run-1", out / "config2" / "run-1" / "best.json"):
        assert main(["view", str(target)]) == 2, target
        err = capsys.readouterr().err
        assert err.count("\n") == 1 and "unfinished" in err and "cga reproduce --resume" in err, err
        assert {p: p.read_bytes() for p in out.rglob("*") if p.is_file()} == before


def test_a_sweep_links_each_points_front_page(tmp_path) -> None:
    p = tmp_path / "sweep.toml"
    p.write_text('[base]\nruns = 1\nbaseline_programs = 0\nlayouts = ["1"]\n[base.ga]\ngenerations = 1\n'
                 'population = 8\n[grid]\nseed = [1, 2]\n')
    out = run_sweep(load_sweep(p), tmp_path / "out")
    points = [t for t in _links(out / "index.html")]
    assert [t.relative_to(out).as_posix() for t in points] == ["point-001/index.html", "point-002/index.html"]
    for page in points:
        assert all(t.is_file() for t in _links(page))
        assert any(t.name == "replay.html" and t.parent.name == "run-1" for t in _links(page))


def test_a_folder_without_keys_says_when_its_replay_is_not_its_trajectory(tmp_path, capsys) -> None:
    out = tmp_path / "exp"
    assert main(["reproduce", "--generations", "2", "--runs", "3", "--layouts", "2", "--population", "12",
                 "--baseline", "0", "--workers", "1", "--quiet", "--out", str(out)]) == 0
    capsys.readouterr()
    notes = {}
    for run in sorted(out.glob("config2/run-*")):
        best = json.loads((run / "best.json").read_text())
        del best["meta"]["key"]
        (run / "best.json").write_text(json.dumps(best))
        (run / "replay.html").unlink()
        assert main(["simulate", str(run), "--trajectory", str(tmp_path / "t.csv")]) == 0
        notes[run.name] = (tmp_path / "t.csv").read_text() != (run / "trajectory.csv").read_text()
    assert main(["view", str(out)]) == 0
    for run in sorted(out.glob("config2/run-*")):
        note = tracks_of_page((run / "replay.html").read_text())[0]["note"]
        assert ("not recorded" in note) == notes[run.name], run
        assert note == "" or "trajectory.csv" in note


@pytest.mark.parametrize("argv", [["--config", "2"], ["-o", "x.html"]])
def test_a_results_folder_is_viewed_as_recorded(tmp_path, capsys, argv) -> None:
    (tmp_path / "summary.csv").write_text("configuration,test\n")
    assert main(["view", str(tmp_path), *argv]) == 2
    assert capsys.readouterr().err.count("\n") == 1


def test_resuming_a_folder_whose_runs_have_no_replay_writes_them(tmp_path) -> None:
    from cga.experiments.experiment import ExperimentConfig, reproduce
    from cga.methods.ga import GAConfig

    config = ExperimentConfig(seed=4, runs=2, layouts=("1",), baseline_programs=0, checkpoint_every=0,
                              ga=GAConfig(generations=1, population=8))
    reproduce(config, tmp_path / "a")
    first = {p: p.read_bytes() for p in (tmp_path / "a").rglob("*.html")}
    for p in [*first, tmp_path / "a" / "summary.csv"]:
        p.unlink()  # finished runs from before replays, in an unfinished experiment
    reproduce(config, tmp_path / "a")
    assert {p: p.read_bytes() for p in (tmp_path / "a").rglob("*.html")} == first


def test_a_run_page_shows_values_as_the_tables_do_not_as_python_writes_them(tmp_path) -> None:
    # Issue 20, item 17: index.html showed raw False/None and unrounded floats.
    from cga.view.frontpage import front_page

    record = {"layout": "3", "run": 1, "seed": 1, "generations": 2, "fitness": 123456.789123, "x": 12.345678,
              "y": 3.0, "min_distance": 7.654321, "reached": False, "time_to_light_s": None, "gen0_best": 99.94}
    (tmp_path / "run.json").write_text(json.dumps(record))
    row = front_page(tmp_path).split("<tr><td>")[1].split("</tr>")[0]
    cells = re.findall(r"(?:<td>)?([^<]*)</td>", row)
    assert cells == ["3", "1", "1", "2", "123456.8", "12.35", "3.00", "7.65", "no", "never", "99.9"]
