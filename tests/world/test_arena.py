"""Layouts as data (§III, §IV.D)."""

from __future__ import annotations


import pytest

from cga.errors import InputError
from cga.world.arena import OBSTACLE_SIZE, START, WALL_THICKNESS, load_layout


def test_three_configurations_have_five_one_foot_obstacles() -> None:
    for n in (1, 2, 3):
        arena = load_layout(n)
        assert len(arena.rects) == 5
        assert all(x1 - x0 == OBSTACLE_SIZE == y1 - y0 for x0, y0, x1, y1 in arena.rects)
        assert arena.start == START == (285.0, 285.0, 225.0) and arena.light == (0.0, 0.0)


def test_configuration_3_moves_only_the_obstacles_nearest_the_upper_and_right_walls() -> None:
    one, three = load_layout(1).rects, load_layout(3).rects
    changed = [(a, b) for a, b in zip(one, three) if a != b]
    assert len(changed) == 2
    top = max(one, key=lambda r: r[3])
    right = max(one, key=lambda r: r[2])
    for a, b in changed:
        assert a in (top, right)
        if a == top:
            assert 300 - b[3] < 300 - a[3]
        else:
            assert 300 - b[2] < 300 - a[2]


def test_configuration_2_leaves_no_gap_between_obstacles() -> None:
    rects = sorted(load_layout(2).rects)
    for a, b in zip(rects, rects[1:]):
        assert a[2] >= b[0] and not (a[3] < b[1] or b[3] < a[1])  # neighbours overlap


def test_user_layout_file(tmp_path) -> None:
    p = tmp_path / "mine.toml"
    p.write_text('name = "mine"\n[[obstacles]]\ncenter = [100.0, 100.0]\nsize = 20.0\n')
    assert load_layout(p).rects == ((90.0, 90.0, 110.0, 110.0),)


@pytest.mark.parametrize(
    "text, words",
    [
        ('name = "x"\nobstacle = []\n', "key 'obstacle'"),
        ('name = "x"\n[[obstacles]]\ncenter = [1.0]\n', "obstacles[0].center"),
        ('name = "x"\n[[obstacles]]\ncenter = [299.0, 100.0]\n', "inside"),
        ('name = "x"\n[[obstacles]]\ncenter = [100.0, 100.0]\nsize = -1.0\n', "positive"),
        ('name = [\n', "line"),
        # walls as segments (issue 19)
        ('name = "x"\nobstacles = []\n[[walls]]\nends = [[10.0, 10.0], [10.0, 10.0]]\n', "key 'walls[0].ends'"),
        ('name = "x"\nobstacles = []\n[[walls]]\nends = [[10.0, 10.0], [50.0, 10.0]]\nthickness = 0.0\n', "key 'walls[0].thickness'"),
        ('name = "x"\nobstacles = []\n[[walls]]\nends = [[10.0, 10.0], [350.0, 10.0]]\n', "key 'walls': wall 0"),
        ('name = "x"\nobstacles = []\n[[walls]]\nends = [[250.0, 250.0], [299.0, 299.0]]\n', "covers the start"),
        ('name = "x"\nobstacles = []\n[[walls]]\nends = [[10.0, 10.0], [50.0, 10.0]]\nheight = 3.0\n', "key 'walls[0].height'"),
        ('name = "x"\nobstacles = []\n[[walls]]\nends = [10.0, 10.0]\n', "walls[0].ends"),
        ('name = "x"\nstart = [100.0, 100.0, 0.0]\n[[obstacles]]\ncenter = [100.0, 100.0]\n', "covers the start"),
    ],
)
def test_bad_layout_names_the_key(tmp_path, text: str, words: str) -> None:
    p = tmp_path / "bad.toml"
    p.write_text(text)
    with pytest.raises(InputError) as err:
        load_layout(p)
    assert "bad.toml" in str(err.value) and words in str(err.value)


def test_a_layout_of_walls_and_its_own_start(tmp_path) -> None:
    p = tmp_path / "walls.toml"
    p.write_text('name = "w"\nstart = [150.0, 150.0, 90.0]\nobstacles = []\n[[walls]]\nends = [[100.0, 50.0], [200.0, 50.0]]\n'
                 '[[walls]]\nends = [[100.0, 250.0], [200.0, 150.0]]\nthickness = 10.0\n')
    arena = load_layout(p)
    assert arena.rects == () and arena.start == (150.0, 150.0, 90.0)
    assert arena.segments == ((100.0, 50.0, 200.0, 50.0, WALL_THICKNESS), (100.0, 250.0, 200.0, 150.0, 10.0))
    # a flat wall's rectangle, corner by corner
    assert arena.wall_corners[0] == ((100.0, 52.5), (200.0, 52.5), (200.0, 47.5), (100.0, 47.5))


def test_the_mazes_are_what_the_script_writes(tmp_path) -> None:
    """The maze layouts are generated from the published walls (tools/mazes.py); the
    files and the script must agree, and the published goal lies near the light."""
    import math
    from importlib import resources

    from tests.helpers import load_tool

    mazes = load_tool("mazes")
    mazes.main(tmp_path)
    for name, maze in (("hard-maze", mazes.HARD), ("medium-maze", mazes.MEDIUM)):
        shipped = (resources.files("cga.world") / "layouts" / f"{name}.toml").read_text(encoding="utf-8")
        assert (tmp_path / f"{name}.toml").read_text(encoding="utf-8") == shipped, name
        arena = load_layout(name)
        assert arena.start == mazes.start(maze)
        assert len(arena.segments) >= 7
        assert math.hypot(*mazes.goal(maze)) < 50.0   # the goal's corner is the light's


def test_the_papers_three_layouts_are_pinned() -> None:
    """Results folders do not copy the paper's layouts 1, 2, 3 (issue 20 item 1:
    ``cga reproduce``'s folder keeps its bytes): so they must never change. Every
    other built-in layout is copied into the folders that use it."""
    import hashlib
    from importlib import resources

    pinned = {"config1": "38737217537d3594fd074a9ec516d465f8070dc7f6cb4efaa8944c43f19fac7d",
              "config2": "54165fe5ba26305a364d1269a06839005028348fb580bdb184172660bfc4dac5",
              "config3": "f3837bc7bf34cca62de79b32b944cbd9b8f6d433a09b456caaeb5cc4cb0cb24c"}
    for name, digest in pinned.items():
        data = (resources.files("cga.world") / "layouts" / f"{name}.toml").read_bytes()
        assert hashlib.sha256(data).hexdigest() == digest, name
