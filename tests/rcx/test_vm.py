"""The virtual RCX, opcode by opcode, against what ``nqc -L`` lists."""

from __future__ import annotations

import re

import pytest

from cga.export.nqc import to_nqc
from cga.program import Program
from cga.randomness import RandomStream
from cga.rcx.compiler import compile_nqc, list_nqc
from cga.rcx.image import Fragment, RcxImage, parse_rcx
from cga.rcx.vm import OPCODES, VirtualRCX, VMError, jump_target
from cga.world.arena import Arena
from cga.world.robot import RobotModel
from cga.world.simulation import Simulation
from tests.helpers import asm, require_tool

_LINE = re.compile(r"^(\d{3,}) (\w+)\s+(.*?)\s+((?:[0-9a-f]{2} )+)$")
SETUP = "SetSensor(SENSOR_1, SENSOR_LIGHT); SetSensor(SENSOR_2, SENSOR_TOUCH); SetSensor(SENSOR_3, SENSOR_LIGHT);"


def _listing(source: str) -> list[tuple[int, str, str, bytes]]:
    """(address, name, operands, bytes) of each opcode ``nqc -TRCX -L`` lists."""
    rows = []
    for line in list_nqc(source).splitlines():
        m = _LINE.match(line)
        if m:
            rows.append((int(m[1]), m[2], m[3], bytes.fromhex(m[4])))
    return rows


def _run(body: str, arena: Arena | None = None, robot: RobotModel | None = None, key: int = 5,
         setup: str = SETUP) -> tuple[VirtualRCX, Simulation, RandomStream]:
    image = parse_rcx(compile_nqc(f"task main()\n{{\n{setup}\n{body}\n}}\n"))
    sim = Simulation(arena or Arena("empty", ()), robot or RobotModel(), record=True)
    rnd = RandomStream(key)
    vm = VirtualRCX(image, sim, rnd)
    vm.halted = vm.run()  # type: ignore[attr-defined]
    return vm, sim, rnd


LONG = "\n".join(["Wait(1);"] * 40)
#: An ``if`` whose body (33 waits, 132 bytes) makes ``nqc`` write a chk with offset 133.
LONG_IF = "if (SENSOR_1 < SENSOR_3) {" + " Wait(1);" * 33 + " } Wait(2);"
CORPUS = [
    "gene_0: OnFwd(OUT_A); OnRev(OUT_C); Off(OUT_A); Wait(50); Wait(Random(50));"
    " if (SENSOR_2 == 1) goto gene_0; goto end; end: Off(OUT_A+OUT_C);",
    "top: if (SENSOR_2 == 1 && SENSOR_1 < SENSOR_3) goto top; if (SENSOR_1 > SENSOR_3) {Fwd(OUT_A);} goto top;",
    # far jumps: chkl and jmpl
    f"top: if (SENSOR_1 < SENSOR_3) goto far; {LONG} far: Wait(2); goto top; {LONG} goto far;",
    "until (SENSOR_2 == 1);",
    LONG_IF,
]


def _listed_target(addr: int, name: str, operands: str) -> int:
    """The jump target that ``nqc -L`` prints for the opcode at ``addr``.

    The reference makes a ``chk`` offset unsigned (0..255, forward only), but the
    listing adds it as a signed byte: an offset of 128..255 prints 256 too low.
    """
    listed = int(operands.rsplit(",", 1)[-1] if "," in operands else operands)
    if name == "chk" and listed < addr + 6:
        listed += 256
    return listed


