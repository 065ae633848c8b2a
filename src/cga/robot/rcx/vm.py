"""A virtual RCX: runs the bytecode that ``nqc -TRCX`` writes, inside the simulator.

It executes task 0 (``main``) of an :class:`cga.robot.rcx.image.RcxImage` one opcode
at a time against a :class:`cga.world.simulation.Simulation`: ``out`` and ``dir``
drive the simulated motors, sensor reads come from the simulated sensors, and
``Random(n)`` comes from the evaluation's :class:`cga.randomness.RandomStream`,
so a program and its translation see the same numbers.  Time is the brick's:
every opcode costs ``RobotModel.opcode_ticks`` (3.2 ms) and its effect lands at
the end of that time, and ``wait`` counts 10 ms ticks.  These are the rules the
reference executor follows (:mod:`cga.machine.executor`).

Opcodes (``../shared/reference/rcx-bytecode.md``; the tests check each against
``nqc -L`` listings): ``pwr`` 0x13, ``dir`` 0xe1, ``out`` 0x21, ``sent`` 0x32,
``senm`` 0x42, ``wait`` 0x43, ``chk`` 0x85, ``chkl`` 0x95, ``jmp`` 0x27,
``jmpl`` 0x72.  Sources: 2 constant, 4 random, 9 sensor value.

What each opcode accepts follows Kekoa Proudfoot's opcode reference ("RCX
Internals", the RCX 1.0 firmware), also for bytes that ``nqc`` never writes for
our exports: a source the reference forbids for an operand is refused, naming
the rule; what the reference defines but the simulator cannot represent
(another opcode or source, float mode, partial power, a sensor read before it
is set up as the robot has it) stops the run too.  Either way the error is a
:class:`VMError` naming the opcode and its address, never a guess
(``docs/model.md`` item 29 lists what is not modelled and why).
"""

from __future__ import annotations

import struct
from dataclasses import dataclass, field

from cga.randomness import RandomStream
from cga.robot.rcx.image import RcxImage
from cga.world.simulation import Simulation

__all__ = ["VMError", "VirtualRCX", "OPCODES", "SENSOR_TYPES", "SENSOR_MODES", "SOURCES", "jump_target"]

#: Opcode byte -> (name, length in bytes).
OPCODES: dict[int, tuple[str, int]] = {
    0x13: ("pwr", 4),
    0xE1: ("dir", 2),
    0x21: ("out", 2),
    0x32: ("sent", 3),
    0x42: ("senm", 3),
    0x43: ("wait", 4),
    0x85: ("chk", 7),
    0x95: ("chkl", 8),
    0x27: ("jmp", 2),
    0x72: ("jmpl", 3),
}
SENSOR_TYPES = {0: "none", 1: "switch", 2: "temperature", 3: "light", 4: "rotation"}
#: Mode byte (mode << 5, slope 0) -> name.
SENSOR_MODES = {0x00: "raw", 0x20: "boolean", 0x40: "edge count", 0x60: "pulse count", 0x80: "percent",
                0xA0: "celsius", 0xC0: "fahrenheit", 0xE0: "angle"}
#: The mode ``sent`` gives each sensor type (the reference: a new type resets the mode).
_DEFAULT_MODE = {0: 0x00, 1: 0x20, 2: 0xA0, 3: 0x80, 4: 0xE0}
#: What the simulated robot has on each input: (type, mode) it must be set up as.
_WIRED = {0: (3, 0x80), 1: (1, 0x20), 2: (3, 0x80)}
#: Operand source -> name, the RCX 1.0 sources (``rcx-bytecode.md``).
SOURCES = {0: "variable", 1: "timer", 2: "constant", 3: "motor status", 4: "random", 8: "program slot",
           9: "sensor value", 10: "sensor type", 11: "sensor mode", 12: "raw sensor value",
           13: "boolean sensor value", 14: "watch", 15: "message"}
_SRC_VARIABLE, _SRC_CONSTANT, _SRC_RANDOM, _SRC_PROGRAM, _SRC_SENSOR = 0, 2, 4, 8, 9
#: The sources the reference allows, per operand: (allowed sources, the rule in words).
#: ``pwr``'s level and ``wait``'s delay come from a variable, a constant or Random only;
#: ``chk``/``chkl`` may compare any source but these: no Random and no program slot on
#: either side, and no constant as the second value.
_ONLY_VALUES = frozenset({_SRC_VARIABLE, _SRC_CONSTANT, _SRC_RANDOM})
_RULE_ONLY_VALUES = "the reference allows only variable, constant and random"
_CHK_FIRST = frozenset(SOURCES) - {_SRC_RANDOM, _SRC_PROGRAM}
_RULE_CHK_FIRST = "first value: the reference allows any source but random and program slot"
_CHK_SECOND = frozenset(SOURCES) - {_SRC_CONSTANT, _SRC_RANDOM, _SRC_PROGRAM}
_RULE_CHK_SECOND = "second value: the reference allows any source but constant, random and program slot"
_RELATIONS = ("<=", ">=", "!=", "==")
#: Output bits of the motor byte: A, B, C.  The robot's wheels are A (left) and C (right).
_WHEEL_OF_BIT = {0: 0, 2: 1}
_FULL_POWER = 7


