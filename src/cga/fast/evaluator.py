"""The compiled evaluator (numba).  The reference :mod:`cga.executor` is the spec.

:func:`_run` mirrors :func:`cga.executor.run_program` and
:class:`cga.world.simulation.Simulation` statement for statement (same order of
time charges, flushes and sensor reads), calling the compiled copies of the
world's own functions.  It supports every instruction and any rectangle layout;
there is no feature it lacks and so nothing it silently falls back on.

Compilation happens once per process and is cached on disk, keyed by the source
of everything compiled in (:mod:`cga.fast.cache`); :func:`warm_up` triggers it and
reports the seconds it took.
"""

from __future__ import annotations

import dataclasses
import math
import time
from collections.abc import Callable
from typing import Any

import numpy as np
from numba import types
from numba.core import cgutils
from numba.extending import intrinsic

from cga.controllers.reactive import STATES, ReactiveController, Sensing
from cga.evaluation import Evaluation, Event, fitness
from cga.executor import STARTUP_OPCODES
from cga.fast.cache import kernel_jit
from cga.fast.kernels import L, M, N, W
from cga.fast.memo import EvaluationMemo
from cga.isa import decode_table
from cga.program import Program
from cga.randomness import NOISE_OFFSET, TRIAL_STRIDE, trial_key
from cga.trials import Scores, Trials, as_trials
from cga.world.arena import Arena, load_layout
from cga.world.light import NO_READING
from cga.world.noise import Noise
from cga.world.robot import QUANTA_PER_TICK, RobotModel
from cga.world.walls import BAND, SAMPLE_QUANTA

__all__ = ["FastEvaluator", "ReactiveEvaluator", "FastPathUnsupported", "check_supported", "run_program_fast", "warm_up", "OUT_FIELDS"]

#: Layout of the per-program result vector.
OUT_FIELDS = ("x", "y", "th", "clock", "min_distance", "time_to_light", "halted",
              "contacts", "branches", "instructions", "random_draws", "events", "overflow",
              "simulated_events", "slots_read", "band_samples", "noise_draws")
_N_OUT = len(OUT_FIELDS)

_OP_NULL, _OP_WAIT, _OP_WAIT_RANDOM, _OP_MOTOR, _OP_IF_LIGHT, _OP_IF_BUMPED, _OP_IF_BR, _OP_IF_BL, _OP_JUMP = range(9)
# numba resolves plain globals only: bind the compiled world functions by name.
_heading_trig = M.heading_trig
_wheel_motion = M.wheel_motion
_first_contact = M.first_contact
_approach = M.approach
_pose_at = M.pose_at
_bumper_pressed = M.bumper_pressed
_readings_at = L.readings_at
_is_blocked = M.is_blocked
_band_samples = W.band_samples
_spread = N.spread
_jittered_quanta = N.jittered_quanta
_noisy_reading = N.noisy_reading
_wheel_gains = N.wheel_gains
_NO_READING = NO_READING
_SAMPLE_Q = SAMPLE_QUANTA
_BAND_LO, _BAND_HI = BAND
_TRIAL_STRIDE = np.uint64(TRIAL_STRIDE)
_NOISE_OFFSET = np.uint64(NOISE_OFFSET)
_QPT = QUANTA_PER_TICK
_GOLDEN = np.uint64(0x9E3779B97F4A7C15)
_M1 = np.uint64(0xBF58476D1CE4E5B9)
_M2 = np.uint64(0x94D049BB133111EB)


@kernel_jit()
def _splitmix(state):  # type: ignore[no-untyped-def]
    state = state + _GOLDEN
    z = state
    z = (z ^ (z >> np.uint64(30))) * _M1
    z = (z ^ (z >> np.uint64(27))) * _M2
    return state, z ^ (z >> np.uint64(31))


@kernel_jit(inline="always")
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


@kernel_jit()
def _draw(ns, nd):  # type: ignore[no-untyped-def]
    """One noise draw in [-1, 1) (:meth:`cga.randomness.RandomStream.uniform`)."""
    ns, z = _splitmix(ns)
    return ns, nd + 1, ((z >> np.uint64(11)) * (1.0 / 9007199254740992.0)) * 2.0 - 1.0


@kernel_jit(inline="always")
def _opcode(clock, cost, timer, jitter, ns, nd):  # type: ignore[no-untyped-def]
    """Mirror of :meth:`cga.world.simulation.Simulation.opcode`: one opcode's time."""
    q = cost
    if jitter != 0.0:
        ns, nd, u = _draw(ns, nd)
        q = _jittered_quanta(cost, u, jitter)
    return min(clock + q, timer), ns, nd