def test_every_listed_opcode_has_the_vms_name_length_and_jump_target(figure1: Program) -> None:
    require_tool("nqc")
    sources = [to_nqc(figure1)] + [f"task main()\n{{\n{SETUP}\n{b}\n}}\n" for b in CORPUS]
    seen = set()
    far_chk = False
    for source in sources:
        rows = _listing(source)
        code = parse_rcx(compile_nqc(source)).task().code
        for addr, name, operands, raw in rows:
            assert code[addr:addr + len(raw)] == raw
            assert OPCODES[raw[0]] == (name, len(raw)), f"{name} at {addr}"
            seen.add(name)
            if name in ("jmp", "jmpl", "chk", "chkl"):
                listed = _listed_target(addr, name, operands)
                assert jump_target(code, addr) == listed, f"{name} at {addr}: {operands}"
                far_chk |= name == "chk" and code[addr + 6] >= 128
    assert seen == {"pwr", "dir", "out", "sent", "senm", "wait", "chk", "chkl", "jmp", "jmpl"}
    assert far_chk  # LONG_IF: a chk offset of 128..255 was compared


@pytest.mark.parametrize(("heading", "taken"), [(235.0, True), (215.0, False)])  # S1 20 < S3 41, or not
def test_a_chk_with_an_offset_above_127_jumps_forward(heading: float, taken: bool) -> None:
    # chk 85 49 09 00 00 02 85: skip the 33 waits of the body, 133 bytes on, if S1 >= S3
    require_tool("nqc")
    vm, sim, _ = _run(LONG_IF, Arena("empty", (), start=(285.0, 285.0, heading)))
    assert bytes.fromhex("85 49 09 00 00 02 85") in vm.image.task().code
    assert sim.clock == vm.executed * 32 + (33 + 2 if taken else 2) * 100


def test_out_and_dir_drive_the_wheels() -> None:
    require_tool("nqc")
    vm, sim, _ = _run("OnRev(OUT_A); OnFwd(OUT_C); Wait(45);")
    assert sim.motors == [-1, 1] and sim.power == [True, True] and sim.forward == [False, True]
    vm, sim, _ = _run("OnFwd(OUT_A+OUT_C); Toggle(OUT_C); Off(OUT_A);")
    assert sim.motors == [0, -1]
    assert vm.histogram == {"pwr": 1, "dir": 3, "out": 2, "sent": 3, "senm": 3}


def test_opcode_time_and_wait_ticks() -> None:
    require_tool("nqc")
    robot = RobotModel()
    vm, sim, _ = _run("Wait(45); Wait(5);", setup="")
    # pwr, dir, two waits: 4 opcodes of 3.2 ms, and 50 ticks of 10 ms
    assert vm.executed == 4 and sim.clock == 4 * robot.opcode_quanta + 50 * 100
    assert vm.halted  # type: ignore[attr-defined]


def test_random_comes_from_the_evaluations_stream() -> None:
    require_tool("nqc")
    vm, sim, rnd = _run("Wait(Random(50)); Wait(Random(50)); Wait(Random(7));", setup="", key=99)
    ref = RandomStream(99)
    ticks = ref.randint(50) + ref.randint(50) + ref.randint(7)
    assert rnd.draws == 3 and sim.clock == 5 * 32 + ticks * 100


@pytest.mark.parametrize(("start", "body", "taken"), [
    ((285.0, 285.0, 235.0), "if (SENSOR_1 < SENSOR_3) goto yes; goto no;", True),   # S1 20, S3 41
    ((285.0, 285.0, 215.0), "if (SENSOR_1 < SENSOR_3) goto yes; goto no;", False),  # facing the brighter S1
    ((285.0, 285.0, 235.0), "if (SENSOR_1 <= 20) goto yes; goto no;", True),
    ((285.0, 285.0, 235.0), "if (SENSOR_1 >= 21) goto yes; goto no;", False),
    ((285.0, 285.0, 235.0), "if (SENSOR_3 == 41) goto yes; goto no;", True),
    ((285.0, 285.0, 235.0), "if (SENSOR_3 != 41) goto yes; goto no;", False),
    ((285.0, 285.0, 235.0), "if (SENSOR_2 == 1) goto yes; goto no;", False),
    ((5e-7, 150.0, 180.0), "if (SENSOR_2 == 1) goto yes; goto no;", True),           # against the west wall
])
def test_chk_reads_the_simulated_sensors(start: tuple[float, float, float], body: str, taken: bool) -> None:
    require_tool("nqc")
    vm, sim, _ = _run(body + " yes: Wait(1); goto done; no: Wait(2); done: ;", Arena("empty", (), start=start))
    assert sim.clock == vm.executed * 32 + (100 if taken else 200)