def jump_target(code: bytes, pc: int) -> int:
    """Where the ``jmp``, ``jmpl``, ``chk`` or ``chkl`` at ``pc`` goes when it jumps.

    Offsets count from the first offset byte: ``chk``'s is unsigned, ``chkl``'s
    signed 16-bit; ``jmp``/``jmpl`` carry a backward bit (bit 7 of the first byte).
    """
    op = code[pc]
    if op == 0x85:
        return pc + 6 + code[pc + 6]
    if op == 0x95:
        return pc + 6 + struct.unpack("<h", code[pc + 6:pc + 8])[0]
    if op in (0x27, 0x72):
        distance = code[pc + 1] & 0x7F
        if op == 0x72:
            distance += code[pc + 2] << 7
        return pc + 1 - distance if code[pc + 1] & 0x80 else pc + 1 + distance
    raise ValueError(f"opcode 0x{op:02x} at {pc} does not jump")


class VMError(RuntimeError):
    """The bytecode does something the virtual RCX does not model."""

    def __init__(self, address: int, opcode: int | None, message: str) -> None:
        self.address = address
        self.opcode = opcode
        if opcode is None:
            super().__init__(f"address {address}: {message}")
        else:
            name = OPCODES.get(opcode, ("unknown opcode",))[0]
            super().__init__(f"address {address}: {name} (0x{opcode:02x}): {message}")


