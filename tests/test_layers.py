"""The house stays in layers (issue 21): no import circle, no import from a lower layer
to a higher one.

The imports are read from the source with :mod:`ast` (``tools/importgraph.py``), every
one of them: top-level, inside functions, and under ``if TYPE_CHECKING:``.  The layers,
lowest first, are ``importgraph.LAYERS``; a module may import from its own layer or a
lower one.  While the modules still lie flat, each one's layer is the folder that
``tools/relayer.py`` moves it to.
"""

from __future__ import annotations

import importlib.util
import sys
from pathlib import Path
from types import ModuleType

import pytest

ROOT = Path(__file__).resolve().parents[1]


def _importgraph() -> ModuleType:
    spec = importlib.util.spec_from_file_location("importgraph", ROOT / "tools" / "importgraph.py")
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    sys.modules.setdefault("importgraph", module)
    spec.loader.exec_module(module)
    return module


ig = _importgraph()
GRAPH, MOVES = ig.house(ROOT / "src")


def test_every_module_lies_in_a_layer() -> None:
    for name in GRAPH:
        assert ig.layer(name, MOVES) in ig.LAYERS, name


def test_no_import_runs_up_from_a_lower_layer_to_a_higher_one() -> None:
    assert ig.upward(GRAPH, MOVES) == []


def test_the_import_graph_has_no_circle() -> None:
    assert ig.circles(GRAPH) == []


# The checks themselves, on small made-up packages: a test that cannot fail proves nothing.

def _package(tmp_path: Path, files: dict[str, str]) -> dict[str, set[str]]:
    for name, text in files.items():
        path = tmp_path / "cga" / name
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(text)
    graph: dict[str, set[str]] = ig.graph(tmp_path)
    return graph


def test_an_upward_import_in_a_function_is_found(tmp_path: Path) -> None:
    g = _package(tmp_path, {
        "__init__.py": "", "world/__init__.py": "", "experiments/__init__.py": "",
        "world/arena.py": "def f():\n    from cga.experiments.run import x\n",
        "experiments/run.py": "from cga.world import arena\n",
    })
    assert ig.upward(g) == [("cga.world.arena", "cga.experiments.run")]
    assert ig.circles(g) == [["cga.experiments.run", "cga.world.arena"]]


def test_an_import_under_type_checking_and_a_relative_one_count(tmp_path: Path) -> None:
    g = _package(tmp_path, {
        "__init__.py": "",
        "errors.py": "from typing import TYPE_CHECKING\nif TYPE_CHECKING:\n    from cga.cli import main\n",
        "cli.py": "from . import errors\n",
    })
    assert g["cga.errors"] == {"cga.cli"} and g["cga.cli"] == {"cga.errors"}
    assert ig.upward(g) == [("cga.errors", "cga.cli")]


def test_a_module_outside_every_layer_is_refused() -> None:
    with pytest.raises(ValueError, match="not in a layer"):
        ig.layer("cga.flat_module")
