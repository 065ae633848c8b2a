"""The compiled evaluator equals the reference executor (the specification).

Over 2,000 programs: random ones, evolved ones (the best programs of the default
reproduce run, ``tests/data/evolved.scm``), and adversarial ones (every one of the
512 codes filling a program, jumps to self, loops with no Wait), in the three
configurations and in random layouts.  Each is compared in both of the fast
evaluator's modes: with events recorded (every event equal, bit for bit) and the
batch mode the GA uses (cycle skipping on; final pose, fitness, minimum distance,
time to the light and counters equal, bit for bit; the issue asks for 1e-9).

The readable reference is the slow side, so most programs run with the timer cut
to 2,500 ticks (a robot-model parameter like any other); every evolved program
and a sample of random ones also run with the paper's 25,000.
"""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path

import numpy as np
import pytest

from cga.controllers.network import THRESHOLD, weight_count
from cga.controllers.reactive import STATES, ReactiveController, Sensing, recurrent_arrays
from cga.controllers.recurrent import ACTIVATIONS, AGGREGATIONS, NETWORK_SIZE, pack
from cga.controllers.reactive_executor import run_reactive
from cga.scoring.evaluator import ReactiveReferenceEvaluator, ReferenceEvaluator
from cga.machine.executor import run_program
from cga.scoring.fast import FastEvaluator
from cga.scoring.fast.evaluator import OUT_FIELDS, ReactiveEvaluator
from cga.methods.cma_es import CMAESConfig
from cga.methods.cma_es import decode as cma_decode
from cga.methods.cma_es import policies as cma_policies
from cga.methods.ga import Scores, random_population
from cga.methods.neat_method import FORWARD_AGGREGATIONS, NEATConfig, tabulate_network
from cga.methods.neat_method import decode as neat_decode
from cga.methods.neat_method import policies as neat_policies
from cga.machine.program import Program
from cga.machine.programfile import parse_scheme_many
from cga.randomness import draw_keys
from cga.tasks import Task, load_task
from cga.scoring.trials import Trials, run_trials
from cga.world.arena import Arena, load_layout
from cga.world.evaluation import Evaluation, EventKind
from cga.world.generator import LayoutGenerator
from cga.world.noise import Noise
from cga.world.robot import RobotModel
from cga.world.scene import Scene
from tests.helpers import asm

SHORT = RobotModel(timer_ticks=2500.0)
PAPER = RobotModel()
EVOLVED = parse_scheme_many((Path(__file__).parents[2] / "data" / "evolved.scm").read_text())


def _same_record(fast: tuple[Evaluation, np.ndarray], ref: Evaluation) -> bool:
    """The kernel's recorded run (:meth:`FastEvaluator.run_rows`) is the reference's: every
    field, and every event's every field (as floats: the kinds, genes and motor signs are
    small integers), bit for bit."""
    evaluation, rows = fast
    assert ref.events is not None
    return evaluation == dataclasses.replace(ref, events=None) and np.array_equal(
        rows, np.array(ref.events, dtype=np.float64).reshape(-1, 7))


def test_a_recorded_run_of_rows_is_the_run_with_events(figure1: Program) -> None:
    fast = FastEvaluator(load_layout("2"))
    evaluation, rows = fast.run_rows(figure1, 7)
    events = fast.run(figure1, 7, record=True)
    assert len(rows) > 10 and events.events is not None
    assert dataclasses.replace(events, events=None) == evaluation
    assert [tuple(map(float, e)) for e in events.events] == [tuple(r) for r in rows.tolist()]
    assert _same_record((evaluation, rows), events)
    wrong = rows.copy()
    wrong[3, 2] = np.nextafter(wrong[3, 2], np.inf)  # one event's x, one ulp off
    assert not _same_record((evaluation, wrong), events)
    with pytest.raises(RuntimeError, match="raise max_events"):
        fast.run_rows(figure1, 7, max_events=4)


def _check(programs: list[Program], arena: Arena, robot: RobotModel, keys: np.ndarray,
           runs: list[Evaluation] | None = None) -> int:
    """Every program's recorded run and batch result equal to the reference's; the
    reference's runs appended to ``runs`` if given."""
    fast = FastEvaluator(arena, robot)
    batch = fast.raw(np.stack([p.to_array() for p in programs]), keys)[:, 0]
    for i, (program, key) in enumerate(zip(programs, keys)):
        ref = run_program(program, arena, robot, int(key), record=True)
        if runs is not None:
            runs.append(ref)
        assert _same_record(fast.run_rows(program, int(key)), ref), f"program {i} in {arena.name}: recorded run differs"
        x, y, th, clock, dmin, ttl, halted, contacts, branches, executed, draws = batch[i, :11]
        assert (x, y) == (ref.x, ref.y), f"program {i} in {arena.name}: batch pose differs"
        assert math.degrees(th) % 360.0 == ref.heading_deg
        assert dmin == ref.min_distance and clock / 1.0 == ref.time_ticks
        assert (ttl if ttl >= 0 else None) == ref.time_to_light
        assert (bool(halted), int(contacts), int(branches), int(executed), int(draws)) == (
            ref.halted, ref.contacts, ref.branches, ref.instructions, ref.random_draws)
    return len(programs)


