"""Unseen layouts: seeded, solvable, five 1-foot obstacles between the start and the light (§III.A)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

from cga.world.arena import ARENA_SIZE, LIGHT, OBSTACLE_SIZE, START, Arena, load_layout
from cga.world.generator import (
    FAR,
    NEAR,
    OBSTACLES,
    SPREAD,
    LayoutGenerator,
    blocks_line,
    generate_layout,
    placement,
    rejection,
)
from cga.world.reachability import disc_clear, solvable

#: How far rounding a centre to 1/8 unit can move it, units, and the line of sight's length.
ROUNDED = 0.5 * math.sqrt(2.0) / 8.0 + 1e-9
SIGHT = math.hypot(START[0] - LIGHT[0], START[1] - LIGHT[1])

seeds = st.integers(0, 2**64 - 1)
indices = st.integers(0, 10**6)
splits = st.sampled_from(["train", "test"])


@settings(max_examples=150, deadline=None)
@given(seeds, splits, indices)
def test_every_generated_layout_is_five_one_foot_obstacles_between_start_and_light(
        seed: int, split: str, index: int) -> None:
    layout = LayoutGenerator(seed=seed).layout(split, index)
    arena = Arena.from_layout(layout)  # its own checks: inside, start and light uncovered
    assert len(arena.rects) == OBSTACLES == 5
    for x0, y0, x1, y1 in arena.rects:
        assert x1 - x0 == OBSTACLE_SIZE == y1 - y0
        assert 0.0 <= x0 and 0.0 <= y0 and x1 <= ARENA_SIZE and y1 <= ARENA_SIZE
        assert not (x0 <= START[0] <= x1 and y0 <= START[1] <= y1)
    for o in layout.obstacles:
        # recovered from the centre, which the generator rounds to 1/8 unit: off by at most
        # half a grain's diagonal (seed 13368: |d| = 165.021; seed 2317: t = 0.2 - 1 ulp)
        t, d = placement(o.center)
        assert NEAR - ROUNDED / SIGHT <= t <= FAR + ROUNDED / SIGHT and abs(d) <= SPREAD + ROUNDED
    assert disc_clear(arena.rects, LIGHT, 20.0)
    assert any(blocks_line(r, START[:2], LIGHT) for r in arena.rects)
    assert solvable(arena.rects, START[:2], LIGHT, 20.0)


@settings(max_examples=30, deadline=None)
@given(seeds, st.floats(20.0, 60.0))
def test_a_larger_success_radius_keeps_its_whole_disc_clear(seed: int, radius: float) -> None:
    layout = LayoutGenerator(seed=seed).layout("train", 0, radius=radius)
    rects = Arena.from_layout(layout).rects
    assert disc_clear(rects, LIGHT, radius)


@settings(max_examples=30, deadline=None)
@given(seeds, splits, indices)
def test_a_seed_gives_the_same_layout_every_time(seed: int, split: str, index: int) -> None:
    g = LayoutGenerator(seed=seed)
    assert g.layout(split, index) == g.layout(split, index) == LayoutGenerator(seed=seed, count=7).layout(split, index)
    assert g.layout(split, index) != g.layout(split, index + 1)
    assert g.layout(split, index).obstacles != LayoutGenerator(seed=seed + 1).layout(split, index).obstacles


@settings(max_examples=10, deadline=None)
@given(seeds)
def test_training_and_test_sets_are_disjoint(seed: int) -> None:
    g = LayoutGenerator(seed=seed, count=20, test_count=40)
    train = {layout.obstacles for layout in g.training()}
    test = {layout.obstacles for layout in g.test()}
    assert len(train) == 20 and len(test) == 40
    assert not train & test
    keys = {g.spawn_key("train", i) for i in range(20)} | {g.spawn_key("test", i) for i in range(40)}
    assert len(keys) == 60


def test_a_set_is_a_prefix_of_a_larger_one_and_the_default_test_set_is_200() -> None:
    small, large = LayoutGenerator(seed=5, count=2), LayoutGenerator(seed=5, count=4, test_count=3)
    assert large.training()[:2] == small.training()
    assert len(LayoutGenerator().test()) == 200
    assert [layout.name for layout in large.test()] == ["generated-test-0", "generated-test-1", "generated-test-2"]


@pytest.mark.parametrize("n", ["1", "2", "3"])
def test_the_papers_layouts_fit_the_generators_meaning_of_between(n: str) -> None:
    arena = load_layout(n)
    for x0, y0, x1, y1 in arena.rects:
        t, d = placement(((x0 + x1) / 2, (y0 + y1) / 2))
        assert NEAR <= t <= FAR and abs(d) <= SPREAD
    assert any(blocks_line(r, START[:2], LIGHT) for r in arena.rects)


def test_placement_and_blocks_line_measure_what_they_say() -> None:
    assert placement((150.0, 150.0)) == pytest.approx((135 / 285, 0.0))
    t, d = placement((100.0, 200.0))  # right of the line of sight, seen from the start
    assert t == pytest.approx(1 - 300 / 570) and d == pytest.approx(-100 / math.sqrt(2))
    assert blocks_line((140.0, 140.0, 160.0, 160.0), (285.0, 285.0), (0.0, 0.0))
    assert not blocks_line((200.0, 10.0, 230.0, 40.0), (285.0, 285.0), (0.0, 0.0))
    assert blocks_line((0.0, 0.0, 10.0, 10.0), (5.0, 50.0), (5.0, -5.0))  # a vertical segment
    assert not blocks_line((0.0, 0.0, 10.0, 10.0), (11.0, 50.0), (11.0, -5.0))


def test_other_starts_are_kept_clear_and_reachable() -> None:
    starts = (START, (285.0, 15.0, 180.0), (15.0, 285.0, 270.0))
    for i in range(20):
        layout = generate_layout(np.random.SeedSequence(9, spawn_key=(0, i)), "x", starts)
        rects = Arena.from_layout(layout).rects
        for sx, sy, _ in starts:
            assert not any(x0 <= sx <= x1 and y0 <= sy <= y1 for x0, y0, x1, y1 in rects)
            assert solvable(rects, (sx, sy), LIGHT, 20.0)


@pytest.mark.parametrize("field, value, words", [
    ("count", 0, "count"), ("test_count", -1, "test_count"), ("seed", -1, "seed"),
])
def test_bad_generator_settings_are_refused(field: str, value: int, words: str) -> None:
    with pytest.raises(ValueError, match=words):
        LayoutGenerator(**{field: value})


def _box(cx: float, cy: float) -> tuple[float, float, float, float]:
    return (cx - 18.75, cy - 18.75, cx + 18.75, cy + 18.75)


@pytest.mark.parametrize("rects, reason", [
    ([_box(150.0, 150.0), _box(290.0, 100.0)], "outside"),
    ([_box(150.0, 150.0), _box(270.0, 270.0)], "start"),
    ([_box(150.0, 150.0), _box(30.0, 30.0)], "disc"),
    ([_box(100.0, 200.0), _box(200.0, 100.0)], "sight"),
    # the light walled off by two boxes and the walls (tests/world/test_reachability.py)
    ([_box(150.0, 150.0), (0.0, 25.0, 37.5, 62.5), (37.5, 0.0, 75.0, 37.5)], "unsolvable"),
    ([_box(150.0, 150.0), _box(100.0, 200.0)], None),
])
def test_each_check_rejects_what_it_names(rects: list, reason: str | None) -> None:
    assert rejection(rects) == reason


def test_each_process_makes_a_layout_once() -> None:
    gen = LayoutGenerator(seed=12, test_count=3)
    first = gen.test()
    assert all(a is b for a, b in zip(first, gen.test()))  # kept, not made again
    fresh = generate_layout(np.random.SeedSequence(12, spawn_key=gen.spawn_key("test", 1)), "generated-test-1")
    assert first[1] == fresh
    assert gen.layout("test", 1, radius=25.0) is not first[1]  # other arguments, another layout