@kernel_jit(inline="always")
def _flush(x, y, th, c, s, ml, mr, gl, gr, clock, moved_to, min_d, ttl, contacts, band, n_ev, ev,  # type: ignore[no-untyped-def]
           rects, buf, params, walls):
    """Mirror of :meth:`cga.world.simulation.Simulation.flush` (clock in quanta);
    ``c``, ``s``: the heading's cosine and sine, handed on with it; ``gl``, ``gr``:
    the wheels' speed fractions (noise); ``params``: the kernel's (width, height,
    wheel speed, track, beam, reach, success radius)."""
    if clock <= moved_to:
        return x, y, th, c, s, moved_to, min_d, ttl, contacts, band, n_ev
    width, height, speed, track, radius = params[0], params[1], params[2], params[3], params[6]
    dt = (clock - moved_to) / _QPT
    v, w = _wheel_motion(ml * gl, mr * gr, speed, track)
    tc = _first_contact(x, y, th, c, s, v, w, dt, width, height, rects, buf)
    if walls:
        band += _band_samples(x, y, th, c, s, v, w, tc, moved_to, clock, _SAMPLE_Q, _BAND_LO, _BAND_HI,
                              width, height)
    dmin, t_in = _approach(x, y, th, c, s, v, w, tc, radius, min_d)
    if dmin < min_d:
        min_d = dmin
    if ttl < 0.0 and t_in >= 0.0:
        ttl = moved_to / _QPT + t_in
    x, y, th, c, s = _pose_at(x, y, th, c, s, v, w, tc)
    kind = 1 if tc < dt else 0
    contacts += kind
    _event(ev, n_ev, clock, kind, x, y, th, ml, mr)
    return x, y, th, c, s, clock, min_d, ttl, contacts, band, n_ev + 1


@kernel_jit(inline="always")
def _drive(pa, fa, pc, fc, ml, mr, gl, gr, x, y, th, c, s, clock, moved_to, min_d, ttl, contacts, band,  # type: ignore[no-untyped-def]
           n_ev, ev, rects, buf, params, walls, mismatch, speed_noise, ns, nd):
    """Mirror of ``Simulation._drive`` for both outputs: give the wheels the signs of
    their outputs' (power, direction), integrating the motion first if one changes;
    each wheel that changes starts a motion, with new speeds on a noisy robot."""
    sa = (1 if fa else -1) if pa else 0
    sc = (1 if fc else -1) if pc else 0
    if sa != ml or sc != mr:
        x, y, th, c, s, moved_to, min_d, ttl, contacts, band, n_ev = _flush(
            x, y, th, c, s, ml, mr, gl, gr, clock, moved_to, min_d, ttl, contacts, band, n_ev, ev,
            rects, buf, params, walls)
        if speed_noise != 0.0:
            # each wheel's change draws a pair (the reference sets one wheel at a time)
            ns, nd, ul = _draw(ns, nd)
            ns, nd, ur = _draw(ns, nd)
            if sa != ml and sc != mr:
                ns, nd, ul = _draw(ns, nd)
                ns, nd, ur = _draw(ns, nd)
            gl, gr = _wheel_gains(mismatch, ul, ur, speed_noise)
    return sa, sc, gl, gr, x, y, th, c, s, moved_to, min_d, ttl, contacts, band, n_ev, ns, nd


@kernel_jit(inline="always")
def _note_read(seen, reads, n_reads, slot):  # type: ignore[no-untyped-def]
    """Append ``slot`` to ``reads`` the first time it is read (``seen``: a bit per slot)."""
    bit = np.uint64(1) << np.uint64(slot)
    if not seen & bit:
        seen |= bit
        reads[n_reads] = slot
        n_reads += 1
    return seen, n_reads


@kernel_jit(inline="always")
def _light(x, y, th, lit, beam, width, height, field, sigma, ns, nd):  # type: ignore[no-untyped-def]
    """``(S1, S3)`` now (off by ``sigma`` points on a noisy robot), and the memo ``lit``
    of :func:`cga.world.light.readings_at` for the next reading."""
    r1, r3, lit = _readings_at(x, y, th, lit, beam, width, height, field)
    if sigma != 0.0:
        ns, nd, u = _draw(ns, nd)
        r1 = _noisy_reading(r1, u, sigma)
        ns, nd, u = _draw(ns, nd)
        r3 = _noisy_reading(r3, u, sigma)
    return r1, r3, lit, ns, nd


@kernel_jit(inline="always")
def _start(start, nz, key, params, iparams, rects):  # type: ignore[no-untyped-def]
    """Mirror of the start of ``Simulation`` and of every translation: the start pose
    (jittered, and the motor mismatch drawn, on a noisy robot: ``Simulation._start_noise``),
    then the startup opcodes.  Returns the pose, its cosine and sine, the noise stream
    ``ns`` of ``key`` and its draws ``nd``, the mismatch, the wheels' speed fractions,
    the clock (quanta), the least distance to the light and the time to it (-1: not yet)."""
    x, y, th = start[0], start[1], start[2]
    width, height, radius = params[0], params[1], params[6]
    cost, timer, startup = iparams[1], iparams[2], iparams[3]
    ns = key + _NOISE_OFFSET
    nd = 0
    mismatch = 0.0
    gl = 1.0
    gr = 1.0
    if nz[4] != 0.0:
        ns, nd, u = _draw(ns, nd)
        jx = x + _spread(u, nz[4])
        ns, nd, u = _draw(ns, nd)
        jy = y + _spread(u, nz[4])
        if not _is_blocked(jx, jy, width, height, rects):
            x, y = jx, jy
    if nz[5] != 0.0:
        ns, nd, u = _draw(ns, nd)
        th += _spread(u, nz[5])
    if nz[0] != 0.0:
        ns, nd, u = _draw(ns, nd)
        mismatch = _spread(u, nz[0])
        gl, gr = _wheel_gains(mismatch, 0.0, 0.0, 0.0)
    c, s = _heading_trig(th)
    clock = 0
    for _ in range(startup):
        clock, ns, nd = _opcode(clock, cost, timer, nz[3], ns, nd)
    min_d = math.sqrt(x * x + y * y)
    ttl = 0.0 if min_d <= radius else -1.0
    return x, y, th, c, s, ns, nd, mismatch, gl, gr, clock, min_d, ttl


