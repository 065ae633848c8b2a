"""The compiled evaluator (numba).  The reference :mod:`cga.executor` is the spec.

:func:`_run` mirrors :func:`cga.executor.run_program` and
:class:`cga.world.simulation.Simulation` statement for statement (same order of
time charges, flushes and sensor reads), calling the compiled copies of the
world's own functions.  It supports every instruction and any rectangle layout;
there is no feature it lacks and so nothing it silently falls back on.

Compilation happens once per process and is cached on disk by numba
(``cache=True``); :func:`warm_up` triggers it and reports the seconds it took.
"""

from __future__ import annotations

import dataclasses
import math
import time
from typing import Any

import numpy as np
from numba import njit, types
from numba.core import cgutils
from numba.extending import intrinsic

from cga.evaluation import Evaluation, Event, fitness
from cga.executor import STARTUP_OPCODES
from cga.fast.kernels import L, M
from cga.fast.memo import EvaluationMemo
from cga.ga import Scores
from cga.isa import decode_table
from cga.program import Program
from cga.world.arena import Arena
from cga.world.motion import candidate_capacity
from cga.world.robot import QUANTA_PER_TICK, RobotModel

__all__ = ["FastEvaluator", "FastPathUnsupported", "check_supported", "run_program_fast", "warm_up", "OUT_FIELDS"]

#: Layout of the per-program result vector.
OUT_FIELDS = ("x", "y", "th", "clock", "min_distance", "time_to_light", "halted",
              "contacts", "branches", "instructions", "random_draws", "events", "overflow",
              "simulated_events", "slots_read")
_N_OUT = len(OUT_FIELDS)

_OP_NULL, _OP_WAIT, _OP_WAIT_RANDOM, _OP_MOTOR, _OP_IF_LIGHT, _OP_IF_BUMPED, _OP_IF_BR, _OP_IF_BL, _OP_JUMP = range(9)
# numba resolves plain globals only: bind the compiled world functions by name.
_heading_trig = M.heading_trig
_wheel_motion = M.wheel_motion
_first_contact = M.first_contact
_approach = M.approach
_pose_at = M.pose_at
_bumper_pressed = M.bumper_pressed
_sensor_readings = L.sensor_readings
_beam_directions = L.beam_directions
_QPT = QUANTA_PER_TICK
_GOLDEN = np.uint64(0x9E3779B97F4A7C15)
_M1 = np.uint64(0xBF58476D1CE4E5B9)
_M2 = np.uint64(0x94D049BB133111EB)


@njit(cache=True)
def _splitmix(state):  # type: ignore[no-untyped-def]
    state = state + _GOLDEN
    z = state
    z = (z ^ (z >> np.uint64(30))) * _M1
    z = (z ^ (z >> np.uint64(27))) * _M2
    return state, z ^ (z >> np.uint64(31))


@njit(cache=True, inline="always")
def _event(ev, n, clock, kind, x, y, th, a, b):  # type: ignore[no-untyped-def]
    """Record event ``n`` (see :class:`cga.evaluation.Event`) if ``ev`` has room for it."""
    if n < ev.shape[0]:
        ev[n, 0] = clock / _QPT
        ev[n, 1] = kind
        ev[n, 2] = x
        ev[n, 3] = y
        ev[n, 4] = th
        ev[n, 5] = a
        ev[n, 6] = b


@njit(cache=True, inline="always")
def _flush(x, y, th, c, s, ml, mr, clock, moved_to, min_d, ttl, contacts, n_ev, ev,  # type: ignore[no-untyped-def]
           rects, buf, width, height, speed, track, radius):
    """Mirror of :meth:`cga.world.simulation.Simulation.flush` (clock in quanta);
    ``c``, ``s``: the heading's cosine and sine, handed on with it."""
    if clock <= moved_to:
        return x, y, th, c, s, moved_to, min_d, ttl, contacts, n_ev
    dt = (clock - moved_to) / _QPT
    v, w = _wheel_motion(ml, mr, speed, track)
    tc = _first_contact(x, y, th, c, s, v, w, dt, width, height, rects, buf)
    dmin, t_in = _approach(x, y, th, c, s, v, w, tc, radius, min_d)
    if dmin < min_d:
        min_d = dmin
    if ttl < 0.0 and t_in >= 0.0:
        ttl = moved_to / _QPT + t_in
    x, y, th, c, s = _pose_at(x, y, th, c, s, v, w, tc)
    kind = 1 if tc < dt else 0
    contacts += kind
    _event(ev, n_ev, clock, kind, x, y, th, ml, mr)
    return x, y, th, c, s, clock, min_d, ttl, contacts, n_ev + 1


