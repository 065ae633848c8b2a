"""The command line: outputs, and bad input ending in one line and exit status 2."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

from cga.cli import main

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


def _run(*args: str, cwd: Path | None = None) -> subprocess.CompletedProcess[str]:
    return subprocess.run([sys.executable, "-m", "cga.cli", *args], capture_output=True, text=True, cwd=cwd)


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
    from cga.programfile import load_program, to_json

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
    from cga.export.nqc import to_nqc
    from cga.programfile import load_program
    from cga.rcx.compiler import compile_nqc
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