@kernel_jit(inline="always")
def _finish(out, x, y, th, clock, min_d, ttl, halted, contacts, branches, executed, draws, n_ev, ev_rows,  # type: ignore[no-untyped-def]
            n_reads, band, nd):
    """Write the result vector (:data:`OUT_FIELDS`)."""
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
    out[11] = min(n_ev, ev_rows)
    out[12] = 1.0 if n_ev > ev_rows else 0.0
    out[13] = n_ev  # motions and branches actually simulated (skipped cycles excluded)
    out[14] = n_reads
    out[15] = band
    out[16] = nd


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

@kernel_jit()
def _run(prog, table, rects, start, params, iparams, field, nz, key, ev, out, reads, skip_cycles,  # type: ignore[no-untyped-def]
         buf, snap_f, snap_i, snap_ok, seen, n_reads):
    """Evaluate one program in one trial; results into ``out``, events into ``ev`` (may
    have 0 rows).  Returns the read slots' bit set and count (see below).

    The state lives in locals, and the flush is repeated inline where the reference
    calls ``Simulation.flush``: a version that kept the state in arrays behind
    helper functions measured half as fast (numba cannot keep heap arrays in
    registers), and this is the hot loop.  The differential tests hold every line
    of it to the reference.  ``pa``/``fa`` and ``pc``/``fc`` are the outputs' power
    and direction (``Simulation.power``, ``Simulation.forward``), ``ml``/``mr`` the
    wheels' signs and ``gl``/``gr`` their speed fractions; ``c``, ``s`` the heading's
    cosine and sine, and ``lit`` the last light reading with its pose and beams
    (:func:`cga.world.light.readings_at`).  ``nz`` is :meth:`cga.world.noise.Noise.as_tuple`; the
    noise stream ``ns`` draws in the reference's order, ``nd`` counts its draws.
    ``band`` counts wall-following samples (:mod:`cga.world.walls`) if ``iparams[4]``; the
    light instruction is the plain test (``RobotModel.light_test``) if ``iparams[5]``.

    ``reads`` receives the program's slots (``7 * gene + position``, position 0
    the loop count) in the order they were first read before the timer ran out,
    after the ``n_reads`` slots of the bit set ``seen`` that earlier trials read, and
    ``out[14]`` their number: the result depends on nothing else of the program
    (and on the key only if ``out[10]``, the random draws, or ``out[16]``, the
    noise draws, is not 0).

    ``buf`` (:func:`cga.world.motion.candidate_capacity` floats), ``snap_f``
    ``(7, 5)``, ``snap_i`` ``(7, 14)`` int64 and ``snap_ok`` ``(7,)`` bool are
    scratch space from the caller.

    With ``skip_cycles``, a pass that starts in exactly the state (bit for bit) of an
    earlier pass of the same gene, with no random or noise draw in between, is a
    cycle that repeats until the timer: whole cycles are skipped at once (the clock
    counts integer quanta, so the skip is exact), and the last, partial cycle runs as
    usual.  The time not yet integrated (``clock - moved_to``) belongs to that state,
    except while both wheels stand still: integrating a stand-still moves nothing, so
    only the time to the light could depend on when it is done, and it cannot once
    the light was reached or while the robot is outside the radius.  (Sums of
    positions that start positive are never -0.0, so adding a zero motion keeps them
    as they are, bit for bit.)  Wall samples lie on a grid of the clock, so a cycle
    counts the same samples each time only if its period is a whole number of grid
    steps; other cycles are not skipped when samples are counted.
    """
    prog = _borrowed(prog)
    table = _borrowed(table)
    rects = _borrowed(rects)
    field = _borrowed(field)
    params = _borrowed(params)
    ev = _borrowed(ev)
    reads = _borrowed(reads)
    buf = _borrowed(buf)
    snap_f = _borrowed(snap_f)
    snap_i = _borrowed(snap_i)
    snap_ok = _borrowed(snap_ok)
    width, height, speed, track, beam, reach, radius = (
        params[0], params[1], params[2], params[3], params[4], params[5], params[6])
    turn_q, cost, timer, startup, walls = iparams[0], iparams[1], iparams[2], iparams[3], iparams[4] != 0
    plain = iparams[5] != 0  # the plain light test (RobotModel.light_test)
    speed_noise, sigma, jitter = nz[1], nz[2], nz[3]
    snap_ok[:] = False
    x, y, th, c, s, ns, nd, mismatch, gl, gr, clock, min_d, ttl = _start(start, nz, key, params, iparams, rects)
    lit = _NO_READING
    ml = mr = 0
    pa = pc = False
    fa = fc = True
    moved_to = 0
    contacts = 0
    band = 0
    branches = 0
    n_ev = 0
    executed = 0
    draws = 0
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
                        and snap_i[gene, 11] == fc and snap_i[gene, 12] == nd):
                    period = clock - snap_i[gene, 4]
                    k = (timer - clock) // period - 1
                    if walls and period % _SAMPLE_Q != 0:
                        k = 0
                    if k >= 1:
                        clock += k * period
                        moved_to += k * period
                        contacts += k * (contacts - snap_i[gene, 5])
                        branches += k * (branches - snap_i[gene, 6])
                        executed += k * (executed - snap_i[gene, 7])
                        band += k * (band - snap_i[gene, 13])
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
                    snap_i[gene, 12] = nd
                    snap_i[gene, 13] = band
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
                    clock, ns, nd = _opcode(clock, cost, timer, jitter, ns, nd)
                    clock = min(clock + table[code, 1] * _QPT, timer)
                elif op == _OP_WAIT_RANDOM:
                    clock, ns, nd = _opcode(clock, cost, timer, jitter, ns, nd)
                    state, z = _splitmix(state)
                    draws += 1
                    r = int(((z >> np.uint64(11)) * (1.0 / 9007199254740992.0)) * (table[code, 1] + 1))
                    clock = min(clock + r * _QPT, timer)
                elif op == _OP_MOTOR:
                    motor = table[code, 1]
                    mode = table[code, 2]
                    if mode != 0:
                        clock, ns, nd = _opcode(clock, cost, timer, jitter, ns, nd)  # dir X
                        if motor == 0:
                            fa = mode == 1
                        else:
                            fc = mode == 1
                        ml, mr, gl, gr, x, y, th, c, s, moved_to, min_d, ttl, contacts, band, n_ev, ns, nd = _drive(
                            pa, fa, pc, fc, ml, mr, gl, gr, x, y, th, c, s, clock, moved_to, min_d, ttl, contacts,
                            band, n_ev, ev, rects, buf, params, walls, mismatch,
                            speed_noise, ns, nd)
                    clock, ns, nd = _opcode(clock, cost, timer, jitter, ns, nd)  # out X
                    if motor == 0:
                        pa = mode != 0
                    else:
                        pc = mode != 0
                    ml, mr, gl, gr, x, y, th, c, s, moved_to, min_d, ttl, contacts, band, n_ev, ns, nd = _drive(
                        pa, fa, pc, fc, ml, mr, gl, gr, x, y, th, c, s, clock, moved_to, min_d, ttl, contacts,
                        band, n_ev, ev, rects, buf, params, walls, mismatch,
                        speed_noise, ns, nd)
                elif op == _OP_JUMP:
                    clock, ns, nd = _opcode(clock, cost, timer, jitter, ns, nd)
                    next_gene = table[code, 3]
                    jumped = True
                else:
                    taken = False
                    if op == _OP_IF_LIGHT:
                        # chk SENSOR_1 < SENSOR_3, then if false chk SENSOR_1 > SENSOR_3; the plain
                        # test stops after the first chk and turns no wheel (then the goto below)
                        spin = 0  # +1 clockwise, -1 counter-clockwise, 0 straight on
                        for attempt in range(1 if plain else 2):
                            clock, ns, nd = _opcode(clock, cost, timer, jitter, ns, nd)
                            x, y, th, c, s, moved_to, min_d, ttl, contacts, band, n_ev = _flush(
                                x, y, th, c, s, ml, mr, gl, gr, clock, moved_to, min_d, ttl, contacts, band, n_ev,
                                ev, rects, buf, params, walls)
                            r1, r3, lit, ns, nd = _light(x, y, th, lit, beam, width, height, field, sigma, ns, nd)
                            if attempt == 0 and r1 < r3:
                                taken = True
                                spin = 1
                                break
                            if attempt == 1 and r1 > r3:
                                spin = -1
                        # the turn (Fwd/Rev A, Rev/Fwd C, On AC, Wait, Fwd C/A) or OnFwd(OUT_A+OUT_C):
                        # one opcode a step, the outputs' state after each step
                        steps = 0 if plain else 5 if spin != 0 else 2
                        for step in range(steps):
                            clock, ns, nd = _opcode(clock, cost, timer, jitter, ns, nd)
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
                            ml, mr, gl, gr, x, y, th, c, s, moved_to, min_d, ttl, contacts, band, n_ev, ns, nd = _drive(
                                pa, fa, pc, fc, ml, mr, gl, gr, x, y, th, c, s, clock, moved_to, min_d, ttl,
                                contacts, band, n_ev, ev, rects, buf, params, walls,
                                mismatch, speed_noise, ns, nd)
                    else:
                        clock, ns, nd = _opcode(clock, cost, timer, jitter, ns, nd)  # chk SENSOR_2 == 1
                        x, y, th, c, s, moved_to, min_d, ttl, contacts, band, n_ev = _flush(
                            x, y, th, c, s, ml, mr, gl, gr, clock, moved_to, min_d, ttl, contacts, band, n_ev, ev,
                            rects, buf, params, walls)
                        taken = _bumper_pressed(x, y, c, s, reach, width, height, rects)
                        if taken and op != _OP_IF_BUMPED:
                            clock, ns, nd = _opcode(clock, cost, timer, jitter, ns, nd)  # chk SENSOR_1 < SENSOR_3 (or >)
                            x, y, th, c, s, moved_to, min_d, ttl, contacts, band, n_ev = _flush(
                                x, y, th, c, s, ml, mr, gl, gr, clock, moved_to, min_d, ttl, contacts, band, n_ev,
                                ev, rects, buf, params, walls)
                            r1, r3, lit, ns, nd = _light(x, y, th, lit, beam, width, height, field, sigma, ns, nd)
                            taken = r1 < r3 if op == _OP_IF_BR else r1 > r3
                    clock, ns, nd = _opcode(clock, cost, timer, jitter, ns, nd)  # goto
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
                clock, ns, nd = _opcode(clock, cost, timer, jitter, ns, nd)  # goto gene_g
        gene = next_gene
    if clock < timer:
        clock, ns, nd = _opcode(clock, cost, timer, jitter, ns, nd)  # end: Off(OUT_A+OUT_C)
        pa = False
        pc = False
        ml, mr, gl, gr, x, y, th, c, s, moved_to, min_d, ttl, contacts, band, n_ev, ns, nd = _drive(
            pa, fa, pc, fc, ml, mr, gl, gr, x, y, th, c, s, clock, moved_to, min_d, ttl, contacts, band, n_ev, ev,
            rects, buf, params, walls, mismatch, speed_noise, ns, nd)
    halted = clock < timer
    x, y, th, c, s, moved_to, min_d, ttl, contacts, band, n_ev = _flush(
        x, y, th, c, s, ml, mr, gl, gr, clock, moved_to, min_d, ttl, contacts, band, n_ev, ev,
        rects, buf, params, walls)
    _finish(out, x, y, th, clock, min_d, ttl, halted, contacts, branches, executed, draws, n_ev, ev.shape[0],
            n_reads, band, nd)
    return seen, n_reads


