"""The virtual RCX, opcode by opcode, against what ``nqc -L`` lists."""

from __future__ import annotations

import re

import pytest

from cga.robot.export.nqc import to_nqc
from cga.machine.program import Program
from cga.randomness import RandomStream
from cga.robot.rcx.compiler import compile_nqc, list_nqc
from cga.robot.rcx.image import Fragment, RcxImage, parse_rcx
from cga.robot.rcx.vm import OPCODES, VirtualRCX, VMError, jump_target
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
    return _execute(image, arena, robot, key)


def _execute(image: RcxImage, arena: Arena | None = None, robot: RobotModel | None = None,
             key: int = 5) -> tuple[VirtualRCX, Simulation, RandomStream]:
    sim = Simulation(arena or Arena("empty", ()), robot or RobotModel(), record=True)
    rnd = RandomStream(key)
    vm = VirtualRCX(image, sim, rnd)
    vm.halted = vm.run()  # type: ignore[attr-defined]
    return vm, sim, rnd


#: What ``SETUP`` compiles to: light/percent on inputs 1 and 3, touch/boolean on 2.
SETUP_CODE = "32 00 03 42 00 80 32 01 01 42 01 20 32 02 03 42 02 80"
#: The robot at the start of the empty arena, turned so that S1 reads 20 and S3 41.
S1_20_S3_41 = Arena("empty", (), start=(285.0, 285.0, 235.0))


def _run_code(hex_code: str, arena: Arena | None = None,
              robot: RobotModel | None = None) -> tuple[VirtualRCX, Simulation, RandomStream]:
    """Run task 0 made of the bytes ``hex_code`` (written as ``nqc -L`` lists them)."""
    return _execute(RcxImage(0, (Fragment(0, 0, bytes.fromhex(hex_code)),), ()), arena, robot)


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


# ---------------------------------------------------------------------------------------
# Proudfoot's opcode reference ("RCX Internals"; bricks-rs/rcx opcodes.yaml), rule by rule,
# on bytecode that nqc does not write for our exports but a hand-written program may.
# Each test gives the bytes, the rule in a comment, and what the VM does with them.


def test_out_with_both_mode_bits_turns_the_outputs_on() -> None:
    # out: 0x80 on, 0x40 off, neither float; both bits set turns the outputs on.
    vm, sim, _ = _run_code("21 45 21 c5")  # out AC off; out AC with 0xc0
    assert sim.power == [True, True] and sim.motors == [1, 1]
    vm, sim, _ = _run_code("21 85 21 c1")  # on, then 0xc0 on A alone: stays on
    assert sim.power == [True, True]


def test_dir_with_both_mode_bits_flips_the_directions() -> None:
    # dir: 0x80 forward, 0x40 flip, neither reverse; both bits set flips, as 0x40 does.
    vm, sim, _ = _run_code("21 85 e1 85 e1 c1")  # on AC, forward AC, 0xc0 on A
    assert sim.forward == [False, True] and sim.motors == [-1, 1]
    vm, sim, _ = _run_code("21 85 e1 05 e1 c5 e1 c1")  # reverse AC, flip AC, flip A again
    assert sim.forward == [False, True]


@pytest.mark.parametrize(("kind", "mode"), [(0, 0x00), (1, 0x20), (2, 0xA0), (3, 0x80), (4, 0xE0)])
def test_sent_sets_the_types_default_mode(kind: int, mode: int) -> None:
    # sent: setting a type also sets the mode to that type's default: none raw, touch
    # boolean, temperature degrees C, light percent, rotation angle (mode << 5).
    vm, _, _ = _run_code(f"42 01 40 32 01 {kind:02x}")  # edge-count mode first, then the type
    assert vm.sensors == {1: (kind, mode)}


def test_sent_alone_sets_up_a_light_sensor_to_be_read() -> None:
    # SetSensorType(light) without SetSensorMode: percent mode, so the read is valid.
    # chk Input(0) >= Input(2) jumps over "wait 1" to "wait 2" when S1 20 >= S3 41 (no).
    vm, sim, _ = _run_code("42 00 00 32 00 03 32 02 03 85 49 09 00 00 02 05 43 02 01 00 43 02 02 00", S1_20_S3_41)
    assert vm.halted and sim.clock == vm.executed * 32 + 300  # type: ignore[attr-defined]
    require_tool("nqc")
    vm, sim, _ = _run("if (SENSOR_1 < SENSOR_3) Wait(1); Wait(2);", S1_20_S3_41,
                      setup="SetSensorType(SENSOR_1, SENSOR_TYPE_LIGHT); SetSensorType(SENSOR_3, SENSOR_TYPE_LIGHT);")
    assert vm.histogram.get("senm") is None and sim.clock == vm.executed * 32 + 300


def test_sent_after_senm_discards_the_mode() -> None:
    # light percent, then SetSensorType(touch): the mode is boolean again, not percent
    with pytest.raises(VMError, match=r"address 21: chk \(0x85\): input 1 is read before it is set up as light "
                                      r"in percent mode \(it is set up as switch in boolean mode\)"):
        _run_code(SETUP_CODE + " 32 00 01 85 49 09 00 00 02 05 43 02 01 00")


