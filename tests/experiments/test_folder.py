"""Results folders that cannot be mixed (issue 9): each records its kind, settings and
layouts; a command refuses, before writing anything, any folder that is not an
unfinished one of its own kind with the same settings."""

from __future__ import annotations

import hashlib
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from cga.cli import main
from tests.helpers import CliProcess, kill_after_progress, run_cli, stop_in_write

SMALL = ["--generations", "2", "--population", "8", "--quiet", "--workers", "1"]
REPRO = ["reproduce", "--runs", "1", "--layouts", "1", "--baseline", "0", *SMALL]
SWEEP = ("[base]\nruns = 1\nbaseline_programs = 0\nlayouts = ['1']\n[base.ga]\ngenerations = 2\npopulation = 8\n"
         "[grid]\nseed = [1, 2]\n")
MAZE = 'name = "maze"\n[[obstacles]]\ncenter = [100.0, 100.0]\n'


def _hashes(folder: Path) -> dict[str, str]:
    return {str(p.relative_to(folder)): hashlib.sha256(p.read_bytes()).hexdigest()
            for p in sorted(folder.rglob("*")) if p.is_file()}


def _refused(argv: list[str], capsys: pytest.CaptureFixture[str], *words: str) -> str:
    """``argv`` exits 2 with one line on stderr that holds ``words``."""
    capsys.readouterr()
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "Traceback" not in err, err
    for w in words:
        assert w in err, err
    return err


def _cga(*args: str) -> list[str]:
    """The arguments of a ``cga`` command, as :func:`tests.helpers.run_cli` takes them."""
    return list(args)


def _refused_then_resumed_elsewhere(first: list[str], kind: str, work: Path, elsewhere: Path, words: str) -> None:
    """After an edit of a file ``work/D`` was started with: ``first`` again into D is
    refused (exit 2, ``words``, no byte of D changed), and ``kind --resume D`` from
    another working folder ends byte-identical to ``work/ref``, the uninterrupted run."""
    out = work / "D"
    before = _hashes(out)
    r = run_cli(_cga(*first, "--out", "D"), cwd=work)
    assert r.returncode == 2 and words in r.stderr, r.stderr
    assert _hashes(out) == before
    elsewhere.mkdir()
    r = run_cli(_cga(kind, "--resume", str(out), "--quiet", "--workers", "1"), cwd=elsewhere)
    assert r.returncode == 0, r.stderr
    assert _hashes(out) == _hashes(work / "ref")


def _interrupted(argv: list[str], folder: Path, cwd: Path | None = None) -> None:
    """Run ``cga argv`` until its first checkpoint is written, then kill -9 it."""
    proc = CliProcess(_cga(*argv), cwd=None if cwd is None else str(cwd))
    t0 = time.monotonic()
    while not any(folder.rglob("checkpoint.json")):
        assert proc.poll() is None, proc.stderr.read().decode() if proc.stderr else ""
        assert time.monotonic() - t0 < 120
        time.sleep(0.05)
    proc.send_signal(signal.SIGKILL)
    proc.wait()
    assert not any(folder.rglob("run.json")), "the run finished before the kill"


def test_commands_refuse_each_others_folders_and_write_nothing(tmp_path, capsys) -> None:
    rep, evo, swp = tmp_path / "rep", tmp_path / "evo", tmp_path / "swp"
    sweep = tmp_path / "sweep.toml"
    sweep.write_text(SWEEP)
    assert main([*REPRO, "--out", str(rep)]) == 0
    assert main(["evolve", *SMALL, "--out", str(evo)]) == 0
    assert main(["sweep", str(sweep), "--out", str(swp), "--quiet", "--workers", "1"]) == 0
    before = {f: _hashes(f) for f in (rep, evo, swp)}
    # (a finished folder of another kind: no --resume to suggest, issue 20 item 13)
    _refused(["evolve", "--resume", str(rep), "--quiet"], capsys, "'reproduce'", "finished",
             "no command changes it")
    _refused(["evolve", *SMALL, "--out", str(rep)], capsys, "'reproduce'", "never mixed")
    _refused(["reproduce", "--resume", str(evo), "--quiet"], capsys, "'evolve'")
    _refused([*REPRO, "--out", str(evo)], capsys, "'evolve'")
    _refused(["sweep", str(sweep), "--resume", "--out", str(rep), "--quiet"], capsys, "'reproduce'")
    _refused(["sweep", str(sweep), "--out", str(evo), "--quiet"], capsys, "'evolve'")
    _refused(["reproduce", "--resume", str(swp), "--quiet"], capsys, "'sweep'")
    _refused(["reproduce", "--resume", str(swp / "point-001"), "--quiet"], capsys, "'sweep-point'")
    for command in (["evolve", *SMALL], REPRO, ["sweep", str(sweep), "--quiet"]):   # no --force to overwrite one
        with pytest.raises(SystemExit) as exc:
            main([*command, "--out", str(rep), "--force"])
        assert exc.value.code == 2 and "unrecognized arguments: --force" in capsys.readouterr().err
    assert {f: _hashes(f) for f in (rep, evo, swp)} == before
    for name in ("rep", "evo", "swp"):
        assert (tmp_path / name / "cga-folder.json").is_file()


