"""The light field and the two light sensors (§III.A, §III.B).

§III.B: "the corners had been given fixed luminosity values.  Along the walls,
luminosity was assumed to decrease linearly with distance; when closer to the
light, however, the change was less.  For the inner points of the experiment
area, the intersection point of the beam line coming from the left and right
light sensors of the robot with each wall was computed. [...] the luminosity of
the point of the beam projection on the wall could be computed.  Then, the
luminosity decreased linearly with the distance from the wall."

Pure functions of floats (shared with the compiled evaluator).  ``field`` is the
tuple of :meth:`cga.world.robot.LightField.as_tuple`.  Obstacles cast no shadow in
the paper's model; a task may ask for shadows (issue 19, ``docs/model.md`` item 94):
then a robot from which the line to the light passes through a box or a wall reads the
room's light on both sensors (:func:`in_shadow`, :func:`scene_readings`).

=======  ========  =================================================
sensor   input     beam
=======  ========  =================================================
S1       1         heading + beam angle (left, counter-clockwise)
S3       3         heading - beam angle (right)
bumper   2         see :func:`cga.world.motion.bumper_pressed`
=======  ========  =================================================
"""

from __future__ import annotations

import math

__all__ = ["near_wall", "far_wall", "beam_directions", "beam_hit", "beam_reading", "sensor_readings", "NO_READING",
           "readings_at", "scene_readings", "in_shadow", "LIGHT_OUT_READING", "LIGHT_CORNER", "KNEE", "KNEE_VALUE", "NEAR_CORNER", "FAR_CORNER", "ATTENUATION"]

#: Positions in ``field`` (:meth:`cga.world.robot.LightField.as_tuple`): the light's
#: corner, the knee's distance and value, the near and far corners (percent, units) and
#: the attenuation away from the wall (percent a unit).
LIGHT_CORNER, KNEE, KNEE_VALUE, NEAR_CORNER, FAR_CORNER, ATTENUATION = range(6)

#: What :func:`readings_at` takes before the first reading: no pose equals its NaNs.
NO_READING = (math.nan, math.nan, math.nan, 0.0, 0.0, 0.0, 0.0, 0, 0)


def near_wall(d: float, size: float, field) -> float:  # type: ignore[no-untyped-def]
    """Percent on a wall that meets the light, ``d`` units from the light."""
    light_corner, knee, knee_value, near_corner = field[LIGHT_CORNER], field[KNEE], field[KNEE_VALUE], field[NEAR_CORNER]
    if d <= knee:
        return light_corner + (knee_value - light_corner) * d / knee
    return knee_value + (near_corner - knee_value) * (d - knee) / (size - knee)


def far_wall(d: float, size: float, field) -> float:  # type: ignore[no-untyped-def]
    """Percent on a far wall, ``d`` units from its corner nearer the light."""
    return field[NEAR_CORNER] + (field[FAR_CORNER] - field[NEAR_CORNER]) * d / size


def beam_directions(th: float, beam_angle: float) -> tuple[float, float, float, float]:
    """``(cos, sin)`` of S1's beam (``th + beam_angle``), then of S3's (``th - beam_angle``).

    They depend on the heading only, so a caller may keep them while the heading holds.
    """
    left = th + beam_angle
    right = th - beam_angle
    return math.cos(left), math.sin(left), math.cos(right), math.sin(right)


def beam_hit(x: float, y: float, c: float, s: float, width: float, height: float) -> tuple[float, float, float]:
    """Where a beam from (x, y) in direction ``(c, s)`` (cosine and sine of its angle)
    meets the wall, and how far it ran.

    Returns ``(hx, hy, length)``, units.
    """
    sx = math.inf
    sy = math.inf
    if c > 0.0:
        sx = (width - x) / c
    elif c < 0.0:
        sx = -x / c
    if s > 0.0:
        sy = (height - y) / s
    elif s < 0.0:
        sy = -y / s
    length = sx if sx < sy else sy
    if length < 0.0:
        length = 0.0
    return x + length * c, y + length * s, length


def beam_reading(x: float, y: float, c: float, s: float, width: float, height: float, field) -> int:  # type: ignore[no-untyped-def]
    """A light sensor's reading, whole percent 0..100, for a beam in direction ``(c, s)``."""
    hx, hy, length = beam_hit(x, y, c, s, width, height)
    # Which wall: the one the hit point lies on (the nearer line wins at a corner).
    dl = abs(hx)
    dr = abs(width - hx)
    db = abs(hy)
    dt = abs(height - hy)
    m = min(dl, dr, db, dt)
    if m == dl:
        lum = near_wall(hy, height, field)
    elif m == db:
        lum = near_wall(hx, width, field)
    elif m == dr:
        lum = far_wall(hy, height, field)
    else:
        lum = far_wall(hx, width, field)
    value = lum - field[ATTENUATION] * length
    if value < 0.0:
        value = 0.0
    if value > 100.0:
        value = 100.0
    return int(math.floor(value + 0.5))


def sensor_readings(x: float, y: float, c1: float, s1: float, c3: float, s3: float,  # type: ignore[no-untyped-def]
                    width: float, height: float, field) -> tuple[int, int]:
    """``(S1, S3)``: the left and right light sensors, percent, for the beam
    directions of :func:`beam_directions`."""
    return (
        beam_reading(x, y, c1, s1, width, height, field),
        beam_reading(x, y, c3, s3, width, height, field),
    )