def _random_layout(rng: np.random.Generator, i: int) -> Arena:
    start = (float(rng.uniform(100, 299)), float(rng.uniform(100, 299)), float(rng.uniform(0, 360)))
    rects = []
    for _ in range(int(rng.integers(0, 9))):
        size = float(rng.uniform(5.0, 60.0))
        x0, y0 = rng.uniform(0.0, 300.0 - size, size=2)
        rect = (float(x0), float(y0), float(x0 + size), float(y0 + size))
        covers_start = rect[0] <= start[0] <= rect[2] and rect[1] <= start[1] <= rect[3]
        if not covers_start and not (rect[0] <= 0.0 and rect[1] <= 0.0):
            rects.append(rect)
    return Arena(f"random {i}", tuple(rects), start=start)


def _adversarial() -> list[Program]:
    programs = [Program.from_array(np.array([[0] + [c] * 6] * 7)) for c in range(512)]
    programs += [
        asm("gene 0: repeat (1) {\n goto gene_0;\n}"),
        asm("gene 0: forever {\n Null;\n}"),
        asm("gene 0: forever {\n OnFwd(OUT_A);\n OnRev(OUT_A);\n}"),
        asm("gene 0: forever {\n OnFwd(OUT_A);\n OnFwd(OUT_C);\n if (BUMPED) goto gene_1; else goto gene_0;\n}\n"
            "gene 1: forever {\n OnRev(OUT_A);\n Wait(Random(50));\n if (S1 < S3) goto gene_0; else goto gene_1;\n}"),
        asm("gene 0: forever {\n if (S1 < S3) goto gene_0; else goto gene_0;\n}"),
        asm("gene 0: forever {\n OnFwd(OUT_A);\n if (BUMPED && S1 > S3) goto gene_2; else goto gene_0;\n}\n"
            "gene 1: repeat (2) {\n Wait(500);\n}\n"
            "gene 2: forever {\n OnRev(OUT_C);\n Wait(Random(50));\n if (BUMPED && S1 < S3) goto end; else goto gene_0;\n}"),
    ]
    return programs


@pytest.mark.parametrize("layout", ["1", "2", "3"])
def test_random_and_adversarial_programs_in_the_paper_layouts(layout: str) -> None:
    rng = np.random.default_rng(int(layout))
    arena = load_layout(layout)
    programs = [Program.from_array(p) for p in random_population(rng, 250)] + _adversarial()[:: 1 if layout == "1" else 4]
    n = _check(programs, arena, SHORT, draw_keys(rng, len(programs)))
    assert n >= 250


@pytest.mark.parametrize("layout", ["1", "2", "3"])
def test_evolved_programs_with_the_papers_timer(layout: str) -> None:
    rng = np.random.default_rng(10 + int(layout))
    programs = EVOLVED[int(layout) - 1 :: 3] + [Program.from_array(p) for p in random_population(rng, 20)]
    assert _check(programs, load_layout(layout), PAPER, draw_keys(rng, len(programs))) >= 60


def test_random_layouts() -> None:
    rng = np.random.default_rng(99)
    n = 0
    for i in range(60):
        arena = _random_layout(rng, i)
        programs = [Program.from_array(p) for p in random_population(rng, 8)] + EVOLVED[i :: 60][:2]
        n += _check(programs, arena, SHORT, draw_keys(rng, len(programs)))
    assert n >= 500


def test_same_seeded_stream_drives_wait_random_in_both() -> None:
    rng = np.random.default_rng(5)
    prog = asm("gene 0: forever {\n OnFwd(OUT_A);\n Wait(Random(50));\n OnFwd(OUT_C);\n Wait(Random(50));\n OnRev(OUT_A);\n}")
    keys = draw_keys(rng, 40)
    fast = FastEvaluator(load_layout(2), SHORT)
    finals = set()
    for key in keys:
        ref = run_program(prog, load_layout(2), SHORT, int(key))
        got = fast.run(prog, int(key))
        assert got == ref and ref.random_draws > 50
        finals.add((ref.x, ref.y))
    assert len(finals) > 30  # the stream really varies the outcome


def test_cycle_skipping_changes_nothing_but_speed() -> None:
    rng = np.random.default_rng(7)
    pop = np.stack([p.to_array() for p in EVOLVED[:60]] + list(random_population(rng, 60)))
    keys = draw_keys(rng, len(pop))
    fast = FastEvaluator(load_layout(2))
    skipped, full = fast.raw(pop, keys, skip_cycles=True)[:, 0], fast.raw(pop, keys, skip_cycles=False)[:, 0]
    simulated = OUT_FIELDS.index("simulated_events")
    results = [i for i in range(len(OUT_FIELDS)) if OUT_FIELDS[i] not in ("simulated_events", "events", "overflow")]
    assert np.array_equal(skipped[:, results], full[:, results])
    assert skipped[:, simulated].sum() < full[:, simulated].sum() / 2   # and it does skip (3.9x here)


def test_bad_population_is_refused() -> None:
    fast = FastEvaluator(load_layout(1))
    with pytest.raises(ValueError, match="9-bit"):
        fast.raw(np.full((1, 7, 7), 600, dtype=np.int16), np.zeros(1, dtype=np.uint64))
    with pytest.raises(ValueError, match="shape"):
        fast.raw(np.zeros((7, 7), dtype=np.int16), np.zeros(1, dtype=np.uint64))


def test_a_model_feature_the_kernel_lacks_is_refused(monkeypatch) -> None:
    from cga.scoring.fast import evaluator as fe

    monkeypatch.setattr(fe, "MODELLED_ROBOT_FIELDS", fe.MODELLED_ROBOT_FIELDS - {"bumper_reach"})
    with pytest.raises(fe.FastPathUnsupported, match="bumper_reach"):
        FastEvaluator(load_layout(1))


# ---------------------------------------------------------------- tasks (issue 11)
# Noise, several trials per evaluation (generated layouts, start poses, repeats) and
# the wall-following count, held to the reference trial by trial, bit for bit.