@dataclass
class VirtualRCX:
    """The brick's state while it runs one program.

    Args:
        image: the compiled program.
        sim: the simulated robot it drives.
        rnd: the random stream for ``Random(n)``.
    """

    image: RcxImage
    sim: Simulation
    rnd: RandomStream
    #: Opcodes executed so far.
    executed: int = 0
    #: (type, mode) each input has been set up as.
    sensors: dict[int, tuple[int, int]] = field(default_factory=dict)
    #: Counts of each opcode executed, by name.
    histogram: dict[str, int] = field(default_factory=dict)
    #: Sensor values read by the current opcode (an opcode reads each input once).
    _sample: dict[int, int] = field(default_factory=dict, repr=False)
    _code: bytes = field(default=b"", repr=False)

    def run(self, task: int = 0) -> bool:
        """Run ``task`` until it ends or the simulator's timer expires.

        Returns:
            True if the task ended (fell off its last byte) before the timer.
        """
        if self.image.target not in (0, 3):
            raise VMError(0, None, f"the image is for the {self.image.target_name}, not an RCX")
        try:
            code = self.image.task(task).code
        except KeyError:
            raise VMError(0, None, f"the image has no task {task}") from None
        self._code = code
        pc = 0
        while not self.sim.expired:
            if pc == len(code):
                return True
            if not 0 <= pc < len(code):
                raise VMError(pc, None, f"jump outside the task's {len(code)} bytes")
            op = code[pc]
            if op not in OPCODES:
                raise VMError(pc, op, "opcode not supported by the virtual RCX")
            name, length = OPCODES[op]
            if pc + length > len(code):
                raise VMError(pc, op, "operands run past the end of the task")
            args = code[pc + 1:pc + length]
            self.sim.opcode()
            self.executed += 1
            self.histogram[name] = self.histogram.get(name, 0) + 1
            self._sample.clear()
            pc = getattr(self, "_" + name)(pc, op, args)
        return False

    # ------------------------------------------------------------ operands
    def _value(self, pc: int, op: int, source: int, data: int, allowed: frozenset[int], rule: str) -> int:
        """The value of operand (``source``, ``data``), reading sensors once per opcode.

        ``allowed`` holds the sources the reference permits for this operand and
        ``rule`` says so in words; another source is refused with that rule.
        """
        if source not in SOURCES:
            raise VMError(pc, op, f"operand source {source} is not an RCX 1.0 source")
        if source not in allowed:
            raise VMError(pc, op, f"operand source {source} ({SOURCES[source]}) is not allowed here: {rule}")
        if source == _SRC_CONSTANT:
            return data
        if source == _SRC_RANDOM:
            # Random(n) draws 0..n; a negative n has no such range.
            if data < 0:
                raise VMError(pc, op, f"Random({data}) has no range (Random(n) draws 0..n)")
            return self.rnd.randint(data)
        if source == _SRC_SENSOR:
            if data not in _WIRED:
                raise VMError(pc, op, f"input {data + 1} does not exist")
            if self.sensors.get(data) != _WIRED[data]:
                want = _WIRED[data]
                now = self.sensors.get(data)
                have = ("not set up" if now is None else
                        f"set up as {SENSOR_TYPES[now[0]]} in {SENSOR_MODES[now[1]]} mode")
                raise VMError(pc, op, f"input {data + 1} is read before it is set up as "
                                      f"{SENSOR_TYPES[want[0]]} in {SENSOR_MODES[want[1]]} mode (it is {have})")
            if data not in self._sample:
                if data == 1:
                    self._sample[1] = int(self.sim.bumped())
                else:
                    self._sample[0], self._sample[2] = self.sim.light()
            return self._sample[data]
        raise VMError(pc, op, f"operand source {source} ({SOURCES[source]}) is not modelled by the virtual RCX")

    @staticmethod
    def _wheels(pc: int, op: int, motors: int) -> list[int]:
        if motors & ~0b111:
            raise VMError(pc, op, f"motor byte selects outputs 0x{motors:02x}")
        return [_WHEEL_OF_BIT[b] for b in (0, 2) if motors >> b & 1]

    # ------------------------------------------------------------ opcodes
    def _pwr(self, pc: int, op: int, a: bytes) -> int:
        # The reference: the level (0..7) comes from a variable, a constant or Random, and a
        # level outside 0..7 is ignored: the power stays as it was.  NQC sets power 7 on
        # every output at the start; the simulated robot has no other.
        level = self._value(pc, op, a[1], a[2], _ONLY_VALUES, _RULE_ONLY_VALUES)
        if 0 <= level < _FULL_POWER:
            raise VMError(pc, op, f"power {level} is not modelled (the simulated robot runs at full power 7)")
        return pc + 4

    def _dir(self, pc: int, op: int, a: bytes) -> int:
        # The reference: 0x80 forward, 0x40 flip, neither reverse, both flip.
        mode = a[0] & 0xC0
        for wheel in self._wheels(pc, op, a[0] & 0x3F):
            if mode == 0x80:
                self.sim.set_direction(wheel, True)
            elif mode == 0x00:
                self.sim.set_direction(wheel, False)
            else:
                self.sim.set_direction(wheel, not self.sim.forward[wheel])
        return pc + 2

    def _out(self, pc: int, op: int, a: bytes) -> int:
        # The reference: 0x80 on, 0x40 off, neither float, both on.
        mode = a[0] & 0xC0
        if mode == 0:
            raise VMError(pc, op, "float mode is not modelled (only on and off)")
        for wheel in self._wheels(pc, op, a[0] & 0x3F):
            self.sim.set_output(wheel, mode != 0x40)
        return pc + 2

    def _sent(self, pc: int, op: int, a: bytes) -> int:
        # The reference: setting the type also sets the type's default mode.
        if a[0] > 2 or a[1] not in SENSOR_TYPES:
            raise VMError(pc, op, f"sensor {a[0]} type {a[1]} is not an RCX sensor setting")
        self.sensors[a[0]] = (a[1], _DEFAULT_MODE[a[1]])
        return pc + 3

    def _senm(self, pc: int, op: int, a: bytes) -> int:
        if a[0] > 2:
            raise VMError(pc, op, f"sensor {a[0]} does not exist")
        if a[1] & 0x1F:
            raise VMError(pc, op, "sensor slope is not modelled")
        kind = self.sensors.get(a[0], (0, 0))[0]
        self.sensors[a[0]] = (kind, a[1] & 0xE0)
        return pc + 3

    def _wait(self, pc: int, op: int, a: bytes) -> int:
        # The reference: the delay is a signed 16-bit count of 10 ms from a variable, a
        # constant or Random.  It says nothing more of a negative delay; a delay of d < 0
        # ticks has passed before it starts, so the wait ends at once, as Wait(0) does
        # (docs/model.md item 29: our reading, not measured on a brick).
        (data,) = struct.unpack("<h", a[1:3])
        ticks = self._value(pc, op, a[0], data, _ONLY_VALUES, _RULE_ONLY_VALUES)
        self.sim.spend_ticks(max(ticks, 0))
        return pc + 4

    def _test(self, pc: int, op: int, a: bytes) -> bool:
        # The reference: bits 6-7 of the first byte are the relation, bits 0-3 the first
        # value's source (bits 4-5 carry nothing); the second byte is the second source.
        relation, src1, src2 = a[0] >> 6, a[0] & 0x0F, a[1]
        (data1,) = struct.unpack("<h", a[2:4])
        v1 = self._value(pc, op, src1, data1, _CHK_FIRST, _RULE_CHK_FIRST)
        v2 = self._value(pc, op, src2, a[4], _CHK_SECOND, _RULE_CHK_SECOND)
        rel = _RELATIONS[relation]
        return (v1 <= v2 if rel == "<=" else v1 >= v2 if rel == ">=" else v1 != v2 if rel == "!=" else v1 == v2)

    def _chk(self, pc: int, op: int, a: bytes) -> int:
        return jump_target(self._code, pc) if self._test(pc, op, a) else pc + 7

    def _chkl(self, pc: int, op: int, a: bytes) -> int:
        return jump_target(self._code, pc) if self._test(pc, op, a) else pc + 8

    def _jmp(self, pc: int, op: int, a: bytes) -> int:
        return jump_target(self._code, pc)

    _jmpl = _jmp
