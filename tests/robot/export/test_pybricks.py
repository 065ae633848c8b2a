"""The Pybricks translation: golden files, it parses, it type-checks against the
``pybricks`` stubs, and run against a small fake of the API it issues the motor
commands and waits the chromosome says."""

from __future__ import annotations

import ast
import subprocess
import sys
import types
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from cga.errors import InputError
from cga.robot.export.pybricks import setup_for, to_pybricks
from cga.methods.ga import random_population
from cga.machine.program import Program
from tests.helpers import asm

GOLDEN = Path(__file__).parents[2] / "data" / "golden"


@pytest.mark.parametrize("hub", ["primehub", "ev3"])
def test_figure1_export_is_the_golden_file_byte_for_byte(figure1: Program, hub: str) -> None:
    # regenerate: cga export tests/data/figure1.scm --target pybricks --hub HUB -o tests/data/golden/figure1_HUB.py
    assert to_pybricks(figure1, setup=setup_for(hub)) == (GOLDEN / f"figure1_{hub}.py").read_text()


def _sources(figure1: Program) -> dict[str, str]:
    programs = [figure1] + [Program.from_array(a) for a in random_population(np.random.default_rng(3), 12)]
    hubs = ["primehub", "ev3", "inventorhub"]
    return {f"p{i}_{hubs[i % len(hubs)]}.py": to_pybricks(p, setup=setup_for(hubs[i % len(hubs)])) for i, p in enumerate(programs)}


def test_exports_parse_as_python(figure1: Program) -> None:
    for name, text in _sources(figure1).items():
        ast.parse(text, name)