def test_resume_of_a_folder_that_does_not_exist_is_refused(tmp_path, capsys) -> None:
    sweep = tmp_path / "sweep.toml"
    sweep.write_text(SWEEP)
    missing = tmp_path / "missing"
    _refused(["sweep", str(sweep), "--resume", "--out", str(missing), "--quiet"], capsys, "does not exist")
    _refused(["reproduce", "--resume", str(missing), "--quiet"], capsys, "does not exist")
    _refused(["evolve", "--resume", str(missing), "--quiet"], capsys, "does not exist")
    assert not missing.exists()


def test_resume_of_a_finished_folder_says_it_is_finished(tmp_path, capsys) -> None:
    out = tmp_path / "evo"
    assert main(["evolve", *SMALL, "--out", str(out)]) == 0
    before = _hashes(out)
    _refused(["evolve", "--resume", str(out), "--quiet"], capsys, "is finished", "nothing to resume")
    assert _hashes(out) == before


def test_resume_with_another_out_is_refused(tmp_path, capsys) -> None:
    out = tmp_path / "evo"
    assert main(["evolve", *SMALL, "--out", str(out)]) == 0
    (out / "run.json").unlink()
    (out / "index.html").unlink()
    _refused(["evolve", "--resume", str(out), "--out", str(tmp_path / "b"), "--quiet"], capsys, "--out")
    _refused(["reproduce", "--resume", str(out), "--out", str(tmp_path / "b"), "--quiet"], capsys, "--out")
    assert not (tmp_path / "b").exists()


def test_a_folder_cga_did_not_write_is_refused(tmp_path, capsys) -> None:
    mine = tmp_path / "mine"
    mine.mkdir()
    (mine / "notes.txt").write_text("keep")
    _refused([*REPRO, "--out", str(mine)], capsys, "not a cga results folder")
    _refused(["evolve", *SMALL, "--out", str(mine)], capsys, "not a cga results folder")
    assert sorted(p.name for p in mine.iterdir()) == ["notes.txt"]


def test_a_mistaken_rerun_writes_nothing_and_the_run_still_resumes(tmp_path, capsys) -> None:
    """Issue 9 item 2: other generations on an interrupted run are refused before
    settings.toml is rewritten, and --resume still works and ends as an
    uninterrupted run does."""
    first = ["evolve", "--config", "2", "--generations", "300", "--population", "12", "--quiet", "--workers", "1"]
    settings = tmp_path / "every2.toml"
    settings.write_text("checkpoint_every = 2\nbaseline_programs = 0\n")
    first += ["--settings", str(settings)]
    out, ref = tmp_path / "D", tmp_path / "ref"
    _interrupted([*first, "--out", str(out)], out)
    before = _hashes(out)
    other = [a if a != "300" else "310" for a in first]
    _refused([*other, "--out", str(out)], capsys, "other settings")
    assert _hashes(out) == before
    assert main(["evolve", "--resume", str(out), "--quiet", "--workers", "1"]) == 0
    assert main([*first, "--out", str(ref)]) == 0
    assert _hashes(out) == _hashes(ref)


def test_a_layout_is_resumed_from_its_recorded_content(tmp_path, capsys) -> None:
    """Issue 9 item 3: resuming from another working folder works; a layout edited
    after the kill is not used by --resume, and given again it is refused."""
    work = tmp_path / "work"
    (work / "lay").mkdir(parents=True)
    (work / "lay" / "maze.toml").write_text(MAZE)
    (work / "every2.toml").write_text("checkpoint_every = 2\nbaseline_programs = 0\n")
    first = ["evolve", "--config", "lay/maze.toml", "--settings", "every2.toml", "--generations", "300",
             "--population", "12", "--quiet", "--workers", "1"]
    run_cli(_cga(*first, "--out", "ref"), cwd=work, check=True)
    out = work / "D"
    _interrupted([*first, "--out", "D"], out, cwd=work)
    (work / "lay" / "maze.toml").write_text(MAZE.replace("100.0, 100.0", "150.0, 150.0"))
    _refused_then_resumed_elsewhere(first, "evolve", work, tmp_path / "elsewhere", "lay/maze.toml: differs from the layout")


