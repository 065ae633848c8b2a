"""The compiled kernel (numba): the machine code's interpreter loop fused with the world.

:func:`_run` mirrors :func:`cga.machine.executor.run_program` and
:class:`cga.world.simulation.Simulation` statement for statement (same order of
time charges, flushes and sensor reads), calling the compiled copies of the
world's own functions (:mod:`cga.scoring.fast.world`); :func:`_run_reactive` mirrors
:func:`cga.controllers.reactive_executor.run_reactive` the same way.  Both start
alike (:func:`_constants`, :func:`_start`) and share the world's steps
(:func:`_flush`, :func:`_drive`, :func:`_light`, :func:`_opcode`).  The arrays they take
are laid out by :func:`world_params`, each position named (:data:`P_WIDTH` ...,
:data:`I_TURN` ..., :data:`Z_MISMATCH` ...).  The Python side, which builds those
arrays and reads the results, is :mod:`cga.scoring.fast.evaluator`.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any, cast

import numpy as np
from numba import types
from numba.core import cgutils
from numba.extending import intrinsic

from cga.controllers.reactive import STATES, Sensing
from cga.machine.executor import STARTUP_OPCODES
from cga.scoring.fast.cache import kernel_jit
from cga.scoring.fast.world import C, L, M, N, W
from cga.randomness import NOISE_OFFSET, TRIAL_STRIDE
from cga.world.light import NO_READING
from cga.world.scene import PAPER_SCENE, Scene
from cga.world.robot import QUANTA_PER_TICK, RobotModel
from cga.world.walls import BAND, SAMPLE_QUANTA

__all__ = ["OUT_FIELDS", "POLICY_NETWORK", "world_params", "P_WIDTH", "P_HEIGHT", "P_SPEED", "P_TRACK", "P_BEAM", "P_REACH",
           "P_RADIUS", "P_GOAL_X", "P_GOAL_Y", "P_CORNER", "P_OUT", "P_HOLD", "P_SETTLE", "P_SHADOW", "I_TURN", "I_COST", "I_TIMER", "I_STARTUP", "I_WALLS", "I_PLAIN", "Z_MISMATCH", "Z_SPEED",
           "Z_LIGHT", "Z_JITTER", "Z_POSITION", "Z_HEADING"]

#: Layout of the per-program result vector.
OUT_FIELDS = ("x", "y", "th", "clock", "min_distance", "time_to_light", "halted",
              "contacts", "branches", "instructions", "random_draws", "events", "overflow",
              "simulated_events", "slots_read", "band_samples", "noise_draws", "band_cover")
_N_OUT = len(OUT_FIELDS)

#: Positions in ``params`` (float64; :func:`world_params`): the arena's width and height
#: (units), the wheel speed (units a tick), the wheel track (units), the beam angle
#: (rad), the bumper's reach (units) and the success radius (units); then the trial's
#: scene (:meth:`cga.world.scene.Scene.as_tuple`, issue 19): the goal (units), the
#: light's corner, the light-out time, the hold and the time from which the scene is
#: still (quanta), and whether boxes and walls cast shadows (1.0 or 0.0); ``params`` holds
#: a row of them per trial.
P_WIDTH, P_HEIGHT, P_SPEED, P_TRACK, P_BEAM, P_REACH, P_RADIUS = range(7)
P_GOAL_X, P_GOAL_Y, P_CORNER, P_OUT, P_HOLD, P_SETTLE, P_SHADOW = range(7, 14)
#: Positions in ``iparams`` (int64; :func:`world_params`): the quanta of the light
#: instruction's turn, of an opcode and of the timer, the startup opcodes, whether wall
#: samples are counted (0/1), whether the light instruction is the plain test (0/1).
I_TURN, I_COST, I_TIMER, I_STARTUP, I_WALLS, I_PLAIN = range(6)
#: Positions in ``nz`` (:meth:`cga.world.noise.Noise.as_tuple`): the motor mismatch, the
#: speed noise, the light noise (points), the opcode jitter, the start position's
#: spread (units) and the start heading's (rad).
Z_MISMATCH, Z_SPEED, Z_LIGHT, Z_JITTER, Z_POSITION, Z_HEADING = range(6)

_OP_NULL, _OP_WAIT, _OP_WAIT_RANDOM, _OP_MOTOR, _OP_IF_LIGHT, _OP_IF_BUMPED, _OP_IF_BR, _OP_IF_BL, _OP_JUMP = range(9)
# numba resolves plain globals only: bind the compiled world functions by name.
_heading_trig = M.heading_trig
_wheel_motion = M.wheel_motion
_first_contact = M.first_contact
_approach = M.approach
_pose_at = M.pose_at
_bumper_pressed = M.bumper_pressed
_scene_readings = L.scene_readings
_is_blocked = M.is_blocked
_candidate_capacity = M.candidate_capacity
_band_samples = W.band_samples
_spread = N.spread
_jittered_quanta = N.jittered_quanta
_noisy_reading = N.noisy_reading
_wheel_gains = N.wheel_gains
_activate = C.activate
_forward = C.forward
_undecided = C.undecided
_motor_sign = C.motor_sign
_action_index = C.action_index
_NO_READING = NO_READING
#: Sensor states of a policy table (``Sensing.READING``).
STATES_READING = STATES[Sensing.READING]
#: The kernel's code for a policy given as a network read at each state's first visit
#: (:func:`cga.controllers.network.policy_networks`); the codes below it are :class:`Sensing`'s.
POLICY_NETWORK = 4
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
    """Record event ``n`` (see :class:`cga.world.evaluation.Event`) if ``ev`` has room for it."""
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
def _flush(x, y, th, c, s, ml, mr, gl, gr, clock, moved_to, min_d, ttl, contacts, wall, n_ev, ev,  # type: ignore[no-untyped-def]
           rects, slabs, buf, params, walls):
    """Mirror of :meth:`cga.world.simulation.Simulation.flush` (clock in quanta);
    ``c``, ``s``: the heading's cosine and sine, handed on with it; ``gl``, ``gr``:
    the wheels' speed fractions (noise); ``params``: the world's
    constants (:data:`P_WIDTH` ...)."""
    if clock <= moved_to:
        return x, y, th, c, s, moved_to, min_d, ttl, contacts, wall, n_ev
    hold = int(params[P_HOLD])
    if moved_to < hold:  # held: the time passes, the robot stays where it is
        moved_to = min(clock, hold)
        if clock <= moved_to:
            return x, y, th, c, s, moved_to, min_d, ttl, contacts, wall, n_ev
    width, height, speed, track = params[P_WIDTH], params[P_HEIGHT], params[P_SPEED], params[P_TRACK]
    radius = params[P_RADIUS]
    dt = (clock - moved_to) / _QPT
    v, w = _wheel_motion(ml * gl, mr * gr, speed, track)
    tc = _first_contact(x, y, th, c, s, v, w, dt, width, height, rects, slabs, buf)
    if walls:
        samples, stretches = _band_samples(x, y, th, c, s, v, w, tc, moved_to, clock, _SAMPLE_Q, _BAND_LO,
                                           _BAND_HI, width, height)
        wall = (wall[0] + samples, wall[1] | stretches)
    dmin, t_in = _approach(x - params[P_GOAL_X], y - params[P_GOAL_Y], th, c, s, v, w, tc, radius, min_d)
    if dmin < min_d:
        min_d = dmin
    if ttl < 0.0 and t_in >= 0.0:
        ttl = moved_to / _QPT + t_in
    x, y, th, c, s = _pose_at(x, y, th, c, s, v, w, tc)
    kind = 1 if tc < dt else 0
    contacts += kind
    _event(ev, n_ev, clock, kind, x, y, th, ml, mr)
    return x, y, th, c, s, clock, min_d, ttl, contacts, wall, n_ev + 1


@kernel_jit(inline="always")
def _drive(pa, fa, pc, fc, ml, mr, gl, gr, x, y, th, c, s, clock, moved_to, min_d, ttl, contacts, wall,  # type: ignore[no-untyped-def]
           n_ev, ev, rects, slabs, buf, params, walls, mismatch, speed_noise, ns, nd):
    """Mirror of ``Simulation._drive`` for both outputs: give the wheels the signs of
    their outputs' (power, direction), integrating the motion first if one changes;
    each wheel that changes starts a motion, with new speeds on a noisy robot."""
    sa = (1 if fa else -1) if pa else 0
    sc = (1 if fc else -1) if pc else 0
    if sa != ml or sc != mr:
        x, y, th, c, s, moved_to, min_d, ttl, contacts, wall, n_ev = _flush(
            x, y, th, c, s, ml, mr, gl, gr, clock, moved_to, min_d, ttl, contacts, wall, n_ev, ev,
            rects, slabs, buf, params, walls)
        if speed_noise != 0.0:
            # each wheel's change draws a pair (the reference sets one wheel at a time)
            ns, nd, ul = _draw(ns, nd)
            ns, nd, ur = _draw(ns, nd)
            if sa != ml and sc != mr:
                ns, nd, ul = _draw(ns, nd)
                ns, nd, ur = _draw(ns, nd)
            gl, gr = _wheel_gains(mismatch, ul, ur, speed_noise)
    return sa, sc, gl, gr, x, y, th, c, s, moved_to, min_d, ttl, contacts, wall, n_ev, ns, nd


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
def _light(x, y, th, lit, beam, width, height, field, sigma, ns, nd, clock, params, rects, slabs):  # type: ignore[no-untyped-def]
    """``(S1, S3)`` at ``clock`` (off by ``sigma`` points on a noisy robot), and the memo ``lit``
    of :func:`cga.world.light.readings_at` for the next reading; the light in the trial's
    corner, out from its time, hidden where a box or wall casts a shadow
    (:func:`cga.world.light.scene_readings`)."""
    r1, r3, lit = _scene_readings(x, y, th, lit, beam, width, height, field, int(params[P_CORNER]),
                                  clock >= params[P_OUT], params[P_SHADOW] != 0.0, rects, slabs)
    if sigma != 0.0:
        ns, nd, u = _draw(ns, nd)
        r1 = _noisy_reading(r1, u, sigma)
        ns, nd, u = _draw(ns, nd)
        r3 = _noisy_reading(r3, u, sigma)
    return r1, r3, lit, ns, nd


@kernel_jit(inline="always")
def _constants(params, iparams, nz):  # type: ignore[no-untyped-def]
    """The world's constants that both loops read, by name: the arena's width and height,
    the beam angle, the bumper's reach, the success radius, an opcode's quanta, the timer,
    whether wall samples count, the speed noise, the light noise and the opcode jitter."""
    return (params[P_WIDTH], params[P_HEIGHT], params[P_BEAM], params[P_REACH], params[P_RADIUS],
            iparams[I_COST], iparams[I_TIMER], iparams[I_WALLS] != 0, nz[Z_SPEED], nz[Z_LIGHT], nz[Z_JITTER])


@kernel_jit(inline="always")
def _start(start, nz, key, params, iparams, rects, slabs):  # type: ignore[no-untyped-def]
    """Mirror of the start of ``Simulation`` and of every translation: the start pose
    (jittered, and the motor mismatch drawn, on a noisy robot: ``Simulation._start_noise``),
    then the startup opcodes.  Returns the pose, its cosine and sine, the noise stream
    ``ns`` of ``key`` and its draws ``nd``, the mismatch, the wheels' speed fractions,
    the clock (quanta), the least distance to the light and the time to it (-1: not yet)."""
    x, y, th = start[0], start[1], start[2]
    width, height, radius = params[P_WIDTH], params[P_HEIGHT], params[P_RADIUS]
    cost, timer, startup = iparams[I_COST], iparams[I_TIMER], iparams[I_STARTUP]
    ns = key + _NOISE_OFFSET
    nd = 0
    mismatch = 0.0
    gl = 1.0
    gr = 1.0
    if nz[Z_POSITION] != 0.0:
        ns, nd, u = _draw(ns, nd)
        jx = x + _spread(u, nz[Z_POSITION])
        ns, nd, u = _draw(ns, nd)
        jy = y + _spread(u, nz[Z_POSITION])
        if not _is_blocked(jx, jy, width, height, rects, slabs):
            x, y = jx, jy
    if nz[Z_HEADING] != 0.0:
        ns, nd, u = _draw(ns, nd)
        th += _spread(u, nz[Z_HEADING])
    if nz[Z_MISMATCH] != 0.0:
        ns, nd, u = _draw(ns, nd)
        mismatch = _spread(u, nz[Z_MISMATCH])
        gl, gr = _wheel_gains(mismatch, 0.0, 0.0, 0.0)
    c, s = _heading_trig(th)
    clock = 0
    for _ in range(startup):
        clock, ns, nd = _opcode(clock, cost, timer, nz[Z_JITTER], ns, nd)
    gx = x - params[P_GOAL_X]
    gy = y - params[P_GOAL_Y]
    min_d = math.sqrt(gx * gx + gy * gy)
    ttl = 0.0 if min_d <= radius else -1.0
    return x, y, th, c, s, ns, nd, mismatch, gl, gr, clock, min_d, ttl


@kernel_jit(inline="always")
def _finish(out, x, y, th, clock, min_d, ttl, halted, contacts, branches, executed, draws, n_ev, ev_rows,  # type: ignore[no-untyped-def]
            n_reads, wall, nd):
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
    out[15] = wall[0]
    out[16] = nd
    out[17] = wall[1]  # the band's stretches moved in, a bit set (exact in a float: 40 bits)


def _borrowed_view(typingctx, arr):  # type: ignore[no-untyped-def]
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


#: ``_borrowed(arr)`` in compiled code (:func:`_borrowed_view`); typed as a plain call,
#: since numba's intrinsic passes its typing context itself.
_borrowed = cast(Callable[[Any], Any], intrinsic(_borrowed_view))


@kernel_jit()
def _run(prog, table, rects, slabs, start, params, iparams, field, nz, key, ev, out, reads, skip_cycles,  # type: ignore[no-untyped-def]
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
    ``wall`` holds the wall-following samples (:mod:`cga.world.walls`) if ``iparams[4]``, and
    their stretches (a bit set; a skipped cycle repeats its path and adds none); the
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
    slabs = _borrowed(slabs)
    field = _borrowed(field)
    params = _borrowed(params)
    ev = _borrowed(ev)
    reads = _borrowed(reads)
    buf = _borrowed(buf)
    snap_f = _borrowed(snap_f)
    snap_i = _borrowed(snap_i)
    snap_ok = _borrowed(snap_ok)
    width, height, beam, reach, radius, cost, timer, walls, speed_noise, sigma, jitter = _constants(params, iparams, nz)
    turn_q = iparams[I_TURN]
    plain = iparams[I_PLAIN] != 0  # the plain light test (RobotModel.light_test)
    goal_x, goal_y = params[P_GOAL_X], params[P_GOAL_Y]
    settle = int(params[P_SETTLE])  # before it, the hold or the light may still change (issue 19)
    snap_ok[:] = False
    x, y, th, c, s, ns, nd, mismatch, gl, gr, clock, min_d, ttl = _start(start, nz, key, params, iparams, rects, slabs)
    lit, ml, mr, pa, fa, pc, fc = _NO_READING, 0, 0, False, True, False, True  # the outputs off, forward
    moved_to = contacts = branches = n_ev = 0
    wall = (0, 0)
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
            if skip_cycles and moved_to >= settle and (rep == 0 or passes == 0):
                if (snap_ok[gene] and snap_f[gene, 0] == x and snap_f[gene, 1] == y
                        and snap_f[gene, 2] == th and snap_f[gene, 3] == min_d
                        and snap_f[gene, 4] == ttl and snap_i[gene, 0] == ml
                        and snap_i[gene, 1] == mr
                        and (snap_i[gene, 2] == clock - moved_to
                             or (ml == 0 and mr == 0
                                 and (ttl >= 0.0 or math.sqrt((x - goal_x) * (x - goal_x) + (y - goal_y) * (y - goal_y))
                                          > radius)))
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
                        wall = (wall[0] + k * (wall[0] - snap_i[gene, 13]), wall[1])  # no new stretch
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
                    snap_i[gene, 13] = wall[0]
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
                        ml, mr, gl, gr, x, y, th, c, s, moved_to, min_d, ttl, contacts, wall, n_ev, ns, nd = _drive(
                            pa, fa, pc, fc, ml, mr, gl, gr, x, y, th, c, s, clock, moved_to, min_d, ttl, contacts,
                            wall, n_ev, ev, rects, slabs, buf, params, walls, mismatch,
                            speed_noise, ns, nd)
                    clock, ns, nd = _opcode(clock, cost, timer, jitter, ns, nd)  # out X
                    if motor == 0:
                        pa = mode != 0
                    else:
                        pc = mode != 0
                    ml, mr, gl, gr, x, y, th, c, s, moved_to, min_d, ttl, contacts, wall, n_ev, ns, nd = _drive(
                        pa, fa, pc, fc, ml, mr, gl, gr, x, y, th, c, s, clock, moved_to, min_d, ttl, contacts,
                        wall, n_ev, ev, rects, slabs, buf, params, walls, mismatch,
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
                            x, y, th, c, s, moved_to, min_d, ttl, contacts, wall, n_ev = _flush(
                                x, y, th, c, s, ml, mr, gl, gr, clock, moved_to, min_d, ttl, contacts, wall, n_ev,
                                ev, rects, slabs, buf, params, walls)
                            r1, r3, lit, ns, nd = _light(x, y, th, lit, beam, width, height, field, sigma, ns, nd, clock, params, rects, slabs)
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
                            ml, mr, gl, gr, x, y, th, c, s, moved_to, min_d, ttl, contacts, wall, n_ev, ns, nd = _drive(
                                pa, fa, pc, fc, ml, mr, gl, gr, x, y, th, c, s, clock, moved_to, min_d, ttl,
                                contacts, wall, n_ev, ev, rects, slabs, buf, params, walls,
                                mismatch, speed_noise, ns, nd)
                    else:
                        clock, ns, nd = _opcode(clock, cost, timer, jitter, ns, nd)  # chk SENSOR_2 == 1
                        x, y, th, c, s, moved_to, min_d, ttl, contacts, wall, n_ev = _flush(
                            x, y, th, c, s, ml, mr, gl, gr, clock, moved_to, min_d, ttl, contacts, wall, n_ev, ev,
                            rects, slabs, buf, params, walls)
                        taken = _bumper_pressed(x, y, c, s, reach, width, height, rects, slabs)
                        if taken and op != _OP_IF_BUMPED:
                            clock, ns, nd = _opcode(clock, cost, timer, jitter, ns, nd)  # chk SENSOR_1 < SENSOR_3 (or >)
                            x, y, th, c, s, moved_to, min_d, ttl, contacts, wall, n_ev = _flush(
                                x, y, th, c, s, ml, mr, gl, gr, clock, moved_to, min_d, ttl, contacts, wall, n_ev,
                                ev, rects, slabs, buf, params, walls)
                            r1, r3, lit, ns, nd = _light(x, y, th, lit, beam, width, height, field, sigma, ns, nd, clock, params, rects, slabs)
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
        ml, mr, gl, gr, x, y, th, c, s, moved_to, min_d, ttl, contacts, wall, n_ev, ns, nd = _drive(
            pa, fa, pc, fc, ml, mr, gl, gr, x, y, th, c, s, clock, moved_to, min_d, ttl, contacts, wall, n_ev, ev,
            rects, slabs, buf, params, walls, mismatch, speed_noise, ns, nd)
    halted = clock < timer
    x, y, th, c, s, moved_to, min_d, ttl, contacts, wall, n_ev = _flush(
        x, y, th, c, s, ml, mr, gl, gr, clock, moved_to, min_d, ttl, contacts, wall, n_ev, ev,
        rects, slabs, buf, params, walls)
    _finish(out, x, y, th, clock, min_d, ttl, halted, contacts, branches, executed, draws, n_ev, ev.shape[0],
            n_reads, wall, nd)
    return seen, n_reads


@kernel_jit(nogil=True)
def _run_trials(pop, table, rects, rect_ofs, slabs, slab_ofs, starts, params, iparams, field, nz, keys,  # type: ignore[no-untyped-def]
                out, reads, skip_cycles):
    """:func:`_run` for each program of ``pop`` in each trial: trial ``t`` runs among
    the obstacles ``rects[rect_ofs[t]:rect_ofs[t + 1]]`` and the walls
    ``slabs[slab_ofs[t]:slab_ofs[t + 1]]`` from ``starts[t]`` in the world ``params[t]``
    (its scene's row, :data:`P_GOAL_X` ...) with the key
    :func:`cga.randomness.trial_key` ``(keys[i], t)``.  ``out`` ``(n, trials,
    len(OUT_FIELDS))``; ``reads`` ``(n, 49)`` int8, the slots the program read in all
    its trials.  It holds no Python object, so it releases the GIL."""
    ev = np.empty((0, 7))
    most = 0
    for t in range(starts.shape[0]):
        most = max(most, rect_ofs[t + 1] - rect_ofs[t] + slab_ofs[t + 1] - slab_ofs[t])
    buf = np.empty(_candidate_capacity(most))
    snap_f = np.empty((7, 5))
    snap_i = np.empty((7, 14), dtype=np.int64)
    snap_ok = np.zeros(7, dtype=np.bool_)
    for i in range(pop.shape[0]):
        seen = np.uint64(0)
        n_reads = 0
        for t in range(starts.shape[0]):
            key = keys[i] + np.uint64(t) * _TRIAL_STRIDE
            seen, n_reads = _run(pop[i], table, rects[rect_ofs[t]:rect_ofs[t + 1]], slabs[slab_ofs[t]:slab_ofs[t + 1]],
                                 starts[t], params[t], iparams, field, nz, key, ev, out[i, t], reads[i], skip_cycles,
                                 buf, snap_f, snap_i, snap_ok, seen, n_reads)


@kernel_jit()
def _run_reactive(actions, lengths, network, sensing, rects, slabs, start, params, iparams, field, nz, key, ev,  # type: ignore[no-untyped-def]
                  out, buf):
    """Mirror of :func:`cga.controllers.reactive_executor.run_reactive`: one reactive
    controller (``actions`` ``(states, longest, 3)``, ``lengths`` ``(states,)``, ``sensing``
    a :class:`cga.controllers.reactive.Sensing`, or :data:`POLICY_NETWORK`; ``network`` the packed
    recurrent network of ``Sensing.RECURRENT``, the packed feed-forward network of
    :data:`POLICY_NETWORK`, any float64 vector otherwise) in one trial;
    results into ``out`` (the fields of :data:`OUT_FIELDS`; ``instructions`` counts
    actions), events into ``ev``.  The state and the helpers are :func:`_run`'s.

    :data:`POLICY_NETWORK` runs as ``Sensing.READING`` (the state is the reading, so the
    events and branches are a table's) with ``actions`` the 9 actions of
    :func:`cga.controllers.reactive.recurrent_arrays`: at a state's first visit the network
    (:func:`cga.controllers.recurrent.forward`) picks the row, kept for the trial.  An output
    :func:`cga.controllers.network.undecided` ends the trial with ``x`` NaN: the caller
    runs that controller from its table."""
    actions = _borrowed(actions)
    lengths = _borrowed(lengths)
    network = _borrowed(network)
    rects = _borrowed(rects)
    slabs = _borrowed(slabs)
    field = _borrowed(field)
    params = _borrowed(params)
    ev = _borrowed(ev)
    buf = _borrowed(buf)
    width, height, beam, reach, radius, cost, timer, walls, speed_noise, sigma, jitter = _constants(params, iparams, nz)
    x, y, th, c, s, ns, nd, mismatch, gl, gr, clock, min_d, ttl = _start(start, nz, key, params, iparams, rects, slabs)
    lit, ml, mr, pa, fa, pc, fc = _NO_READING, 0, 0, False, True, False, True  # the outputs off, forward
    moved_to = contacts = branches = n_ev = 0
    wall = (0, 0)
    steps = 0
    state = -1
    index = 0
    nodes = int(network[0]) if sensing >= 3 else 0
    previous = np.zeros(nodes)  # a recurrent network's values (cga.controllers.reactive_executor.NetworkStep)
    current = np.zeros(nodes)
    # POLICY_NETWORK: the policy table's action of each state, -1 until its first visit
    policy = np.full(STATES_READING if sensing == POLICY_NETWORK else 0, -1, dtype=np.int8)
    row = -1  # the row of ``actions`` that runs: the state's, or a network's action
    undecided = False
    while clock < timer:
        now = 0
        if sensing != 0:
            clock, ns, nd = _opcode(clock, cost, timer, jitter, ns, nd)  # chk SENSOR_2
            x, y, th, c, s, moved_to, min_d, ttl, contacts, wall, n_ev = _flush(
                x, y, th, c, s, ml, mr, gl, gr, clock, moved_to, min_d, ttl, contacts, wall, n_ev, ev,
                rects, slabs, buf, params, walls)
            bumped = 1 if _bumper_pressed(x, y, c, s, reach, width, height, rects, slabs) else 0
            clock, ns, nd = _opcode(clock, cost, timer, jitter, ns, nd)  # chk SENSOR_1, SENSOR_3
            x, y, th, c, s, moved_to, min_d, ttl, contacts, wall, n_ev = _flush(
                x, y, th, c, s, ml, mr, gl, gr, clock, moved_to, min_d, ttl, contacts, wall, n_ev, ev,
                rects, slabs, buf, params, walls)
            r1, r3, lit, ns, nd = _light(x, y, th, lit, beam, width, height, field, sigma, ns, nd, clock, params, rects, slabs)
            if sensing == 1:
                clock, ns, nd = _opcode(clock, cost, timer, jitter, ns, nd)  # jmp to the picked action
                now = 2 * bumped + (1 if r1 < r3 else 0)
            elif sensing == 3:
                left, right = _activate(network, previous, current, r1, r3, bumped != 0)
                now = _action_index(_motor_sign(left), _motor_sign(right))
            else:
                now = (r1 * 101 + r3) * 2 + bumped
        if now != state:
            if state >= 0:
                branches += 1
                _event(ev, n_ev, clock, 2, x, y, th, state, now)
                n_ev += 1
            state = now
            index = 0
            row = now
            if sensing == POLICY_NETWORK:
                picked = policy[now]
                if picked < 0:
                    left, right = _forward(network, current, r1, r3, bumped != 0)
                    if _undecided(left) or _undecided(right):
                        undecided = True
                        break
                    picked = _action_index(_motor_sign(left), _motor_sign(right))
                    policy[now] = picked
                row = picked
        if clock >= timer:
            break
        for wheel in range(2):
            sign = actions[row, index, wheel]
            if sign != 0:
                clock, ns, nd = _opcode(clock, cost, timer, jitter, ns, nd)  # dir X
                if wheel == 0:
                    fa = sign > 0
                else:
                    fc = sign > 0
                ml, mr, gl, gr, x, y, th, c, s, moved_to, min_d, ttl, contacts, wall, n_ev, ns, nd = _drive(
                    pa, fa, pc, fc, ml, mr, gl, gr, x, y, th, c, s, clock, moved_to, min_d, ttl, contacts,
                    wall, n_ev, ev, rects, slabs, buf, params, walls, mismatch, speed_noise, ns, nd)
            clock, ns, nd = _opcode(clock, cost, timer, jitter, ns, nd)  # out X
            if wheel == 0:
                pa = sign != 0
            else:
                pc = sign != 0
            ml, mr, gl, gr, x, y, th, c, s, moved_to, min_d, ttl, contacts, wall, n_ev, ns, nd = _drive(
                pa, fa, pc, fc, ml, mr, gl, gr, x, y, th, c, s, clock, moved_to, min_d, ttl, contacts,
                wall, n_ev, ev, rects, slabs, buf, params, walls, mismatch, speed_noise, ns, nd)
        clock, ns, nd = _opcode(clock, cost, timer, jitter, ns, nd)  # Wait
        clock = min(clock + actions[row, index, 2] * _QPT, timer)
        steps += 1
        index += 1
        if index == lengths[row]:
            index = 0
            if sensing == 0:
                clock, ns, nd = _opcode(clock, cost, timer, jitter, ns, nd)  # jmp back to the first action
    x, y, th, c, s, moved_to, min_d, ttl, contacts, wall, n_ev = _flush(
        x, y, th, c, s, ml, mr, gl, gr, clock, moved_to, min_d, ttl, contacts, wall, n_ev, ev,
        rects, slabs, buf, params, walls)
    _finish(out, x, y, th, clock, min_d, ttl, clock < timer, contacts, branches, steps, 0, n_ev, ev.shape[0],
            0, wall, nd)
    if undecided:
        out[0] = np.nan  # the caller runs this controller from its table (cga.controllers.network.undecided)


@kernel_jit(nogil=True)
def _run_reactive_trials(actions, lengths, networks, sensing, rects, rect_ofs, slabs, slab_ofs, starts, params,  # type: ignore[no-untyped-def]
                         iparams, field, nz, keys, out):
    """:func:`_run_reactive` for each controller ``i`` (``actions[i]``, ``lengths[i]``,
    ``networks[i]``) in each trial, as :func:`_run_trials` does for programs."""
    ev = np.empty((0, 7))
    most = 0
    for t in range(starts.shape[0]):
        most = max(most, rect_ofs[t + 1] - rect_ofs[t] + slab_ofs[t + 1] - slab_ofs[t])
    buf = np.empty(_candidate_capacity(most))
    for i in range(actions.shape[0]):
        for t in range(starts.shape[0]):
            key = keys[i] + np.uint64(t) * _TRIAL_STRIDE
            _run_reactive(actions[i], lengths[i], networks[i], sensing, rects[rect_ofs[t]:rect_ofs[t + 1]],
                          slabs[slab_ofs[t]:slab_ofs[t + 1]], starts[t], params[t], iparams, field, nz, key, ev,
                          out[i, t], buf)


def world_params(width: float, height: float, robot: RobotModel, walls: bool,
                 scenes: tuple[Scene, ...] = (PAPER_SCENE,)) -> tuple[np.ndarray, np.ndarray]:
    """``params`` (a row per scene, one per trial) and ``iparams`` of an arena ``width`` x
    ``height`` (units) and ``robot`` (:data:`P_WIDTH` ..., :data:`I_TURN` ...); ``walls``:
    count wall samples."""
    speed, track, beam, reach = robot.as_tuple()
    params = np.empty((len(scenes), 14))
    params[:, [P_WIDTH, P_HEIGHT, P_SPEED, P_TRACK, P_BEAM, P_REACH, P_RADIUS]] = (
        width, height, speed, track, beam, reach, robot.success_radius)
    params[:, [P_GOAL_X, P_GOAL_Y, P_CORNER, P_OUT, P_HOLD, P_SETTLE, P_SHADOW]] = [scene.as_tuple() for scene in scenes]
    iparams = np.empty(6, dtype=np.int64)
    iparams[[I_TURN, I_COST, I_TIMER, I_STARTUP, I_WALLS, I_PLAIN]] = (
        robot.turn_ticks * QUANTA_PER_TICK, robot.opcode_quanta, robot.timer_quanta, STARTUP_OPCODES,
        int(walls), int(robot.plain_light))
    return params, iparams