def test_exports_type_check_with_mypy_against_the_pybricks_stubs(figure1: Program, tmp_path: Path) -> None:
    pytest.importorskip("mypy")
    pytest.importorskip("pybricks")
    files = []
    for name, text in _sources(figure1).items():
        (tmp_path / name).write_text(text)
        files.append(str(tmp_path / name))
    proc = subprocess.run([sys.executable, "-m", "mypy", "--strict", "--cache-dir", str(tmp_path / ".mypy"), *files],
                          capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stdout + proc.stderr


def test_mypy_catches_a_wrong_call(tmp_path: Path) -> None:
    # the check above can fail: the stubs know the API
    pytest.importorskip("mypy")
    pytest.importorskip("pybricks")
    bad = tmp_path / "bad.py"
    bad.write_text("from pybricks.pupdevices import Motor\nfrom pybricks.parameters import Port\n"
                   "Motor(Port.A).dc('fast')\n")
    proc = subprocess.run([sys.executable, "-m", "mypy", "--strict", "--cache-dir", str(tmp_path / ".mypy"), str(bad)],
                          capture_output=True, text=True, timeout=300)
    assert proc.returncode != 0


# ------------------------------------------------------------------ a fake of the API
class _Stop(Exception):
    pass


class _Fake:
    """Records motor commands and waits; sensors read from a script."""

    def __init__(self, s1: int, s3: int, pressed: bool, randoms: list[int], budget_ms: int = 10**9) -> None:
        self.log: list[tuple[Any, ...]] = []
        self.s1, self.s3, self.pressed, self.randoms, self.budget = s1, s3, pressed, list(randoms), budget_ms
        self.ports: dict[str, Any] = {}

    def modules(self) -> dict[str, types.ModuleType]:
        fake = self
        parameters = types.ModuleType("pybricks.parameters")
        parameters.Port = types.SimpleNamespace(**{p: p for p in ("A", "B", "C", "D", "E", "F", "S1", "S2", "S3", "S4")})
        parameters.Direction = types.SimpleNamespace(CLOCKWISE="cw", COUNTERCLOCKWISE="ccw")

        class Motor:
            def __init__(self, port: str, direction: str = "cw") -> None:
                self.port = port
                fake.ports[port] = ("Motor", direction)

            def dc(self, duty: int) -> None:
                fake.log.append(("dc", self.port, duty))

            def brake(self) -> None:
                fake.log.append(("brake", self.port))

        class ColorSensor:
            def __init__(self, port: str) -> None:
                self.port = port
                fake.ports[port] = ("ColorSensor",)

            def ambient(self) -> int:
                return fake.s1 if self.port in ("C", "S1") else fake.s3

            reflection = ambient

        class Pressable:
            def __init__(self, port: str) -> None:
                fake.ports[port] = (type(self).__name__,)

            def pressed(self) -> bool:
                return fake.pressed

        class ForceSensor(Pressable):
            pass

        class TouchSensor(Pressable):
            pass

        devices = {}
        for name in ("pupdevices", "ev3devices"):
            mod = types.ModuleType(f"pybricks.{name}")
            mod.Motor, mod.ColorSensor, mod.ForceSensor, mod.TouchSensor = Motor, ColorSensor, ForceSensor, TouchSensor
            devices[f"pybricks.{name}"] = mod
        tools = types.ModuleType("pybricks.tools")

        def wait(ms: int) -> None:
            fake.log.append(("wait", ms))
            fake.budget -= ms
            if fake.budget < 0:
                raise _Stop

        tools.wait = wait
        urandom = types.ModuleType("urandom")
        urandom.randint = lambda a, b: fake.randoms.pop(0)
        return {"pybricks": types.ModuleType("pybricks"), "pybricks.parameters": parameters,
                "pybricks.tools": tools, "urandom": urandom, **devices}


def _run(text: str, fake: _Fake, monkeypatch: pytest.MonkeyPatch) -> None:
    for name, mod in fake.modules().items():
        monkeypatch.setitem(sys.modules, name, mod)
    code = compile(text, "<exported>", "exec")
    try:
        exec(code, {"__name__": "__main__"})  # our own generated program, in a test
    except _Stop:
        pass


PROGRAM = asm(
    "gene 0: repeat (2) {\n OnFwd(OUT_A);\n OnRev(OUT_C);\n Wait(50);\n Off(OUT_A);\n Wait(Random(50));\n}\n"
    "gene 1: repeat (3) {\n if (S1 < S3) goto gene_2; else goto gene_3;\n}\n"
    "gene 2: repeat (1) {\n if (BUMPED) goto gene_3; else goto end;\n}\n"
    "gene 3: forever {\n OnFwd(OUT_C);\n Wait(10);\n if (BUMPED && S1 > S3) goto end; else goto gene_3;\n}\n"
)


def test_the_fake_robot_sees_the_chromosomes_commands(monkeypatch: pytest.MonkeyPatch) -> None:
    # right brighter, bumper free: gene 0 twice, S1<S3 turns clockwise and takes gene 2,
    # BUMPED is false: halt, both motors braked
    fake = _Fake(s1=20, s3=40, pressed=False, randoms=[7, 50])
    _run(to_pybricks(PROGRAM), fake, monkeypatch)
    gene0 = [("dc", "A", 100), ("dc", "B", -100), ("wait", 500), ("brake", "A")]
    assert fake.log == (gene0 + [("wait", 70)] + gene0 + [("wait", 500)]
                        + [("dc", "A", 100), ("dc", "B", -100), ("wait", 300), ("dc", "A", 100), ("dc", "B", 100)]
                        + [("brake", "A"), ("brake", "B")])
    assert fake.ports["A"] == ("Motor", "ccw") and fake.ports["B"] == ("Motor", "cw")
    assert fake.ports["E"] == ("ForceSensor",)


def test_the_fake_robot_turns_left_then_loops_until_bumped_with_the_left_brighter(monkeypatch: pytest.MonkeyPatch) -> None:
    fake = _Fake(s1=60, s3=40, pressed=False, randoms=[0, 0], budget_ms=2000)
    _run(to_pybricks(PROGRAM, setup=setup_for("ev3")), fake, monkeypatch)
    turn = [("dc", "B", -100), ("dc", "C", 100), ("wait", 300), ("dc", "B", 100), ("dc", "C", 100)]
    start = 2 * 4 + 2  # gene 0's two passes: 4 commands and the random wait each
    assert fake.log[start:start + 5] == turn
    # gene 3 forever: OnFwd(OUT_C), Wait(10), not bumped: again, until the budget runs out
    assert fake.log[start + 5:start + 9] == [("dc", "C", 100), ("wait", 100)] * 2
    assert fake.ports["S2"] == ("TouchSensor",)


def test_ports_and_sensor_kinds_are_configurable_and_checked() -> None:
    text = to_pybricks(PROGRAM, setup=setup_for("primehub", {"left_motor": "F", "light_mode": "reflection"}))
    assert "left = Motor(Port.F, Direction.COUNTERCLOCKWISE)" in text and "light_left.reflection()" in text
    with pytest.raises(InputError, match="left_motor"):
        setup_for("ev3", {"left_motor": "F"}, "ports.toml")
    with pytest.raises(InputError, match="share a port"):
        setup_for("primehub", {"bumper": "A"}, "ports.toml")
    with pytest.raises(InputError, match="unknown key"):
        setup_for("primehub", {"wheel": "A"}, "ports.toml")
    with pytest.raises(InputError, match="unknown hub"):
        setup_for("rcx")


@pytest.mark.parametrize("hub, ports", [("cityhub", "A, B"), ("essentialhub", "A, B"), ("technichub", "A, B, C, D")])
def test_ports_the_hub_lacks_are_refused(hub: str, ports: str) -> None:
    with pytest.raises(InputError) as err:
        setup_for(hub, None, "--hub")
    assert f"{hub} has ports {ports}" in err.value.message
    with pytest.raises(InputError) as err:
        setup_for("technichub", {"left_motor": "A", "right_motor": "B", "left_light": "C", "right_light": "D",
                                 "bumper": "E"}, "ports.toml")
    assert err.value.where == "key 'bumper'" and "technichub has ports A, B, C, D" in err.value.message


def test_two_devices_on_one_port_name_the_key() -> None:
    with pytest.raises(InputError) as err:
        setup_for("primehub", {"bumper": "A"}, "ports.toml")
    assert err.value.where == "key 'bumper'" and "left_motor" in err.value.message