@kernel_jit(nogil=True)
def _run_trials(pop, table, rects, rect_ofs, starts, params, iparams, field, nz, keys, out, reads,  # type: ignore[no-untyped-def]
                skip_cycles):
    """:func:`_run` for each program of ``pop`` in each trial: trial ``t`` runs among
    the obstacles ``rects[rect_ofs[t]:rect_ofs[t + 1]]`` from ``starts[t]`` with the key
    :func:`cga.randomness.trial_key` ``(keys[i], t)``.  ``out`` ``(n, trials,
    len(OUT_FIELDS))``; ``reads`` ``(n, 49)`` int8, the slots the program read in all
    its trials.  It holds no Python object, so it releases the GIL."""
    ev = np.empty((0, 7))
    most = 0
    for t in range(starts.shape[0]):
        most = max(most, rect_ofs[t + 1] - rect_ofs[t])
    buf = np.empty(8 * (most + 1))
    snap_f = np.empty((7, 5))
    snap_i = np.empty((7, 14), dtype=np.int64)
    snap_ok = np.zeros(7, dtype=np.bool_)
    for i in range(pop.shape[0]):
        seen = np.uint64(0)
        n_reads = 0
        for t in range(starts.shape[0]):
            key = keys[i] + np.uint64(t) * _TRIAL_STRIDE
            seen, n_reads = _run(pop[i], table, rects[rect_ofs[t]:rect_ofs[t + 1]], starts[t], params, iparams,
                                 field, nz, key, ev, out[i, t], reads[i], skip_cycles, buf, snap_f, snap_i,
                                 snap_ok, seen, n_reads)