@pytest.mark.parametrize("layouts", ["1,1", "1,config1", "a/maze.toml,b/maze.toml"])
def test_layouts_that_would_share_a_folder_are_refused(tmp_path, capsys, layouts: str) -> None:
    for sub in ("a", "b"):
        (tmp_path / sub).mkdir()
        (tmp_path / sub / "maze.toml").write_text(MAZE)
    given = ",".join(str(tmp_path / n) if "/" in n else n for n in layouts.split(","))
    argv = ["reproduce", "--runs", "1", "--layouts", given, "--baseline", "0", *SMALL, "--out", str(tmp_path / "o")]
    _refused(argv, capsys, "would share the folder")
    assert not (tmp_path / "o").exists()


@pytest.mark.parametrize("layouts", ["", "1,", ",2", "1,,3"])
def test_an_empty_layout_name_is_refused(tmp_path, capsys, layouts: str) -> None:
    argv = ["reproduce", "--runs", "1", "--layouts", layouts, "--baseline", "0", *SMALL, "--out", str(tmp_path / "o")]
    _refused(argv, capsys, "--layouts", "empty name")
    assert not (tmp_path / "o").exists()


def test_a_sweep_checks_every_point_before_it_writes(tmp_path, capsys) -> None:
    """docs/cluster.md's example named a layout file that is missing: the sweep made
    its folders, then failed.  Every point's layouts are checked first."""
    sweep = tmp_path / "sweep.toml"
    sweep.write_text(SWEEP.replace("[grid]\nseed = [1, 2]\n",
                                   "[grid]\nlayouts = [['1'], ['2'], ['layouts/my_maze.toml']]\n"))
    out = tmp_path / "out"
    _refused(["sweep", str(sweep), "--out", str(out), "--quiet", "--workers", "1"], capsys,
             "layouts/my_maze.toml", "no such layout file")
    assert not out.exists()


def test_show_names_the_kind_progress_and_contents(tmp_path, capsys) -> None:
    rep = tmp_path / "rep"
    assert main([*REPRO, "--out", str(rep)]) == 0
    capsys.readouterr()
    assert main(["show", str(rep)]) == 0
    text = capsys.readouterr().out
    assert f"{rep}: reproduce, finished" in text
    assert "seed 1, layouts 1, 1 runs, 2 generations, population 8" in text
    assert "config1/run-1: finished, fitness" in text and "summary.csv" in text
    (rep / "summary.csv").unlink()
    (rep / "index.html").unlink()
    (rep / "config1" / "run-1" / "run.json").unlink()
    assert main(["show", str(rep)]) == 0
    text = capsys.readouterr().out
    assert "reproduce, unfinished (continue: cga reproduce --resume" in text
    assert "config1/run-1: generation 2 of 2 logged" in text
    _refused(["show", str(tmp_path)], capsys, "holds no cga-folder.json")
    sweep = tmp_path / "sweep.toml"
    sweep.write_text(SWEEP)
    assert main(["sweep", str(sweep), "--out", str(tmp_path / "swp"), "--quiet", "--workers", "1"]) == 0
    (tmp_path / "swp" / "sweep.csv").unlink()
    (tmp_path / "swp" / "index.html").unlink()
    capsys.readouterr()
    assert main(["show", str(tmp_path / "swp")]) == 0
    text = capsys.readouterr().out
    assert "sweep, unfinished" in text and "2 point folders, 2 finished" in text
    assert "point-002: finished\n  settings: settings.toml: seed 2," in text


def test_show_follows_a_run_that_was_killed(tmp_path, capsys) -> None:
    settings = tmp_path / "every2.toml"
    settings.write_text("checkpoint_every = 2\nbaseline_programs = 0\n")
    out = tmp_path / "D"
    _interrupted(["evolve", "--settings", str(settings), "--generations", "300", "--population", "12",
                  "--quiet", "--workers", "1", "--out", str(out)], out)
    capsys.readouterr()
    assert main(["show", str(out)]) == 0
    text = capsys.readouterr().out
    assert "evolve, unfinished" in text and "of 300 logged" in text and "checkpoint at generation" in text
    lines = (out / "log.csv").read_text().split("\n")
    assert lines[-1] == "" and all(len(line.split(",")) == 8 for line in lines[:-1])
    assert [int(line.split(",")[0]) for line in lines[1:-1]] == list(range(len(lines) - 2))


def test_kinds_are_a_registry_and_a_tampered_marker_is_refused(tmp_path) -> None:
    from cga.errors import InputError
    from cga.experiments.folder import KINDS, FolderKind, claim, read_marker, register_kind

    compare = register_kind(FolderKind("compare-test", "compare.csv", "cga compare --resume {dir}"))
    try:
        taken = claim(tmp_path / "c", compare, "a = 1\n", {"maze.toml": MAZE})
        taken.take()
        marker = read_marker(tmp_path / "c")
        assert marker is not None and marker.kind == "compare-test" and marker.layouts == {"maze.toml": MAZE}
        with pytest.raises(InputError, match="never mixed"):
            claim(tmp_path / "c", KINDS["evolve"], "a = 1\n")
        with pytest.raises(ValueError, match="registered already"):
            register_kind(FolderKind("compare-test", "other.csv", ""))
        path = tmp_path / "c" / "cga-folder.json"
        path.write_text(path.read_text().replace("100.0, 100.0", "120.0, 100.0"))
        with pytest.raises(InputError, match="layouts.maze.toml.*sha256"):
            read_marker(tmp_path / "c")
    finally:
        del KINDS["compare-test"]


