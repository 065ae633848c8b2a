"""The kernels' compile cache cannot go stale (:mod:`cga.scoring.fast.cache`)."""

from __future__ import annotations

import ast
import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import cga
from cga.scoring.fast.cache import KERNEL_MODULES, source_digest

SRC = Path(cga.__file__).parent
FIGURE1 = Path(__file__).parents[2] / "data" / "figure1.scm"

#: cga modules the kernel modules import for their Python code only: nothing of
#: them is compiled in, so an edit of them needs no new kernel.
PYTHON_ONLY = {
    "cga.machine.executor",  # STARTUP_OPCODES, laid into the kernel's arguments (world_params)
}

#: Runs the kernel and the reference on Figure 1's program in an empty arena, and reports both end poses and whether the kernel came from the cache.
SCRIPT = """
import json, sys
import cga
from cga.machine.executor import run_program
from cga.scoring.fast.evaluator import run_program_fast
from cga.scoring.fast.kernel import _run
from cga.machine.programfile import load_program
from cga.world.arena import Arena
program = load_program(sys.argv[1])
arena = Arena("empty", ())
fast = run_program_fast(program, arena)
ref = run_program(program, arena)
print(json.dumps({"file": cga.__file__, "fast": [fast.x, fast.y], "ref": [ref.x, ref.y],
                  "hits": sum(_run.stats.cache_hits.values())}))
"""


def test_every_cga_module_the_kernels_import_is_keyed_or_declared_python_only() -> None:
    for name in KERNEL_MODULES:
        path = SRC.parent / (name.replace(".", "/") + ".py")
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.ImportFrom) and node.module and node.module.startswith("cga"):
                for alias in node.names:  # (``from cga.world import motion`` imports a module)
                    sub = f"{node.module}.{alias.name}"
                    module = sub if (SRC.parent / (sub.replace(".", "/") + ".py")).exists() else node.module
                    assert module in KERNEL_MODULES or module in PYTHON_ONLY, (name, module)


def test_the_digest_covers_each_kernel_module(tmp_path: Path) -> None:
    # (a copy of the package whose motion.py differs by one byte has another digest)
    copy = tmp_path / "cga"
    shutil.copytree(SRC, copy, ignore=shutil.ignore_patterns("__pycache__"))
    (copy / "world" / "motion.py").write_text((copy / "world" / "motion.py").read_text() + "#\n")
    code = "from cga.scoring.fast.cache import source_digest; print(source_digest())"
    env = {**os.environ, "PYTHONPATH": str(tmp_path)}
    out = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True, check=True)
    assert out.stdout.strip() != source_digest()


def test_an_edit_of_a_world_function_reaches_the_cached_kernel(tmp_path: Path) -> None:
    # The copy keeps numba's in-tree caches (and the files' stamps): its first run loads
    # the kernel the tests compiled, and only the edit below makes it compile again.
    copy = tmp_path / "src" / "cga"
    shutil.copytree(SRC, copy)
    env = {k: v for k, v in os.environ.items() if k != "NUMBA_CACHE_DIR"}
    env["PYTHONPATH"] = str(tmp_path / "src")

    def run() -> dict[str, object]:
        out = subprocess.run([sys.executable, "-c", SCRIPT, str(FIGURE1)], env=env, capture_output=True,
                             text=True, timeout=3600)
        assert out.returncode == 0, out.stderr
        result: dict[str, object] = json.loads(out.stdout)
        assert str(result["file"]).startswith(str(copy))
        return result

    first = run()
    assert first["fast"] == first["ref"]
    again = run()
    assert again["fast"] == first["fast"] and again["hits"] > 0  # the cache is used
    # the robot drives at half speed after this edit of the world's own function
    motion = copy / "world" / "motion.py"
    old = "    return 0.5 * (vl + vr), (vr - vl) / track\n"
    text = motion.read_text()
    assert old in text
    motion.write_text(text.replace(old, "    return 0.25 * (vl + vr), (vr - vl) / track\n"))
    edited = run()
    assert edited["fast"] == edited["ref"] != first["ref"]