@njit(cache=True, inline="always")
def _drive(pa, fa, pc, fc, ml, mr, x, y, th, c, s, clock, moved_to, min_d, ttl, contacts, n_ev, ev,  # type: ignore[no-untyped-def]
           rects, buf, width, height, speed, track, radius):
    """Mirror of ``Simulation._drive`` for both outputs: give the wheels the signs of
    their outputs' (power, direction), integrating the motion first if one changes."""
    sa = (1 if fa else -1) if pa else 0
    sc = (1 if fc else -1) if pc else 0
    if sa != ml or sc != mr:
        x, y, th, c, s, moved_to, min_d, ttl, contacts, n_ev = _flush(
            x, y, th, c, s, ml, mr, clock, moved_to, min_d, ttl, contacts, n_ev, ev,
            rects, buf, width, height, speed, track, radius)
    return sa, sc, x, y, th, c, s, moved_to, min_d, ttl, contacts, n_ev


@njit(cache=True, inline="always")
def _note_read(seen, reads, n_reads, slot):  # type: ignore[no-untyped-def]
    """Append ``slot`` to ``reads`` the first time it is read (``seen``: a bit per slot)."""
    bit = np.uint64(1) << np.uint64(slot)
    if not seen & bit:
        seen |= bit
        reads[n_reads] = slot
        n_reads += 1
    return seen, n_reads


@njit(cache=True, inline="always")
def _light(x, y, th, beams_th, c1, s1, c3, s3, beam, width, height, field):  # type: ignore[no-untyped-def]
    """``(S1, S3)`` now, and the beams' directions, computed again only if the heading
    ``th`` is not the ``beams_th`` they are for."""
    if th != beams_th:
        c1, s1, c3, s3 = _beam_directions(th, beam)
        beams_th = th
    r1, r3 = _sensor_readings(x, y, c1, s1, c3, s3, width, height, field)
    return r1, r3, beams_th, c1, s1, c3, s3


@intrinsic
def _borrowed(typingctx, arr):  # type: ignore[no-untyped-def]
    """A view of ``arr`` that takes part in no reference counting (a null meminfo).

    Numba counts references to every array it passes to a function or slices
    (atomic increments and decrements); in this kernel, whose helpers take the
    obstacle table and scratch buffers thousands of times per program, that was
    most of the time.  The views are made at the top of :func:`_run` from its own
    arguments, which its caller holds for the whole call, so they cannot outlive
    their data.
    """
    if not isinstance(arr, types.Array):
        return None

    def codegen(context, builder, signature, args):  # type: ignore[no-untyped-def]
        src = context.make_array(arr)(context, builder, value=args[0])
        dst = context.make_array(arr)(context, builder)
        dst.meminfo = cgutils.get_null_value(dst.meminfo.type)
        dst.parent = cgutils.get_null_value(dst.parent.type)
        dst.nitems = src.nitems
        dst.itemsize = src.itemsize
        dst.data = src.data
        dst.shape = src.shape
        dst.strides = src.strides
        return dst._getvalue()

    return arr(arr), codegen