def test_a_kill_inside_the_marker_write_leaves_a_folder_that_starts_afresh(tmp_path) -> None:
    from cga.experiments.folder import EVOLVE, claim

    out = tmp_path / "o"
    out.mkdir()
    (out / ".cga-folder.json.abc123.tmp").write_text("{")
    taken = claim(out, EVOLVE, "s\n")
    assert taken.fresh
    taken.take()
    assert sorted(p.name for p in out.iterdir()) == ["cga-folder.json"]


def test_no_file_a_user_names_is_written_inside_a_results_folder(tmp_path, capsys, monkeypatch) -> None:
    """Every output a user names (-o, --plot, --trajectory, --programs, a new --out) that lies in a
    results folder, finished or not, is refused in one line naming it, before a byte is written."""
    run = tmp_path / "evo"
    assert main(["evolve", *SMALL, "--out", str(run)]) == 0
    unfinished = tmp_path / "unf"
    unfinished.mkdir()
    (unfinished / "cga-folder.json").write_text((run / "cga-folder.json").read_text())
    before = {f: _hashes(f) for f in (run, unfinished)}
    for inside in (run, run / "deeper", unfinished):
        for argv in (["simulate", str(run), "--trajectory", str(inside / "t.csv")],
                     ["simulate", str(run), "--plot", str(inside / "t.png")],
                     ["view", str(run), "--seed", "3", "-o", str(inside / "other.html")],
                     ["export", str(run), "--check-trials", "0", "-o", str(inside / "p.nqc")],
                     ["robustness", str(run), "--task", "noisy", "--trials", "2", "--plot", str(inside / "r.png")],
                     ["calibrate", "--programs", str(inside / "programs")],
                     ["evolve", *SMALL, "--out", str(inside / "nested")]):
            _refused(argv, capsys, "is inside the cga results folder", str(argv[-1]))
    monkeypatch.chdir(run)   # cga view's default page for other settings goes to the working folder: here, refused
    _refused(["view", "best.json", "--seed", "3"], capsys, "is inside the cga results folder", "best.html")
    monkeypatch.chdir(tmp_path)
    assert {f: _hashes(f) for f in (run, unfinished)} == before
    assert not (run / "deeper").exists()
    assert main(["simulate", str(run), "--trajectory", str(tmp_path / "t.csv")]) == 0   # outside it: written
    assert (tmp_path / "t.csv").is_file()


def test_a_finished_folder_of_its_own_kind_is_refused_whatever_the_settings(tmp_path, capsys) -> None:
    """No command overwrites a finished run (there is no --force): the same command with
    other settings is refused in one line that says how to run it again, and no byte changes."""
    out = tmp_path / "evo"
    assert main(["evolve", *SMALL, "--out", str(out)]) == 0
    before = _hashes(out)
    _refused(["evolve", *SMALL, "--seed", "3", "--out", str(out)], capsys, "finished results",
             "never overwritten", "move or remove it yourself")
    assert _hashes(out) == before and sorted(p.name for p in tmp_path.iterdir()) == ["evo"]


def test_a_resumed_sweep_clears_what_a_kill_inside_its_own_writes_left(tmp_path) -> None:
    """Found by the sequence test: a kill inside the write of sweep.toml (or
    sweep.md) left a temporary file that stayed in the finished sweep."""
    sweep = tmp_path / "sweep.toml"
    sweep.write_text(SWEEP)
    out = tmp_path / "swp"
    argv = ["sweep", str(sweep), "--out", str(out), "--quiet", "--workers", "1"]
    assert main(argv) == 0
    finished = _hashes(out)
    (out / "sweep.csv").unlink()
    (out / "index.html").unlink()
    (out / ".sweep.toml.k1ll3d.tmp").write_text("[base")
    assert main([*argv, "--resume"]) == 0
    assert _hashes(out) == finished


# ------------------------------------------------------- random command sequences
#: The commands of the property test: name -> (kind, argv without the folder).
_SEQ_SETTINGS = "seed = 4\nbaseline_programs = 0\ncheckpoint_every = 2\n[ga]\ngenerations = 60\npopulation = 12\n"
_SEQ_SWEEP = ("[base]\nruns = 1\nbaseline_programs = 0\ncheckpoint_every = 2\nlayouts = ['3']\n[base.ga]\n"
              "generations = 60\npopulation = 12\n[grid]\nseed = [1, 2]\n")


