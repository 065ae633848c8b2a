"""The compiled evaluator: populations scored by the kernel (:mod:`cga.scoring.fast.kernel`).

The reference :mod:`cga.machine.executor` is the spec.  :class:`FastEvaluator` (machine code)
and :class:`ReactiveEvaluator` (reactive controllers) lay a task's trials out as the
kernel's arrays, split a batch over threads, look programs up in the exact memo and
turn the kernel's result vectors into scores and :class:`~cga.world.evaluation.Evaluation`
records.  The kernel supports every instruction and any rectangle layout; there is no
feature it lacks and so nothing it silently falls back on.

Compilation happens once per process and is cached on disk, keyed by the source
of everything compiled in (:mod:`cga.scoring.fast.cache`); :func:`warm_up` triggers it and
reports the seconds it took.
"""

from __future__ import annotations

import dataclasses
import math
import time
from collections.abc import Callable
from typing import Any

import numpy as np

from cga.controllers.reactive import STATES, ReactiveController, Sensing, recurrent_arrays
from cga.controllers.recurrent import check_networks
from cga.world.evaluation import Evaluation, Event, fitness
from cga.scoring.fast.kernel import OUT_FIELDS, POLICY_NETWORK, _N_OUT, _run, _run_reactive, _run_reactive_trials, _run_trials, world_params
from cga.scoring.fast.memo import EvaluationMemo
from cga.machine.isa import decode_table
from cga.machine.program import Program
from cga.randomness import trial_key
from cga.scoring.trials import Scores, Trials, as_trials
from cga.world.arena import Arena, load_layout
from cga.world.motion import SLAB_FIELDS, candidate_capacity
from cga.world.noise import Noise
from cga.world.robot import RobotModel

__all__ = ["FastEvaluator", "ReactiveEvaluator", "FastPathUnsupported", "check_supported", "run_program_fast", "warm_up", "OUT_FIELDS"]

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
        trials: the trials (:class:`cga.scoring.trials.Trials`), or one arena: the paper's evaluation there.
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
        slabs = [np.asarray(a.slabs, dtype=np.float64).reshape(-1, len(SLAB_FIELDS)) for a in trials.arenas]
        self._slabs = np.ascontiguousarray(np.concatenate(slabs))
        self._slab_ofs = np.cumsum([0] + [len(x) for x in slabs]).astype(np.int64)
        self._starts = np.array([[a.start[0], a.start[1], math.radians(a.start[2])] for a in trials.arenas])
        self._params, self._iparams = world_params(self.arena.width, self.arena.height, r, trials.walls,
                                                   tuple(a.scene for a in trials.arenas))
        self._field = np.array(r.light.as_tuple())
        self._noise = np.array(trials.noise.as_tuple())
        self._pool: Any = None

    def _world(self) -> tuple[np.ndarray, ...]:
        """The kernels' world arguments: obstacles, walls, their offsets, starts, parameters, field, noise."""
        return (self._rects, self._rect_ofs, self._slabs, self._slab_ofs, self._starts, self._params, self._iparams,
                self._field, self._noise)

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
        """One trial's kernel arguments: its obstacles, walls, start, parameters, field and noise, and a buffer."""
        a, b = self._rect_ofs[trial], self._rect_ofs[trial + 1]
        c, d = self._slab_ofs[trial], self._slab_ofs[trial + 1]
        return (self._rects[a:b], self._slabs[c:d], self._starts[trial], self._params[trial], self._iparams,
                self._field, self._noise, np.empty(candidate_capacity(b - a + d - c)))

    def __getstate__(self) -> dict[str, object]:
        # A copy sent to another process starts with its own threads.
        state = dict(self.__dict__)
        state["_pool"] = None
        return state

    def _recorded(self, out: np.ndarray, ev: np.ndarray, record: bool, max_events: int, trial: int) -> Evaluation:
        """The :class:`Evaluation` of one run in ``trial`` (its events if ``record``)."""
        return _evaluation(out, ev, record, max_events, self.trials.arenas[trial].scene.goal)

    def _rows_of(self, out: np.ndarray, ev: np.ndarray, max_events: int, trial: int) -> tuple[Evaluation, np.ndarray]:
        """What ``run_rows`` returns for one run in ``trial``."""
        return self._recorded(out, ev, False, max_events, trial), _rows(out, ev, max_events)