@njit(cache=True)
def _run(prog, table, rects, start, params, iparams, field, key, ev, out, reads, skip_cycles,  # type: ignore[no-untyped-def]
         buf, snap_f, snap_i, snap_ok):
    """Evaluate one program; results into ``out``, events into ``ev`` (may have 0 rows).

    The state lives in locals, and the flush is repeated inline where the reference
    calls ``Simulation.flush``: a version that kept the state in arrays behind
    helper functions measured half as fast (numba cannot keep heap arrays in
    registers), and this is the hot loop.  The differential tests hold every line
    of it to the reference.  ``pa``/``fa`` and ``pc``/``fc`` are the outputs' power
    and direction (``Simulation.power``, ``Simulation.forward``), ``ml``/``mr`` the
    wheels' signs; ``c``, ``s`` the heading's cosine and sine, and ``c1`` .. ``s3``
    the beams' (:func:`cga.world.light.beam_directions`), kept for the heading
    ``beams_th`` they were computed at.

    ``reads`` receives the program's slots (``7 * gene + position``, position 0
    the loop count) in the order they were first read before the timer ran out,
    and ``out[14]`` their number: the result depends on nothing else of the
    program (and on the key only if ``out[10]``, the random draws, is not 0).

    ``buf`` (:func:`cga.world.motion.candidate_capacity` floats), ``snap_f``
    ``(7, 5)``, ``snap_i`` ``(7, 12)`` int64 and ``snap_ok`` ``(7,)`` bool are
    scratch space from the caller.

    With ``skip_cycles``, a pass that starts in exactly the state (bit for bit) of an
    earlier pass of the same gene, with no random draw in between, is a cycle that
    repeats until the timer: whole cycles are skipped at once (the clock counts
    integer quanta, so the skip is exact), and the last, partial cycle runs as usual.
    The time not yet integrated (``clock - moved_to``) belongs to that state, except
    while both wheels stand still: integrating a stand-still moves nothing, so only
    the time to the light could depend on when it is done, and it cannot once the
    light was reached or while the robot is outside the radius.  (Sums of positions
    that start positive are never -0.0, so adding a zero motion keeps them as they
    are, bit for bit.)
    """
    prog = _borrowed(prog)
    table = _borrowed(table)
    rects = _borrowed(rects)
    field = _borrowed(field)
    ev = _borrowed(ev)
    reads = _borrowed(reads)
    buf = _borrowed(buf)
    snap_f = _borrowed(snap_f)
    snap_i = _borrowed(snap_i)
    snap_ok = _borrowed(snap_ok)
    width, height, speed, track, beam, reach, radius = (
        params[0], params[1], params[2], params[3], params[4], params[5], params[6])
    turn_q, cost, timer, startup = iparams[0], iparams[1], iparams[2], iparams[3]
    snap_ok[:] = False
    x, y, th = start[0], start[1], start[2]
    c, s = _heading_trig(th)
    beams_th = math.nan
    c1 = s1 = c3 = s3 = 0.0
    ml = 0
    mr = 0
    pa = False
    pc = False
    fa = True
    fc = True
    clock = min(startup * cost, timer)
    moved_to = 0
    min_d = math.sqrt(x * x + y * y)
    ttl = 0.0 if min_d <= radius else -1.0
    contacts = 0
    branches = 0
    n_ev = 0
    executed = 0
    draws = 0
    seen = np.uint64(0)
    n_reads = 0
    state = np.uint64(key)
    gene = 0
    while gene < 7 and clock < timer:
        seen, n_reads = _note_read(seen, reads, n_reads, 7 * gene)
        rep = prog[gene, 0]
        next_gene = gene + 1
        passes = 0
        while (rep == 0 or passes < rep) and clock < timer:
            if skip_cycles and (rep == 0 or passes == 0):
                if (snap_ok[gene] and snap_f[gene, 0] == x and snap_f[gene, 1] == y
                        and snap_f[gene, 2] == th and snap_f[gene, 3] == min_d
                        and snap_f[gene, 4] == ttl and snap_i[gene, 0] == ml
                        and snap_i[gene, 1] == mr
                        and (snap_i[gene, 2] == clock - moved_to
                             or (ml == 0 and mr == 0
                                 and (ttl >= 0.0 or math.sqrt(x * x + y * y) > radius)))
                        and snap_i[gene, 3] == draws and snap_i[gene, 8] == pa
                        and snap_i[gene, 9] == pc and snap_i[gene, 10] == fa
                        and snap_i[gene, 11] == fc):
                    period = clock - snap_i[gene, 4]
                    k = (timer - clock) // period - 1
                    if k >= 1:
                        clock += k * period
                        moved_to += k * period
                        contacts += k * (contacts - snap_i[gene, 5])
                        branches += k * (branches - snap_i[gene, 6])
                        executed += k * (executed - snap_i[gene, 7])
                    snap_ok[:] = False
                else:
                    snap_ok[gene] = True
                    snap_f[gene, 0] = x
                    snap_f[gene, 1] = y
                    snap_f[gene, 2] = th
                    snap_f[gene, 3] = min_d
                    snap_f[gene, 4] = ttl
                    snap_i[gene, 0] = ml
                    snap_i[gene, 1] = mr
                    snap_i[gene, 2] = clock - moved_to
                    snap_i[gene, 3] = draws
                    snap_i[gene, 4] = clock
                    snap_i[gene, 5] = contacts
                    snap_i[gene, 6] = branches
                    snap_i[gene, 7] = executed
                    snap_i[gene, 8] = pa
                    snap_i[gene, 9] = pc
                    snap_i[gene, 10] = fa
                    snap_i[gene, 11] = fc
            jumped = False
            for j in range(1, 7):
                if clock >= timer:
                    continue
                seen, n_reads = _note_read(seen, reads, n_reads, 7 * gene + j)
                code = prog[gene, j]
                op = table[code, 0]
                if op == _OP_NULL:
                    continue
                executed += 1
                if op == _OP_WAIT:
                    clock = min(clock + cost, timer)
                    clock = min(clock + table[code, 1] * _QPT, timer)
                elif op == _OP_WAIT_RANDOM:
                    clock = min(clock + cost, timer)
                    state, z = _splitmix(state)
                    draws += 1
                    r = int(((z >> np.uint64(11)) * (1.0 / 9007199254740992.0)) * (table[code, 1] + 1))
                    clock = min(clock + r * _QPT, timer)
                elif op == _OP_MOTOR:
                    motor = table[code, 1]
                    mode = table[code, 2]
                    if mode != 0:
                        clock = min(clock + cost, timer)  # dir X
                        if motor == 0:
                            fa = mode == 1
                        else:
                            fc = mode == 1
                        ml, mr, x, y, th, c, s, moved_to, min_d, ttl, contacts, n_ev = _drive(
                            pa, fa, pc, fc, ml, mr, x, y, th, c, s, clock, moved_to, min_d, ttl, contacts, n_ev,
                            ev, rects, buf, width, height, speed, track, radius)
                    clock = min(clock + cost, timer)  # out X
                    if motor == 0:
                        pa = mode != 0
                    else:
                        pc = mode != 0
                    ml, mr, x, y, th, c, s, moved_to, min_d, ttl, contacts, n_ev = _drive(
                        pa, fa, pc, fc, ml, mr, x, y, th, c, s, clock, moved_to, min_d, ttl, contacts, n_ev,
                        ev, rects, buf, width, height, speed, track, radius)
                elif op == _OP_JUMP:
                    clock = min(clock + cost, timer)
                    next_gene = table[code, 3]
                    jumped = True
                else:
                    taken = False
                    if op == _OP_IF_LIGHT:
                        # chk SENSOR_1 < SENSOR_3, then if false chk SENSOR_1 > SENSOR_3
                        spin = 0  # +1 clockwise, -1 counter-clockwise, 0 straight on
                        for attempt in range(2):
                            clock = min(clock + cost, timer)
                            x, y, th, c, s, moved_to, min_d, ttl, contacts, n_ev = _flush(
                                x, y, th, c, s, ml, mr, clock, moved_to, min_d, ttl, contacts, n_ev, ev,
                                rects, buf, width, height, speed, track, radius)
                            r1, r3, beams_th, c1, s1, c3, s3 = _light(
                                x, y, th, beams_th, c1, s1, c3, s3, beam, width, height, field)
                            if attempt == 0 and r1 < r3:
                                taken = True
                                spin = 1
                                break
                            if attempt == 1 and r1 > r3:
                                spin = -1
                        # the turn (Fwd/Rev A, Rev/Fwd C, On AC, Wait, Fwd C/A) or OnFwd(OUT_A+OUT_C):
                        # one opcode a step, the outputs' state after each step
                        steps = 5 if spin != 0 else 2
                        for step in range(steps):
                            clock = min(clock + cost, timer)
                            if spin == 0:
                                if step == 0:
                                    fa = True
                                    fc = True
                                else:
                                    pa = True
                                    pc = True
                            elif step == 0:
                                fa = spin == 1
                            elif step == 1:
                                fc = spin != 1
                            elif step == 2:
                                pa = True
                                pc = True
                            elif step == 3:
                                clock = min(clock + turn_q, timer)
                            else:
                                fa = True
                                fc = True
                            ml, mr, x, y, th, c, s, moved_to, min_d, ttl, contacts, n_ev = _drive(
                                pa, fa, pc, fc, ml, mr, x, y, th, c, s, clock, moved_to, min_d, ttl, contacts,
                                n_ev, ev, rects, buf, width, height, speed, track, radius)
                    else:
                        clock = min(clock + cost, timer)  # chk SENSOR_2 == 1
                        x, y, th, c, s, moved_to, min_d, ttl, contacts, n_ev = _flush(
                            x, y, th, c, s, ml, mr, clock, moved_to, min_d, ttl, contacts, n_ev, ev,
                            rects, buf, width, height, speed, track, radius)
                        taken = _bumper_pressed(x, y, c, s, reach, width, height, rects)
                        if taken and op != _OP_IF_BUMPED:
                            clock = min(clock + cost, timer)  # chk SENSOR_1 < SENSOR_3 (or >)
                            x, y, th, c, s, moved_to, min_d, ttl, contacts, n_ev = _flush(
                                x, y, th, c, s, ml, mr, clock, moved_to, min_d, ttl, contacts, n_ev, ev,
                                rects, buf, width, height, speed, track, radius)
                            r1, r3, beams_th, c1, s1, c3, s3 = _light(
                                x, y, th, beams_th, c1, s1, c3, s3, beam, width, height, field)
                            taken = r1 < r3 if op == _OP_IF_BR else r1 > r3
                    clock = min(clock + cost, timer)  # goto
                    next_gene = table[code, 3] if taken else table[code, 4]
                    jumped = True
                if jumped:
                    branches += 1
                    _event(ev, n_ev, clock, 2, x, y, th, gene, next_gene)
                    n_ev += 1
                    break
            if jumped:
                break
            passes += 1
            if rep == 0 and clock < timer:
                clock = min(clock + cost, timer)  # goto gene_g
        gene = next_gene
    if clock < timer:
        clock = min(clock + cost, timer)  # end: Off(OUT_A+OUT_C)
        pa = False
        pc = False
        ml, mr, x, y, th, c, s, moved_to, min_d, ttl, contacts, n_ev = _drive(
            pa, fa, pc, fc, ml, mr, x, y, th, c, s, clock, moved_to, min_d, ttl, contacts, n_ev, ev,
            rects, buf, width, height, speed, track, radius)
    halted = clock < timer
    x, y, th, c, s, moved_to, min_d, ttl, contacts, n_ev = _flush(
        x, y, th, c, s, ml, mr, clock, moved_to, min_d, ttl, contacts, n_ev, ev,
        rects, buf, width, height, speed, track, radius)
    out[0] = x
    out[1] = y
    out[2] = th
    out[3] = clock / _QPT
    out[4] = min_d
    out[5] = ttl
    out[6] = 1.0 if halted else 0.0
    out[7] = contacts
    out[8] = branches
    out[9] = executed
    out[10] = draws
    out[11] = min(n_ev, ev.shape[0])
    out[12] = 1.0 if n_ev > ev.shape[0] else 0.0
    out[13] = n_ev  # motions and branches actually simulated (skipped cycles excluded)
    out[14] = n_reads