def readings_at(x: float, y: float, th: float, last, beam_angle: float, width: float,  # type: ignore[no-untyped-def]
                height: float, field) -> tuple[int, int, tuple[float, float, float, float, float, float, float, int, int]]:
    """``(S1, S3, memo)``: the light sensors at the pose ``(x, y, th)``, percent.

    ``last`` is the ``memo`` the previous reading returned (:data:`NO_READING` at
    first): the pose it read at, its beams' directions (:func:`beam_directions`) and
    its readings.  Readings are a function of the pose, so while the robot has not
    moved they are the ones read last, and while its heading holds so are the beams'
    directions: neither is computed again.  (A robot pinned against a wall reads at
    one pose again and again.)
    """
    if th == last[2]:
        if x == last[0] and y == last[1]:
            return last[7], last[8], last
        c1, s1, c3, s3 = last[3], last[4], last[5], last[6]
    else:
        c1, s1, c3, s3 = beam_directions(th, beam_angle)
    r1, r3 = sensor_readings(x, y, c1, s1, c3, s3, width, height, field)
    return r1, r3, (x, y, th, c1, s1, c3, s3, r1, r3)


#: What both light sensors read while the light is out (issue 19, ``docs/model.md`` item 82):
#: an even field, the far corner's percent of the paper's field (the room's own light).
LIGHT_OUT_READING = 10


def _clip(t0: float, t1: float, p: float, d: float, lo: float, hi: float) -> tuple[float, float]:
    """The part ``[t0, t1]`` of the parameters ``t`` at which ``p + t d`` lies in ``[lo, hi]``
    along one axis (Liang and Barsky's clipping); none left when ``t0 >= t1``."""
    if d == 0.0:
        if p <= lo or p >= hi:
            return 1.0, 0.0
        return t0, t1
    a = (lo - p) / d
    b = (hi - p) / d
    if a > b:
        a, b = b, a
    return (a if a > t0 else t0), (b if b < t1 else t1)


def _crosses_box(x: float, y: float, dx: float, dy: float, x0: float, y0: float, x1: float, y1: float) -> bool:
    """True if a stretch of positive length of the segment from ``(x, y)`` to
    ``(x + dx, y + dy)`` lies inside the box ``[x0, x1] x [y0, y1]``: a segment that only
    touches an edge or a corner does not cross it."""
    t0, t1 = _clip(0.0, 1.0, x, dx, x0, x1)
    t0, t1 = _clip(t0, t1, y, dy, y0, y1)
    return t0 < t1


def in_shadow(x: float, y: float, lx: float, ly: float, rects, slabs) -> bool:  # type: ignore[no-untyped-def]
    """True if the line from the robot at ``(x, y)`` to the light at ``(lx, ly)`` passes
    through a box (``rects``, as :mod:`cga.world.motion` takes them) or a wall (``slabs``,
    the rows of :func:`cga.world.motion.slab`), units (issue 19, ``docs/model.md`` item 94).
    A wall is tested in its own frame, where it is the box ``[0, length] x [-half, half]``."""
    dx = lx - x
    dy = ly - y
    for i in range(len(rects)):
        if _crosses_box(x, y, dx, dy, rects[i][0], rects[i][1], rects[i][2], rects[i][3]):
            return True
    for i in range(len(slabs)):
        ux = slabs[i][2]
        uy = slabs[i][3]
        px = x - slabs[i][0]
        py = y - slabs[i][1]
        if _crosses_box(px * ux + py * uy, py * ux - px * uy, dx * ux + dy * uy, dy * ux - dx * uy,
                        0.0, -slabs[i][5], slabs[i][4], slabs[i][5]):
            return True
    return False


def scene_readings(x: float, y: float, th: float, last, beam_angle: float, width: float,  # type: ignore[no-untyped-def]
                   height: float, field, corner: int, out: bool, shadows: bool, rects,
                   slabs) -> tuple[int, int, tuple[float, float, float, float, float, float, float, int, int]]:
    """``(S1, S3, memo)`` as :func:`readings_at`, with the light in ``corner`` of the arena
    and perhaps out (issue 19; ``docs/model.md`` item 82).

    ``corner``: 0 the paper's (0, 0) (§IV.B), 1 (``width``, 0), 2 (0, ``height``),
    3 (``width``, ``height``).  The field is the paper's mirrored: the pose is mirrored
    into the paper's field (x to ``width - x`` for corner 1 or 3, y to ``height - y`` for
    2 or 3, the heading with it), read there, and a mirror in one axis swaps the left and
    right beams.  ``out``: the light is out, an even field: both sensors read
    :data:`LIGHT_OUT_READING`, and the memo stays as it was.  ``shadows``: where the line
    from the robot to the light passes through a box or a wall of ``rects`` and ``slabs``
    (:func:`in_shadow`), both sensors read :data:`LIGHT_OUT_READING` too, the room's light
    without the lamp's, and the memo stays as it was.  Corner 0 with the light on and
    no shadows is :func:`readings_at` itself, bit for bit.
    """
    if out:
        return LIGHT_OUT_READING, LIGHT_OUT_READING, last
    flip_x = corner == 1 or corner == 3
    flip_y = corner == 2 or corner == 3
    if shadows and in_shadow(x, y, width if flip_x else 0.0, height if flip_y else 0.0, rects, slabs):
        return LIGHT_OUT_READING, LIGHT_OUT_READING, last
    if corner == 0:
        return readings_at(x, y, th, last, beam_angle, width, height, field)
    mx = width - x if flip_x else x
    my = height - y if flip_y else y
    if flip_x and flip_y:
        mth = th + math.pi
    elif flip_x:
        mth = math.pi - th
    else:
        mth = -th
    r1, r3, memo = readings_at(mx, my, mth, last, beam_angle, width, height, field)
    if flip_x != flip_y:
        return r3, r1, memo
    return r1, r3, memo