@kernel_jit()
def _run_reactive(actions, lengths, sensing, rects, start, params, iparams, field, nz, key, ev, out,  # type: ignore[no-untyped-def]
                  buf):
    """Mirror of :func:`cga.controllers.reactive_executor.run_reactive`: one reactive
    controller (``actions`` ``(states, longest, 3)``, ``lengths`` ``(states,)``, ``sensing``
    a :class:`cga.controllers.reactive.Sensing`) in one trial; results into ``out`` (the
    fields of :data:`OUT_FIELDS`; ``instructions`` counts actions), events into ``ev``.
    The state and the helpers are :func:`_run`'s."""
    actions = _borrowed(actions)
    lengths = _borrowed(lengths)
    rects = _borrowed(rects)
    field = _borrowed(field)
    params = _borrowed(params)
    ev = _borrowed(ev)
    buf = _borrowed(buf)
    width, height, beam, reach, radius = params[0], params[1], params[4], params[5], params[6]
    cost, timer, startup, walls = iparams[1], iparams[2], iparams[3], iparams[4] != 0
    speed_noise, sigma, jitter = nz[1], nz[2], nz[3]
    x, y, th, c, s, ns, nd, mismatch, gl, gr, clock, min_d, ttl = _start(start, nz, key, params, iparams, rects)
    lit = _NO_READING
    ml = mr = 0
    pa = pc = False
    fa = fc = True
    moved_to = 0
    contacts = 0
    band = 0
    branches = 0
    n_ev = 0
    steps = 0
    state = -1
    index = 0
    while clock < timer:
        now = 0
        if sensing != 0:
            clock, ns, nd = _opcode(clock, cost, timer, jitter, ns, nd)  # chk SENSOR_2
            x, y, th, c, s, moved_to, min_d, ttl, contacts, band, n_ev = _flush(
                x, y, th, c, s, ml, mr, gl, gr, clock, moved_to, min_d, ttl, contacts, band, n_ev, ev,
                rects, buf, params, walls)
            bumped = 1 if _bumper_pressed(x, y, c, s, reach, width, height, rects) else 0
            clock, ns, nd = _opcode(clock, cost, timer, jitter, ns, nd)  # chk SENSOR_1, SENSOR_3
            x, y, th, c, s, moved_to, min_d, ttl, contacts, band, n_ev = _flush(
                x, y, th, c, s, ml, mr, gl, gr, clock, moved_to, min_d, ttl, contacts, band, n_ev, ev,
                rects, buf, params, walls)
            r1, r3, lit, ns, nd = _light(x, y, th, lit, beam, width, height, field, sigma, ns, nd)
            if sensing == 1:
                now = 2 * bumped + (1 if r1 < r3 else 0)
            else:
                now = (r1 * 101 + r3) * 2 + bumped
        if now != state:
            if state >= 0:
                branches += 1
                _event(ev, n_ev, clock, 2, x, y, th, state, now)
                n_ev += 1
            state = now
            index = 0
        if clock >= timer:
            break
        for wheel in range(2):
            sign = actions[state, index, wheel]
            if sign != 0:
                clock, ns, nd = _opcode(clock, cost, timer, jitter, ns, nd)  # dir X
                if wheel == 0:
                    fa = sign > 0
                else:
                    fc = sign > 0
                ml, mr, gl, gr, x, y, th, c, s, moved_to, min_d, ttl, contacts, band, n_ev, ns, nd = _drive(
                    pa, fa, pc, fc, ml, mr, gl, gr, x, y, th, c, s, clock, moved_to, min_d, ttl, contacts,
                    band, n_ev, ev, rects, buf, params, walls, mismatch, speed_noise, ns, nd)
            clock, ns, nd = _opcode(clock, cost, timer, jitter, ns, nd)  # out X
            if wheel == 0:
                pa = sign != 0
            else:
                pc = sign != 0
            ml, mr, gl, gr, x, y, th, c, s, moved_to, min_d, ttl, contacts, band, n_ev, ns, nd = _drive(
                pa, fa, pc, fc, ml, mr, gl, gr, x, y, th, c, s, clock, moved_to, min_d, ttl, contacts,
                band, n_ev, ev, rects, buf, params, walls, mismatch, speed_noise, ns, nd)
        clock, ns, nd = _opcode(clock, cost, timer, jitter, ns, nd)  # Wait
        clock = min(clock + actions[state, index, 2] * _QPT, timer)
        steps += 1
        index += 1
        if index == lengths[state]:
            index = 0
    x, y, th, c, s, moved_to, min_d, ttl, contacts, band, n_ev = _flush(
        x, y, th, c, s, ml, mr, gl, gr, clock, moved_to, min_d, ttl, contacts, band, n_ev, ev,
        rects, buf, params, walls)
    _finish(out, x, y, th, clock, min_d, ttl, clock < timer, contacts, branches, steps, 0, n_ev, ev.shape[0],
            0, band, nd)


