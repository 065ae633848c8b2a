"""The command line: outputs, and bad input ending in one line and exit status 2."""

from __future__ import annotations

import json
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from cga.cli import main
from tests.helpers import run_cli

DATA = Path(__file__).parent / "data"


def test_decode_prints_text(capsys) -> None:
    assert main(["decode", str(DATA / "figure1.scm")]) == 0
    out = capsys.readouterr().out
    assert out.startswith("// cga program") and "gene 6: repeat (1) {" in out


def test_decode_converts_between_formats(tmp_path, capsys) -> None:
    assert main(["decode", str(DATA / "figure1.scm"), "--to", "json"]) == 0
    j = tmp_path / "p.json"
    j.write_text(capsys.readouterr().out)
    assert main(["decode", str(j), "--to", "scheme"]) == 0
    assert capsys.readouterr().out == (DATA / "figure1.scm").read_text()


def test_simulate_json_has_the_documented_keys(tmp_path, capsys) -> None:
    csv, png = tmp_path / "t.csv", tmp_path / "t.png"
    assert main(["simulate", str(DATA / "figure1.scm"), "--config", "2", "--seed", "4", "--json",
                 "--trajectory", str(csv), "--plot", str(png)]) == 0
    data = json.loads(capsys.readouterr().out)
    for key in ("x", "y", "heading_deg", "fitness", "min_distance", "reached", "time_to_light", "elapsed_s"):
        assert key in data
    assert data["fitness"] == pytest.approx(180000 - data["x"] ** 2 - data["y"] ** 2)
    assert csv.read_text().startswith("t_s,event,x,y")
    assert png.read_bytes()[:4] == b"\x89PNG"


def test_simulate_fast_and_reference_agree(capsys) -> None:
    outs = []
    for ev in ("reference", "fast"):
        assert main(["simulate", str(DATA / "figure1.scm"), "--config", "3", "--seed", "9", "--json", "--evaluator", ev]) == 0
        outs.append(json.loads(capsys.readouterr().out))
    assert outs[0] == outs[1]


