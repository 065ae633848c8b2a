"""Calibration: a robot model from what a user measured on their own robot (§IV.A).

The paper calibrated its simulation by running short programs on the robot:
"OnRev(OUT_A), OnFwd(OUT_C), Wait(45)" turned it 45 degrees, linearly in the
wait.  :func:`calibration_programs` writes three such programs as NQC:

* ``spin.nqc``: ``OnRev(OUT_A); OnFwd(OUT_C); Wait(W); Off(OUT_A+OUT_C);`` -
  measure the angle turned, degrees;
* ``straight.nqc``: ``OnFwd(OUT_A+OUT_C); Wait(W); Off(OUT_A+OUT_C);`` -
  measure the distance driven, cm;
* ``timing.nqc``: a tone, 1000 one-opcode statements, a tone - measure the
  seconds between the two tones; that is 1001 opcode times.

:func:`calibrate` turns the measurements into a :class:`RobotModel`, accounting
for the opcode times inside the programs exactly as the simulator charges them
(each opcode's effect lands at the end of its time):

* spin: one wheel turns alone for 2 opcodes (``dir C``, ``out C``: half the spin
  rate), both for ``W`` ticks and 2 opcodes (the wait's own and the final
  ``Off``), so the angle is ``rate * (W + 3 op)``;
* straight: both wheels run for ``W`` ticks and 2 opcodes: ``v * (W + 2 op)``;
* the wheel track follows from the two: ``b = 2 v / rate`` (``rate`` in radians).

``tests/test_calibration.py`` runs the compiled programs in the virtual RCX and
gets the model's own constants back.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

from cga.errors import LimitError
from cga.world.robot import QUANTA_PER_TICK, RobotModel

__all__ = ["Measurements", "calibrate", "calibration_programs", "TIMING_OPCODES", "UNIT_CM"]

#: One arena unit in cm (300 units = 8 ft, §III.A).
UNIT_CM = 8 * 30.48 / 300.0
#: Opcode times between the two tones of ``timing.nqc``.
TIMING_OPCODES = 1001
_TIMING_STATEMENTS = 1000
#: The longest ``Wait`` NQC takes: its operand is a signed 16-bit constant, ticks.
MAX_WAIT_TICKS = 32767


def _wait_ticks(name: str, ticks: int) -> int:
    """``ticks`` if a calibration program can ``Wait`` it (1..32767), else a
    :class:`LimitError` naming ``name`` (``spin_wait``, ``straight_wait``)."""
    if isinstance(ticks, bool) or not isinstance(ticks, int) or not 1 <= ticks <= MAX_WAIT_TICKS:
        raise LimitError(name, f"must be whole ticks in 1..{MAX_WAIT_TICKS} (NQC's Wait), got {ticks!r}")
    return ticks


@dataclass(frozen=True, slots=True)
class Measurements:
    """What the user measured with the calibration programs.

    Attributes:
        spin_wait_ticks: ``W`` of ``spin.nqc``, ticks of 10 ms.
        spin_degrees: the angle the robot turned, degrees.
        straight_wait_ticks: ``W`` of ``straight.nqc``, ticks.
        straight_cm: the distance it drove, cm.
        beam_angle_deg: the angle between the robot's heading and each light
            sensor's beam, degrees (the paper's robot: 30).
        timing_seconds: seconds between the two tones of ``timing.nqc``; None
            keeps the RCX's 3.2 ms per opcode.
    """

    spin_wait_ticks: int
    spin_degrees: float
    straight_wait_ticks: int
    straight_cm: float
    beam_angle_deg: float = 30.0
    timing_seconds: float | None = None

    def __post_init__(self) -> None:
        _wait_ticks("spin_wait", self.spin_wait_ticks)
        _wait_ticks("straight_wait", self.straight_wait_ticks)
        if not 0 < self.spin_degrees < 3600:
            raise ValueError("spin_degrees must be positive (and under 10 turns)")
        if not 0 < self.straight_cm < 10_000:
            raise ValueError("straight_cm must be positive")
        if not 0.5 <= self.beam_angle_deg < 89.5:
            raise ValueError("beam_angle_deg must lie in 1..89 degrees")
        if self.timing_seconds is not None and not 0 < self.timing_seconds < 1000:
            raise ValueError("timing_seconds must be positive")


def calibrate(m: Measurements, base: RobotModel | None = None) -> RobotModel:
    """The robot model that makes the calibration programs do what was measured.

    Args:
        m: the measurements.
        base: the model whose other constants (timer, light field, ...) are kept.

    The opcode time is rounded to the clock's quantum (0.1 ms), and the beam angle
    to whole degrees (the light instruction waits whole ticks).
    """
    base = base or RobotModel()
    if m.timing_seconds is None:
        op_ticks = base.opcode_ticks
    else:
        quanta = round(m.timing_seconds * 1000.0 * 10.0 / TIMING_OPCODES)
        op_ticks = max(1, quanta) / QUANTA_PER_TICK
    rate = m.spin_degrees / (m.spin_wait_ticks + 3 * op_ticks)
    speed = (m.straight_cm / UNIT_CM) / (m.straight_wait_ticks + 2 * op_ticks)
    track = 2.0 * speed / math.radians(rate)
    return replace(base, spin_deg_per_tick=rate, wheel_track=track,
                   beam_angle_deg=int(round(m.beam_angle_deg)), opcode_ticks=op_ticks)


def calibration_programs(spin_wait: int = 90, straight_wait: int = 200) -> dict[str, str]:
    """The three NQC programs of the method, by file name.

    Raises:
        LimitError: a wait NQC cannot take, naming ``spin_wait`` or ``straight_wait``.
    """
    _wait_ticks("spin_wait", spin_wait)
    _wait_ticks("straight_wait", straight_wait)
    head = "// cga calibration program ({}): {}\n// Compile and download: nqc -TRCX -d {} (then press Run)\n"
    spin = (head.format("spin", "measure the angle the robot turns, degrees", "spin.nqc")
            + f"task main()\n{{\n  OnRev(OUT_A);\n  OnFwd(OUT_C);\n  Wait({spin_wait});\n"
              "  Off(OUT_A+OUT_C);\n}\n")
    straight = (head.format("straight", "measure the distance the robot drives, cm", "straight.nqc")
                + f"task main()\n{{\n  OnFwd(OUT_A+OUT_C);\n  Wait({straight_wait});\n  Off(OUT_A+OUT_C);\n}}\n")
    body = "".join("  Off(OUT_B);\n" for _ in range(_TIMING_STATEMENTS))
    timing = (head.format("timing", f"measure the seconds between the two tones ({TIMING_OPCODES} opcodes)",
                          "timing.nqc")
              + "// OUT_B is not connected: each Off(OUT_B) is one opcode that does nothing visible.\n"
              + "task main()\n{\n  PlayTone(440, 10);\n" + body + "  PlayTone(880, 10);\n}\n")
    return {"spin.nqc": spin, "straight.nqc": straight, "timing.nqc": timing}
