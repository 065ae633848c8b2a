"""Reactive controllers as code for real robots: NQC, NXC and Pybricks (issue 23, §VI).

A :class:`cga.controllers.reactive.ReactiveController` (the single-loop and the
segment CGAs' segments, a network's policy table) runs a sense-act loop
(:mod:`cga.controllers.reactive_executor`).  The translations:

* **Segments, NQC and NXC** (:func:`write_segments`): the RCX has no arrays and
  32 variables, so the program counter holds the state: a label per action of
  each state's segment.  An action sets OUT_A, then OUT_C (``OnFwd``/``OnRev``
  or ``Off``), then waits.  Before each action a controller that senses reads
  the bumper (one ``chk``), then the light sensors (one ``chk``) and jumps
  (one ``jmp``) to the action: the next of its segment if the state held, else
  the first of the new state's.  The open loop (one state, no sensing) writes
  its actions in order and jumps back after the last.  These are the bytecodes
  the simulator charges (``docs/model.md`` item 50); the tests compile the files
  with ``nqc`` and run them in the virtual RCX against the simulator.
* **Segments, Pybricks** (:func:`segments_pybricks`): the segments as a tuple and
  the same loop in Python.
* **A policy over the whole reading** (a CMA-ES or NEAT network, 20,402 states):
  NQC cannot hold it (:func:`refusal`).  NXC and Pybricks get the **table**, not the
  network: 9 actions fit 4 bits, so two states a byte (10,201 bytes), read as
  ``(S1 * 101 + S3) * 2 + bumped`` and held for the control period (0.2 s by
  default) as in the simulator.  The table is what the simulator ran, exactly;
  the network on the brick would round its floats differently near the
  thresholds.
"""

from __future__ import annotations

from cga.controllers.reactive import (LIGHT_LEVELS, MOTOR_WORDS, STATES, ReactiveController,
                                      Sensing, action_index, state_name)
from cga.robot.export.dialect import Dialect, header_words
from cga.robot.export.pybricks import PybricksSetup, devices, header, sensors, setup_for
from cga.machine.isa import Motor, MotorMode

__all__ = ["write_segments", "policy_nxc", "segments_pybricks", "policy_pybricks", "refusal", "packed_table",
           "policy_table"]

_MODE = {1: MotorMode.FWD, -1: MotorMode.REV, 0: MotorMode.OFF}
_COMMENT_COLUMN = 40
_SENSING_WORDS = {Sensing.NONE: "open loop (no sensing): one cycle of actions",
                  Sensing.BRIGHTER: "a segment of actions for each of bumper x (S1 < S3), 4 states",
                  Sensing.READING: "a policy over the whole reading (S1, S3, bumper): 20,402 states",
                  Sensing.RECURRENT: "a recurrent network over the reading (S1, S3, bumper)"}


def refusal(controller: ReactiveController, target: str) -> str | None:
    """Why ``target`` cannot hold ``controller``, in one sentence; None if it can."""
    if controller.sensing is Sensing.RECURRENT:
        return ("a recurrent network has no export yet: its step is not written for a brick (the RCX has no "
                "floating point; an NXC or Pybricks translation would have to reproduce the C library's tanh "
                "bit for bit to run as simulated)")
    if target == "nqc" and controller.sensing is Sensing.READING:
        return (f"a policy over the whole reading has {STATES[Sensing.READING]:,} states, and the RCX has no "
                "arrays and 32 variables: export it with --target nxc or --target pybricks (the NXT and the hubs "
                "hold its table)")
    return None


def _line(statement: str, comment: str = "") -> str:
    text = "  " + statement
    if comment:
        text = f"{text.ljust(_COMMENT_COLUMN - 2)}  // {comment}" if statement else f"  // {comment}"
    return text


def _label(state: int, index: int) -> str:
    return f"state{state}_action{index}"


def _action_words(left: int, right: int, ticks: int) -> str:
    return f"A {MOTOR_WORDS[left]}, C {MOTOR_WORDS[right]}, {ticks} ticks"


def _head(d: Dialect, controller: ReactiveController, meta: dict[str, object] | None, version: int) -> list[str]:
    known = header_words(meta)
    out = [f"// cga export, format {version}: {d.title}"]
    if known:
        out.append(f"// {known}")
    out += [f"// {n}" if n else "//" for n in d.notes]
    return out + ["", f"// A reactive controller: {_SENSING_WORDS[controller.sensing]}."]