@kernel_jit(nogil=True)
def _run_reactive_trials(actions, lengths, sensing, rects, rect_ofs, starts, params, iparams, field, nz,  # type: ignore[no-untyped-def]
                         keys, out):
    """:func:`_run_reactive` for each controller ``i`` (``actions[i]``, ``lengths[i]``) in
    each trial, as :func:`_run_trials` does for programs."""
    ev = np.empty((0, 7))
    most = 0
    for t in range(starts.shape[0]):
        most = max(most, rect_ofs[t + 1] - rect_ofs[t])
    buf = np.empty(8 * (most + 1))
    for i in range(actions.shape[0]):
        for t in range(starts.shape[0]):
            key = keys[i] + np.uint64(t) * _TRIAL_STRIDE
            _run_reactive(actions[i], lengths[i], sensing, rects[rect_ofs[t]:rect_ofs[t + 1]], starts[t], params,
                          iparams, field, nz, key, ev, out[i, t], buf)


#: The model parameters this kernel implements.  A field added to the robot model or
#: the light field that is not listed here is a feature the fast path lacks: it
#: refuses to run rather than silently ignore it.
MODELLED_ROBOT_FIELDS = frozenset({"spin_deg_per_tick", "wheel_track", "beam_angle_deg", "opcode_ticks",
                                   "bumper_reach", "timer_ticks", "success_radius", "light",
                                   "light_test"})
MODELLED_LIGHT_FIELDS = frozenset({"light_corner", "knee", "knee_value", "near_corner", "far_corner",
                                   "attenuation"})
MODELLED_NOISE_FIELDS = frozenset({"motor_mismatch", "speed_noise", "light_noise", "opcode_jitter",
                                   "start_position", "start_heading_deg"})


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


def check_supported(robot: RobotModel, noise: Noise | None = None) -> None:
    """Refuse a robot model or noise with parameters the kernel does not implement."""
    robot_fields = {f.name for f in dataclasses.fields(robot)}
    light_fields = {f.name for f in dataclasses.fields(robot.light)}
    noise_fields = {f.name for f in dataclasses.fields(noise or Noise())}
    missing = sorted((robot_fields - MODELLED_ROBOT_FIELDS) | (light_fields - MODELLED_LIGHT_FIELDS)
                     | (noise_fields - MODELLED_NOISE_FIELDS))
    if missing:
        raise FastPathUnsupported(
            f"the fast evaluator does not implement {', '.join(missing)}; use --evaluator reference")