#: The task file of the sequence's task commands, in two versions; between steps the
#: test may put the other one in place (issue 20: a task edited between a kill and a resume).
_SEQ_TASKS = ('name = "seq-task"\nlayout = "seq-maze.toml"\ntimer_ticks = 9000\n',
              'name = "seq-task"\nlayout = "seq-maze.toml"\ntimer_ticks = 7000\n')
_SEQ_MAZE = 'name = "seq-maze"\n[[obstacles]]\ncenter = [100.0, 100.0]\n'
_SEQ_STUDY = ('seed = 3\nruns = 2\nbudget = 96\nmethods = ["cyclic-ga", "random-search"]\ntasks = ["seq-task.toml"]\n'
              'checkpoint_every = 1\n[settings.cyclic-ga]\npopulation = 12\n[settings.random-search]\nbatch = 12\n')
#: Commands whose folder depends on the task file's content (version 0 or 1).
_TASK_COMMANDS = ("evolve-task", "compare")


def _sequence_commands(tmp: Path) -> dict[str, tuple[str, list[str]]]:
    (tmp / "seq.toml").write_text(_SEQ_SETTINGS)
    (tmp / "seq-sweep.toml").write_text(_SEQ_SWEEP)
    (tmp / "seq-maze.toml").write_text(_SEQ_MAZE)
    (tmp / "seq-task.toml").write_text(_SEQ_TASKS[0])
    (tmp / "seq-study.toml").write_text(_SEQ_STUDY)
    common = ["--settings", str(tmp / "seq.toml"), "--quiet", "--workers", "1"]
    return {
        "evolve": ("evolve", ["evolve", "--config", "2", *common]),
        "evolve-seed9": ("evolve", ["evolve", "--config", "2", "--seed", "9", *common]),
        "reproduce": ("reproduce", ["reproduce", "--runs", "2", "--layouts", "1,2", *common]),
        "sweep": ("sweep", ["sweep", str(tmp / "seq-sweep.toml"), "--quiet", "--workers", "1"]),
        "evolve-task": ("evolve", ["evolve", "--task", str(tmp / "seq-task.toml"), *common]),
        "compare": ("compare", ["compare", str(tmp / "seq-study.toml"), "--quiet", "--workers", "1"]),
    }


def _argv(command: list[str], kind: str, mode: str, folder: Path) -> list[str]:
    if mode == "resume":
        return [kind, command[1], "--out", str(folder), "--resume", "--quiet", "--workers", "1"] \
            if kind in ("sweep", "compare") else [kind, "--resume", str(folder), "--quiet", "--workers", "1"]
    return [*command, "--out", str(folder)]


_FINISHED = {"evolve": "index.html", "reproduce": "index.html", "sweep": "index.html", "compare": "index.html"}


def _kept(folder: Path) -> dict[str, str]:
    """A folder's bytes, but a study's ``timing.csv`` (wall times: the one file that
    differs after a resume, by design)."""
    return {k: v for k, v in _hashes(folder).items() if k != "timing.csv"}


def _identity(folder: Path) -> tuple[str, tuple[str, ...]]:
    """What a folder was started with, from its marker: the settings' hash and the recorded tasks."""
    marker = json.loads((folder / "cga-folder.json").read_text())
    return marker["settings_sha256"], tuple(t["text"] for _, t in sorted(marker.get("tasks", {}).items()))


