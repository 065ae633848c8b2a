"""Closed-form motion of a differential-drive point robot, with contact (§III.B, §IV.A).

Pure functions of plain floats, written so that the reference executor calls them
as Python and the fast evaluator compiles the very same source with numba.  No
time stepping: a motion with constant motor states is a straight segment, an arc
or a spin in place, and is solved exactly.

Conventions:

* Pose ``(x, y, th)``: units, units, radians counter-clockwise from +x.  The
  functions also take the heading's cosine and sine, ``c = cos(th)`` and
  ``s = sin(th)``, computed once per heading by the caller (:func:`heading_trig`)
  and handed on by :func:`pose_at`: a straight motion keeps its heading, and its
  trigonometry is then never computed again.
* ``v``: forward speed of the robot's centre, units per tick; ``w``: turn rate,
  radians per tick.  With wheel speeds ``vl``, ``vr``: ``v = (vl + vr) / 2`` and
  ``w = (vr - vl) / track``.
* ``rects``: the obstacles, indexable as ``rects[i][0..3] = x0, y0, x1, y1``
  (a tuple of tuples in Python, an ``(n, 4)`` array in compiled code).
* ``slabs``: the walls given as segments with a thickness (issue 19; empty in the
  paper's layouts), each the row :func:`slab` makes of it: a rectangle turned along
  its segment, indexable as ``slabs[i][0..9]`` (:data:`SLAB_FIELDS`).

Contact (§III.B: "the coordinates were adjusted to the point that the robot
encountered the obstacle"): the motion stops at the first moment the robot would
enter an obstacle or leave the arena, and the robot stays there (heading too)
for the rest of that motion.  The robot may touch and slide along a boundary.
Touching obstacles act as one solid: a point on a shared edge is inside.
Boxes and walls act as one solid too.
"""

from __future__ import annotations

import math

__all__ = [
    "EPS",
    "heading_trig",
    "wheel_motion",
    "pose_at",
    "is_blocked",
    "slab",
    "SLAB_FIELDS",
    "first_contact",
    "bumper_pressed",
    "approach",
    "candidate_capacity",
]

#: Geometric tolerance, units: a point closer than this to a boundary is on it.
EPS = 1e-9
_TWO_PI = 2.0 * math.pi


def wheel_motion(left: float, right: float, wheel_speed: float, track: float) -> tuple[float, float]:
    """``(v, w)`` for motor signs ``left``, ``right`` in {-1, 0, 1}, each times its wheel's
    gain (1 for the model robot; a noisy robot's differ, :mod:`cga.world.noise`)."""
    vl = left * wheel_speed
    vr = right * wheel_speed
    return 0.5 * (vl + vr), (vr - vl) / track


def heading_trig(th: float) -> tuple[float, float]:
    """``(cos th, sin th)``: what the functions below take with a heading."""
    return math.cos(th), math.sin(th)


def pose_at(x: float, y: float, th: float, c: float, s: float, v: float, w: float,
            t: float) -> tuple[float, float, float, float, float]:
    """The pose after ``t`` ticks of constant ``(v, w)``, with no obstacles.

    Returns ``(x, y, th, cos th, sin th)`` of the new pose.
    """
    if w == 0.0:
        return x + v * t * c, y + v * t * s, th, c, s
    th1 = th + w * t
    r = v / w
    c1 = math.cos(th1)
    s1 = math.sin(th1)
    return x + r * (s1 - s), y - r * (c1 - c), th1, c1, s1


#: The columns of a wall's row (:func:`slab`): a corner ``(ax, ay)`` of the segment,
#: its unit direction ``(ux, uy)``, its length and half its thickness (units), and the
#: wall's bounding box ``(x0, y0, x1, y1)``.
SLAB_FIELDS = ("ax", "ay", "ux", "uy", "length", "half", "x0", "y0", "x1", "y1")


def slab(x0: float, y0: float, x1: float, y1: float,
         thickness: float) -> tuple[float, float, float, float, float, float, float, float, float, float]:
    """The row of :data:`SLAB_FIELDS` for the wall from ``(x0, y0)`` to ``(x1, y1)``,
    ``thickness`` units thick: the rectangle of the points at most half the thickness
    from the segment's line, between the lines through its ends square to it (flat ends).

    Raises:
        ValueError: for a segment of zero length or a thickness that is not positive.
    """
    dx = x1 - x0
    dy = y1 - y0
    length = math.sqrt(dx * dx + dy * dy)
    if not length > 0.0:
        raise ValueError("a wall must have a length")
    if not thickness > 0.0:
        raise ValueError("a wall's thickness must be positive")
    ux = dx / length
    uy = dy / length
    half = 0.5 * thickness
    ex = half * abs(uy)
    ey = half * abs(ux)
    return (x0, y0, ux, uy, length, half, min(x0, x1) - ex, min(y0, y1) - ey, max(x0, x1) + ex, max(y0, y1) + ey)


