"""The import graph of ``src/cga``, file by file, read from the source with :mod:`ast`.

Every import counts: top-level ones, those inside functions and those under
``if TYPE_CHECKING:``, since each is a dependency a reader has to follow.  The
figures it prints are the ones issue 21 quotes: *floors* (modules on the longest
chain of imports once every circle is contracted to one node; and layers on the
longest chain of imports between layers), *upward imports*
(a module importing one of a higher layer) and *circles* (strongly connected groups
of two or more modules).

Usage: ``python tools/importgraph.py [SRC]`` (default ``src``).  Before the move to
layer folders (``tools/relayer.py``) a flat module's layer is the folder the move
puts it in.
"""

from __future__ import annotations

import ast
import sys
from collections.abc import Iterable, Mapping
from pathlib import Path

#: The layers, lowest first.  A module may import from its own layer or a lower one.
LAYERS: tuple[str, ...] = (
    "helpers", "world", "machine", "controllers", "scoring", "tasks", "view", "robot",
    "kinds", "methods", "experiments", "entry",
)
#: The top-level modules of each layer that is not a folder.
HELPERS = frozenset({"errors", "config", "files", "randomness", "progress", "stats"})
ENTRY = frozenset({"__init__", "cli", "gym"})


def module_name(path: Path, src: Path) -> str:
    """``src/cga/world/arena.py`` -> ``cga.world.arena``; a package's ``__init__`` is the package."""
    parts = list(path.relative_to(src).with_suffix("").parts)
    if parts[-1] == "__init__":
        parts.pop()
    return ".".join(parts)


def modules(src: Path) -> dict[str, Path]:
    """Every module of the package ``cga`` under ``src``, by dotted name."""
    return {module_name(p, src): p for p in sorted((src / "cga").rglob("*.py"))}


def imports(name: str, path: Path, known: Iterable[str]) -> set[str]:
    """The modules of ``known`` that module ``name`` (file ``path``) imports, anywhere in it."""
    known = set(known)
    package = name if path.name == "__init__.py" else name.rpartition(".")[0]
    found: set[str] = set()
    for node in ast.walk(ast.parse(path.read_text(), str(path))):
        if isinstance(node, ast.Import):
            targets = [a.name for a in node.names]
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".")
                base = base[: len(base) - node.level + 1]
                stem = ".".join(base + ([node.module] if node.module else []))
            else:
                stem = node.module or ""
            # ``from cga.x import y``: y may be a submodule or a name of cga.x.
            targets = [f"{stem}.{a.name}" if f"{stem}.{a.name}" in known else stem for a in node.names]
        else:
            continue
        for target in targets:
            while target and target not in known:
                target = target.rpartition(".")[0]
            if target and target != name:
                found.add(target)
    return found


def graph(src: Path) -> dict[str, set[str]]:
    """Module -> the modules it imports."""
    mods = modules(src)
    return {name: imports(name, path, mods) for name, path in mods.items()}


def layer(name: str, moves: Mapping[str, str] | None = None) -> str:
    """The layer of a module: its folder under ``cga``, or helpers / entry at the top."""
    if moves is not None:
        name = moves.get(name, name)
    parts = name.split(".")
    if len(parts) == 1:
        return "entry"
    if len(parts) == 2 and parts[1] in HELPERS:
        return "helpers"
    if len(parts) == 2 and parts[1] in ENTRY:
        return "entry"
    if parts[1] not in LAYERS:
        raise ValueError(f"{name}: not in a layer ({', '.join(LAYERS)})")
    return parts[1]


def circles(g: Mapping[str, set[str]]) -> list[list[str]]:
    """The strongly connected groups of two or more modules (Tarjan), each sorted."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on: set[str] = set()
    groups: list[list[str]] = []

    def visit(v: str) -> None:
        index[v] = low[v] = len(index)
        stack.append(v)
        on.add(v)
        for w in sorted(g[v]):
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            group = []
            while True:
                w = stack.pop()
                on.discard(w)
                group.append(w)
                if w == v:
                    break
            if len(group) > 1:
                groups.append(sorted(group))

    sys.setrecursionlimit(10_000)
    for v in sorted(g):
        if v not in index:
            visit(v)
    return sorted(groups)


def floors(g: Mapping[str, set[str]]) -> int:
    """Modules on the longest chain of imports, each circle counted as one module."""
    group = {v: v for v in g}
    for c in circles(g):
        for v in c:
            group[v] = c[0]
    dag: dict[str, set[str]] = {group[v]: set() for v in g}
    for v, ws in g.items():
        dag[group[v]] |= {group[w] for w in ws if group[w] != group[v]}
    depth: dict[str, int] = {}

    def height(v: str) -> int:
        if v not in depth:
            depth[v] = 1 + max((height(w) for w in dag[v]), default=0)
        return depth[v]

    return max((height(v) for v in dag), default=0)


def chain(g: Mapping[str, set[str]]) -> list[str]:
    """A longest chain of imports (no circle may be on it): the modules, the importer first."""
    best: dict[str, list[str]] = {}

    def longest(v: str) -> list[str]:
        if v not in best:
            best[v] = [v]
            best[v] = [v, *max((longest(w) for w in sorted(g[v]) if w != v), key=len, default=[])]
        return best[v]

    return max((longest(v) for v in sorted(g)), key=len, default=[])


def layer_floors(g: Mapping[str, set[str]], moves: Mapping[str, str] | None = None) -> int:
    """Layers on the longest chain of imports between layers (imports within a layer not counted)."""
    layers: dict[str, set[str]] = {}
    for v, ws in g.items():
        layers.setdefault(layer(v, moves), set()).update(layer(w, moves) for w in ws)
    for k, ws in layers.items():
        ws.discard(k)
    if circles(layers):
        raise ValueError("the layers import each other in a circle")
    return floors(layers)


def upward(g: Mapping[str, set[str]], moves: Mapping[str, str] | None = None) -> list[tuple[str, str]]:
    """The imports from a module to one of a higher layer."""
    rank = {name: i for i, name in enumerate(LAYERS)}
    return sorted((v, w) for v, ws in g.items() for w in ws
                  if rank[layer(v, moves)] < rank[layer(w, moves)])


def house(src: Path) -> tuple[dict[str, set[str]], dict[str, str] | None]:
    """The import graph of ``src``, and where the move puts each module while the house
    is still flat (``tools/relayer.py``'s table; None once it is in layers)."""
    g = graph(src)
    if not (src / "cga" / "experiment.py").exists():
        return g, None
    sys.path.insert(0, str(Path(__file__).parent))
    from relayer import new_name

    renamed = {"cga.executors": "cga.experiments.pools"}  # renamed before the move (issue 21)
    return g, {name: new_name(renamed.get(name, name)) for name in g}


def main(argv: list[str]) -> int:
    src = Path(argv[0]) if argv else Path("src")
    g, moves = house(src)
    up = upward(g, moves)
    cs = circles(g)
    try:
        by_layer = str(layer_floors(g, moves))
    except ValueError:
        by_layer = "(layers in a circle)"
    print(f"modules {len(g)}  imports {sum(map(len, g.values()))}  floors {floors(g)} (layers: {by_layer})  "
          f"upward imports {len(up)}  circles {len(cs)}")
    if not cs:
        print("  longest chain:", " -> ".join(chain(g)))
    for v, w in up:
        print(f"  up: {v} ({layer(v, moves)}) -> {w} ({layer(w, moves)})")
    for c in cs:
        print("  circle:", " ".join(c))
    return 0


if __name__ == "__main__":
    raise SystemExit(main(sys.argv[1:]))
