"""Pybricks MicroPython for EV3, SPIKE Prime, Robot Inventor and other Powered Up hubs.

Python has no ``goto``, so each gene becomes a function that runs the gene's loop
and returns the number of the gene to run next (7: halt), and a small loop calls
them, starting at gene 0 (§IV.C).  Motors run at full duty (``dc(±100)``), ``Off``
brakes as the RCX's does, ``Wait(n)`` waits ``10 n`` ms, ``Wait(Random(n))`` uses
``urandom.randint(0, n)``, and the light instruction reads each light sensor once.

Which ports and which kinds of sensor the robot has is a :class:`PybricksSetup`:
defaults for each hub, or a TOML file of its fields (``cga export --ports``).
Timing on a hub differs from the RCX's 3.2 ms per opcode: calibrate the robot
model (``cga calibrate``) for the hub's robot before you evolve for it.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from cga.config import build
from cga.errors import InputError
from cga.robot.export.blocks import GeneBlock, blocks, code_comment, turn_ticks
from cga.robot.export.dialect import header_words
from cga.machine.isa import HALT_TARGET, Instruction, Motor, MotorMode, Op
from cga.machine.program import N_GENES, Program
from cga.world.robot import RobotModel

__all__ = ["PybricksSetup", "HUBS", "HUB_PORTS", "setup_for", "to_pybricks", "header", "devices", "sensors"]

#: Hub name -> the module its devices come from.
HUBS = {"ev3": "ev3devices", "primehub": "pupdevices", "inventorhub": "pupdevices",
        "technichub": "pupdevices", "essentialhub": "pupdevices", "cityhub": "pupdevices"}
#: Hub name -> (motor ports, sensor ports) the hub has.  A Powered Up port takes a
#: motor or a sensor; the City Hub and the Essential Hub have two, the Technic Hub
#: four, SPIKE Prime and Robot Inventor six.  The paper's robot has five devices.
HUB_PORTS: dict[str, tuple[tuple[str, ...], tuple[str, ...]]] = {
    "ev3": (("A", "B", "C", "D"), ("S1", "S2", "S3", "S4")),
    "primehub": (("A", "B", "C", "D", "E", "F"),) * 2,
    "inventorhub": (("A", "B", "C", "D", "E", "F"),) * 2,
    "technichub": (("A", "B", "C", "D"),) * 2,
    "essentialhub": (("A", "B"),) * 2,
    "cityhub": (("A", "B"),) * 2,
}
#: The longest wait, ticks: ``wait(ms)`` takes a MicroPython small int (31 bits).
MAX_WAIT_TICKS = (2**30 - 1) // 10
_MOTORS = ("left_motor", "right_motor")
_SENSORS = ("left_light", "right_light", "bumper")


@dataclass(frozen=True, slots=True)
class PybricksSetup:
    """Where the robot's motors and sensors are plugged in, and what they are.

    Attributes:
        hub: ``ev3``, ``primehub`` (SPIKE Prime), ``inventorhub`` (Robot Inventor),
            ``technichub``, ``essentialhub`` or ``cityhub``.
        left_motor, right_motor: motor ports (``A``..``F``; EV3 ``A``..``D``).
        left_reversed, right_reversed: the motor is mounted mirrored, so that
            "forward" is counter-clockwise (``Direction.COUNTERCLOCKWISE``).
        left_light, right_light: ports of the light sensors (S1 and S3 in the paper).
        bumper: port of the front bumper (S2 in the paper).
        light_mode: ``ambient`` (light falling on the sensor, as the paper's
            sensors measure it) or ``reflection``.
        bumper_kind: ``touch`` (EV3 TouchSensor) or ``force`` (Powered Up ForceSensor).
    """

    hub: str = "primehub"
    left_motor: str = "A"
    right_motor: str = "B"
    left_reversed: bool = True
    right_reversed: bool = False
    left_light: str = "C"
    right_light: str = "D"
    bumper: str = "E"
    light_mode: str = "ambient"
    bumper_kind: str = "force"

    def __post_init__(self) -> None:
        if self.hub not in HUBS:
            raise ValueError(f"hub must be one of {', '.join(HUBS)}")
        ev3 = self.hub == "ev3"
        motors, sensors = HUB_PORTS[self.hub]
        for names, ports in ((_MOTORS, motors), (_SENSORS, sensors)):
            for name in names:
                if getattr(self, name) not in ports:
                    raise ValueError(f"{name} on port {getattr(self, name)!r}: {self.hub} has ports "
                                     f"{', '.join(ports)} for {'motors' if names is _MOTORS else 'sensors'}; "
                                     f"the robot has {len(_MOTORS) + len(_SENSORS)} devices, each on its own port")
        seen: dict[str, str] = {}
        for name in _MOTORS + _SENSORS:
            port = getattr(self, name)
            if port in seen:
                raise ValueError(f"{name} would share port {port} with {seen[port]} (two devices share a port)")
            seen[port] = name
        if self.light_mode not in ("ambient", "reflection"):
            raise ValueError("light_mode must be ambient or reflection")
        if self.bumper_kind not in ("touch", "force") or (self.bumper_kind == "touch") != ev3:
            raise ValueError("bumper_kind must be touch on ev3 and force on the other hubs")


def setup_for(hub: str, overrides: dict[str, Any] | None = None, path: str = "<ports>") -> PybricksSetup:
    """The default wiring of ``hub``, with ``overrides`` (from a TOML file) applied."""
    if hub == "ev3":
        base: dict[str, Any] = {"hub": "ev3", "left_motor": "B", "right_motor": "C", "left_reversed": False,
                                "left_light": "S1", "right_light": "S3", "bumper": "S2", "bumper_kind": "touch"}
    elif hub in HUBS:
        base = {"hub": hub}
    else:
        raise InputError("command line", "--hub", f"unknown hub {hub!r} (known: {', '.join(HUBS)})")
    return build(PybricksSetup, {**base, **(overrides or {})}, path)


def header(s: PybricksSetup, meta: dict[str, object] | None, version: int) -> list[str]:
    """The comment lines a translation starts with: format, stamp, wiring, how to run it."""
    known = header_words(meta)
    return [f"# cga export, format {version}: Pybricks MicroPython for the {s.hub} hub",
            *([f"# {known}"] if known else []),
            f"# Wiring: left motor {s.left_motor}, right motor {s.right_motor}; left light sensor {s.left_light},",
            f"# right light sensor {s.right_light} ({s.light_mode}), front bumper {s.bumper} ({s.bumper_kind}).",
            "# Run: pybricksdev run ble program.py   (or paste it into code.pybricks.com)"]


def devices(s: PybricksSetup, uses_random: bool = False) -> list[str]:
    """The imports and the five devices of the wiring ``s``."""
    port = (lambda p: f"Port.{p}")
    bumper_class = "TouchSensor" if s.bumper_kind == "touch" else "ForceSensor"
    return [
        "from pybricks.parameters import Direction, Port" if s.left_reversed or s.right_reversed
        else "from pybricks.parameters import Port",
        f"from pybricks.{HUBS[s.hub]} import ColorSensor, {bumper_class}, Motor",
        "from pybricks.tools import wait",
        *(["from urandom import randint"] if uses_random else []),
        "",
        f"left = Motor({port(s.left_motor)}{_direction(s.left_reversed)})",
        f"right = Motor({port(s.right_motor)}{_direction(s.right_reversed)})",
        f"light_left = ColorSensor({port(s.left_light)})",
        f"light_right = ColorSensor({port(s.right_light)})",
        f"bumper = {bumper_class}({port(s.bumper)})",
    ]


def sensors(s: PybricksSetup) -> list[str]:
    """``s1()``, ``s3()`` (whole percent) and ``bumped()``, each after two blank lines."""
    return [
        "",
        "",
        "def s1() -> int:",
        '    """The left light sensor, percent."""',
        f"    return int(light_left.{s.light_mode}())",
        "",
        "",
        "def s3() -> int:",
        '    """The right light sensor, percent."""',
        f"    return int(light_right.{s.light_mode}())",
        "",
        "",
        "def bumped() -> bool:",
        '    """The front bumper is pressed."""',
        "    return bool(bumper.pressed())",
    ]


def _direction(reversed_: bool) -> str:
    return ", Direction.COUNTERCLOCKWISE" if reversed_ else ""


def _call(ins: Instruction) -> list[str]:
    """The statements of one instruction, inside a gene function."""
    if ins.op is Op.WAIT:
        return [f"wait({10 * ins.arg})"]
    if ins.op is Op.WAIT_RANDOM:
        return [f"wait(10 * randint(0, {ins.arg}))"]
    if ins.op is Op.MOTOR:
        motor = "left" if ins.arg == Motor.A else "right"
        if ins.mode == MotorMode.OFF:
            return [f"{motor}.brake()"]
        return [f"{motor}.dc({100 if ins.mode == MotorMode.FWD else -100})"]
    if ins.op is Op.JUMP:
        return [f"return {ins.true_target}"]
    cond = {Op.IF_LIGHT: "light_instruction()", Op.IF_BUMPED: "bumped()",
            Op.IF_BUMPED_LIGHT_RIGHT: "bumped() and s1() < s3()",
            Op.IF_BUMPED_LIGHT_LEFT: "bumped() and s1() > s3()"}.get(ins.op)
    if cond is None:
        return []
    return [f"if {cond}:", f"    return {ins.true_target}", f"return {ins.false_target}"]


def _gene(g: GeneBlock) -> list[str]:
    out = ["", "", f"def gene_{g.index}() -> int:",
           f'    """Gene {g.index}: {g.loop_words}{"; the branch leaves the gene" if g.leaves else ""}."""']
    indent = "    "
    if g.repeat == 0 and not g.leaves:
        out.append("    while True:")
        indent = "        "
    elif g.passes_written > 1:
        out.append(f"    for _ in range({g.passes_written}):")
        indent = "        "
    body_start = len(out)
    for ins in g.body:
        calls = _call(ins) or ["pass"]
        out.append(f"{indent}{calls[0]:<32}  # {code_comment(ins)}")
        out += [indent + c for c in calls[1:]]
    if len(out) == body_start:
        out.append(f"{indent}pass")
    for ins in g.dead:
        out.append(f"{indent}# {code_comment(ins)} (never runs: after the branch)")
    if not g.leaves and g.repeat != 0:
        out.append(f"    return {g.index + 1}")
    return out


def to_pybricks(program: Program, meta: dict[str, object] | None = None, robot: RobotModel | None = None,
                setup: PybricksSetup | None = None, version: int = 1) -> str:
    """A Pybricks MicroPython program for ``program``.

    Args:
        program: the chromosome.
        meta: what is known of it (seed, layout, generation, fitness).
        robot: the robot model whose turn the light instruction uses (or whose
            ``light_test`` makes it the plain comparison).
        setup: the wiring (default: :func:`setup_for` ``("primehub")``).
        version: the export format version, named in the header.
    """
    robot = robot or RobotModel()
    s = setup or setup_for("primehub")
    turn = turn_ticks(robot, MAX_WAIT_TICKS, "Pybricks")
    genes = blocks(program)
    uses_random = any(ins.op is Op.WAIT_RANDOM for g in genes for ins in g.body)
    out = [
        *header(s, meta, version),
        '"""An evolved multi-loop program (Parker & Georgescu): genes are loops, branches jump."""',
        "",
        *devices(s, uses_random),
        f"TURN_MS = {10 * turn}  # the light instruction's turn: {robot.beam_angle_deg} degrees",
        *sensors(s),
        "",
        "",
        "def light_instruction() -> bool:",
        *(['    """S1<S3, the plain test: compare the beams, no turn, no drive."""',
           "    return s1() < s3()"] if robot.plain_light else [
          '    """S1<S3 (Section IV.A): turn toward the brighter beam, then drive forward."""',
          "    a, b = s1(), s3()",
          "    if a != b:",
          "        clockwise = a < b",
          "        left.dc(100 if clockwise else -100)",
          "        right.dc(-100 if clockwise else 100)",
          "        wait(TURN_MS)",
          "    left.dc(100)",
          "    right.dc(100)",
          "    return a < b"]),
    ]
    for g in genes:
        out += _gene(g)
    names = ", ".join(f"gene_{i}" for i in range(N_GENES))
    out += [
        "",
        "",
        "def main() -> None:",
        f'    """Run from gene 0 until a gene sends control past the last one ({HALT_TARGET}: halt)."""',
        f"    genes = [{names}]",
        "    gene = 0",
        f"    while gene < {N_GENES}:",
        "        gene = genes[gene]()",
        "    left.brake()",
        "    right.brake()",
        "",
        "",
        "main()",
    ]
    return "\n".join(out) + "\n"