class _KernelTrials:
    """The trials of one evaluation as the kernels' arrays, and the threads that split a batch.

    Args:
        trials: the trials (:class:`cga.trials.Trials`), or one arena: the paper's evaluation there.
        robot: physical constants, with an arena (trials carry their own).
        threads: split each batch over this many threads (the kernels release the GIL).

    Raises:
        FastPathUnsupported: for a model parameter the kernels do not implement.
    """

    def __init__(self, trials: Trials | Arena, robot: RobotModel | None = None, threads: int = 1) -> None:
        trials = as_trials(trials, robot)
        check_supported(trials.robot, trials.noise)
        if threads < 1:
            raise ValueError("threads must be at least 1")
        self.trials = trials
        self.threads = threads
        self.arena = trials.arenas[0]
        self.robot = r = trials.robot
        rects = [np.asarray(a.rects, dtype=np.float64).reshape(-1, 4) for a in trials.arenas]
        self._rects = np.ascontiguousarray(np.concatenate(rects))
        self._rect_ofs = np.cumsum([0] + [len(x) for x in rects]).astype(np.int64)
        self._starts = np.array([[a.start[0], a.start[1], math.radians(a.start[2])] for a in trials.arenas])
        speed, track, beam, reach = r.as_tuple()
        self._params = np.array([self.arena.width, self.arena.height, speed, track, beam, reach,
                                 r.success_radius])
        self._iparams = np.array([r.turn_ticks * QUANTA_PER_TICK, r.opcode_quanta, r.timer_quanta,
                                  STARTUP_OPCODES, int(trials.walls), int(r.plain_light)], dtype=np.int64)
        self._field = np.array(r.light.as_tuple())
        self._noise = np.array(trials.noise.as_tuple())
        self._pool: Any = None

    def _world(self) -> tuple[np.ndarray, ...]:
        """The kernels' world arguments: obstacles, their offsets, starts, parameters, field, noise."""
        return (self._rects, self._rect_ofs, self._starts, self._params, self._iparams, self._field, self._noise)

    def _split(self, n: int, call: Callable[[int, int], None]) -> None:
        """``call(a, b)`` for slices of ``range(n)``: at once, or spread over the threads."""
        if self.threads == 1 or n < 2:
            call(0, n)
            return
        if self._pool is None:
            from concurrent.futures import ThreadPoolExecutor

            self._pool = ThreadPoolExecutor(self.threads)
        bounds = np.linspace(0, n, min(4 * self.threads, n) + 1).astype(int)
        futures = [self._pool.submit(call, a, b) for a, b in zip(bounds[:-1], bounds[1:]) if b > a]
        for f in futures:
            f.result()

    def _trial(self, trial: int) -> tuple[Any, ...]:
        """One trial's kernel arguments: its obstacles, start, parameters, field and noise, and a buffer."""
        a, b = self._rect_ofs[trial], self._rect_ofs[trial + 1]
        return (self._rects[a:b], self._starts[trial], self._params, self._iparams, self._field, self._noise,
                np.empty(8 * (b - a + 1)))

    def __getstate__(self) -> dict[str, object]:
        # A copy sent to another process starts with its own threads.
        state = dict(self.__dict__)
        state["_pool"] = None
        return state


def _evaluation(out: np.ndarray, ev: np.ndarray, record: bool, max_events: int) -> Evaluation:
    """The :class:`Evaluation` of one kernel result vector and its events."""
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
        random_draws=int(out[10]), events=events, band_samples=int(out[15]),
    )


def _scores(trials: Trials, out: np.ndarray) -> Scores:
    """The GA's scores of ``(n, trials, len(OUT_FIELDS))`` result vectors."""
    return trials.scores(out[:, :, 0], out[:, :, 1], out[:, :, 4], out[:, :, 5], out[:, :, 15])


class FastEvaluator(_KernelTrials):
    """Scores populations with the compiled kernel.

    Args:
        trials: the trials of one evaluation (:class:`cga.trials.Trials`), or one
            arena: the paper's evaluation there (one trial, the model robot).
        robot: physical constants, with an arena (trials carry their own).
        memo: look programs up in an :class:`cga.fast.memo.EvaluationMemo` before
            simulating them (:meth:`__call__` only; results are the same either way).
            A noisy robot's results depend on the key, so it has no memo.
        threads: split each batch over this many threads (the kernel releases the GIL).

    Raises:
        FastPathUnsupported: for a model parameter the kernel does not implement.
    """

    def __init__(self, trials: Trials | Arena, robot: RobotModel | None = None, memo: bool = True,
                 threads: int = 1) -> None:
        super().__init__(trials, robot, threads)
        #: The exact memo of :meth:`__call__` (None with ``memo=False`` or a noisy robot).
        self.memo = EvaluationMemo() if memo and self.trials.noise.silent else None
        self._table = decode_table()

    def raw(self, population: np.ndarray, keys: np.ndarray, skip_cycles: bool = True) -> np.ndarray:
        """``(n, trials, len(OUT_FIELDS))`` result vectors for a ``(n, 7, 7)`` population.

        ``skip_cycles=False`` runs every cycle (for measuring what skipping saves).
        """
        return self._simulate(_population(population), np.ascontiguousarray(keys, dtype=np.uint64),
                              skip_cycles)[0]

    def _simulate(self, pop: np.ndarray, keys: np.ndarray, skip_cycles: bool = True) -> tuple[np.ndarray, np.ndarray]:
        """The kernel's result vectors and read slots for a checked population."""
        out = np.zeros((len(pop), self.trials.count, _N_OUT))
        reads = np.zeros((len(pop), 49), dtype=np.int8)
        world = self._world()

        def call(a: int, b: int) -> None:
            _run_trials(pop[a:b], self._table, *world, keys[a:b], out[a:b], reads[a:b], skip_cycles)

        self._split(len(pop), call)
        return out, reads

    def evaluate(self, population: np.ndarray, keys: np.ndarray) -> np.ndarray:
        """:meth:`raw`, with the memo: programs found there are not simulated."""
        pop = _population(population)
        keys = np.ascontiguousarray(keys, dtype=np.uint64)
        if self.memo is None:
            return self._simulate(pop, keys)[0]
        slots = pop.reshape(len(pop), 49).tolist()
        out = np.empty((len(pop), self.trials.count, _N_OUT))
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
                if not fresh[k, :, _DRAWS].any():
                    self.memo.store(slots[i], reads[k, : int(fresh[k, -1, _READS])], fresh[k])
        return out

    def __getstate__(self) -> dict[str, object]:
        # A copy sent to another process starts with an empty memo and its own threads.
        state = super().__getstate__()
        state["memo"] = EvaluationMemo() if self.memo is not None else None
        return state

    def __call__(self, population: np.ndarray, keys: np.ndarray) -> Scores:
        return _scores(self.trials, self.evaluate(population, keys))

    def run(self, program: Program, key: int = 0, record: bool = False,
            max_events: int = 200_000, trial: int = 0) -> Evaluation:
        """Evaluate one program in one trial, with its events if asked (same record as
        :func:`cga.executor.run_program` with the trial's arena, key and noise)."""
        ev = np.zeros((max_events if record else 0, 7))
        out = np.zeros(_N_OUT)
        rects, start, params, iparams, field, noise, buf = self._trial(trial)
        _run(program.to_array(), self._table, rects, start, params, iparams, field, noise,
             np.uint64(trial_key(key, trial)), ev, out, np.zeros(49, dtype=np.int8), not record, buf,
             np.empty((7, 5)), np.empty((7, 14), dtype=np.int64), np.zeros(7, dtype=np.bool_), np.uint64(0), 0)
        return _evaluation(out, ev, record, max_events)