@njit(cache=True, nogil=True)
def _run_batch(pop, table, rects, start, params, iparams, field, keys, out, reads, skip_cycles):  # type: ignore[no-untyped-def]
    """:func:`_run` for each program of ``pop``; ``out`` ``(n, len(OUT_FIELDS))``,
    ``reads`` ``(n, 49)`` int8.  It holds no Python object, so it releases the GIL."""
    ev = np.empty((0, 7))
    buf = np.empty(8 * (rects.shape[0] + 1))
    snap_f = np.empty((7, 5))
    snap_i = np.empty((7, 12), dtype=np.int64)
    snap_ok = np.zeros(7, dtype=np.bool_)
    for i in range(pop.shape[0]):
        _run(pop[i], table, rects, start, params, iparams, field, keys[i], ev, out[i], reads[i], skip_cycles,
             buf, snap_f, snap_i, snap_ok)


#: The model parameters this kernel implements.  A field added to the robot model or
#: the light field that is not listed here is a feature the fast path lacks: it
#: refuses to run rather than silently ignore it.
MODELLED_ROBOT_FIELDS = frozenset({"spin_deg_per_tick", "wheel_track", "beam_angle_deg", "opcode_ticks",
                                   "bumper_reach", "timer_ticks", "success_radius", "light"})