#: A noisy robot runs every opcode (no cycle skip), so its many programs run a shorter timer.
NOISY_TIMER = RobotModel(timer_ticks=1500.0)
NOISY = Noise(motor_mismatch=0.1, speed_noise=0.05, light_noise=3.0, opcode_jitter=0.2, start_position=8.0,
              start_heading_deg=10.0)


#: Every this many programs, the reference evaluator also scores from runs of its own
#: (not recorded); for the rest it scores the recorded runs that the checks compared.
SCORED_AGAIN = 10


def _same_scores(fast: Scores, reference: Scores) -> None:
    """Both evaluators' scores equal, bit for bit, and as many of them."""
    assert len(fast) == len(reference) and all(np.array_equal(a, b, equal_nan=True) for a, b in zip(fast, reference))


def _check_trials(programs: list[Program], trials: Trials, keys: np.ndarray) -> int:
    """Every trial of every program: recorded runs equal, and the batch (cycle skipping
    on) equal to the reference in every result; the scores of both evaluators equal."""
    fast = FastEvaluator(trials)
    pop = np.stack([p.to_array() for p in programs])
    batch = fast.raw(pop, keys)
    runs = []
    for i, (program, key) in enumerate(zip(programs, keys)):
        refs = run_trials(program, trials, int(key), record=True)
        runs.append(refs)
        for t, ref in enumerate(refs):
            assert _same_record(fast.run_rows(program, int(key), trial=t), ref), f"program {i}, trial {t}: recorded run differs"
            x, y, th, clock, dmin, ttl, halted, contacts, branches, executed, draws = batch[i, t, :11]
            assert (x, y, dmin, clock) == (ref.x, ref.y, ref.min_distance, ref.time_ticks), (i, t)
            assert (ttl if ttl >= 0 else None) == ref.time_to_light
            assert (bool(halted), int(contacts), int(branches), int(executed), int(draws)) == (
                ref.halted, ref.contacts, ref.branches, ref.instructions, ref.random_draws), (i, t)
            assert int(batch[i, t, OUT_FIELDS.index("band_samples")]) == ref.band_samples, (i, t)
            assert int(batch[i, t, OUT_FIELDS.index("band_cover")]) == ref.band_cover, (i, t)
    _same_scores(fast(pop, keys), ReferenceEvaluator(trials).score(runs))
    _same_scores(fast(pop[::SCORED_AGAIN], keys[::SCORED_AGAIN]), ReferenceEvaluator(trials)(pop[::SCORED_AGAIN], keys[::SCORED_AGAIN]))
    return len(programs) * trials.count


def test_a_noisy_robot_in_the_paper_layouts() -> None:
    rng = np.random.default_rng(111)
    n = 0
    for layout in ("1", "2", "3"):
        programs = ([Program.from_array(p) for p in random_population(rng, 250)] + EVOLVED[int(layout) - 1 :: 9]
                    + _adversarial()[:: 1 if layout == "1" else 4])
        n += _check_trials(programs, Trials((load_layout(layout),), NOISY_TIMER, NOISY), draw_keys(rng, len(programs)))
    assert n >= 1400   # as many programs as the noise-free tests above run


@pytest.mark.parametrize("field", [f.name for f in dataclasses.fields(Noise)])
def test_each_kind_of_noise_alone(field: str) -> None:
    rng = np.random.default_rng(len(field))
    noise = Noise(**{field: getattr(NOISY, field)})
    programs = [Program.from_array(p) for p in random_population(rng, 60)] + EVOLVED[:: 15]
    keys = draw_keys(rng, len(programs))
    assert _check_trials(programs, Trials((load_layout(2),), SHORT, noise), keys) >= 60
    # the noise changes what happens, and the key's stream decides how
    fast = FastEvaluator(Trials((load_layout(2),), SHORT, noise))
    quiet = FastEvaluator(load_layout(2), SHORT)
    pop = np.stack([p.to_array() for p in programs])
    assert not np.array_equal(fast.raw(pop, keys)[:, 0, :6], quiet.raw(pop, keys)[:, 0, :6])


def test_several_trials_in_generated_layouts_with_several_starts_and_repeats() -> None:
    rng = np.random.default_rng(7)
    task = Task("t", generator=LayoutGenerator(seed=3, count=3, test_count=1),
                starts=((285.0, 285.0, 225.0), (285.0, 150.0, 180.0)), repeats=2, timer_ticks=2500,
                noise=Noise(light_noise=2.0, start_position=3.0))
    trials = task.trials()
    assert trials.count == 12
    programs = [Program.from_array(p) for p in random_population(rng, 60)] + EVOLVED[:: 12]
    assert _check_trials(programs, trials, draw_keys(rng, len(programs))) >= 600