@pytest.mark.parametrize("op", ["85", "95"])
@pytest.mark.parametrize("high", [0x10, 0x20, 0x30])
def test_chk_reads_the_first_source_from_bits_0_to_3(op: str, high: int) -> None:
    # chk/chkl: bits 0-3 of the first operand byte are the first source, bits 6-7 the
    # relation; bits 4-5 carry nothing.  >= with source 9 (sensor) and 4 or 5 more bits.
    offset = "05" if op == "85" else "06 00"  # to the byte after the next wait
    first = f"{0x49 | high:02x}"
    for arena, skipped in ((S1_20_S3_41, False), (Arena("empty", (), start=(285.0, 285.0, 215.0)), True)):
        vm, sim, _ = _run_code(f"{SETUP_CODE} {op} {first} 09 00 00 02 {offset} 43 02 01 00 43 02 02 00", arena)
        assert sim.clock == vm.executed * 32 + (200 if skipped else 300), (arena.start, first)


@pytest.mark.parametrize("op", ["85", "95"])
@pytest.mark.parametrize(("operands", "message"), [
    # first value: any source but 4 (random) and 8 (program slot)
    ("04 09 0a 00 00", "first value: the reference allows any source but random and program slot"),
    ("08 09 00 00 00", "first value: the reference allows any source but random and program slot"),
    # second value: any source but 2 (constant), 4 (random) and 8 (program slot)
    ("09 02 00 00 05", "second value: the reference allows any source but constant, random and program"),
    ("02 04 05 00 0a", "second value: the reference allows any source but constant, random and program"),
    ("02 08 05 00 00", "second value: the reference allows any source but constant, random and program"),
])
def test_chk_refuses_the_sources_the_reference_forbids(op: str, operands: str, message: str) -> None:
    offset = "05" if op == "85" else "06 00"  # to the byte after the next wait
    with pytest.raises(VMError, match=f"address 18: chkl? \\(0x{op}\\): .*{message}"):
        _run_code(f"{SETUP_CODE} {op} {operands} {offset} 43 02 01 00", S1_20_S3_41)


@pytest.mark.parametrize("level", ["08", "09", "ff"])
def test_pwr_above_7_is_ignored(level: str) -> None:
    # pwr: levels 0..7 set the power; any other level leaves it as it was.
    vm, sim, _ = _run_code(f"13 05 02 07 21 85 13 05 02 {level} 43 02 0a 00")
    assert vm.halted and vm.executed == 4 and sim.clock == 4 * 32 + 1000  # type: ignore[attr-defined]
    assert sim.motors == [1, 1]


def test_pwr_below_7_is_still_not_modelled() -> None:
    with pytest.raises(VMError, match=r"address 0: pwr \(0x13\): power 6 is not modelled"):
        _run_code("13 05 02 06")


def test_pwr_refuses_a_sensor_as_the_level() -> None:
    # pwr: the level comes from a variable, a constant or Random (sources 0, 2, 4) only.
    with pytest.raises(VMError, match=r"address 18: pwr \(0x13\): .*the reference allows only variable, constant "
                                      r"and random"):
        _run_code(SETUP_CODE + " 13 05 09 00", S1_20_S3_41)


@pytest.mark.parametrize(("data", "ticks"), [("ff ff", 0), ("00 80", 0), ("00 00", 0), ("ff 7f", 32767)])
def test_wait_reads_a_signed_delay_and_a_negative_one_is_over_at_once(data: str, ticks: int) -> None:
    # wait: the delay is a signed 16-bit count of 10 ms; a negative delay has already
    # passed, so the wait ends at once (the opcode's own 3.2 ms still count).
    vm, sim, _ = _run_code(f"43 02 {data} 43 02 01 00", robot=RobotModel(timer_ticks=40000.0))
    assert vm.halted and sim.clock == 2 * 32 + (ticks + 1) * 100  # type: ignore[attr-defined]


def test_nqc_writes_wait_minus_1_as_the_vm_reads_it() -> None:
    require_tool("nqc")
    vm, sim, _ = _run("Wait(-1); Wait(3);", setup="")
    assert bytes.fromhex("43 02 ff ff 43 02 03 00") in vm.image.task().code
    assert vm.halted and sim.clock == vm.executed * 32 + 300  # type: ignore[attr-defined]


def test_wait_refuses_random_with_a_negative_maximum() -> None:
    # Random(n) gives 0..n; the reference defines no range for n below 0.
    with pytest.raises(VMError, match=r"address 0: wait \(0x43\): Random\(-2\) has no range"):
        _run_code("43 04 fe ff")


@pytest.mark.parametrize(("code", "message"), [
    # allowed by the reference, but the simulated robot has no timers and the VM no variables
    ("85 01 09 00 00 00 05", r"chk \(0x85\): operand source 1 \(timer\) is not modelled"),
    ("85 49 01 00 00 00 05", r"chk \(0x85\): operand source 1 \(timer\) is not modelled"),
    ("43 00 01 00", r"wait \(0x43\): operand source 0 \(variable\) is not modelled"),
    # no such source on the RCX 1.0 firmware: 5, and the RCX 2.0 10 ms timer 26
    ("85 05 09 00 00 00 05", r"chk \(0x85\): operand source 5 is not an RCX 1.0 source"),
    ("43 1a 00 00", r"wait \(0x43\): operand source 26 is not an RCX 1.0 source"),
])
def test_sources_the_vm_does_not_model_are_named(code: str, message: str) -> None:
    with pytest.raises(VMError, match=r"address 18: " + message):
        _run_code(f"{SETUP_CODE} {code}", S1_20_S3_41)