def _in_slab(px: float, py: float, slabs, i: int) -> bool:  # type: ignore[no-untyped-def]
    """True if the point lies in wall ``i`` (its closed rectangle)."""
    dx = px - slabs[i][0]
    dy = py - slabs[i][1]
    along = dx * slabs[i][2] + dy * slabs[i][3]
    across = dy * slabs[i][2] - dx * slabs[i][3]
    return 0.0 <= along <= slabs[i][4] and -slabs[i][5] <= across <= slabs[i][5]


def _in_obstacles(x: float, y: float, rects, slabs) -> bool:  # type: ignore[no-untyped-def]
    """True if a small square around the point is covered by the union of obstacles and walls."""
    for dx in (-EPS, EPS):
        for dy in (-EPS, EPS):
            px = x + dx
            py = y + dy
            covered = False
            for i in range(len(rects)):
                # rects[i][k], not a name for rects[i]: compiled, a named row would be
                # an array view whose reference count costs more than the test
                if rects[i][0] <= px <= rects[i][2] and rects[i][1] <= py <= rects[i][3]:
                    covered = True
                    break
            if not covered:
                for i in range(len(slabs)):
                    if _in_slab(px, py, slabs, i):
                        covered = True
                        break
            if not covered:
                return False
    return True


def is_blocked(x: float, y: float, width: float, height: float, rects, slabs) -> bool:  # type: ignore[no-untyped-def]
    """True if the point is outside the arena or inside an obstacle or a wall (by more than EPS)."""
    if x < -EPS or x > width + EPS or y < -EPS or y > height + EPS:
        return True
    return _in_obstacles(x, y, rects, slabs)


def candidate_capacity(n_rects: int) -> int:
    """Size of the crossing-time buffer that :func:`first_contact` needs for ``n_rects``
    obstacles and walls together (four lines each, two crossings a line, and the arena's)."""
    return 8 * (n_rects + 1)


def _insert(buf, n: int, t: float, horizon: float) -> int:  # type: ignore[no-untyped-def]
    """Insert ``t`` into the sorted ``buf[:n]`` if it lies in (0, horizon); return the new n."""
    if not (0.0 < t < horizon):
        return n
    k = n
    while k > 0 and buf[k - 1] > t:
        buf[k] = buf[k - 1]
        k -= 1
    buf[k] = t
    return n + 1


def _crossings(buf, n: int, line: float, vertical: bool, x: float, y: float, th: float,  # type: ignore[no-untyped-def]
               c: float, s: float, v: float, w: float, horizon: float) -> int:
    """Add the times in (0, horizon) when the path crosses the line x = line (or y = line)."""
    if w == 0.0:
        d = v * (c if vertical else s)
        p = x if vertical else y
        if d != 0.0:
            n = _insert(buf, n, (line - p) / d, horizon)
        return n
    r = v / w
    period = _TWO_PI / abs(w)
    if vertical:
        cx = x - r * s
        k = (line - cx) / r
        if -1.0 <= k <= 1.0:
            a = math.asin(k)
            n = _insert(buf, n, ((a - th) / w) % period, horizon)
            n = _insert(buf, n, ((math.pi - a - th) / w) % period, horizon)
    else:
        cy = y + r * c
        k = (cy - line) / r
        if -1.0 <= k <= 1.0:
            a = math.acos(k)
            n = _insert(buf, n, ((a - th) / w) % period, horizon)
            n = _insert(buf, n, ((-a - th) / w) % period, horizon)
    return n


def _line_crossings(buf, n: int, nx: float, ny: float, d: float, x: float, y: float, th: float,  # type: ignore[no-untyped-def]
                    c: float, s: float, v: float, w: float, horizon: float) -> int:
    """Add the times in (0, horizon) when the path crosses the line ``nx px + ny py = d``
    (``(nx, ny)`` a unit normal): a wall's side or end, in any direction."""
    if w == 0.0:
        rate = v * (c * nx + s * ny)
        if rate != 0.0:
            n = _insert(buf, n, (d - (x * nx + y * ny)) / rate, horizon)
        return n
    # On the arc, nx px + ny py = n.C + r sin(phi - alpha), phi = th + w t, alpha the normal's angle.
    r = v / w
    period = _TWO_PI / abs(w)
    k = (d - ((x - r * s) * nx + (y + r * c) * ny)) / r
    if -1.0 <= k <= 1.0:
        alpha = math.atan2(ny, nx)
        a = math.asin(k)
        n = _insert(buf, n, ((alpha + a - th) / w) % period, horizon)
        n = _insert(buf, n, ((alpha + math.pi - a - th) / w) % period, horizon)
    return n


