"""NQC for the paper's LEGO RCX robot (§VI), compiled by ``nqc -TRCX`` or ``-TRCX2``.

Wiring as in the paper (§IV.A): OUT_A drives the left wheel, OUT_C the right;
SENSOR_1 and SENSOR_3 are the left and right light sensors, SENSOR_2 the front
bumper's touch sensor.  The bytecodes each statement compiles to are the time
that :mod:`cga.machine.executor` charges (its table); ``cga verify`` runs the compiled
file in the virtual RCX (:mod:`cga.robot.rcx`) to prove it.
"""

from __future__ import annotations

from cga.robot.export.dialect import Dialect, write
from cga.machine.isa import Motor, MotorMode
from cga.machine.program import Program
from cga.world.robot import RobotModel

__all__ = ["NQC", "to_nqc"]

_MOTOR = {MotorMode.FWD: "OnFwd", MotorMode.REV: "OnRev", MotorMode.OFF: "Off"}

NQC = Dialect(
    title="NQC for the LEGO RCX (Parker & Georgescu's robot)",
    notes=(
        "Wiring: OUT_A left wheel, OUT_C right wheel; SENSOR_1 left light sensor,",
        "SENSOR_2 front bumper (touch), SENSOR_3 right light sensor.",
        "Compile:  nqc -TRCX -Oprogram.rcx program.nqc    (RCX 2.0 firmware: -TRCX2)",
        "Download: nqc -TRCX -d program.nqc               (then press Run on the brick)",
        "Time: the brick runs about one bytecode per 3.2 ms; cga's simulator charges",
        "exactly the bytecodes this file compiles to (see cga verify).",
    ),
    setup=(
        "SetSensor(SENSOR_1, SENSOR_LIGHT);",
        "SetSensor(SENSOR_2, SENSOR_TOUCH);",
        "SetSensor(SENSOR_3, SENSOR_LIGHT);",
    ),
    wait=lambda n: f"Wait({n});",
    wait_random=lambda n: f"Wait(Random({n}));",
    motor=lambda m, mode: f"{_MOTOR[mode]}(OUT_{m.name});",
    both_forward="OnFwd(OUT_A+OUT_C);",
    both_off="Off(OUT_A+OUT_C);",
    spin_right=lambda t: f"Fwd(OUT_A); Rev(OUT_C); On(OUT_A+OUT_C); Wait({t}); Fwd(OUT_C)",
    spin_left=lambda t: f"Rev(OUT_A); Fwd(OUT_C); On(OUT_A+OUT_C); Wait({t}); Fwd(OUT_A)",
    bumped="SENSOR_2 == 1",
    max_wait=32767,  # Wait's operand is a signed 16-bit constant (rcx-bytecode.md: 0x43 wait)
    name="NQC",
)


def to_nqc(program: Program, meta: dict[str, object] | None = None, robot: RobotModel | None = None) -> str:
    """NQC source for ``program`` (see :func:`cga.robot.export.dialect.write`)."""
    return write(program, NQC, meta, robot)


assert set(Motor) == {Motor.A, Motor.C}
