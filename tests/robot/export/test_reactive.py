"""Reactive controllers' translations (issue 23): NQC and NXC compiled by the real
``nqc`` and ``nbc``, the RCX bytecode per step as the simulator charges it, Pybricks
run against the fake API of ``test_pybricks``, a policy's table packed exactly."""

from __future__ import annotations

import ast
import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from cga.controllers.network import tabulate
from cga.controllers.reactive import MOTOR_SIGNS, ReactiveController, Sensing, state_of
from cga.controllers.segments import SEGMENT_PER_STATE, SINGLE_LOOP
from cga.errors import InputError
from cga.robot.export import export
from cga.robot.export.nqc import NQC
from cga.robot.export.reactive import packed_table, policy_table, write_segments
from cga.robot.export.pybricks import setup_for
from cga.robot.rcx.compiler import compile_nqc, list_nqc
from cga.robot.rcx.image import parse_rcx
from tests.robot.export.test_pybricks import _Fake, _run
from tests.helpers import require_tool


def _segments(n: int, seed: int) -> list[ReactiveController]:
    rng = np.random.default_rng(seed)
    return [kind.controller(g) for kind in (SINGLE_LOOP, SEGMENT_PER_STATE) for g in kind.random(rng, n)]


def _policy(seed: int) -> ReactiveController:
    return ReactiveController.policy(tabulate(np.random.default_rng(seed).normal(size=(1, 26)), 4)[0], 20)


@pytest.mark.parametrize("target", ["RCX", "RCX2"])
def test_segment_exports_compile_with_nqc_within_the_rcx_limits(target: str) -> None:
    require_tool("nqc")
    for i, c in enumerate(_segments(10, 5)):
        image = parse_rcx(compile_nqc(export(c, "nqc"), target), f"controller {i}")
        assert [(f.kind, f.number) for f in image.fragments] == [(0, 0)]
        assert [s.kind for s in image.symbols] == [0], "no variables: the program counter holds the state"
        assert len(image.task().code) < 6000


def test_rcx_and_rcx2_give_the_same_bytecode() -> None:
    require_tool("nqc")
    c = _segments(1, 6)[1]
    assert list_nqc(export(c, "nqc"), "RCX") == list_nqc(export(c, "nqc"), "RCX2")


def _opcodes(listing: str) -> list[str]:
    """The listing's opcodes in address order, a long jump or test named as the short one."""
    names = [m.group(1) for m in re.finditer(r"^\d{3,} (\w+)", listing, re.M)]
    return [{"jmpl": "jmp", "chkl": "chk"}.get(n, n) for n in names]


def test_a_segment_step_is_three_sensing_opcodes_then_the_motors_and_the_wait() -> None:
    """What docs/model.md item 50 charges, read off nqc's listing of one state's code."""
    require_tool("nqc")
    actions = np.zeros((4, 1, 3), dtype=np.int16)
    actions[:, 0] = [(1, 0, 10), (-1, 1, 20), (0, 0, 30), (1, 1, 40)]
    c = ReactiveController(Sensing.BRIGHTER, actions, [1, 1, 1, 1])
    ops = _opcodes(list_nqc(export(c, "nqc")))
    assert ops[:8] == ["pwr", "dir", "sent", "senm", "sent", "senm", "sent", "senm"]
    tree = ["chk", "chk", "jmp", "jmp", "chk", "jmp", "jmp"]  # every path: chk, chk, one jmp
    motors = {1: ["dir", "out"], -1: ["dir", "out"], 0: ["out"]}
    expected = ops[:8] + tree
    for left, right, _ in actions[:, 0]:
        expected += motors[int(left)] + motors[int(right)] + ["wait"] + tree
    assert ops == expected


def test_the_open_loop_jumps_back_once_a_cycle() -> None:
    require_tool("nqc")
    actions = np.array([[(1, 1, 10), (0, -1, 5), (0, 0, 7)]], dtype=np.int16)
    ops = _opcodes(list_nqc(export(ReactiveController(Sensing.NONE, actions, [3]), "nqc")))
    assert ops[8:] == ["dir", "out", "dir", "out", "wait", "out", "dir", "out", "wait", "out", "out", "wait", "jmp"]