def _slab_crossings(buf, n: int, slabs, i: int, x: float, y: float, th: float,  # type: ignore[no-untyped-def]
                    c: float, s: float, v: float, w: float, horizon: float) -> int:
    """Add the times in (0, horizon) when the path crosses one of wall ``i``'s four lines."""
    ax, ay, ux, uy, length, half = slabs[i][0], slabs[i][1], slabs[i][2], slabs[i][3], slabs[i][4], slabs[i][5]
    base = ax * ux + ay * uy
    n = _line_crossings(buf, n, ux, uy, base, x, y, th, c, s, v, w, horizon)
    n = _line_crossings(buf, n, ux, uy, base + length, x, y, th, c, s, v, w, horizon)
    side = ay * ux - ax * uy
    n = _line_crossings(buf, n, -uy, ux, side - half, x, y, th, c, s, v, w, horizon)
    n = _line_crossings(buf, n, -uy, ux, side + half, x, y, th, c, s, v, w, horizon)
    return n


def first_contact(x: float, y: float, th: float, c: float, s: float, v: float, w: float,  # type: ignore[no-untyped-def]
                  duration: float, width: float, height: float, rects, slabs, buf) -> float:
    """Time in ``[0, duration]`` at which the motion is stopped by contact.

    Returns ``duration`` when nothing stops it.  ``buf`` is scratch space of
    :func:`candidate_capacity` floats.

    Method: collect every time the path crosses a wall line or the edge line of
    an obstacle or wall segment near the path; between two such times the robot stays
    in one cell of the arrangement those lines make, and every obstacle and wall is
    convex (the points inside all four of its lines), so the robot is blocked for the
    whole interval or for none of it.  The first blocked interval starts at the contact time.  An arc
    repeats after one revolution, so only the first revolution is searched.
    """
    if duration <= 0.0 or v == 0.0:
        return duration
    if w == 0.0:
        horizon = duration
        ex = x + v * duration * c
        ey = y + v * duration * s
        bx0, bx1 = min(x, ex), max(x, ex)
        by0, by1 = min(y, ey), max(y, ey)
    else:
        # The arc's circle, cut to the square of half-side the path's length around the
        # start (no point of the path is farther from it), widened by more than the
        # rounding of pose_at: a short motion on a wide arc has a small box.
        horizon = min(duration, _TWO_PI / abs(w))
        r = v / w
        cx = x - r * s
        cy = y + r * c
        ar = abs(r)
        reach = abs(v) * horizon
        slack = EPS + 1e-15 * (ar + abs(x) + abs(y) + reach)
        bx0 = max(cx - ar, x - reach) - slack
        bx1 = min(cx + ar, x + reach) + slack
        by0 = max(cy - ar, y - reach) - slack
        by1 = min(cy + ar, y + reach) + slack
    # The path stays inside its bounding box: if the box is free, nothing stops it.
    near = bx0 < EPS or by0 < EPS or bx1 > width - EPS or by1 > height - EPS
    if not near:
        for i in range(len(rects)):
            if not (rects[i][2] < bx0 - EPS or rects[i][0] > bx1 + EPS
                    or rects[i][3] < by0 - EPS or rects[i][1] > by1 + EPS):
                near = True
                break
        if not near:
            for i in range(len(slabs)):
                if not (slabs[i][8] < bx0 - EPS or slabs[i][6] > bx1 + EPS
                        or slabs[i][9] < by0 - EPS or slabs[i][7] > by1 + EPS):
                    near = True
                    break
        if not near:
            return duration
    n = 0
    n = _crossings(buf, n, 0.0, True, x, y, th, c, s, v, w, horizon)
    n = _crossings(buf, n, width, True, x, y, th, c, s, v, w, horizon)
    n = _crossings(buf, n, 0.0, False, x, y, th, c, s, v, w, horizon)
    n = _crossings(buf, n, height, False, x, y, th, c, s, v, w, horizon)
    for i in range(len(rects)):
        if (rects[i][2] < bx0 - EPS or rects[i][0] > bx1 + EPS
                or rects[i][3] < by0 - EPS or rects[i][1] > by1 + EPS):
            continue
        n = _crossings(buf, n, rects[i][0], True, x, y, th, c, s, v, w, horizon)
        n = _crossings(buf, n, rects[i][2], True, x, y, th, c, s, v, w, horizon)
        n = _crossings(buf, n, rects[i][1], False, x, y, th, c, s, v, w, horizon)
        n = _crossings(buf, n, rects[i][3], False, x, y, th, c, s, v, w, horizon)
    for i in range(len(slabs)):
        if (slabs[i][8] < bx0 - EPS or slabs[i][6] > bx1 + EPS
                or slabs[i][9] < by0 - EPS or slabs[i][7] > by1 + EPS):
            continue
        n = _slab_crossings(buf, n, slabs, i, x, y, th, c, s, v, w, horizon)
    prev = 0.0
    for k in range(n + 1):
        t = buf[k] if k < n else horizon
        if t <= prev:
            continue
        px, py, _, _, _ = pose_at(x, y, th, c, s, v, w, 0.5 * (prev + t))
        if is_blocked(px, py, width, height, rects, slabs):
            return prev
        prev = t
    return duration


