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

``tests/robot/test_calibration.py`` runs the compiled programs in the virtual RCX and
gets the model's own constants back.

Issue 23: each program run ``N`` times (a measurement file, :func:`load_measurements`)
gives the model from the means and, from the spreads, a ``[noise]`` section
(:func:`estimate_noise`: which estimator, and a 95 % interval for each magnitude).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

from cga.errors import LimitError
from cga.world.noise import Noise
from cga.world.robot import QUANTA_PER_TICK, RobotModel

__all__ = ["Measurements", "calibrate", "calibration_programs", "TIMING_OPCODES", "UNIT_CM", "RepeatedMeasurements",
           "Estimate", "load_measurements", "estimate_noise", "calibrate_measured", "MIN_REPEATS"]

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


# ------------------------------------------------------------------ repeated measurements (issue 23)
#: The fewest repeats of each measurement: a spread needs at least 2, and 3 is the least
#: that gives its interval a finite upper end worth reading.
MIN_REPEATS = 3
_MEASUREMENT_KEYS = {"": ("spin_wait", "straight_wait", "beam_angle", "timing_seconds", "straight", "spin", "light"),
                     "straight": ("distance_cm", "end_heading_deg"), "spin": ("angle_deg",), "light": ("places",)}


@dataclass(frozen=True, slots=True)
class RepeatedMeasurements:
    """What the user measured, each calibration program run ``N`` times (a measurement file).

    Attributes:
        spin_wait_ticks, straight_wait_ticks: ``W`` of ``spin.nqc`` and ``straight.nqc``, ticks.
        beam_angle_deg: the light sensors' beam angle, degrees.
        timing_seconds: the gap of ``timing.nqc``, s (None: keep 3.2 ms per opcode).
        straight_cm: each straight run's distance, cm.
        end_heading_deg: each straight run's heading at its end against its start, degrees,
            counter-clockwise (the robot veered left) positive.
        spin_degrees: each spin's angle, degrees.
        light: readings (whole percent) at each of a few fixed places, a tuple per place.
    """

    spin_wait_ticks: int
    straight_wait_ticks: int
    beam_angle_deg: float
    timing_seconds: float | None
    straight_cm: tuple[float, ...]
    end_heading_deg: tuple[float, ...]
    spin_degrees: tuple[float, ...]
    light: tuple[tuple[float, ...], ...]


@dataclass(frozen=True, slots=True)
class Estimate:
    """A noise magnitude estimated from measurements, with its 95 % interval and how."""

    value: float
    low: float
    high: float
    how: str


def _numbers(path: str, key: str, values: object, low: float, high: float, what: str,
             open_low: bool = False) -> tuple[float, ...]:
    """``values`` as floats if it is a list of at least :data:`MIN_REPEATS` numbers in range."""
    from cga.errors import InputError

    if not isinstance(values, list):
        raise InputError(path, f"key {key!r}", f"must be a list of {what}, got {str(values)[:30]!r}")
    if len(values) < MIN_REPEATS:
        raise InputError(path, f"key {key!r}", f"{len(values)} value{'s' if len(values) != 1 else ''}: too few "
                                               f"repeats to estimate a spread (at least {MIN_REPEATS})")
    out = []
    for i, v in enumerate(values):
        where = f"key '{key}[{i}]'"
        if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
            raise InputError(path, where, f"{str(v)[:30]!r} is not a number ({what})")
        if v < low or v > high or (open_low and v == low):
            raise InputError(path, where, f"{v!r} is out of range: {what} lie in "
                                          f"{'(' if open_low else '['}{low:g}, {high:g}]")
        out.append(float(v))
    return tuple(out)