def test_wall_following_counts_the_same_samples_as_the_reference() -> None:
    rng = np.random.default_rng(8)
    programs = [Program.from_array(p) for p in random_population(rng, 250)] + EVOLVED[:: 6] + _adversarial()[::8]
    keys = draw_keys(rng, len(programs))
    for robot, every in ((SHORT, 1), (PAPER, 5)):
        trials = Trials((load_layout(2),), robot, fitness="wall-following")
        assert _check_trials(programs[::every], trials, keys[::every]) >= 60
    # the same runs scored by the stretches they moved in (issue 19): both evaluators alike
    pop = np.stack([p.to_array() for p in programs])
    coverage = Trials((load_layout(2),), PAPER, fitness="wall-coverage")
    _same_scores(FastEvaluator(coverage)(pop[::5], keys[::5]), ReferenceEvaluator(coverage)(pop[::5], keys[::5]))
    # cycle skipping still skips where a cycle's period is whole samples, and only there;
    # a skipped cycle adds no stretch
    fast = FastEvaluator(Trials((load_layout(2),), PAPER, fitness="wall-following"))
    skipped, full = fast.raw(pop, keys)[:, 0], fast.raw(pop, keys, skip_cycles=False)[:, 0]
    assert np.array_equal(skipped[:, :11], full[:, :11])
    assert np.array_equal(skipped[:, 15], full[:, 15]) and skipped[:, 15].max() > 0
    cover = OUT_FIELDS.index("band_cover")
    assert np.array_equal(skipped[:, cover], full[:, cover])
    stretches = np.bitwise_count(skipped[:, cover].astype(np.int64))
    assert stretches.max() >= 10 and len(set(stretches.tolist())) >= 5


def test_one_trial_of_a_task_is_the_papers_evaluation_bit_for_bit() -> None:
    rng = np.random.default_rng(9)
    pop = random_population(rng, 200)
    keys = draw_keys(rng, len(pop))
    task = load_task("paper-2")
    for a, b in zip(FastEvaluator(task.trials(PAPER))(pop, keys), FastEvaluator(load_layout(2))(pop, keys)):
        assert np.array_equal(a, b, equal_nan=True)


# ---------------------------------------------------------------- reactive controllers (issue 12)
# The segment machine of cga.controllers: open loop (the single-loop CGA), a segment
# per sensor state, and the tabulated reactive policy, each held to
# cga.controllers.reactive_executor.run_reactive, event for event and in the batch.


def _random_networks(rng: np.random.Generator, n: int) -> np.ndarray:
    """``n`` random packed recurrent networks: up to 4 hidden nodes, every activation and
    aggregation, self-loops and cycles, an output sometimes never evaluated, some weights 0."""
    nets = np.empty((n, NETWORK_SIZE))
    for i in range(n):
        nodes = 5 + int(rng.integers(0, 5))
        targets = [int(t) for t in rng.permutation(np.arange(3, nodes))]
        evals = []
        for target in targets[: int(rng.integers(1, len(targets) + 1))]:
            links = [(int(rng.integers(0, nodes)), float(rng.choice([0.0, 1.0, rng.normal(0.0, 3.0)])))
                     for _ in range(int(rng.integers(0, 5)))]
            evals.append((target, str(rng.choice(ACTIVATIONS, p=[0.4, 0.15, 0.15, 0.15, 0.15])), str(rng.choice(AGGREGATIONS)),
                          float(rng.normal(0.0, 1.0)), float(rng.choice([1.0, rng.normal(1.0, 0.5)])), links))
        nets[i] = pack(evals, nodes)
    return nets