def test_segment_and_policy_exports_compile_with_nbc(tmp_path: Path) -> None:
    nbc = require_tool("nbc")
    for i, c in enumerate(_segments(2, 7) + [_policy(1)]):
        src = tmp_path / f"c{i}.nxc"
        src.write_text(export(c, "nxc"))
        proc = subprocess.run([nbc, "-q", "-sm-", f"-O={tmp_path / f'c{i}.rxe'}", str(src)],
                              capture_output=True, text=True, timeout=120)
        assert proc.returncode == 0, f"controller {i}: {proc.stdout} {proc.stderr}"
        assert (tmp_path / f"c{i}.rxe").stat().st_size > 0


def test_the_packed_table_holds_every_states_action() -> None:
    c = _policy(2)
    table, packed = policy_table(c), packed_table(c)
    assert len(packed) == 10201 and len(set(table)) > 2
    for s in range(len(table)):
        assert (packed[s // 2] >> (4 * (s % 2))) & 15 == table[s]
        assert MOTOR_SIGNS[table[s]] == c.action(s, 0)[:2]
    text = export(c, "nxc")
    values = [int(v, 16) for v in re.findall(r"0x([0-9a-f]{2})", text.split("byte POLICY[] = {")[1].split("};")[0])]
    assert bytes(values) == packed


def test_the_rcx_cannot_hold_a_policy_and_says_why() -> None:
    with pytest.raises(InputError, match="20,402 states.*no arrays and 32 variables") as err:
        export(_policy(3), "nqc", source="cell/best.json")
    assert err.value.path == "cell/best.json"
    with pytest.raises(ValueError):
        write_segments(_policy(3), NQC)


def _pybricks_sources() -> dict[str, str]:
    hubs = ["primehub", "ev3", "inventorhub"]
    return {f"c{i}.py": export(c, "pybricks", setup=setup_for(hubs[i % 3]))
            for i, c in enumerate(_segments(2, 8) + [_policy(4)])}


def test_pybricks_exports_parse_and_type_check_against_the_stubs(tmp_path: Path) -> None:
    sources = _pybricks_sources()
    for name, text in sources.items():
        ast.parse(text, name)
    pytest.importorskip("mypy")
    pytest.importorskip("pybricks")
    files = []
    for name, text in sources.items():
        (tmp_path / name).write_text(text)
        files.append(str(tmp_path / name))
    proc = subprocess.run([sys.executable, "-m", "mypy", "--strict", "--cache-dir", str(tmp_path / ".mypy"), *files],
                          capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stdout + proc.stderr


def _commands(left: int, right: int, ticks: int) -> list[tuple[object, ...]]:
    def one(port: str, sign: int) -> tuple[object, ...]:
        return ("dc", port, 100 * sign) if sign else ("brake", port)

    return [one("A", left), one("B", right), ("wait", 10 * ticks)]


@pytest.mark.parametrize("s1, s3, pressed", [(20, 40, False), (60, 40, False), (10, 90, True), (50, 50, True)])
def test_the_fake_hub_runs_the_states_segment_in_a_cycle(monkeypatch: pytest.MonkeyPatch, s1: int, s3: int,
                                                        pressed: bool) -> None:
    c = _segments(1, 9)[1]
    state = state_of(Sensing.BRIGHTER, s1, s3, pressed)
    cycle = [c.action(state, i) for i in range(int(c.lengths[state]))]
    budget = sum(10 * t for *_, t in cycle) * 2 - 1  # two cycles, stopped in the last wait
    fake = _Fake(s1=s1, s3=s3, pressed=pressed, randoms=[], budget_ms=budget)
    _run(export(c, "pybricks"), fake, monkeypatch)
    assert fake.log == [cmd for a in cycle * 2 for cmd in _commands(*a)]


@pytest.mark.parametrize("s1, s3, pressed", [(0, 0, False), (100, 3, True), (37, 64, False)])
def test_the_fake_hub_looks_the_policy_up_and_holds_it_for_the_period(monkeypatch: pytest.MonkeyPatch, s1: int,
                                                                       s3: int, pressed: bool) -> None:
    c = _policy(5)
    fake = _Fake(s1=s1, s3=s3, pressed=pressed, randoms=[], budget_ms=199)
    _run(export(c, "pybricks"), fake, monkeypatch)
    assert fake.log == _commands(*c.action(state_of(Sensing.READING, s1, s3, pressed), 0))