def load_measurements(path: str) -> RepeatedMeasurements:
    """A measurement file (TOML, parsed, never evaluated; see ``docs/deploy.md``).

    Raises:
        InputError: one line naming the file, the key (and index) and the value: an unknown
            key, fewer than :data:`MIN_REPEATS` repeats, a negative distance, an angle out of
            range, a reading outside 0..100, anything that is not a number.
    """
    from cga.config import load_toml
    from cga.errors import InputError

    data = load_toml(path)
    for table, known in _MEASUREMENT_KEYS.items():
        section = data if not table else data.get(table)
        if not isinstance(section, dict):
            raise InputError(path, f"key {table!r}", f"missing: give a [{table}] table ({', '.join(known)})")
        for k in section:
            if k not in known:
                raise InputError(path, f"key {(table + '.' if table else '') + k!r}",
                                 f"unknown key (known: {', '.join(known)})")
    straight, spin, light = data["straight"], data["spin"], data["light"]
    for key, section, name in (("straight.distance_cm", straight, "distance_cm"),
                               ("straight.end_heading_deg", straight, "end_heading_deg"),
                               ("spin.angle_deg", spin, "angle_deg"), ("light.places", light, "places")):
        if name not in section:
            raise InputError(path, f"key {key!r}", "missing: this key is required")
    distances = _numbers(path, "straight.distance_cm", straight["distance_cm"], 0.0, 10_000.0,
                         "distances driven, cm, above 0", open_low=True)
    headings = _numbers(path, "straight.end_heading_deg", straight["end_heading_deg"], -180.0, 180.0,
                        "end headings, degrees")
    if len(headings) != len(distances):
        raise InputError(path, "key 'straight.end_heading_deg'", f"{len(headings)} headings for {len(distances)} "
                                                                 "distances: give both of each straight run")
    angles = _numbers(path, "spin.angle_deg", spin["angle_deg"], 0.0, 3600.0, "spin angles, degrees, above 0",
                      open_low=True)
    places = light["places"]
    if not isinstance(places, list) or not places:
        raise InputError(path, "key 'light.places'", "must be a list of lists of readings, one list per place")
    readings = tuple(_numbers(path, f"light.places[{k}]", p, 0.0, 100.0, "light readings, percent")
                     for k, p in enumerate(places))

    def scalar(key: str, default: float | None, kind: type) -> float | None:
        v = data.get(key, default)
        if v is None:
            return None
        if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v) \
                or (kind is int and not isinstance(v, int)):
            raise InputError(path, f"key {key!r}", f"{str(v)[:30]!r} is not a {'whole ' if kind is int else ''}number")
        return v

    try:
        first = Measurements(int(scalar("spin_wait", 90, int) or 0), sum(angles) / len(angles),
                             int(scalar("straight_wait", 200, int) or 0), sum(distances) / len(distances),
                             float(scalar("beam_angle", 30.0, float) or 0.0), scalar("timing_seconds", None, float))
    except LimitError as exc:
        raise InputError(path, f"key {exc.key!r}", exc.message) from None
    except ValueError as exc:
        raise InputError(path, f"key {str(exc).split(' ')[0]!r}", str(exc)) from None
    return RepeatedMeasurements(first.spin_wait_ticks, first.straight_wait_ticks, first.beam_angle_deg,
                                first.timing_seconds, distances, headings, angles, readings)


def _mean(values: tuple[float, ...]) -> float:
    return sum(values) / len(values)


def _sd_interval(ss: float, df: int, scale: float = 1.0, less: float = 0.0) -> tuple[float, float, float]:
    """A standard deviation from a sum of squares ``ss`` with ``df`` degrees of freedom, and its
    95 % chi-square interval, each ``sqrt(max(variance - less, 0)) * scale``."""
    from scipy.stats import chi2  # type: ignore[import-untyped]  # scipy only where an interval is asked for

    def sd(variance: float) -> float:
        return math.sqrt(max(variance - less, 0.0)) * scale

    return sd(ss / df), sd(ss / float(chi2.ppf(0.975, df))), sd(ss / float(chi2.ppf(0.025, df)))