def test_random_command_sequences_never_change_a_finished_folder_and_resume_to_the_same_bytes(tmp_path) -> None:
    """Issue 9's property, with compare and a task file edited between steps (issue
    20): random sequences of evolve (a layout, a task), reproduce, sweep, compare,
    --resume and kill -9 against three folders.  A refused command exits 2
    and changes no byte of any folder; no finished folder ever changes; every finished folder equals the uninterrupted run of the command that
    owns it with the task as it was when the folder was started; at the end every
    unfinished folder resumes to those bytes.  ``CGA_SEQUENCE_STEPS`` sets the
    number of commands (default 24), ``CGA_SEQUENCE_SEED`` the sequence (default 9009)."""
    import numpy as np

    commands = _sequence_commands(tmp_path)
    task_file = tmp_path / "seq-task.toml"
    refs, by_identity = {}, {}
    for name, (kind, argv) in commands.items():
        for version in (0, 1) if name in _TASK_COMMANDS else (0,):
            task_file.write_text(_SEQ_TASKS[version])
            ref = tmp_path / "ref" / f"{name}-{version}"
            run_cli(_cga(*argv, "--out", str(ref)), check=True)
            refs[name, version] = _kept(ref)
            by_identity[_identity(ref)] = (name, version)
    assert len(by_identity) == len(refs)
    task_file.write_text(_SEQ_TASKS[0])
    version = 0
    folders = [tmp_path / f"f{i}" for i in range(3)]
    owner: dict[Path, tuple[str, int]] = {}     # folder -> the command (and task version) whose folder it is
    rng = np.random.default_rng(np.random.SeedSequence(int(os.environ.get("CGA_SEQUENCE_SEED", "9009"))))
    counts = {"steps": 0, "refused": 0, "killed": 0, "killed inside a write": 0, "finished": 0,
              "task edits": 0, "resumed at the end": 0}
    for _ in range(int(os.environ.get("CGA_SEQUENCE_STEPS", "24"))):
        if rng.random() < 0.25:  # the user edits the task file between two commands
            version = 1 - version
            task_file.write_text(_SEQ_TASKS[version])
            counts["task edits"] += 1
        folder = folders[int(rng.integers(len(folders)))]
        # Half the time the folder's own command (more runs get far), else any.
        name = owner[folder][0] if folder in owner and rng.random() < 0.5 \
            else list(commands)[int(rng.integers(len(commands)))]
        kind, command = commands[name]
        mode = ["fresh", "fresh", "resume"][int(rng.integers(3))]
        mine = owner.get(folder)
        mine_kind = commands[mine[0]][0] if mine is not None else None
        finished = mine is not None and (folder / _FINISHED[mine_kind]).exists()
        started = mine is not None and any((folder / f).exists() for f in ("settings.toml", "sweep.toml"))
        same_task = mine is not None and (mine[0] not in _TASK_COMMANDS or mine[1] == version)
        if mine is None:
            allowed = mode != "resume"
        elif mode == "resume":
            # compare reads the study file (and its task) again: only the version it began with goes on
            allowed = mine_kind == kind and not finished and (started or kind in ("sweep", "compare")) \
                and (kind != "compare" or same_task)
        else:
            allowed = mine[0] == name and not finished and same_task
        before = {f: _hashes(f) if f.exists() else None for f in folders}
        argv = _argv(command, kind, mode, folder)
        counts["steps"] += 1
        if not allowed:
            assert main(argv) == 2, (argv, mode, mine)
            assert {f: _hashes(f) if f.exists() else None for f in folders} == before, argv
            counts["refused"] += 1
            continue
        # Six commands in ten are killed: by a coin, inside one of their first three atomic
        # writes (where they stop themselves) or a moment after a checkpoint
        # (tests.helpers.kill_after_progress); the rest run to the end.
        kill, inside_write = bool(rng.random() < 0.6), bool(rng.random() < 0.5)
        proc = CliProcess(_cga(*argv), env=stop_in_write(int(rng.integers(1, 4)) if kill and inside_write else 0))
        if kill and kill_after_progress(proc, folder, inside_write, float(rng.uniform(0.0, 0.3))):
            counts["killed"] += 1
            counts["killed inside a write"] += any(folder.rglob(".*.tmp"))
        else:
            assert proc.wait() == 0, (argv, proc.stderr.read().decode())
        # Whose folder it is now: a fresh one is the new command's once its marker
        # is written; one killed before that is free.
        if (folder / "cga-folder.json").exists():
            owner[folder] = by_identity[_identity(folder)]
            assert owner[folder] in (mine, (name, version if name in _TASK_COMMANDS else 0))
        else:
            assert not folder.exists() or not [p for p in folder.iterdir() if not p.name.endswith(".tmp")]
            owner.pop(folder, None)
        for f in folders:
            if f != folder:
                assert (_hashes(f) if f.exists() else None) == before[f], argv
        if folder in owner and (folder / _FINISHED[commands[owner[folder][0]][0]]).exists():
            assert _kept(folder) == refs[owner[folder]], argv
            counts["finished"] += 1
    for folder, (name, started_with) in owner.items():
        kind, command = commands[name]
        if not (folder / _FINISHED[kind]).exists():
            # a resume of a task's evolve runs on the recorded task: give it the other version to
            # show it; a study is resumed from its file, which must be the version it began with
            task_file.write_text(_SEQ_TASKS[started_with if kind == "compare" else 1 - started_with])
            started = any((folder / f).exists() for f in ("settings.toml", "sweep.toml"))
            argv = _argv(command, kind, "resume" if started or kind in ("sweep", "compare") else "fresh", folder)
            if argv[1] == "--task":  # a fresh start of a task's evolve takes the task as the folder began
                task_file.write_text(_SEQ_TASKS[started_with])
            r = run_cli(_cga(*argv))
            assert r.returncode == 0, (argv, r.stderr)
            counts["resumed at the end"] += 1
        assert _kept(folder) == refs[name, started_with], name
    print("command sequences:", ", ".join(f"{k} {v}" for k, v in counts.items()))