def _rows(out: np.ndarray, ev: np.ndarray, max_events: int) -> np.ndarray:
    """The event rows that the kernel wrote into ``ev`` for the result vector ``out``."""
    if out[12]:
        raise RuntimeError(f"more than {max_events} events; raise max_events")
    return ev[: int(out[11])]


def _evaluation(out: np.ndarray, ev: np.ndarray, record: bool, max_events: int,
                goal: tuple[float, float] = (0.0, 0.0)) -> Evaluation:
    """The :class:`Evaluation` of one kernel result vector and its events; Equation (1)
    measured to ``goal`` (the trial's scene's, issue 19)."""
    events = None
    if record:
        rows = _rows(out, ev, max_events)
        t, _, x, y, th, _, _ = rows.T.tolist()  # Python floats, column by column
        kind, a, b = rows[:, [1, 5, 6]].astype(np.int64).T.tolist()
        events = tuple(map(Event, t, kind, x, y, th, a, b))
    halted = bool(out[6])
    ttl = float(out[5])
    return Evaluation(
        x=float(out[0]), y=float(out[1]), heading_deg=math.degrees(out[2]) % 360.0,
        time_ticks=float(out[3]), fitness=fitness(float(out[0]) - goal[0], float(out[1]) - goal[1]),
        min_distance=float(out[4]), time_to_light=ttl if ttl >= 0.0 else None,
        reached=ttl >= 0.0, halted=halted, timed_out=not halted,
        contacts=int(out[7]), branches=int(out[8]), instructions=int(out[9]),
        random_draws=int(out[10]), events=events, band_samples=int(out[15]),
        band_cover=int(out[17]),
    )


def _scores(trials: Trials, out: np.ndarray) -> Scores:
    """The GA's scores of ``(n, trials, len(OUT_FIELDS))`` result vectors."""
    return trials.scores(out[:, :, 0], out[:, :, 1], out[:, :, 4], out[:, :, 5],
                         out[:, :, OUT_FIELDS.index(trials.wall_field)])