def test_a_robot_pressed_on_the_wall_at_zero_is_printed_at_zero_not_minus_zero(capsys) -> None:
    """A noise-evolved cell ends its trials against the wall y = 0, a rounding error beyond it
    (y = -8.8e-14 in trial 1): the text says 0.00, as the JSON keeps the float."""
    cell = Path(__file__).parents[1] / "docs" / "results" / "noisy-cga" / "noisy" / "cyclic-ga" / "run-01"
    assert main(["simulate", str(cell)]) == 0
    out = capsys.readouterr().out
    assert "final position (0.18, 0.00)" in out and "-0.00" not in out
    assert main(["simulate", str(cell), "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["trials"][0]["y"] < 0.0


def test_verify_prints_an_end_on_the_wall_at_zero_at_zero(capsys) -> None:
    """cga verify's line of both end positions, for a trap-shadows cell that ends on y = 0
    (in the simulator and the virtual RCX alike)."""
    from tests.helpers import require_tool

    require_tool("nqc")
    cell = Path(__file__).parents[1] / "docs" / "results" / "trap-shadows" / "trap-shadows" / "cyclic-ga" / "run-01"
    assert main(["verify", str(cell)]) == 0
    out = capsys.readouterr().out
    assert "simulator: (0.1151, 0.0000)" in out and "-0.0000" not in out


def _run(*args: str, cwd: Path | None = None) -> subprocess.CompletedProcess[str]:
    """``cga ARGS`` in its own process, forked (:func:`tests.helpers.run_cli`: a fresh
    interpreter's 1.5 s of loading was most of these tests; ``python -m cga.cli`` itself is
    run by the tests of a closed pipe, of an unreachable scheduler and of the imports)."""
    return run_cli(list(args), cwd=cwd)


def test_bad_program_file_exits_2_with_one_line(tmp_path) -> None:
    bad = tmp_path / "bad.scm"
    bad.write_text('(("11" "000000101" "000011000" "000000010" "100000110" "000000101" "000000110")\n("10" "0000000x1"))')
    r = _run("simulate", str(bad))
    assert r.returncode == 2
    assert r.stderr.count("\n") == 1 and "Traceback" not in r.stderr
    assert str(bad) in r.stderr and "line 2" in r.stderr


def test_bad_settings_name_the_key(tmp_path) -> None:
    bad = tmp_path / "settings.toml"
    bad.write_text("seed = 3\n[ga]\npopulaton = 10\n")
    r = _run("reproduce", "--settings", str(bad), "--out", str(tmp_path / "out"))
    assert r.returncode == 2 and "Traceback" not in r.stderr
    assert "ga.populaton" in r.stderr and "unknown key" in r.stderr
    bad.write_text("seed = 'three'\n")
    r = _run("reproduce", "--settings", str(bad), "--out", str(tmp_path / "out"))
    assert r.returncode == 2 and "'seed'" in r.stderr and "integer" in r.stderr


def test_bad_layout_and_missing_file_exit_2(tmp_path) -> None:
    layout = tmp_path / "layout.toml"
    layout.write_text('name = "x"\n[[obstacles]]\ncenter = [285.0, 285.0]\nsize = 10.0\n')
    r = _run("simulate", str(DATA / "figure1.scm"), "--config", str(layout))
    assert r.returncode == 2 and "covers the start" in r.stderr
    r = _run("simulate", str(tmp_path / "nope.scm"))
    assert r.returncode == 2 and "nope.scm" in r.stderr and "Traceback" not in r.stderr


def test_bad_flag_value_exits_2() -> None:
    r = _run("reproduce", "--generations", "-3", "--out", "/tmp/never")
    assert r.returncode == 2 and "generations" in r.stderr


# ------------------------------------------------------------------ export, verify
def test_export_writes_the_golden_nqc_or_prints_it(tmp_path, capsys) -> None:
    out = tmp_path / "f.nqc"
    assert main(["export", str(DATA / "figure1.scm"), "-o", str(out)]) == 0
    assert out.read_text() == (DATA / "golden" / "figure1.nqc").read_text()
    assert main(["export", str(DATA / "figure1.scm"), "--target", "pybricks", "--hub", "ev3"]) == 0
    assert capsys.readouterr().out == (DATA / "golden" / "figure1_ev3.py").read_text()


def test_export_carries_the_stamp_of_a_program_file(tmp_path, capsys) -> None:
    from cga.machine.programfile import load_program, to_json

    p = tmp_path / "best.json"
    p.write_text(to_json(load_program(DATA / "figure1.scm"), {"seed": 5, "generation": 350, "fitness": 179999.9}))
    assert main(["export", str(p), "--target", "nxc"]) == 0
    assert capsys.readouterr().out.splitlines()[1] == "// seed 5, generation 350, fitness 179999.9"


@pytest.mark.parametrize("argv", [
    ["export", "missing.scm"],
    ["export", str(DATA / "figure1.scm"), "--target", "nqc", "--hub", "ev3"],
    ["export", str(DATA / "figure1.scm"), "--target", "pybricks", "--hub", "rcx"],
    ["verify", str(DATA / "figure1.scm"), "--rcx", str(DATA / "figure1.scm")],
    ["verify", str(DATA / "figure1.scm"), "--seed", "-1"],
])
def test_export_and_verify_bad_input_is_one_line_and_exit_2(argv, capsys) -> None:
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert err.startswith("cga: ") and err.count("\n") == 1


def test_verify_agrees_on_figure1(capsys) -> None:
    from tests.helpers import require_tool

    require_tool("nqc")
    assert main(["verify", str(DATA / "figure1.scm"), "--config", "2", "--seed", "3"]) == 0
    out = capsys.readouterr().out
    assert "max deviation: position 0 units, heading 0 deg" in out and out.rstrip().endswith("agree")


def test_verify_exits_1_when_the_bytecode_does_something_else(tmp_path, capsys) -> None:
    from cga.robot.export.nqc import to_nqc
    from cga.machine.programfile import load_program
    from cga.robot.rcx.compiler import compile_nqc
    from tests.helpers import require_tool

    require_tool("nqc")
    data = bytearray(compile_nqc(to_nqc(load_program(DATA / "figure1.scm"))))
    wait200 = data.index(bytes([0x43, 0x02, 200, 0]))
    data[wait200 + 2] = 201  # Wait(200) becomes Wait(201) on the "brick"
    bad = tmp_path / "bad.rcx"
    bad.write_bytes(bytes(data))
    assert main(["verify", str(DATA / "figure1.scm"), "--rcx", str(bad)]) == 1
    assert capsys.readouterr().out.rstrip().endswith("DIFFER")
    data[wait200] = 0x23  # an opcode the virtual RCX does not have
    bad.write_bytes(bytes(data))
    assert main(["verify", str(DATA / "figure1.scm"), "--rcx", str(bad)]) == 1
    assert f"address {wait200 - 16}: unknown opcode (0x23)" in capsys.readouterr().err


def test_verify_without_nqc_says_how_to_install_it(monkeypatch, capsys) -> None:
    monkeypatch.setenv("PATH", "/nonexistent")
    assert main(["verify", str(DATA / "figure1.scm")]) == 2
    assert "apt-get install nqc" in capsys.readouterr().err


def test_export_pybricks_with_a_ports_file(tmp_path, capsys) -> None:
    ports = tmp_path / "ports.toml"
    ports.write_text('left_motor = "F"\nlight_mode = "reflection"\n')
    assert main(["export", str(DATA / "figure1.scm"), "--target", "pybricks", "--ports", str(ports)]) == 0
    out = capsys.readouterr().out
    assert "left = Motor(Port.F, Direction.COUNTERCLOCKWISE)" in out and ".reflection()" in out
    ports.write_text('left_motor = "F"\nbumper = "F"\n')
    assert main(["export", str(DATA / "figure1.scm"), "--target", "pybricks", "--ports", str(ports)]) == 2
    assert f"{ports}" in capsys.readouterr().err


# ------------------------------------------------------------------ issue 9: messages that name what was given
def test_export_to_a_folder_names_the_folder_and_exits_2(tmp_path, capsys) -> None:
    assert main(["export", str(DATA / "figure1.scm"), "-o", str(tmp_path)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and str(tmp_path) in err and "folder" in err
    assert ".tmp" not in err and "--resume" not in err and not list(tmp_path.iterdir())


def test_a_closed_standard_output_exits_quietly() -> None:
    import os

    r, w = os.pipe()
    os.close(r)  # the reader is gone before cga writes: every write is EPIPE
    try:
        p = subprocess.run([sys.executable, "-m", "cga.cli", "decode", str(DATA / "figure1.scm")],
                           stdout=w, stderr=subprocess.PIPE, text=True)
    finally:
        os.close(w)
    assert p.stderr == "" and p.returncode == 141


@pytest.mark.parametrize("address", ["foo", "tcp://", "tcp://host:notaport", "tcp://host:70000", "http://h:1"])
def test_a_malformed_scheduler_address_is_one_line_before_anything_is_written(tmp_path, address) -> None:
    out = tmp_path / "out"
    r = _run("evolve", "--generations", "1", "--quiet", "--scheduler", address, "--out", str(out))
    assert r.returncode == 2 and "Traceback" not in r.stderr and r.stderr.count("\n") == 1
    assert "--scheduler" in r.stderr and repr(address) in r.stderr
    assert not out.exists()


def test_an_unreachable_scheduler_names_the_address(tmp_path) -> None:
    import os

    env = {**os.environ, "DASK_DISTRIBUTED__COMM__TIMEOUTS__CONNECT": "1s"}
    r = subprocess.run([sys.executable, "-m", "cga.cli", "sweep", str(tmp_path / "s.toml"), "--quiet",
                        "--scheduler", "tcp://127.0.0.1:9", "--out", str(tmp_path / "out")],
                       capture_output=True, text=True, env=env)
    assert r.returncode == 2  # the sweep file is missing: that is found first
    (tmp_path / "s.toml").write_text("[base]\nruns = 1\nbaseline_programs = 0\n[base.ga]\ngenerations = 1\n"
                                     "population = 4\n[grid]\nseed = [1]\n")
    r = subprocess.run([sys.executable, "-m", "cga.cli", "sweep", str(tmp_path / "s.toml"), "--quiet",
                        "--scheduler", "tcp://127.0.0.1:9", "--out", str(tmp_path / "out")],
                       capture_output=True, text=True, env=env)
    assert r.returncode == 2 and "Traceback" not in r.stderr and r.stderr.count("\n") == 1, r.stderr
    assert "cannot reach the Dask scheduler at tcp://127.0.0.1:9" in r.stderr
    assert "results folder" not in r.stderr


@pytest.mark.parametrize("command", [["evolve", "--generations", "1"], ["reproduce", "--generations", "1"]])
def test_out_naming_an_existing_file_exits_2(tmp_path, command) -> None:
    f = tmp_path / "afile"
    f.write_text("mine\n")
    r = _run(*command, "--quiet", "--out", str(f))
    assert r.returncode == 2 and r.stderr.count("\n") == 1 and str(f) in r.stderr and "not a folder" in r.stderr
    assert f.read_text() == "mine\n"


@pytest.mark.parametrize("value", ["-4", "0"])
def test_workers_must_be_at_least_one(value) -> None:
    r = _run("reproduce", "--workers", value, "--out", "/tmp/never-written")
    assert r.returncode == 2 and "--workers" in r.stderr and "at least 1" in r.stderr


def test_an_empty_config_is_no_such_layout_not_a_directory() -> None:
    r = _run("simulate", str(DATA / "figure1.scm"), "--config", "")
    assert r.returncode == 2 and r.stderr.count("\n") == 1
    assert "Is a directory" not in r.stderr and "no such layout" in r.stderr


@pytest.mark.parametrize(("suffix", "magic"), [(".svg", b"<?xml"), (".pdf", b"%PDF"), (".png", b"\x89PNG")])
def test_plot_honours_the_suffix(tmp_path, capsys, suffix, magic) -> None:
    out = tmp_path / f"t{suffix}"
    assert main(["simulate", str(DATA / "figure1.scm"), "--plot", str(out)]) == 0
    assert out.read_bytes().startswith(magic)


def test_plot_with_an_unknown_suffix_is_refused_before_running(tmp_path, capsys) -> None:
    out = tmp_path / "t.xyz"
    assert main(["simulate", str(DATA / "figure1.scm"), "--plot", str(out)]) == 2
    err = capsys.readouterr().err
    assert "--plot" in err and "'.xyz'" in err and ".svg" in err and not out.exists()


def test_decode_keeps_the_header_in_every_format(tmp_path, capsys) -> None:
    from cga.machine.programfile import load_program, load_program_meta, to_json

    meta = {"seed": 5, "layout": "2", "generation": 350, "fitness": 179999.9}
    src = tmp_path / "best.json"
    src.write_text(to_json(load_program(DATA / "figure1.scm"), meta))
    for fmt, suffix in (("json", ".json"), ("scheme", ".scm"), ("text", ".txt")):
        assert main(["decode", str(src), "--to", fmt]) == 0
        copy = tmp_path / f"copy{suffix}"
        copy.write_text(capsys.readouterr().out)
        program, got = load_program_meta(copy)
        assert program == load_program(src)
        assert {k: got[k] for k in ("seed", "generation", "fitness")} == {"seed": 5, "generation": 350,
                                                                        "fitness": 179999.9}, fmt


def test_decoding_a_run_record_says_what_the_file_is(tmp_path, capsys) -> None:
    run = tmp_path / "run.json"
    run.write_text(json.dumps({"format": "cga-run", "version": 1, "best_curve": [1.0], "fitness": 1.0}))
    assert main(["decode", str(run)]) == 2
    err = capsys.readouterr().err
    assert "unknown key" not in err and "run record" in err and "best.json" in err


# ------------------------------------------------------------------ issue 9: help
_SUBCOMMANDS = ("reproduce", "sweep", "evolve", "simulate", "decode", "export", "verify", "calibrate")


@pytest.mark.parametrize("command", _SUBCOMMANDS)
def test_each_subcommand_help_has_a_summary_defaults_and_exit_codes(command, capsys) -> None:
    with pytest.raises(SystemExit) as exc:
        main([command, "--help"])
    assert exc.value.code == 0
    out = capsys.readouterr().out
    summary = " ".join(out.split("\n\n")[1].split())
    assert 20 < len(summary) <= 80 and summary.endswith(".") and ". " not in summary
    assert "exit status: 0" in out.replace("\n", " ") and "2 bad input" in out.replace("\n", " ")
    from cga.cli import _parser

    sub = _parser()._subparsers._group_actions[0].choices[command]  # type: ignore[union-attr]
    for action in sub._actions:
        if action.default not in (None, False, argparse_SUPPRESS) and action.option_strings:
            assert action.help and "default" in action.help, (command, action.option_strings)


argparse_SUPPRESS = "==SUPPRESS=="


def test_version(capsys) -> None:
    from importlib.metadata import version

    with pytest.raises(SystemExit) as exc:
        main(["--version"])
    assert exc.value.code == 0 and capsys.readouterr().out.strip() == f"cga {version('cga')}"


def test_simulate_and_evolve_default_to_the_same_evaluator() -> None:
    from cga.cli import _parser
    from cga.experiments.experiment import ExperimentConfig

    args = _parser().parse_args(["simulate", "p.scm"])
    assert args.evaluator == ExperimentConfig().evaluator


def test_the_readme_synopsis_lists_every_option() -> None:
    import re

    from cga.cli import _parser

    readme = (Path(__file__).parents[1] / "README.md").read_text()
    block = readme.split("## Commands", 1)[1].split("```", 2)[1]
    subs = _parser()._subparsers._group_actions[0].choices  # type: ignore[union-attr]
    entries: dict[str, str] = {}
    for line in block.strip().splitlines():
        if line.startswith("cga "):
            command = line.split()[1]
        entries[command] = entries.get(command, "") + " " + line  # indented lines continue the entry
    assert "--version" in entries
    for command, sub in subs.items():
        listed = set(re.findall(r"(?<![\w-])(--?[a-z][\w-]*)", entries[command]))
        for action in sub._actions:
            opts = [o for o in action.option_strings if o not in ("-h", "--help")]
            if opts:
                assert listed & set(opts), (command, opts)


@pytest.mark.parametrize("flag", ["--trajectory", "--plot"])
def test_simulate_outputs_naming_a_folder_name_the_folder(tmp_path, capsys, flag) -> None:
    folder = tmp_path / "out.png"
    folder.mkdir()
    assert main(["simulate", str(DATA / "figure1.scm"), flag, str(folder)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and f"{folder}: is a folder" in err and flag in err and ".tmp" not in err


def test_a_failed_atomic_write_names_the_target_not_its_temporary(tmp_path) -> None:
    from cga.files import atomic_write_text

    (tmp_path / "taken").mkdir()
    with pytest.raises(OSError) as err:
        atomic_write_text(tmp_path / "taken", "x")
    assert err.value.filename == str(tmp_path / "taken")
    assert not [p for p in tmp_path.iterdir() if p.name.endswith(".tmp")]


@pytest.mark.parametrize("flag", ["--trajectory", "--plot"])
def test_an_output_that_cannot_be_written_is_bad_input_naming_it(tmp_path, capsys, flag) -> None:
    (tmp_path / "afile").write_text("")
    target = tmp_path / "afile" / "t.png"
    assert main(["simulate", str(DATA / "figure1.scm"), flag, str(target)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and str(target.parent) in err and "resume" not in err


def test_no_memo_gives_the_same_results_folder(tmp_path, capsys) -> None:
    """The memo changes how fast, never what: --no-memo writes the same bytes."""
    common = ["evolve", "--config", "3", "--generations", "40", "--population", "24", "--quiet", "--workers", "1"]
    assert main([*common, "--out", str(tmp_path / "memo")]) == 0
    assert "reused exactly" in capsys.readouterr().out
    assert main([*common, "--no-memo", "--out", str(tmp_path / "plain")]) == 0
    assert "reused" not in capsys.readouterr().out
    files = sorted(p.relative_to(tmp_path / "memo") for p in (tmp_path / "memo").rglob("*") if p.is_file())
    assert files and files == sorted(p.relative_to(tmp_path / "plain") for p in (tmp_path / "plain").rglob("*")
                                     if p.is_file())
    for f in files:
        assert (tmp_path / "memo" / f).read_bytes() == (tmp_path / "plain" / f).read_bytes(), f


def test_reproduce_reports_what_the_memo_found(tmp_path, capsys) -> None:
    argv = ["reproduce", "--runs", "1", "--layouts", "2", "--generations", "40", "--population", "24",
            "--baseline", "0", "--quiet", "--workers", "1"]
    assert main([*argv, "--out", str(tmp_path / "a")]) == 0
    line = [x for x in capsys.readouterr().out.splitlines() if x.startswith("memo: ")]
    hits, total = (int(w) for w in line[0].split()[1:4:2])
    assert total == 24 * 41 and 0 < hits < total
    assert main([*argv, "--no-memo", "--out", str(tmp_path / "b")]) == 0
    assert "memo: " not in capsys.readouterr().out


def test_evolve_on_a_task_reports_training_fitness_and_test_success(tmp_path) -> None:
    out = tmp_path / "run"
    r = _run("evolve", "--task", "unseen", "--generations", "2", "--population", "10", "--quiet", "--out", str(out))
    assert r.returncode == 0, r.stderr
    assert "task unseen: training fitness" in r.stdout and "/200 trials succeeded" in r.stdout
    record = json.loads((out / "task.json").read_text())
    assert record["trials_per_evaluation"] == 5 and record["test"]["trials"] == 200
    run = json.loads((out / "run.json").read_text())
    assert run["fitness"] == record["training_fitness"]
    assert (out / "task.toml").read_text().startswith('name = "unseen"')
    # the same command gives the same bytes
    again = tmp_path / "again"
    assert _run("evolve", "--task", "unseen", "--generations", "2", "--population", "10", "--quiet",
                "--out", str(again)).returncode == 0
    assert (again / "task.json").read_bytes() == (out / "task.json").read_bytes()
    assert (again / "log.csv").read_bytes() == (out / "log.csv").read_bytes()


def test_the_paper_tasks_on_the_command_line_are_the_layouts(tmp_path) -> None:
    by_task, by_layout = tmp_path / "t", tmp_path / "l"
    common = ["--generations", "2", "--population", "10", "--runs", "1", "--baseline", "64", "--quiet"]
    assert _run("reproduce", "--tasks", "paper-1,paper-3", *common, "--out", str(by_task)).returncode == 0
    assert _run("reproduce", "--layouts", "1,3", *common, "--out", str(by_layout)).returncode == 0
    for name in ("settings.toml", "summary.csv", "config3/run-1/log.csv", "config3/run-1/run.json"):
        assert (by_task / name).read_bytes() == (by_layout / name).read_bytes(), name
    r = _run("evolve", "--task", "paper-2", "--generations", "1", "--population", "8", "--quiet",
             "--out", str(tmp_path / "e"))
    assert r.returncode == 0 and not (tmp_path / "e" / "task.json").exists()


def test_reproduce_on_tasks_and_simulate_on_a_task(tmp_path) -> None:
    out = tmp_path / "r"
    r = _run("reproduce", "--tasks", "trap,wall-following", "--generations", "2", "--population", "10", "--runs", "1",
             "--baseline", "64", "--quiet", "--out", str(out))
    assert r.returncode == 0, r.stderr
    assert (out / "trap" / "run-1" / "task.json").is_file() and (out / "wall-following" / "run-1" / "run.json").is_file()
    assert 'tasks = ["trap", "wall-following"]' in (out / "settings.toml").read_text()
    s = _run("simulate", str(out / "wall-following" / "run-1"), "--task", "wall-following", "--json")
    assert s.returncode == 0, s.stderr
    got = json.loads(s.stdout)
    run = json.loads((out / "wall-following" / "run-1" / "run.json").read_text())
    assert got["fitness"] == run["fitness"]          # simulate --task gives the GA's score


@pytest.mark.parametrize("args, words", [
    (["reproduce", "--tasks", "paper-1,,trap"], "empty name"),
    (["reproduce", "--tasks", "nope"], "no such task file"),
    (["reproduce", "--tasks", "trap", "--layouts", "1"], "not both"),
    (["evolve", "--task", "trap", "--config", "2"], "not allowed with argument"),
])
def test_bad_task_flags_get_one_line(tmp_path, args, words) -> None:
    r = _run(*args, "--out", str(tmp_path / "o"))
    assert r.returncode == 2 and words in r.stderr, r.stderr
    assert not (tmp_path / "o").exists()


def test_a_noisy_task_runs_recorded_trajectory_replays_exactly_from_the_folder(tmp_path) -> None:
    out = tmp_path / "run"
    assert _run("evolve", "--task", "noisy", "--generations", "2", "--population", "8", "--quiet",
                "--out", str(out)).returncode == 0
    for evaluator in ("fast", "reference"):
        r = _run("simulate", str(out), "--evaluator", evaluator, "--trajectory", str(tmp_path / f"{evaluator}.csv"))
        assert r.returncode == 0, r.stderr
        assert (tmp_path / f"{evaluator}.csv").read_text() == (out / "trajectory.csv").read_text()


def test_a_plain_light_test_run_replays_exports_and_verifies_from_its_folder_and_its_stamp(tmp_path) -> None:
    # issue 19: the task's light test and timer go with the run folder (task.toml) and the
    # program's stamp (light_test plain), so simulate, export and verify do what the run did
    out = tmp_path / "run"
    assert _run("evolve", "--task", "paper-1-45s-plain", "--generations", "2", "--population", "8", "--quiet",
                "--out", str(out)).returncode == 0
    assert json.loads((out / "best.json").read_text())["meta"]["light_test"] == "plain"
    assert "light_test plain" in (out / "best.scm").read_text().splitlines()[0]
    alone = tmp_path / "alone.scm"
    alone.write_text((out / "best.scm").read_text())
    for target in (out, out / "best.json"):
        r = _run("simulate", str(target), "--trajectory", str(tmp_path / "t.csv"))
        assert r.returncode == 0, r.stderr
        assert (tmp_path / "t.csv").read_text() == (out / "trajectory.csv").read_text(), target
    export = _run("export", str(alone))
    assert export.returncode == 0 and "plain comparison" in export.stdout and "SPIN_RIGHT" not in export.stdout
    if shutil.which("nqc"):
        r = _run("verify", str(out))
        assert r.returncode == 0, r.stdout + r.stderr


# ------------------------------------------------------------------ issue 20, items 16-17: outputs and messages
def _one_line(capsys, *words: str) -> str:
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and err.startswith("cga: ") and "Traceback" not in err, err
    for w in words:
        assert w in err, err
    return err


def test_every_output_is_checked_before_any_is_written(tmp_path, capsys) -> None:
    trajectory = tmp_path / "t.csv"
    assert main(["simulate", str(DATA / "figure1.scm"), "--trajectory", str(trajectory),
                 "--plot", "/proc/x.png"]) == 2
    _one_line(capsys, "/proc/x.png: cannot be written")
    assert not trajectory.exists()


@pytest.mark.parametrize("argv", [
    ["view", str(DATA / "figure1.scm"), "-o", "{missing}/page.html"],
    ["simulate", str(DATA / "figure1.scm"), "--plot", "{missing}/plot.png"],
    ["simulate", str(DATA / "figure1.scm"), "--trajectory", "{missing}/t.csv"],
    ["export", str(DATA / "figure1.scm"), "-o", "{missing}/p.nqc"],
    ["robustness", str(DATA / "figure1.scm"), "--task", "noisy", "--trials", "1", "--plot", "{missing}/r.png"],
])
def test_a_missing_folder_of_an_output_is_refused_not_made(tmp_path, capsys, argv) -> None:
    missing = tmp_path / "no" / "such"
    assert main([a.format(missing=missing) for a in argv]) == 2
    _one_line(capsys, f"the folder {str(missing)!r} does not exist")
    assert not (tmp_path / "no").exists()


def test_an_unwritable_view_output_names_the_file(capsys) -> None:
    assert main(["view", str(DATA / "figure1.scm"), "-o", "/proc/x.html"]) == 2
    err = _one_line(capsys, "/proc/x.html: cannot be written")
    assert "cannot write /proc" not in err


def test_view_of_a_program_writes_its_page_beside_it(tmp_path, monkeypatch, capsys) -> None:
    program = tmp_path / "progs" / "best.scm"
    program.parent.mkdir()
    program.write_text((DATA / "figure1.scm").read_text())
    monkeypatch.chdir(tmp_path)
    assert main(["view", str(program)]) == 0
    assert (program.parent / "best.html").is_file() and not (tmp_path / "best.html").exists()


def test_a_task_given_twice_is_named(tmp_path, capsys) -> None:
    assert main(["reproduce", "--tasks", "paper-1,unseen,paper-1", "--out", str(tmp_path / "o"), "--quiet"]) == 2
    err = _one_line(capsys, "--tasks: 'paper-1' is given twice")
    assert "layouts" not in err
    assert not (tmp_path / "o").exists()


def test_simulate_task_json_gives_each_trial_one_fitness_the_tasks(capsys) -> None:
    assert main(["simulate", str(DATA / "figure1.scm"), "--task", "wall-following", "--json"]) == 0
    got = json.loads(capsys.readouterr().out)
    (trial,) = got["trials"]
    assert "trial_fitness" not in trial
    assert trial["fitness"] == got["fitness"]  # one trial: the task's fitness (wall ticks), not Equation (1)


def test_evolve_on_a_task_names_how_its_trials_combine(tmp_path, capsys) -> None:
    # Issue 20, item 15: it said "(mean of N trials' combined)" whatever the task's combine.
    task = tmp_path / "worst.toml"
    task.write_text('name = "worst"\nlayout = "1"\nrepeats = 2\ncombine = "min"\n[noise]\nlight_noise = 1.0\n')
    assert main(["evolve", "--task", str(task), "--generations", "1", "--population", "8", "--quiet",
                 "--workers", "1", "--out", str(tmp_path / "o")]) == 0
    out = capsys.readouterr().out
    assert "(minimum of 2 trials)" in out and "mean" not in out.split("test:")[0]


def test_view_of_a_runs_best_program_adds_no_file_anywhere(tmp_path, monkeypatch, capsys) -> None:
    # Issue 20, item 17: it wrote best.html into the current directory; beside it would add a file
    # to a finished results folder, so it writes the run's own page again, the same bytes.
    import hashlib

    out = tmp_path / "run"
    assert main(["evolve", "--generations", "1", "--population", "8", "--quiet", "--workers", "1",
                 "--out", str(out)]) == 0

    def hashes() -> dict[str, str]:
        return {p.name: hashlib.sha256(p.read_bytes()).hexdigest() for p in sorted(out.iterdir())}

    before = hashes()
    monkeypatch.chdir(tmp_path)
    assert main(["view", str(out / "best.scm")]) == 0
    assert hashes() == before and sorted(p.name for p in tmp_path.iterdir()) == ["run"]


@pytest.mark.parametrize("text, key", [
    ('goals = [[150.0, 150.0]]\n', "goals"),          # a goal inside an obstacle of configuration 1
    ('goals = [[-5.0, 150.0]]\n', "goals"),           # outside the arena
    ('hold_ticks = 30000\n', "hold_ticks"),           # longer than the timer
    ('light_out_ticks = -10\n', "light_out_ticks"),
    ('light_outs = [10]\n', "light_outs"),            # an unknown key
])
def test_a_bad_cue_setting_in_a_task_file_gets_one_line_naming_file_and_key(tmp_path, text, key) -> None:
    path = tmp_path / "bad.toml"
    path.write_text('name = "x"\nlayout = "1"\n' + text)
    r = _run("evolve", "--task", str(path), "--generations", "1", "--population", "4", "--out", str(tmp_path / "o"))
    assert r.returncode == 2 and r.stderr.count("\n") == 1 and f"{path}: key {key!r}" in r.stderr, r.stderr
    assert not (tmp_path / "o").exists()