def _sense(d: Dialect, targets: list[str]) -> list[str]:
    """Read the bumper, then the light sensors, and go to ``targets[state]`` (3 opcodes on the RCX)."""
    return [_line(f"if ({d.bumped}) {{", "read the bumper (chk), then the light sensors (chk); jump"),
            _line(f"  if (SENSOR_1 < SENSOR_3) goto {targets[3]};"), _line(f"  goto {targets[2]};"), _line("}"),
            _line(f"if (SENSOR_1 < SENSOR_3) goto {targets[1]};"), _line(f"goto {targets[0]};")]


def write_segments(controller: ReactiveController, d: Dialect, meta: dict[str, object] | None = None,
                   version: int = 1) -> str:
    """A single-loop or segment controller (``Sensing.NONE`` or ``BRIGHTER``) in dialect ``d``."""
    if controller.sensing is Sensing.READING:
        raise ValueError("a policy over the whole reading has no label-per-action translation")
    lengths = [int(n) for n in controller.lengths]
    senses = controller.sensing is Sensing.BRIGHTER
    out = _head(d, controller, meta, version)
    if senses:
        out += ["// Before each action it reads the bumper, then the light sensors: the state is",
                "// 2 * bumped + (S1 < S3). While the state holds, its segment runs in a cycle; a",
                "// new state starts its segment at the first action."]
    else:
        out.append("// The actions run in a cycle, forever; the sensors are set up but never read.")
    out += ["", "task main()", "{"]
    out += [_line(s) for s in d.setup]
    if senses:
        out += ["", _line("", "the first reading picks the first state")]
        out += _sense(d, [_label(s, 0) for s in range(len(lengths))])
    for state, length in enumerate(lengths):
        out += ["", _line("", f"state {state} ({state_name(controller.sensing, state)}): "
                              f"{length} action{'s' if length != 1 else ''}")]
        for index in range(length):
            left, right, ticks = controller.action(state, index)
            out.append(f"{_label(state, index)}:")
            out.append(_line(d.motor(Motor.A, _MODE[left]),
                             f"action {index + 1} of {length}: {_action_words(left, right, ticks)}"))
            out += [_line(d.motor(Motor.C, _MODE[right])), _line(d.wait(ticks))]
            if senses:
                nxt = (index + 1) % length
                out += _sense(d, [_label(s, nxt if s == state else 0) for s in range(len(lengths))])
            elif index == length - 1:
                out.append(_line(f"goto {_label(0, 0)};", "back to the first action"))
    out.append("}")
    return "\n".join(out) + "\n"


def policy_table(controller: ReactiveController) -> list[int]:
    """A policy's action index (0..8, :data:`MOTOR_SIGNS`) of every state."""
    if controller.sensing is not Sensing.READING:
        raise ValueError("only a policy over the whole reading has a table")
    return [int(a) for a in action_index(controller.actions[:, 0, 0], controller.actions[:, 0, 1])]


def packed_table(controller: ReactiveController) -> bytes:
    """The table, two states a byte: state ``2 k`` in the low 4 bits of byte ``k``, ``2 k + 1`` in the high."""
    table = policy_table(controller)
    return bytes(table[k] | table[k + 1] << 4 for k in range(0, len(table), 2))


def _period(controller: ReactiveController) -> int:
    return int(controller.actions[0, 0, 2])


def policy_nxc(controller: ReactiveController, d: Dialect, meta: dict[str, object] | None = None,
               version: int = 1) -> str:
    """A policy as NXC: the packed table (:func:`packed_table`) in a byte array, and the loop."""
    packed = packed_table(controller)
    period = _period(controller)
    out = _head(d, controller, meta, version)
    out += [f"// Its table, not the network: {len(packed):,} bytes, two states a byte (state s in byte s / 2,",
            "// low 4 bits for even s), each an action index 3 * (A + 1) + (C + 1) of the signs",
            f"// -1 rev, 0 off, 1 fwd; every action is held {period} ticks ({10 * period} ms).", "",
            "byte POLICY[] = {"]
    for k in range(0, len(packed), 16):
        out.append("  " + ", ".join(f"0x{b:02x}" for b in packed[k:k + 16]) + ("," if k + 16 < len(packed) else ""))
    out += ["};", "", "void drive(byte port, int way)", "{",
            "  if (way > 0) OnFwd(port, 100);", "  else if (way < 0) OnRev(port, 100);", "  else Off(port);", "}",
            "", "task main()", "{"]
    out += [_line(s) for s in d.setup]
    out += [_line("int state;"), _line("int action;"), _line("while (true) {"),
            _line(f"  state = (SENSOR_1 * {LIGHT_LEVELS} + SENSOR_3) * 2;", "(S1 * 101 + S3) * 2 + bumped"),
            _line(f"  if ({d.bumped}) state = state + 1;"),
            _line("  action = (POLICY[state / 2] >> (4 * (state % 2))) & 15;"),
            _line("  drive(OUT_A, action / 3 - 1);"), _line("  drive(OUT_C, action % 3 - 1);"),
            _line(f"  {d.wait(period)}"), _line("}"), "}"]
    return "\n".join(out) + "\n"