def test_a_chk_reads_both_light_sensors_with_one_sample(monkeypatch: pytest.MonkeyPatch) -> None:
    require_tool("nqc")
    calls = []
    real = Simulation.light

    def counting(self: Simulation) -> tuple[int, int]:
        calls.append(self.clock)
        return real(self)

    monkeypatch.setattr(Simulation, "light", counting)
    _run("if (SENSOR_1 < SENSOR_3) Wait(1); if (SENSOR_1 > SENSOR_3) Wait(1);")
    # two chk opcodes, one sample of both sensors each, one opcode (32 quanta) apart or more
    assert len(calls) == 2 and calls[1] - calls[0] >= 32


@pytest.mark.parametrize(("body", "message"), [
    ("PlayTone(440, 10);", r"address 28: unknown opcode \(0x23\)"),
    ("int x; x = 3;", r"address 28: unknown opcode \(0x14\)"),
    ("Float(OUT_A);", r"address 28: out \(0x21\): float mode is not modelled"),
    ("SetPower(OUT_A, 3);", r"address 28: pwr \(0x13\): power 3 is not modelled"),
    ("repeat (2) { Wait(1); }", r"address 28: unknown opcode \(0x82\)"),
])
def test_anything_else_fails_loudly_naming_the_opcode_and_address(body: str, message: str) -> None:
    require_tool("nqc")
    with pytest.raises(VMError, match=message):
        _run("Wait(1); " + body)


def test_a_sensor_read_before_set_up_fails() -> None:
    require_tool("nqc")
    with pytest.raises(VMError, match="input 1 is read before it is set up as light in percent mode"):
        _run("if (SENSOR_1 < SENSOR_3) Wait(1);", setup="")


def test_the_exported_program_runs_to_the_timer_or_halts_with_motors_off() -> None:
    require_tool("nqc")
    prog = asm("gene 0: repeat (1) {\n OnFwd(OUT_A);\n OnFwd(OUT_C);\n Wait(100);\n}")
    image = parse_rcx(compile_nqc(to_nqc(prog)))
    sim = Simulation(Arena("empty", ()), RobotModel())
    vm = VirtualRCX(image, sim, RandomStream(0))
    assert vm.run() and sim.motors == [0, 0]
    # 8 start, 2+2 motors, 1 wait, 1 Off at the end
    assert vm.executed == 14 and sim.clock == 14 * 32 + 100 * 100


def test_damaged_bytecode_stops_with_a_vm_error_or_runs_never_anything_else(figure1: Program) -> None:
    # 400 images of Figure 1 with 1-3 bytes of code changed: each runs to its end or the
    # (short) timer, or raises VMError; no IndexError, struct.error or endless loop
    require_tool("nqc")
    import numpy as np

    from cga.errors import InputError
    from cga.world.arena import load_layout

    data = compile_nqc(to_nqc(figure1))
    code_at, length = 16, parse_rcx(data).task().code.__len__()
    rng = np.random.default_rng(2024)
    robot = RobotModel(timer_ticks=300.0)
    outcomes = {"ran": 0, "VMError": 0, "InputError": 0}
    for _ in range(400):
        bad = bytearray(data)
        for pos in rng.integers(code_at, code_at + length, size=int(rng.integers(1, 4))):
            bad[pos] = int(rng.integers(0, 256))
        try:
            image = parse_rcx(bytes(bad))
            sim = Simulation(load_layout("2"), robot)
            VirtualRCX(image, sim, RandomStream(1)).run()
            outcomes["ran"] += 1
        except VMError:
            outcomes["VMError"] += 1
        except InputError:
            outcomes["InputError"] += 1
    assert outcomes["ran"] > 0 and outcomes["VMError"] > 0