MODELLED_LIGHT_FIELDS = frozenset({"light_corner", "knee", "knee_value", "near_corner", "far_corner",
                                   "attenuation"})


_DRAWS = OUT_FIELDS.index("random_draws")
_READS = OUT_FIELDS.index("slots_read")


def _population(population: np.ndarray) -> np.ndarray:
    """``population`` as a contiguous ``(n, 7, 7)`` int16 array, its values checked."""
    pop = np.ascontiguousarray(population, dtype=np.int16)
    if pop.ndim != 3 or pop.shape[1:] != (7, 7):
        raise ValueError(f"expected a (n, 7, 7) population, got shape {pop.shape}")
    if pop.size and (pop[:, :, 0].min() < 0 or pop[:, :, 0].max() > 3
                     or pop[:, :, 1:].min() < 0 or pop[:, :, 1:].max() > 511):
        raise ValueError("population holds values that are not 2-bit loop counts or 9-bit codes")
    return pop


class FastPathUnsupported(NotImplementedError):
    """The model uses something the compiled evaluator does not implement."""


def check_supported(robot: RobotModel) -> None:
    """Refuse a robot model with parameters the kernel does not implement."""
    robot_fields = {f.name for f in dataclasses.fields(robot)}
    light_fields = {f.name for f in dataclasses.fields(robot.light)}
    missing = sorted((robot_fields - MODELLED_ROBOT_FIELDS) | (light_fields - MODELLED_LIGHT_FIELDS))
    if missing:
        raise FastPathUnsupported(
            f"the fast evaluator does not implement {', '.join(missing)}; use --evaluator reference")