@pytest.mark.parametrize("command", ["evolve", "reproduce"])
def test_a_task_is_resumed_from_its_recorded_content(tmp_path, command: str) -> None:
    """Issue 20 item 1: a task file (and the layout file it names) edited after a
    kill -9 is not mixed into the run: --resume, from another working folder, runs
    on the task recorded when the folder was started and ends byte-identical to the
    uninterrupted run; the same command given again with the edited task is refused
    and writes nothing."""
    work = tmp_path / "work"
    (work / "lay").mkdir(parents=True)
    (work / "lay" / "maze.toml").write_text(MAZE)
    (work / "lay" / "t.toml").write_text('name = "t"\nlayout = "maze.toml"\ntimer_ticks = 9000\n')
    (work / "every2.toml").write_text("checkpoint_every = 2\nbaseline_programs = 0\n")
    which = ["--task", "lay/t.toml"] if command == "evolve" else ["--tasks", "lay/t.toml", "--runs", "1"]
    first = [command, *which, "--settings", "every2.toml", "--generations", "300", "--population", "12",
             "--quiet", "--workers", "1"]
    run_cli(_cga(*first, "--out", "ref"), cwd=work, check=True)
    marker = json.loads((work / "ref" / "cga-folder.json").read_text())
    assert "timer_ticks = 9000" in marker["tasks"]["lay/t.toml"]["text"]
    out = work / "D"
    _interrupted([*first, "--out", "D"], out, cwd=work)
    (work / "lay" / "t.toml").write_text('name = "t"\nlayout = "maze.toml"\ntimer_ticks = 7000\n')
    (work / "lay" / "maze.toml").write_text(MAZE.replace("100.0, 100.0", "150.0, 150.0"))
    _refused_then_resumed_elsewhere(first, command, work, tmp_path / "elsewhere", "lay/t.toml: differs from the task")


# ------------------------------------------------------------------ issue 20, item 13: what a refusal suggests
def _study_file(tmp_path: Path) -> Path:
    study = tmp_path / "s.toml"
    study.write_text('seed = 1\nruns = 1\nbudget = 16\nmethods = ["random-search"]\ntasks = ["paper-2"]\n'
                     "checkpoint_every = 0\njudge_keys = 1\n[settings.random-search]\nbatch = 8\n")
    return study


def test_refusals_suggest_only_what_the_command_has(tmp_path, capsys) -> None:
    study, out = _study_file(tmp_path), tmp_path / "out"
    assert main(["compare", str(study), "--out", str(out), "--quiet", "--workers", "1"]) == 0
    before = _hashes(out)
    err = _refused(["compare", str(study), "--out", str(out), "--quiet"], capsys, "finished results")
    assert "--force" not in err                               # no command has a --force
    err = _refused(["evolve", *SMALL, "--out", str(out)], capsys, "kind 'study'", "it is finished")
    assert "--resume" not in err and "--force" not in err      # a finished study is neither resumed nor forced
    err = _refused(["evolve", "--resume", str(out)], capsys, "kind 'study'", "it is finished")
    assert "--resume" not in err.split("not 'evolve'")[1]
    assert _hashes(out) == before


def test_an_interrupted_command_says_how_to_continue_only_a_folder_it_began(tmp_path, capsys, monkeypatch) -> None:
    import cga.experiments.experiment

    def stop(*args: object, **kwargs: object) -> None:
        raise KeyboardInterrupt

    monkeypatch.setattr(cga.experiments.experiment, "evolve_run", stop)
    out = tmp_path / "out"
    assert main(["evolve", *SMALL, "--out", str(out)]) == 130
    err = capsys.readouterr().err
    assert err == f"cga: interrupted; what is done is kept in {out} (continue it with: cga evolve --resume {out})\n"
    monkeypatch.setattr(cga.experiments.experiment, "open_folder", stop)   # stopped before any folder was begun
    assert main(["evolve", *SMALL, "--out", str(tmp_path / "none")]) == 130
    assert capsys.readouterr().err == "cga: interrupted\n"


# ------------------------------------------------------------------ issue 20, item 12: one command per folder
_HOLD = ("import fcntl, os, sys, time\nfd = os.open(sys.argv[1], os.O_RDONLY)\n"
         "try:\n    fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)\nexcept BlockingIOError:\n"
         "    print('busy', flush=True)\n    sys.exit(1)\nprint('held', flush=True)\ntime.sleep(120)\n")


def _hold_in_another_process(folder: Path) -> subprocess.Popen[bytes]:
    """A process that holds ``folder``'s lock (as a running cga command does) until killed."""
    folder.mkdir(parents=True, exist_ok=True)
    proc = subprocess.Popen([sys.executable, "-c", _HOLD, str(folder)], stdout=subprocess.PIPE)
    assert proc.stdout is not None
    line = proc.stdout.readline()
    if line != b"held\n":
        proc.wait()
        raise AssertionError(f"{folder} is held by another process ({line!r})")
    return proc