class FastEvaluator(_KernelTrials):
    """Scores populations with the compiled kernel.

    Args:
        trials: the trials of one evaluation (:class:`cga.scoring.trials.Trials`), or one
            arena: the paper's evaluation there (one trial, the model robot).
        robot: physical constants, with an arena (trials carry their own).
        memo: look programs up in an :class:`cga.scoring.fast.memo.EvaluationMemo` before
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
        :func:`cga.machine.executor.run_program` with the trial's arena, key and noise)."""
        out, ev = self._kernel_run(program, key, max_events if record else 0, trial)
        return self._recorded(out, ev, record, max_events, trial)

    def run_rows(self, program: Program, key: int = 0, max_events: int = 200_000,
                 trial: int = 0) -> tuple[Evaluation, np.ndarray]:
        """:meth:`run` with ``record``, its events left as the kernel's ``(n, 7)`` rows (columns
        t, kind, x, y, th, a, b of :class:`cga.world.evaluation.Event`, as floats), and the
        evaluation without them: for comparing long trajectories at array speed."""
        return self._rows_of(*self._kernel_run(program, key, max_events, trial), max_events, trial)

    def _kernel_run(self, program: Program, key: int, max_events: int, trial: int) -> tuple[np.ndarray, np.ndarray]:
        """The kernel's result vector and event buffer of one program in one trial (no
        events written with ``max_events`` 0)."""
        ev = np.empty((max_events, 7))  # the kernel writes the rows it reports
        out = np.zeros(_N_OUT)
        rects, slabs, start, params, iparams, field, noise, buf = self._trial(trial)
        _run(program.to_array(), self._table, rects, slabs, start, params, iparams, field, noise,
             np.uint64(trial_key(key, trial)), ev, out, np.zeros(49, dtype=np.int8), max_events == 0, buf,
             np.empty((7, 5)), np.empty((7, 14), dtype=np.int64), np.zeros(7, dtype=np.bool_), np.uint64(0), 0)
        return out, ev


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

    def raw(self, actions: np.ndarray, lengths: np.ndarray, keys: np.ndarray,
            networks: np.ndarray | None = None) -> np.ndarray:
        """``(n, trials, len(OUT_FIELDS))`` result vectors for ``actions`` ``(n, states, longest, 3)``
        and ``lengths`` ``(n, states)`` (each controller's, as :class:`ReactiveController` holds them),
        and for recurrent networks their packed vectors ``networks`` ``(n, NETWORK_SIZE)``
        (each checked: the kernel trusts its indices)."""
        if (networks is None) != (self.sensing is not Sensing.RECURRENT):
            raise ValueError("recurrent controllers, and only they, come with their networks")
        nets = np.zeros((len(actions), 1)) if networks is None else check_networks(networks)
        actions = np.ascontiguousarray(actions, dtype=np.int16)
        lengths = np.ascontiguousarray(lengths, dtype=np.int16)
        keys = np.ascontiguousarray(keys, dtype=np.uint64)
        states = STATES[self.sensing]
        if actions.ndim != 4 or actions.shape[1] != states or actions.shape[3] != 3 \
                or lengths.shape != actions.shape[:2] or keys.shape != actions.shape[:1] \
                or len(nets) != len(actions):
            raise ValueError(f"expected actions (n, {states}, longest, 3), lengths (n, {states}) and keys (n,); "
                             f"got {actions.shape}, {lengths.shape}, {keys.shape}")
        signs = actions[..., :2]
        if actions.size and (lengths.min() < 1 or lengths.max() > actions.shape[2]
                             or signs.min() < -1 or signs.max() > 1 or actions[..., 2].min() < 1):
            raise ValueError("lengths outside 1..longest, signs outside -1..1 or ticks below 1")
        out = np.zeros((len(actions), self.trials.count, _N_OUT))
        world = self._world()

        def call(a: int, b: int) -> None:
            _run_reactive_trials(actions[a:b], lengths[a:b], nets[a:b], int(self.sensing), *world, keys[a:b],
                                 out[a:b])

        self._split(len(actions), call)
        return out

    def __call__(self, actions: np.ndarray, lengths: np.ndarray, keys: np.ndarray,
                 networks: np.ndarray | None = None) -> Scores:
        return _scores(self.trials, self.raw(actions, lengths, keys, networks))

    def raw_policies(self, networks: np.ndarray, usable: np.ndarray, period: int, keys: np.ndarray,
                     tables: Callable[[np.ndarray], tuple[np.ndarray, np.ndarray]]) -> np.ndarray:
        """:meth:`raw` for policies given as feed-forward networks (``Sensing.READING``; issue 24):
        ``networks`` ``(n, NETWORK_SIZE)`` (CMA-ES's of one shape, :func:`cga.controllers.network.policy_networks`,
        checked at once; NEAT's, :func:`cga.methods.neat_method.policies`, one by one), each read
        at a state's first visit, its action held ``period`` ticks.  A network not
        ``usable``, or one whose output fell within the guard of a threshold, runs from its
        table: ``tables(rows)`` gives those rows' ``(actions, lengths)``.  So every result is
        the table's, bit for bit (``tests/scoring/fast/test_evaluator.py``)."""
        if self.sensing is not Sensing.READING:
            raise ValueError("policy networks are policy tables: a READING evaluator runs them")
        nets = check_networks(networks)
        usable = np.asarray(usable, dtype=bool)
        keys = np.ascontiguousarray(keys, dtype=np.uint64)
        if usable.shape != (len(nets),) or keys.shape != (len(nets),):
            raise ValueError(f"expected usable and keys ({len(nets)},), got {usable.shape} and {keys.shape}")
        out = np.zeros((len(nets), self.trials.count, _N_OUT))
        rows = np.flatnonzero(usable)
        actions, lengths = recurrent_arrays(len(rows), period)
        picked, picked_keys, result = nets[rows], keys[rows], np.zeros((len(rows), self.trials.count, _N_OUT))
        world = self._world()

        def call(a: int, b: int) -> None:
            _run_reactive_trials(actions[a:b], lengths[a:b], picked[a:b], POLICY_NETWORK, *world, picked_keys[a:b],
                                 result[a:b])

        self._split(len(rows), call)
        out[rows] = result
        redo = np.flatnonzero(~usable | np.isnan(out[:, :, 0]).any(axis=1))
        if len(redo):
            table_actions, table_lengths = tables(redo)
            out[redo] = self.raw(table_actions, table_lengths, keys[redo])
        return out

    def policy_scores(self, networks: np.ndarray, usable: np.ndarray, period: int, keys: np.ndarray,
                      tables: Callable[[np.ndarray], tuple[np.ndarray, np.ndarray]]) -> Scores:
        """The scores of :meth:`raw_policies`."""
        return _scores(self.trials, self.raw_policies(networks, usable, period, keys, tables))

    def run(self, controller: ReactiveController, key: int = 0, record: bool = False,
            max_events: int = 200_000, trial: int = 0) -> Evaluation:
        """One controller in one trial, with its events if asked (the record of
        :func:`cga.controllers.reactive_executor.run_reactive` in the trial's arena, with its key and noise)."""
        out, ev = self._kernel_run(controller, key, max_events if record else 0, trial)
        return self._recorded(out, ev, record, max_events, trial)

    def run_rows(self, controller: ReactiveController, key: int = 0, max_events: int = 200_000,
                 trial: int = 0) -> tuple[Evaluation, np.ndarray]:
        """:meth:`run` with ``record``, its events left as rows (as :meth:`FastEvaluator.run_rows`)."""
        return self._rows_of(*self._kernel_run(controller, key, max_events, trial), max_events, trial)

    def _kernel_run(self, controller: ReactiveController, key: int, max_events: int,
                    trial: int) -> tuple[np.ndarray, np.ndarray]:
        """The kernel's result vector and event buffer of one controller in one trial."""
        if controller.sensing != self.sensing:
            raise ValueError(f"this evaluator runs {self.sensing.name} controllers, not {controller.sensing.name}")
        ev = np.empty((max_events, 7))  # the kernel writes the rows it reports
        out = np.zeros(_N_OUT)
        rects, slabs, start, params, iparams, field, noise, buf = self._trial(trial)
        network = np.zeros(1) if controller.network is None else controller.network
        _run_reactive(controller.actions, controller.lengths, network, int(self.sensing), rects, slabs, start, params,
                      iparams, field, noise, np.uint64(trial_key(key, trial)), ev, out, buf)
        return out, ev


def run_program_fast(program: Program, arena: Arena, robot: RobotModel | None = None,
                     key: int = 0, record: bool = False) -> Evaluation:
    """Same signature and record as :func:`cga.machine.executor.run_program`."""
    return FastEvaluator(arena, robot).run(program, key, record)


def warm_up() -> float:
    """Compile (or load from the cache) every kernel; seconds it took."""
    t0 = time.perf_counter()
    ev = FastEvaluator(load_layout(1))
    ev(np.zeros((1, 7, 7), dtype=np.int16), np.zeros(1, dtype=np.uint64))
    ev.run(Program.from_array(np.zeros((7, 7), dtype=np.int16)), record=True, max_events=4)
    return time.perf_counter() - t0