class FastEvaluator:
    """Scores populations with the compiled kernel.

    Args:
        arena: where programs run (any rectangles).
        robot: physical constants.
        memo: look programs up in an :class:`cga.fast.memo.EvaluationMemo` before
            simulating them (:meth:`__call__` only; results are the same either way).
        threads: split each batch over this many threads (the kernel releases the GIL).

    Raises:
        FastPathUnsupported: for a model parameter the kernel does not implement.
    """

    def __init__(self, arena: Arena, robot: RobotModel | None = None, memo: bool = True,
                 threads: int = 1) -> None:
        check_supported(robot or RobotModel())
        if threads < 1:
            raise ValueError("threads must be at least 1")
        #: The exact memo of :meth:`__call__` (None with ``memo=False``).
        self.memo = EvaluationMemo() if memo else None
        self.threads = threads
        self.arena = arena
        self.robot = robot or RobotModel()
        r = self.robot
        self._table = decode_table()
        self._rects = np.asarray(arena.rects, dtype=np.float64).reshape(-1, 4)
        self._start = np.array([arena.start[0], arena.start[1], math.radians(arena.start[2])])
        speed, track, beam, reach = r.as_tuple()
        self._params = np.array([arena.width, arena.height, speed, track, beam, reach,
                                 r.success_radius])
        self._iparams = np.array([r.turn_ticks * QUANTA_PER_TICK, r.opcode_quanta, r.timer_quanta,
                                  STARTUP_OPCODES], dtype=np.int64)
        self._field = np.array(r.light.as_tuple())
        self._pool: Any = None
        assert candidate_capacity(len(arena.rects)) == 8 * (len(arena.rects) + 1)

    def raw(self, population: np.ndarray, keys: np.ndarray, skip_cycles: bool = True) -> np.ndarray:
        """``(n, len(OUT_FIELDS))`` result vectors for a ``(n, 7, 7)`` population.

        ``skip_cycles=False`` runs every cycle (for measuring what skipping saves).
        """
        return self._simulate(_population(population), np.ascontiguousarray(keys, dtype=np.uint64),
                              skip_cycles)[0]

    def _simulate(self, pop: np.ndarray, keys: np.ndarray, skip_cycles: bool = True) -> tuple[np.ndarray, np.ndarray]:
        """The kernel's result vectors and read slots for a checked population."""
        out = np.zeros((len(pop), _N_OUT))
        reads = np.zeros((len(pop), 49), dtype=np.int8)
        args = (self._table, self._rects, self._start, self._params, self._iparams, self._field)
        if self.threads == 1 or len(pop) < 2:
            _run_batch(pop, *args, keys, out, reads, skip_cycles)
            return out, reads
        if self._pool is None:
            from concurrent.futures import ThreadPoolExecutor

            self._pool = ThreadPoolExecutor(self.threads)
        bounds = np.linspace(0, len(pop), min(4 * self.threads, len(pop)) + 1).astype(int)
        futures = [self._pool.submit(_run_batch, pop[a:b], *args, keys[a:b], out[a:b], reads[a:b], skip_cycles)
                   for a, b in zip(bounds[:-1], bounds[1:]) if b > a]
        for f in futures:
            f.result()
        return out, reads

    def evaluate(self, population: np.ndarray, keys: np.ndarray) -> np.ndarray:
        """:meth:`raw`, with the memo: programs found there are not simulated."""
        pop = _population(population)
        keys = np.ascontiguousarray(keys, dtype=np.uint64)
        if self.memo is None:
            return self._simulate(pop, keys)[0]
        slots = pop.reshape(len(pop), 49).tolist()
        out = np.empty((len(pop), _N_OUT))
        missing = []
        for i, program in enumerate(slots):
            found = self.memo.lookup(program)
            if found is None:
                missing.append(i)
            else:
                out[i] = found
        if missing:
            fresh, reads = self._simulate(pop[missing], keys[missing])
            out[missing] = fresh
            for k, i in enumerate(missing):
                if fresh[k, _DRAWS] == 0.0:
                    self.memo.store(slots[i], reads[k, : int(fresh[k, _READS])], fresh[k])
        return out

    def __getstate__(self) -> dict[str, object]:
        # A copy sent to another process starts with an empty memo and its own threads.
        state = dict(self.__dict__)
        state["memo"] = EvaluationMemo() if self.memo is not None else None
        state["_pool"] = None
        return state

    def __call__(self, population: np.ndarray, keys: np.ndarray) -> Scores:
        out = self.evaluate(population, keys)
        x, y = out[:, 0], out[:, 1]
        ttl = np.where(out[:, 5] >= 0.0, out[:, 5], np.nan)
        return Scores(fitness(x, y), out[:, 4].copy(), ttl, x.copy(), y.copy())

    def run(self, program: Program, key: int = 0, record: bool = False,
            max_events: int = 200_000) -> Evaluation:
        """Evaluate one program, with its events if asked (same record as the reference)."""
        ev = np.zeros((max_events if record else 0, 7))
        out = np.zeros(_N_OUT)
        _run(program.to_array(), self._table, self._rects, self._start, self._params,
             self._iparams, self._field, np.uint64(key), ev, out, np.zeros(49, dtype=np.int8), not record,
             np.empty(8 * (len(self._rects) + 1)), np.empty((7, 5)), np.empty((7, 12), dtype=np.int64),
             np.zeros(7, dtype=np.bool_))
        if record and out[12]:
            raise RuntimeError(f"more than {max_events} events; raise max_events")
        events = None
        if record:
            events = tuple(Event(float(e[0]), int(e[1]), float(e[2]), float(e[3]), float(e[4]),
                                 int(e[5]), int(e[6])) for e in ev[: int(out[11])])
        halted = bool(out[6])
        ttl = float(out[5])
        return Evaluation(
            x=float(out[0]), y=float(out[1]), heading_deg=math.degrees(out[2]) % 360.0,
            time_ticks=float(out[3]), fitness=fitness(float(out[0]), float(out[1])),
            min_distance=float(out[4]), time_to_light=ttl if ttl >= 0.0 else None,
            reached=ttl >= 0.0, halted=halted, timed_out=not halted,
            contacts=int(out[7]), branches=int(out[8]), instructions=int(out[9]),
            random_draws=int(out[10]), events=events,
        )


def run_program_fast(program: Program, arena: Arena, robot: RobotModel | None = None,
                     key: int = 0, record: bool = False) -> Evaluation:
    """Same signature and record as :func:`cga.executor.run_program`."""
    return FastEvaluator(arena, robot).run(program, key, record)


def warm_up() -> float:
    """Compile (or load from the cache) every kernel; seconds it took."""
    from cga.world.arena import load_layout

    t0 = time.perf_counter()
    ev = FastEvaluator(load_layout(1))
    ev(np.zeros((1, 7, 7), dtype=np.int16), np.zeros(1, dtype=np.uint64))
    ev.run(Program.from_array(np.zeros((7, 7), dtype=np.int16)), record=True, max_events=4)
    return time.perf_counter() - t0