class ReactiveEvaluator(_KernelTrials):
    """Scores batches of reactive controllers (:mod:`cga.controllers.reactive`) with the compiled kernel.

    Args:
        trials: the trials of one evaluation, or one arena (the paper's evaluation there).
        sensing: what the controllers read (:class:`cga.controllers.reactive.Sensing`).
        robot: physical constants, with an arena.
        threads: split each batch over this many threads.
    """

    def __init__(self, trials: Trials | Arena, sensing: Sensing, robot: RobotModel | None = None,
                 threads: int = 1) -> None:
        super().__init__(trials, robot, threads)
        self.sensing = Sensing(sensing)

    def raw(self, actions: np.ndarray, lengths: np.ndarray, keys: np.ndarray) -> np.ndarray:
        """``(n, trials, len(OUT_FIELDS))`` result vectors for ``actions`` ``(n, states, longest, 3)``
        and ``lengths`` ``(n, states)`` (each controller's, as :class:`ReactiveController` holds them)."""
        actions = np.ascontiguousarray(actions, dtype=np.int16)
        lengths = np.ascontiguousarray(lengths, dtype=np.int16)
        keys = np.ascontiguousarray(keys, dtype=np.uint64)
        states = STATES[self.sensing]
        if actions.ndim != 4 or actions.shape[1] != states or actions.shape[3] != 3 \
                or lengths.shape != actions.shape[:2] or keys.shape != actions.shape[:1]:
            raise ValueError(f"expected actions (n, {states}, longest, 3), lengths (n, {states}) and keys (n,); "
                             f"got {actions.shape}, {lengths.shape}, {keys.shape}")
        signs = actions[..., :2]
        if actions.size and (lengths.min() < 1 or lengths.max() > actions.shape[2]
                             or signs.min() < -1 or signs.max() > 1 or actions[..., 2].min() < 1):
            raise ValueError("lengths outside 1..longest, signs outside -1..1 or ticks below 1")
        out = np.zeros((len(actions), self.trials.count, _N_OUT))
        world = self._world()

        def call(a: int, b: int) -> None:
            _run_reactive_trials(actions[a:b], lengths[a:b], int(self.sensing), *world, keys[a:b], out[a:b])

        self._split(len(actions), call)
        return out

    def __call__(self, actions: np.ndarray, lengths: np.ndarray, keys: np.ndarray) -> Scores:
        return _scores(self.trials, self.raw(actions, lengths, keys))

    def run(self, controller: ReactiveController, key: int = 0, record: bool = False,
            max_events: int = 200_000, trial: int = 0) -> Evaluation:
        """One controller in one trial, with its events if asked (the record of
        :func:`cga.controllers.reactive_executor.run_reactive` in the trial's arena, with its key and noise)."""
        if controller.sensing != self.sensing:
            raise ValueError(f"this evaluator runs {self.sensing.name} controllers, not {controller.sensing.name}")
        ev = np.zeros((max_events if record else 0, 7))
        out = np.zeros(_N_OUT)
        rects, start, params, iparams, field, noise, buf = self._trial(trial)
        _run_reactive(controller.actions, controller.lengths, int(self.sensing), rects, start, params, iparams,
                      field, noise, np.uint64(trial_key(key, trial)), ev, out, buf)
        return _evaluation(out, ev, record, max_events)


def run_program_fast(program: Program, arena: Arena, robot: RobotModel | None = None,
                     key: int = 0, record: bool = False) -> Evaluation:
    """Same signature and record as :func:`cga.executor.run_program`."""
    return FastEvaluator(arena, robot).run(program, key, record)


def warm_up() -> float:
    """Compile (or load from the cache) every kernel; seconds it took."""
    t0 = time.perf_counter()
    ev = FastEvaluator(load_layout(1))
    ev(np.zeros((1, 7, 7), dtype=np.int16), np.zeros(1, dtype=np.uint64))
    ev.run(Program.from_array(np.zeros((7, 7), dtype=np.int16)), record=True, max_events=4)
    return time.perf_counter() - t0
