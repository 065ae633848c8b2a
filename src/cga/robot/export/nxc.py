"""NXC for the LEGO NXT, compiled by ``nbc`` (Debian package ``nbc``).

The same program as the NQC translation, in NXC's words: motors on OUT_A (left)
and OUT_C (right) at full power, light sensors on IN_1 (left) and IN_3 (right),
the bumper's touch sensor on IN_2.  NXC's ``Wait`` counts milliseconds, so a
chromosome's ``Wait(n)`` (10 ms ticks) becomes ``Wait(10 * n)``; NXC's
``Random(n)`` gives 0..n-1.  The NXT runs bytecode far faster than the RCX, so
the simulator's 3.2 ms per opcode does not describe it: calibrate the robot
model (``cga calibrate``) before evolving for an NXT.
"""

from __future__ import annotations

from cga.robot.export.dialect import Dialect, write
from cga.machine.isa import MotorMode
from cga.machine.program import Program
from cga.world.robot import RobotModel

__all__ = ["NXC", "to_nxc"]


def _motor(port: str, mode: MotorMode) -> str:
    if mode == MotorMode.OFF:
        return f"Off({port});"
    return f"{'OnFwd' if mode == MotorMode.FWD else 'OnRev'}({port}, 100);"


NXC = Dialect(
    title="NXC for the LEGO NXT",
    notes=(
        "Wiring: OUT_A left wheel, OUT_C right wheel; IN_1 left light sensor,",
        "IN_2 front bumper (touch), IN_3 right light sensor.",
        "Compile:  nbc -sm- -O=program.rxe program.nxc",
        "Download: nbc -d -S=usb program.nxc   (or the NXT's own tools), then run it on the brick",
    ),
    setup=("SetSensorLight(IN_1);", "SetSensorTouch(IN_2);", "SetSensorLight(IN_3);"),
    wait=lambda n: f"Wait({10 * n});",
    wait_random=lambda n: f"Wait(10 * Random({n + 1}));",
    motor=lambda m, mode: _motor(f"OUT_{m.name}", mode),
    both_forward="OnFwd(OUT_AC, 100);",
    both_off="Off(OUT_AC);",
    spin_right=lambda t: f"OnFwd(OUT_A, 100); OnRev(OUT_C, 100); Wait({10 * t}); OnFwd(OUT_C, 100)",
    spin_left=lambda t: f"OnRev(OUT_A, 100); OnFwd(OUT_C, 100); Wait({10 * t}); OnFwd(OUT_A, 100)",
    bumped="SENSOR_2 == 1",
    max_wait=(2**32 - 1) // 10,  # Wait(unsigned long ms), 10 ms a tick
    name="NXC",
)


def to_nxc(program: Program, meta: dict[str, object] | None = None, robot: RobotModel | None = None) -> str:
    """NXC source for ``program`` (see :func:`cga.robot.export.dialect.write`)."""
    return write(program, NXC, meta, robot)