def estimate_noise(m: RepeatedMeasurements, robot: RobotModel) -> dict[str, Estimate]:
    """The noise magnitudes the measurements give (``docs/model.md`` item 81), for the
    calibrated ``robot`` (its wheel track turns headings into a wheel mismatch).

    * ``speed_noise``: each wheel's speed is off by a fraction of standard deviation
      ``s`` per motion, and a straight run's distance and a spin's angle follow the mean
      of the two wheels' speeds, off by ``s / sqrt(2)``: so ``sqrt(2)`` times the pooled
      relative sample standard deviation of the distances and the angles, with the
      chi-square interval (``n_straight + n_spin - 2`` degrees of freedom).
    * ``motor_mismatch``: a straight run turns by ``(v_right - v_left) / track`` times its
      time, so each run's end heading gives ``m = -heading * track / distance``; the
      magnitude is the robot's own ``|mean m|``, with the t interval of the mean.
    * ``light_noise``: the pooled standard deviation of the readings at each place about
      that place's mean, less the whole-percent rounding's variance 1/12 (Sheppard's
      correction), with the chi-square interval (``sum(n_place - 1)`` degrees of freedom).
    """
    from scipy.stats import t as student  # type: ignore[import-untyped]

    d, a = m.straight_cm, m.spin_degrees
    ss = sum((x / _mean(d) - 1.0) ** 2 for x in d) + sum((x / _mean(a) - 1.0) ** 2 for x in a)
    df = len(d) + len(a) - 2
    speed = _sd_interval(ss, df, math.sqrt(2.0))
    out = {"speed_noise": Estimate(*speed, f"sqrt(2) x the pooled relative sample sd of {len(d)} straight "
                                           f"distances and {len(a)} spin angles; chi-square interval, {df} df")}
    track_cm = robot.wheel_track * UNIT_CM
    per_run = [-math.radians(h) * track_cm / x for h, x in zip(m.end_heading_deg, d)]
    mean = _mean(tuple(per_run))
    sd = math.sqrt(sum((v - mean) ** 2 for v in per_run) / (len(per_run) - 1))
    half = float(student.ppf(0.975, len(per_run) - 1)) * sd / math.sqrt(len(per_run))
    lo, hi = mean - half, mean + half
    low = 0.0 if lo <= 0.0 <= hi else min(abs(lo), abs(hi))
    out["motor_mismatch"] = Estimate(abs(mean), low, max(abs(lo), abs(hi)),
                                     f"|mean| of -heading x track / distance over {len(per_run)} straight runs "
                                     f"(this robot's mismatch, {mean:+.4f}); t interval of the mean")
    ss_light = sum((x - _mean(p)) ** 2 for p in m.light for x in p)
    df_light = sum(len(p) - 1 for p in m.light)
    out["light_noise"] = Estimate(*_sd_interval(ss_light, df_light, less=1.0 / 12.0),
                                  f"pooled sample sd of {sum(len(p) for p in m.light)} readings at "
                                  f"{len(m.light)} place{'s' if len(m.light) != 1 else ''} about each place's mean, "
                                  f"less the rounding's 1/12 (Sheppard); chi-square interval, {df_light} df")
    return out


def calibrate_measured(m: RepeatedMeasurements, guesses: Noise, base: RobotModel | None = None,
                       path: str = "<measurements>") -> tuple[RobotModel, Noise, dict[str, Estimate]]:
    """The robot model of the measurements' means (:func:`calibrate`), its noise section (the
    estimated magnitudes; the others, not measured, from ``guesses``) and the estimates.

    Raises:
        InputError: naming ``path``, for an estimate beyond what the noise model accepts.
    """
    from cga.errors import InputError

    robot = calibrate(Measurements(m.spin_wait_ticks, _mean(m.spin_degrees), m.straight_wait_ticks,
                                   _mean(m.straight_cm), m.beam_angle_deg, m.timing_seconds), base)
    estimates = estimate_noise(m, robot)
    try:
        noise = replace(guesses, **{k: e.value for k, e in estimates.items()})
    except ValueError as exc:
        keys = {"speed_noise": "straight.distance_cm", "motor_mismatch": "straight.end_heading_deg",
                "light_noise": "light.places"}
        field = str(exc).split(" ")[0]
        raise InputError(path, f"key {keys.get(field, field)!r}", f"the measurements give {field} "
                                                                 f"{estimates[field].value:.3g}, beyond the noise "
                                                                 f"model: {exc}") from None
    return robot, noise, estimates
