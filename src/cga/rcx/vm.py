"""A virtual RCX: runs the bytecode that ``nqc -TRCX`` writes, inside the simulator.

It executes task 0 (``main``) of an :class:`cga.rcx.image.RcxImage` one opcode
at a time against a :class:`cga.world.simulation.Simulation`: ``out`` and ``dir``
drive the simulated motors, sensor reads come from the simulated sensors, and
``Random(n)`` comes from the evaluation's :class:`cga.randomness.RandomStream`,
so a program and its translation see the same numbers.  Time is the brick's:
every opcode costs ``RobotModel.opcode_ticks`` (3.2 ms) and its effect lands at
the end of that time, and ``wait`` counts 10 ms ticks.  These are the rules the
reference executor follows (:mod:`cga.executor`).

Opcodes (``../shared/reference/rcx-bytecode.md``; the tests check each against
``nqc -L`` listings): ``pwr`` 0x13, ``dir`` 0xe1, ``out`` 0x21, ``sent`` 0x32,
``senm`` 0x42, ``wait`` 0x43, ``chk`` 0x85, ``chkl`` 0x95, ``jmp`` 0x27,
``jmpl`` 0x72.  Sources: 2 constant, 4 random, 9 sensor value.  Anything else
(another opcode, a source, a float or partial-power output the simulator does not
model, a sensor read before it was set up) stops the run with
:class:`VMError`, naming the opcode and its address.
"""

from __future__ import annotations

import struct
from dataclasses import dataclass, field

from cga.randomness import RandomStream
from cga.rcx.image import RcxImage
from cga.world.simulation import Simulation

__all__ = ["VMError", "VirtualRCX", "OPCODES", "SENSOR_TYPES", "SENSOR_MODES", "jump_target"]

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
SENSOR_MODES = {0x00: "raw", 0x20: "boolean", 0x80: "percent"}
#: What the simulated robot has on each input: (type, mode) it must be set up as.
_WIRED = {0: (3, 0x80), 1: (1, 0x20), 2: (3, 0x80)}
_SRC_CONSTANT, _SRC_RANDOM, _SRC_SENSOR = 2, 4, 9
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
        cost = self.sim.robot.opcode_quanta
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
            self.sim.spend(cost)
            self.executed += 1
            self.histogram[name] = self.histogram.get(name, 0) + 1
            self._sample.clear()
            pc = getattr(self, "_" + name)(pc, op, args)
        return False

    # ------------------------------------------------------------ operands
    def _value(self, pc: int, op: int, source: int, data: int) -> int:
        """The value of operand (``source``, ``data``), reading sensors once per opcode."""
        if source == _SRC_CONSTANT:
            return data
        if source == _SRC_RANDOM:
            return self.rnd.randint(data)
        if source == _SRC_SENSOR:
            if data not in _WIRED:
                raise VMError(pc, op, f"input {data + 1} does not exist")
            if self.sensors.get(data) != _WIRED[data]:
                want = _WIRED[data]
                raise VMError(pc, op, f"input {data + 1} is read before it is set up as "
                                      f"{SENSOR_TYPES[want[0]]} in {SENSOR_MODES[want[1]]} mode")
            if data not in self._sample:
                if data == 1:
                    self._sample[1] = int(self.sim.bumped())
                else:
                    self._sample[0], self._sample[2] = self.sim.light()
            return self._sample[data]
        raise VMError(pc, op, f"operand source {source} is not supported")

    @staticmethod
    def _wheels(pc: int, op: int, motors: int) -> list[int]:
        if motors & ~0b111:
            raise VMError(pc, op, f"motor byte selects outputs 0x{motors:02x}")
        return [_WHEEL_OF_BIT[b] for b in (0, 2) if motors >> b & 1]

    # ------------------------------------------------------------ opcodes
    def _pwr(self, pc: int, op: int, a: bytes) -> int:
        # NQC sets power 7 on every output at the start; the simulated robot has no other.
        level = self._value(pc, op, a[1], a[2])
        if level != _FULL_POWER:
            raise VMError(pc, op, f"power {level} is not modelled (the simulated robot runs at full power 7)")
        return pc + 4

    def _dir(self, pc: int, op: int, a: bytes) -> int:
        mode = a[0] & 0xC0
        for wheel in self._wheels(pc, op, a[0] & 0x3F):
            if mode == 0x80:
                self.sim.set_direction(wheel, True)
            elif mode == 0x00:
                self.sim.set_direction(wheel, False)
            elif mode == 0x40:
                self.sim.set_direction(wheel, not self.sim.forward[wheel])
            else:
                raise VMError(pc, op, f"direction bits 0x{mode:02x} are undefined")
        return pc + 2

    def _out(self, pc: int, op: int, a: bytes) -> int:
        mode = a[0] & 0xC0
        if mode not in (0x40, 0x80):
            raise VMError(pc, op, "float mode is not modelled (only on and off)" if mode == 0
                          else f"output mode bits 0x{mode:02x} are undefined")
        for wheel in self._wheels(pc, op, a[0] & 0x3F):
            self.sim.set_output(wheel, mode == 0x80)
        return pc + 2

    def _sent(self, pc: int, op: int, a: bytes) -> int:
        if a[0] > 2 or a[1] not in SENSOR_TYPES:
            raise VMError(pc, op, f"sensor {a[0]} type {a[1]} is not an RCX sensor setting")
        mode = self.sensors.get(a[0], (0, 0))[1]
        self.sensors[a[0]] = (a[1], mode)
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
        (data,) = struct.unpack("<H", a[1:3])
        if a[0] not in (_SRC_CONSTANT, _SRC_RANDOM):
            raise VMError(pc, op, f"wait from source {a[0]} is not supported")
        self.sim.spend_ticks(self._value(pc, op, a[0], data))
        return pc + 4

    def _test(self, pc: int, op: int, a: bytes) -> bool:
        relation, src1, src2 = a[0] >> 6, a[0] & 0x3F, a[1]
        (data1,) = struct.unpack("<h", a[2:4])
        v1 = self._value(pc, op, src1, data1)
        v2 = self._value(pc, op, src2, a[4])
        rel = _RELATIONS[relation]
        return (v1 <= v2 if rel == "<=" else v1 >= v2 if rel == ">=" else v1 != v2 if rel == "!=" else v1 == v2)

    def _chk(self, pc: int, op: int, a: bytes) -> int:
        return jump_target(self._code, pc) if self._test(pc, op, a) else pc + 7

    def _chkl(self, pc: int, op: int, a: bytes) -> int:
        return jump_target(self._code, pc) if self._test(pc, op, a) else pc + 8

    def _jmp(self, pc: int, op: int, a: bytes) -> int:
        return jump_target(self._code, pc)

    _jmpl = _jmp