def _py_drive() -> list[str]:
    return ["", "", "def drive(motor: Motor, sign: int) -> None:",
            '    """Full speed forward (1) or reverse (-1), or brake (0), as the RCX\'s Off."""',
            "    if sign:", "        motor.dc(100 * sign)", "    else:", "        motor.brake()"]


def segments_pybricks(controller: ReactiveController, meta: dict[str, object] | None = None,
                      setup: PybricksSetup | None = None, version: int = 1) -> str:
    """A single-loop or segment controller as Pybricks MicroPython: its segments as data, the loop."""
    if controller.sensing is Sensing.READING:
        raise ValueError("a policy over the whole reading is written by policy_pybricks")
    s = setup or setup_for("primehub")
    out = [*header(s, meta, version), f'"""A reactive controller: {_SENSING_WORDS[controller.sensing]}."""', "",
           *devices(s), "", "#: Each state's segment: (A sign, C sign, ticks of 10 ms) per action.", "SEGMENTS = ("]
    for state, length in enumerate(controller.lengths):
        actions = ", ".join(str(controller.action(state, i)) for i in range(int(length)))
        out.append(f"    ({actions}{',' if int(length) == 1 else ''}),  # {state_name(controller.sensing, state)}")
    out += [")", *sensors(s), *_py_drive(), "", "", "def state() -> int:"]
    if controller.sensing is Sensing.NONE:
        out += ['    """One state: the open loop reads nothing."""', "    return 0"]
    else:
        out += ['    """2 * bumped + (S1 < S3): the bumper first, then the light sensors."""',
                "    pressed = 1 if bumped() else 0", "    return 2 * pressed + (1 if s1() < s3() else 0)"]
    out += ["", "", "def main() -> None:",
            '    """While the state holds, its segment runs in a cycle; a new state starts at its first action."""',
            "    current = -1", "    index = 0", "    while True:", "        now = state()",
            "        if now != current:", "            current, index = now, 0",
            "        left_sign, right_sign, ticks = SEGMENTS[current][index]",
            "        drive(left, left_sign)", "        drive(right, right_sign)", "        wait(10 * ticks)",
            "        index = (index + 1) % len(SEGMENTS[current])", "", "", "main()"]
    return "\n".join(out) + "\n"


def policy_pybricks(controller: ReactiveController, meta: dict[str, object] | None = None,
                    setup: PybricksSetup | None = None, version: int = 1) -> str:
    """A policy as Pybricks MicroPython: the packed table (:func:`packed_table`) as bytes, the loop."""
    s = setup or setup_for("primehub")
    packed = packed_table(controller).hex()
    period = _period(controller)
    out = [*header(s, meta, version), f'"""A reactive controller: {_SENSING_WORDS[controller.sensing]}."""', "",
           *devices(s), "",
           f"#: Its table, not the network: {len(packed) // 2:,} bytes, two states a byte (state s in byte s // 2,",
           "#: low 4 bits for even s), each an action index 3 * (A + 1) + (C + 1) of the signs -1, 0, 1.",
           "POLICY = bytes.fromhex("]
    out += [f'    "{packed[k:k + 96]}"' for k in range(0, len(packed), 96)]
    out += [")", f"PERIOD_MS = {10 * period}  # every action is held {period} ticks", *sensors(s), *_py_drive(),
            "", "", "def main() -> None:", '    """Read, look the action up, hold it for the period; forever."""',
            "    while True:", "        pressed = 1 if bumped() else 0",
            f"        now = (s1() * {LIGHT_LEVELS} + s3()) * 2 + pressed",
            "        action = (POLICY[now // 2] >> (4 * (now % 2))) & 15",
            "        drive(left, action // 3 - 1)", "        drive(right, action % 3 - 1)",
            "        wait(PERIOD_MS)", "", "", "main()"]
    return "\n".join(out) + "\n"