def _random_reactive(rng: np.random.Generator, sensing: Sensing, n: int, longest: int,
                     most_ticks: int = 60) -> tuple[np.ndarray, np.ndarray, np.ndarray | None]:
    """``n`` random controllers: ``actions`` ``(n, states, longest, 3)``, ``lengths``, and for
    recurrent networks their packed vectors (each deciding every 1..``most_ticks`` ticks);
    a tenth of them hold actions of one tick, and some segments stand still."""
    if sensing is Sensing.RECURRENT:
        periods = rng.integers(1, most_ticks + 1, size=n)
        periods[: n // 10] = 1
        arrays = [recurrent_arrays(1, int(p)) for p in periods]
        return (np.concatenate([a for a, _ in arrays]), np.concatenate([b for _, b in arrays]),
                _random_networks(rng, n))
    states = STATES[sensing]
    actions = np.zeros((n, states, longest, 3), dtype=np.int16)
    actions[..., :2] = rng.integers(-1, 2, size=(n, states, longest, 2))
    actions[..., 2] = rng.integers(1, most_ticks + 1, size=(n, states, longest))
    actions[: n // 10, ..., 2] = 1
    actions[n // 10: n // 5, ..., :2] = 0
    lengths = rng.integers(1, longest + 1, size=(n, states)).astype(np.int16)
    return actions, lengths, None


def _check_reactive(sensing: Sensing, actions: np.ndarray, lengths: np.ndarray, nets: np.ndarray | None,
                    trials: Trials, keys: np.ndarray) -> int:
    """Every trial of every controller: the recorded runs equal, every batch result
    equal, and both evaluators' scores equal."""
    fast = ReactiveEvaluator(trials, sensing)
    batch = fast.raw(actions, lengths, keys, nets)
    runs = []
    for i in range(len(actions)):
        controller = ReactiveController(sensing, actions[i], lengths[i], None if nets is None else nets[i])
        runs.append(run_trials(controller, trials, int(keys[i]), record=True))
        for t, ref in enumerate(runs[-1]):
            assert _same_record(fast.run_rows(controller, int(keys[i]), trial=t), ref), (i, t)
            x, y, th, clock, dmin, ttl, halted, contacts, branches, executed, draws = batch[i, t, :11]
            assert (x, y, dmin, clock) == (ref.x, ref.y, ref.min_distance, ref.time_ticks), (i, t)
            assert math.degrees(th) % 360.0 == ref.heading_deg
            assert (ttl if ttl >= 0 else None) == ref.time_to_light
            assert (bool(halted), int(contacts), int(branches), int(executed), int(draws)) == (
                ref.halted, ref.contacts, ref.branches, ref.instructions, ref.random_draws), (i, t)
            assert int(batch[i, t, OUT_FIELDS.index("band_samples")]) == ref.band_samples, (i, t)
            assert int(batch[i, t, OUT_FIELDS.index("band_cover")]) == ref.band_cover, (i, t)
    reference = ReactiveReferenceEvaluator(trials, sensing)
    _same_scores(fast(actions, lengths, keys, nets), reference.score(runs))
    some = slice(None, None, SCORED_AGAIN)
    sub = None if nets is None else nets[some]
    _same_scores(fast(actions[some], lengths[some], keys[some], sub),
                 reference(actions[some], lengths[some], keys[some], sub))
    return len(actions) * trials.count


#: (sensing, longest segment): the single-loop CGA's 16 genes, 4 genes a state, a policy table.
#: And a recurrent network (issue 24), whose state is the action its step picks.
REACTIVE_KINDS = [(Sensing.NONE, 16), (Sensing.BRIGHTER, 4), (Sensing.READING, 1), (Sensing.RECURRENT, 1)]


@pytest.mark.parametrize(("sensing", "longest"), REACTIVE_KINDS)
def test_reactive_controllers_in_the_paper_layouts(sensing: Sensing, longest: int) -> None:
    rng = np.random.default_rng(120 + int(sensing))
    n = 0
    for layout in ("1", "2", "3"):
        actions, lengths, nets = _random_reactive(rng, sensing, 300, longest)
        n += _check_reactive(sensing, actions, lengths, nets, Trials((load_layout(layout),), SHORT),
                             draw_keys(rng, len(actions)))
        actions, lengths, nets = _random_reactive(rng, sensing, 20, longest, most_ticks=200)
        n += _check_reactive(sensing, actions, lengths, nets, Trials((load_layout(layout),), PAPER),
                             draw_keys(rng, len(actions)))
    assert n == 960


@pytest.mark.parametrize(("sensing", "longest"), REACTIVE_KINDS)
def test_reactive_controllers_on_a_noisy_robot_in_several_trials(sensing: Sensing, longest: int) -> None:
    rng = np.random.default_rng(130 + int(sensing))
    task = Task("t", generator=LayoutGenerator(seed=4, count=2, test_count=1),
                starts=((285.0, 285.0, 225.0), (285.0, 150.0, 180.0)), timer_ticks=1500, noise=NOISY)
    actions, lengths, nets = _random_reactive(rng, sensing, 150, longest)
    assert _check_reactive(sensing, actions, lengths, nets, task.trials(), draw_keys(rng, len(actions))) == 600
    walls = Trials((load_layout(2),), SHORT, fitness="wall-following")
    actions, lengths, nets = _random_reactive(rng, sensing, 150, longest)
    assert _check_reactive(sensing, actions, lengths, nets, walls, draw_keys(rng, len(actions))) == 150


def test_the_reactive_kernel_reads_the_sensors_it_is_told_to() -> None:
    # The same actions: open loop never branches; a policy that turns toward the
    # brighter side reaches the light of configuration 2 from its start, which an
    # open-loop forward drive does not (the wall is in between).
    arena = load_layout(2)
    forward = np.array([[[1, 1, 10]]], dtype=np.int16)
    open_loop = ReactiveEvaluator(arena, Sensing.NONE).run(ReactiveController(Sensing.NONE, forward, [1]))
    assert open_loop.branches == 0
    readings = np.arange(STATES[Sensing.READING])
    s1, s3, bumped = readings // 2 // 101, readings // 2 % 101, readings % 2
    table = np.where(bumped == 1, 3 * 0 + 1, np.where(s1 < s3, 3 * 2 + 0, np.where(s1 > s3, 3 * 0 + 2, 8)))
    policy = ReactiveController.policy(table, 10)
    steered = ReactiveEvaluator(arena, Sensing.READING).run(policy, record=True)
    assert steered == run_reactive(policy, arena, record=True)
    assert steered.branches > 0 and steered.min_distance < open_loop.min_distance


# ------------------------------------------------------------------ issue 19: the plain light test
PLAIN = RobotModel(timer_ticks=2500.0, light_test="plain")


def test_the_plain_light_test_in_the_paper_and_random_layouts() -> None:
    """``light_test = "plain"``: S1<S3 only compares (2 opcodes), in the kernel as in the
    reference, on 1,000 random, evolved and adversarial programs."""
    rng = np.random.default_rng(19)
    n = 0
    for layout in ("1", "2", "3"):
        programs = ([Program.from_array(p) for p in random_population(rng, 200)] + EVOLVED[int(layout) - 1 :: 6]
                    + _adversarial()[:: 1 if layout == "1" else 8])
        n += _check(programs, load_layout(layout), PLAIN, draw_keys(rng, len(programs)))
    for i in range(20):
        programs = [Program.from_array(p) for p in random_population(rng, 5)]
        n += _check(programs, _random_layout(rng, i), PLAIN, draw_keys(rng, len(programs)))
    assert n >= 1000


def test_the_plain_light_test_on_a_noisy_robot_from_several_starts() -> None:
    rng = np.random.default_rng(191)
    task = dataclasses.replace(load_task("paper-2-starts-plain"), timer_ticks=1500, noise=NOISY)
    trials = task.trials()
    assert trials.robot.light_test == "plain" and trials.count == 4
    programs = [Program.from_array(p) for p in random_population(rng, 150)] + EVOLVED[:: 10]
    assert _check_trials(programs, trials, draw_keys(rng, len(programs))) >= 600


def test_the_plain_light_test_changes_what_light_programs_do() -> None:
    """The setting reaches the kernel: a program that loops on S1<S3 no longer moves (the
    paper's instruction turns and drives; the plain one leaves the motors off)."""
    seek = asm("gene 0: forever {\n if (S1 < S3) goto gene_0; else goto gene_0;\n}")
    pop = seek.to_array()[None]
    keys = np.zeros(1, dtype=np.uint64)
    paper = FastEvaluator(load_layout(1), PAPER).raw(pop, keys)[0, 0]
    plain = FastEvaluator(load_layout(1), dataclasses.replace(PAPER, light_test="plain")).raw(pop, keys)[0, 0]
    assert (paper[0], paper[1]) != (285.0, 285.0)
    assert (plain[0], plain[1], plain[2]) == (285.0, 285.0, math.radians(225.0))


# ------------------------------------------------------------------ issue 19: walls as segments
def _walled_layout(rng: np.random.Generator, i: int) -> Arena:
    """A random layout of turned walls (2 to 8, 1 to 25 units thick), with a few boxes in
    every other one, none covering the start or the light."""
    boxes = _random_layout(rng, i)
    rects = boxes.rects[:2] if i % 2 else ()
    segments: list[tuple[float, float, float, float, float]] = []
    while len(segments) < int(rng.integers(2, 9)):
        x0, y0, x1, y1 = (float(v) for v in rng.uniform(0.0, 300.0, size=4))
        wall = (x0, y0, x1, y1, float(rng.uniform(1.0, 25.0)))
        try:
            Arena("one wall", (), start=boxes.start, segments=(wall,))
        except ValueError:
            continue
        segments.append(wall)
    return Arena(f"walls {i}", rects, start=boxes.start, segments=tuple(segments))


def _wall_contacts(arenas: list[Arena], runs: list[Evaluation]) -> int:
    """Contacts that stopped the robot on a wall (not a box or the arena's edge)."""
    from cga.world.motion import heading_trig, is_blocked

    n = 0
    for arena, run in zip(arenas, runs):
        for e in run.events or ():
            if e.kind == EventKind.CONTACT:
                c, s = heading_trig(e.th)
                for sign in (1.0, -1.0):  # a step ahead or behind (it may have reversed)
                    px, py = e.x + sign * 0.01 * c, e.y + sign * 0.01 * s
                    if is_blocked(px, py, 1e9, 1e9, (), arena.slabs) and 0 < px < 300 and 0 < py < 300:
                        n += 1
                        break
    return n


def test_walls_as_segments_in_random_layouts() -> None:
    """Programs among turned walls: every event equal, bit for bit, on 560 programs in 70
    layouts, and the walls are met (hundreds of contacts on them)."""
    rng = np.random.default_rng(1919)
    n = 0
    arenas: list[Arena] = []
    runs: list[Evaluation] = []
    for i in range(70):
        arena = _walled_layout(rng, i)
        programs = [Program.from_array(p) for p in random_population(rng, 7)] + EVOLVED[i :: 70][:1]
        keys = draw_keys(rng, len(programs))
        n += _check(programs, arena, SHORT, keys, runs)
        arenas += [arena] * len(programs)
    assert n >= 560
    assert _wall_contacts(arenas, runs) >= 200


def test_the_mazes_for_programs_and_reactive_controllers_also_on_a_noisy_robot() -> None:
    rng = np.random.default_rng(1920)
    n = 0
    for name in ("hard-maze", "medium-maze"):
        maze = load_layout(name)
        programs = [Program.from_array(p) for p in random_population(rng, 150)] + EVOLVED[:: 20]
        n += _check(programs, maze, SHORT, draw_keys(rng, len(programs)))
        noisy = Trials((maze, dataclasses.replace(maze, start=(150.0, 120.0, 45.0))), NOISY_TIMER, NOISY)
        n += _check_trials(programs[::2], noisy, draw_keys(rng, len(programs[::2])))
        for sensing, longest in REACTIVE_KINDS:
            actions, lengths, nets = _random_reactive(rng, sensing, 60, longest)
            n += _check_reactive(sensing, actions, lengths, nets, noisy, draw_keys(rng, len(actions)))
    assert n >= 1300


# ---------------------------------------------------------------- issue 19: a goal, a light that changes, a hold
# Each trial's scene (cga.world.scene): a goal apart from the light, the light in each
# corner, the light going out early, late or from the start, holds shorter and longer
# than the light; the kernel held to the reference event for event, with cycle skipping.
SCENES = (Scene(goal=(100.0, 200.0)), Scene(light=(300.0, 0.0), light_out_ticks=900),
          Scene(light=(0.0, 300.0), hold_ticks=700), Scene(goal=(250.0, 40.0), light=(300.0, 300.0),
                                                           light_out_ticks=0, hold_ticks=1200),
          Scene(goal=(20.0, 50.0), light_out_ticks=1500, hold_ticks=300))


def _scened(layout: str, robot: RobotModel, noise: Noise | None = None) -> Trials:
    return Trials(tuple(dataclasses.replace(load_layout(layout), scene=scene) for scene in SCENES), robot,
                  noise or Noise())


def test_goals_changing_lights_and_holds_in_the_kernel_as_in_the_reference() -> None:
    rng = np.random.default_rng(1919)
    n = 0
    for layout in ("1", "2", "3"):
        programs = ([Program.from_array(p) for p in random_population(rng, 60)] + EVOLVED[int(layout) - 1 :: 12]
                    + _adversarial()[:: 16])
        n += _check_trials(programs, _scened(layout, SHORT), draw_keys(rng, len(programs)))
    # the paper's timer: cycles are skipped once the scene is still (after the hold and the light-out)
    n += _check_trials(EVOLVED[:: 8], _scened("2", PAPER), draw_keys(rng, len(EVOLVED[:: 8])))
    n += _check_trials([Program.from_array(p) for p in random_population(rng, 40)],
                       _scened("2", NOISY_TIMER, NOISY), draw_keys(rng, 40))
    assert n >= 1500


def test_each_scene_setting_changes_what_programs_do() -> None:
    """Every setting reaches the kernel: the goal the distances, a corner, a light-out or
    shadows the readings, a hold the motion (against the paper's scene, same programs, same keys)."""
    rng = np.random.default_rng(1920)
    pop = random_population(rng, 300)
    keys = draw_keys(rng, len(pop))
    paper = FastEvaluator(Trials((load_layout(1),), SHORT)).raw(pop, keys)[:, 0]
    for scene in (Scene(goal=(100.0, 200.0)), Scene(light=(300.0, 0.0)), Scene(light_out_ticks=300),
                  Scene(hold_ticks=300), Scene(shadows=True)):
        other = FastEvaluator(Trials((dataclasses.replace(load_layout(1), scene=scene),), SHORT)).raw(pop, keys)[:, 0]
        assert not np.array_equal(paper[:, :6], other[:, :6]), scene


@pytest.mark.parametrize(("sensing", "longest"), REACTIVE_KINDS)
def test_reactive_controllers_with_goals_changing_lights_and_holds(sensing: Sensing, longest: int) -> None:
    rng = np.random.default_rng(1930 + int(sensing))
    actions, lengths, nets = _random_reactive(rng, sensing, 40, longest)
    assert _check_reactive(sensing, actions, lengths, nets, _scened("2", SHORT), draw_keys(rng, 40)) == 200
    actions, lengths, nets = _random_reactive(rng, sensing, 30, longest)
    assert _check_reactive(sensing, actions, lengths, nets, _scened("3", NOISY_TIMER, NOISY), draw_keys(rng, 30)) == 150


def test_the_cue_tmaze_in_the_kernel_as_in_the_reference_also_on_a_noisy_robot() -> None:
    rng = np.random.default_rng(1940)
    task = load_task("cue-tmaze")
    programs = [Program.from_array(p) for p in random_population(rng, 150)] + EVOLVED[:: 10] + _adversarial()[:: 16]
    n = _check_trials(programs, task.trials(), draw_keys(rng, len(programs)))
    noisy = dataclasses.replace(task, noise=NOISY).trials()
    n += _check_trials(programs[:: 2], noisy, draw_keys(rng, len(programs[:: 2])))
    for sensing, longest in REACTIVE_KINDS:
        actions, lengths, nets = _random_reactive(rng, sensing, 30, longest)
        n += _check_reactive(sensing, actions, lengths, nets, noisy, draw_keys(rng, 30))
    assert n >= 700


# ---------------------------------------------------------------- issue 19: shadows
def _shadowed(arenas: list[Arena], robot: RobotModel, noise: Noise | None = None) -> Trials:
    """The arenas with shadows on, the light in each corner in turn."""
    corners = ((0.0, 0.0), (300.0, 0.0), (0.0, 300.0), (300.0, 300.0))
    return Trials(tuple(dataclasses.replace(a, scene=Scene(light=corners[i % 4], shadows=True))
                        for i, a in enumerate(arenas)), robot, noise or Noise())


def test_shadows_in_the_kernel_as_in_the_reference() -> None:
    """Boxes and walls hide the light (cga.world.light.in_shadow): machine code and every kind
    of reactive controller among the paper's boxes, the trap's, random turned walls and the
    hard maze, the light in each corner, event for event, noise-free and noisy, cycle
    skipping on; with the paper's timer too, where robots pinned in a shadow are skipped."""
    rng = np.random.default_rng(1950)
    arenas = [load_layout(k) for k in ("1", "2", "3", "trap")] + [_walled_layout(rng, i) for i in range(4)]
    arenas.append(load_layout("hard-maze"))
    programs = [Program.from_array(p) for p in random_population(rng, 60)] + EVOLVED[:: 12] + _adversarial()[:: 32]
    n = _check_trials(programs, _shadowed(arenas, SHORT), draw_keys(rng, len(programs)))
    n += _check_trials(EVOLVED[:: 15], _shadowed(arenas[:4], PAPER), draw_keys(rng, len(EVOLVED[:: 15])))
    n += _check_trials(programs[:: 4], _shadowed(arenas[:4], NOISY_TIMER, NOISY), draw_keys(rng, len(programs[:: 4])))
    for sensing, longest in REACTIVE_KINDS:
        actions, lengths, nets = _random_reactive(rng, sensing, 12, longest)
        n += _check_reactive(sensing, actions, lengths, nets, _shadowed(arenas, SHORT), draw_keys(rng, 12))
    assert n >= 150


# ---------------------------------------------------------------- a policy read at each decision (issue 24)
def _policy_weights(rng: np.random.Generator, n: int) -> np.ndarray:
    """CMA-ES's weights ``(n, 26)``: most N(0, 1) to N(0, 5), a tenth beyond the guard's bound
    (so run from their tables), and a tenth with an output's bias on a threshold (so the
    kernel cannot decide them at the state where the other weights give that output nothing)."""
    w = rng.normal(size=(n, weight_count(4))) * rng.choice([1.0, 2.0, 5.0], size=(n, 1))
    w[: n // 10, 4 * 4:4 * 4 + 8] *= 1e5                      # output weights far beyond WEIGHT_BOUND
    on = slice(n // 10, n // 5)
    w[on, 4 * 4:4 * 4 + 4] = 0.0                              # the left output reads no hidden unit
    w[on, 6 * 4] = math.atanh(THRESHOLD)                      # and its bias is at the threshold
    return w


def _check_policies(trials: Trials, read: tuple[np.ndarray, np.ndarray, int], actions: np.ndarray,
                    lengths: np.ndarray, keys: np.ndarray) -> tuple[int, int]:
    """The networks ``read`` at each decision (packed, usable, period) give their tables'
    (``actions``, ``lengths``) result vectors, bit for bit; how many controllers the kernel
    could not decide (an output on the guard), and the controller-trials run."""
    fast = ReactiveEvaluator(trials, Sensing.READING)
    nets, usable, period = read
    handed: list[int] = []

    def tables(rows: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        handed.extend(rows.tolist())
        return actions[rows], lengths[rows]

    got = fast.raw_policies(nets, usable, period, keys, tables)
    want = fast.raw(actions, lengths, keys)
    assert np.array_equal(got, want), np.argwhere((got != want).any(axis=-1))[:5]
    assert set(handed) >= set(np.flatnonzero(~usable).tolist())
    _same_scores(fast.policy_scores(nets, usable, period, keys, tables), fast(actions, lengths, keys))
    return len(set(handed) & set(np.flatnonzero(usable).tolist())), len(nets) * trials.count


def _policy_cases() -> list[Trials]:
    """The paper's layouts and timer, a noisy robot in several trials, the hard maze's walls,
    the cue T-maze's hold and dark."""
    cases = [Trials((load_layout(layout),), PAPER) for layout in ("1", "2", "3")]
    return cases + [Task("t", generator=LayoutGenerator(seed=4, count=2, test_count=1),
                         starts=((285.0, 285.0, 225.0), (285.0, 150.0, 180.0)), timer_ticks=1500, noise=NOISY).trials(),
                    load_task("hard-maze").trials(), load_task("cue-tmaze").trials()]


def test_a_policy_read_at_each_decision_gives_its_tables_results() -> None:
    """The compiled evaluator reads a CMA-ES network at each state's first visit instead of
    tabulating it; its results equal the table's on 3,000 controller-trials (the paper's
    layouts and timer, a noisy robot in several trials, the hard maze's walls, the cue
    T-maze's hold and dark), with the networks beyond the guard's bound and those with an
    output on a threshold run from their tables."""
    rng = np.random.default_rng(240)
    handed = total = 0
    cfg = CMAESConfig()
    for trials in _policy_cases():
        weights = _policy_weights(rng, 300)
        h, t = _check_policies(trials, cma_policies(cfg, weights), *cma_decode(cfg, weights),
                               draw_keys(rng, len(weights)))
        handed, total = handed + h, total + t
    assert total == 3000 and 0 < handed < 300, handed   # some undecided in the kernel, redone from the table


def _forward_networks(rng: np.random.Generator, n: int) -> np.ndarray:
    """``n`` random packed feed-forward networks as NEAT's (:func:`cga.methods.neat_method.pack_network`):
    up to 5 hidden nodes evaluated in order, then the outputs (one sometimes not), every
    link from an input or a node evaluated before; NEAT's activations and its table's
    aggregations; a tenth with weights far beyond the guard's bound, and a tenth whose left
    output reads nothing and has its bias on a threshold."""
    nets = np.empty((n, NETWORK_SIZE))
    for i in range(n):
        hidden = int(rng.integers(0, 6))
        order = list(range(5, 5 + hidden)) + [int(o) for o in rng.permutation([3, 4])][: int(rng.integers(1, 3))]
        scale = 1e6 if i < n // 10 else float(rng.choice([1.0, 3.0, 10.0]))
        evals, ready = [], [0, 1, 2]
        for target in order:
            links = [(int(rng.choice(ready)), float(rng.normal(0.0, scale))) for _ in range(int(rng.integers(0, 5)))]
            evals.append((target, str(rng.choice(["tanh", "sigmoid", "relu", "identity"], p=[0.55, 0.15, 0.15, 0.15])),
                          str(rng.choice(list(FORWARD_AGGREGATIONS.values()))), float(rng.normal(0.0, 1.0)), 1.0,
                          links))
            ready.append(target)
        if n // 10 <= i < n // 5:
            evals = [e for e in evals if e[0] != 3] + [(3, "tanh", "plain-sum", math.atanh(THRESHOLD) / 2.5, 1.0, [])]
        nets[i] = pack(evals, 5 + hidden)
    return nets


def _neat_tables(nets: np.ndarray) -> np.ndarray:
    """The policy tables of packed feed-forward networks (the form NEAT keeps its best in)."""
    return np.array([tabulate_network(net) for net in nets], dtype=np.int8)


def test_a_neat_network_read_at_each_decision_gives_its_tables_results() -> None:
    """The compiled evaluator reads a feed-forward NEAT network at each state's first visit
    instead of tabulating it (issue 24); on 2,000 controller-trials of every kind of trial
    its results equal the table's (:func:`cga.methods.neat_method.tabulate_network`), bit for
    bit, with the networks beyond the error bound's reach and those with an output on a
    threshold run from their tables."""
    rng = np.random.default_rng(241)
    settings = NEATConfig()
    handed = total = unread = 0
    for trials in _policy_cases():
        nets = _forward_networks(rng, 200)
        read = neat_policies(settings, nets)
        assert read is not None and neat_policies(settings, _neat_tables(nets)) is None
        unread += int((~read[1]).sum())
        h, t = _check_policies(trials, read, *neat_decode(settings, nets), draw_keys(rng, len(nets)))
        handed, total = handed + h, total + t
    assert total == 2000 and 0 < handed < 6 * 200 and 6 * 10 <= unread < 6 * 200, (handed, unread)