def bumper_pressed(x: float, y: float, c: float, s: float, reach: float,  # type: ignore[no-untyped-def]
                   width: float, height: float, rects, slabs) -> bool:
    """The front bump sensor: pressed when the point ``reach`` units ahead is blocked
    (``c``, ``s``: the heading's cosine and sine)."""
    return is_blocked(x + reach * c, y + reach * s, width, height, rects, slabs)


def approach(x: float, y: float, th: float, c: float, s: float, v: float, w: float,
             duration: float, radius: float, beat: float) -> tuple[float, float]:
    """How close the motion comes to the light at the origin.

    ``beat`` is the least distance known so far (``math.inf``: none).  When the
    whole motion stays farther than both ``beat`` and ``radius`` (by more than
    rounding), nothing it could report would count, and ``(inf, -1.0)`` comes back
    at once: an exact early-out, since the result would be ignored either way.

    Returns:
        ``(min_distance, t_within)``: the least distance to (0, 0) over
        ``[0, duration]``, and the first time the distance is at most ``radius``
        (-1.0 if never).  Units and ticks.
    """
    d0 = math.sqrt(x * x + y * y)
    if d0 <= radius:
        t_in = 0.0
    else:
        t_in = -1.0
    if v == 0.0 or duration <= 0.0:
        return d0, t_in
    far = max(beat, radius) * (1.0 + 1e-9) + 1e-9
    if d0 - abs(v) * duration > far:  # no point of the path (its length |v| duration) is nearer
        return math.inf, -1.0
    if w == 0.0:
        ux = v * c
        uy = v * s
        a = ux * ux + uy * uy
        b = x * ux + y * uy
        ts = -b / a
        if ts < 0.0:
            ts = 0.0
        if ts > duration:
            ts = duration
        px = x + ux * ts
        py = y + uy * ts
        dmin = math.sqrt(px * px + py * py)
        if t_in < 0.0:
            c = x * x + y * y - radius * radius
            disc = b * b - a * c
            if disc >= 0.0:
                t1 = (-b - math.sqrt(disc)) / a
                if 0.0 <= t1 <= duration:
                    t_in = t1
        return min(dmin, d0), t_in
    r = v / w
    period = _TWO_PI / abs(w)
    cx = x - r * s
    cy = y + r * c
    rho = math.sqrt(cx * cx + cy * cy)
    if abs(rho - abs(r)) > far:  # no point of the whole circle is nearer than that
        return math.inf, -1.0
    ex, ey, _, _, _ = pose_at(x, y, th, c, s, v, w, duration)
    dmin = min(d0, math.sqrt(ex * ex + ey * ey))
    if rho < EPS:
        return dmin, t_in
    beta = math.atan2(cy, cx)
    # distance^2 = rho^2 + r^2 + 2 r rho sin(phi - beta), phi = th + w t
    target = beta - 0.5 * math.pi if r > 0.0 else beta + 0.5 * math.pi
    ts = ((target - th) / w) % period
    if ts <= duration:
        dmin = min(dmin, abs(rho - abs(r)))
    if t_in < 0.0:
        q = (radius * radius - rho * rho - r * r) / (2.0 * r * rho)
        if -1.0 <= q <= 1.0:
            a = math.asin(q)
            t1 = ((beta + a - th) / w) % period
            t2 = ((beta + math.pi - a - th) / w) % period
            best = min(t1, t2)
            if best <= duration:
                t_in = best
    return dmin, t_in