@pytest.mark.parametrize("argv", [
    [*REPRO, "--out", "{out}"],
    ["evolve", *SMALL, "--out", "{out}"],
    ["compare", "{study}", "--out", "{out}", "--quiet", "--workers", "1"],
])
def test_a_folder_another_command_holds_is_refused_and_left_as_it_is(tmp_path, capsys, argv) -> None:
    out = tmp_path / "out"
    holder = _hold_in_another_process(out)
    args = [a.format(out=out, study=_study_file(tmp_path)) for a in argv]
    try:
        _refused(args, capsys, str(out), "in use by another cga command")
        assert list(out.iterdir()) == []
    finally:
        holder.kill()
        holder.wait()
    assert main(args) == 0  # free again: it runs
    _hold_in_another_process(out).kill()  # and the command let go of it when it returned


def test_two_identical_compares_on_one_folder_never_both_run_its_cells(tmp_path) -> None:
    study, out = _study_file(tmp_path), tmp_path / "out"
    procs = [CliProcess(_cga("compare", str(study), "--out", str(out), "--quiet", "--workers", "1")) for _ in range(2)]
    codes = sorted(p.wait() for p in procs)
    errors = [p.stderr.read().decode() for p in procs]
    assert codes == [0, 2], errors  # the second is refused: the folder is in use, or finished by then
    cells = [line for line in (out / "timing.csv").read_text().splitlines() if line.startswith("cell,")]
    assert len(cells) == 1, cells


def test_a_claim_taken_after_another_command_began_the_folder_is_refused(tmp_path) -> None:
    from cga.errors import InputError
    from cga.experiments.folder import EVOLVE, claim, holding, read_marker, sha256_text

    out = tmp_path / "out"
    late = claim(out, EVOLVE, "seed = 1\n")            # looked while the folder did not exist
    holding(claim(out, EVOLVE, "seed = 2\n").take)()   # another command began it meanwhile
    with pytest.raises(InputError, match="changed by another cga command"):
        late.take()
    assert read_marker(out).settings_sha256 == sha256_text("seed = 2\n")  # the other's marker, untouched
    _hold_in_another_process(out).kill()                # and the refused claim let go of it


def test_a_lock_dies_with_a_killed_command_and_its_workers_do_not_keep_it(tmp_path) -> None:
    import multiprocessing

    from cga.experiments.folder import EVOLVE, claim, holding

    out = tmp_path / "out"
    context = multiprocessing.get_context("fork")
    child: list[multiprocessing.process.BaseProcess] = []

    def work() -> None:
        claim(out, EVOLVE, "seed = 1\n").take()
        child.append(context.Process(target=time.sleep, args=(60,)))
        child[0].start()
        with pytest.raises(AssertionError, match="is held"):
            _hold_in_another_process(out)            # held while the command runs

    holding(work)()
    try:  # the command let go; its forked worker, still alive, holds nothing
        _hold_in_another_process(out).kill()
    finally:
        child[0].kill()
    # A command killed with kill -9 while it holds a folder (and its pool workers) leaves it free.
    killed = tmp_path / "killed"
    proc = CliProcess(_cga("reproduce", "--runs", "2", "--layouts", "1,2", "--baseline", "0",
                           "--generations", "300", "--population", "16", "--quiet", "--workers", "2",
                           "--out", str(killed)))
    t0 = time.monotonic()
    while not any(killed.rglob("log.csv")):
        assert proc.poll() is None and time.monotonic() - t0 < 120
        time.sleep(0.05)
    with pytest.raises(AssertionError, match="is held"):
        _hold_in_another_process(killed)
    proc.send_signal(signal.SIGKILL)
    proc.wait()
    _hold_in_another_process(killed).kill()


def test_default_folder_names_of_commands_started_in_the_same_second_differ(tmp_path) -> None:
    """Two processes name their folders 0.2 s into the same second.  They are forks of this
    one, with cga imported already, so the second they wait for can be the next one (fresh
    interpreters needed six seconds of margin for their imports on a loaded machine)."""
    from cga.experiments.experiment import run_folder_default

    at = int(time.time()) + 1
    pipes = []
    for _ in range(2):
        r, w = os.pipe()
        pid = os.fork()
        if pid == 0:  # the child: name a folder at the agreed moment, never return into pytest
            code = 1
            try:
                time.sleep(max(0.0, at + 0.2 - time.time()))
                os.write(w, str(run_folder_default(Path("results"), 1, "evolve")).encode())
                code = 0
            finally:
                os._exit(code)
        os.close(w)
        pipes.append((pid, r))
    names = []
    for pid, r in pipes:
        with os.fdopen(r, "rb") as fh:
            names.append(fh.read().decode())
        assert os.waitstatus_to_exitcode(os.waitpid(pid, 0)[1]) == 0, "a child failed to name its folder"
    assert time.time() < at + 1.0, "the machine was too slow to name both in the same second"
    assert names[0].startswith("results/evolve-seed1-") and names[0] != names[1]
    assert names[0].rsplit("-", 1)[0] == names[1].rsplit("-", 1)[0]  # the same second, told apart
