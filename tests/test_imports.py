"""What starting cga loads: ``import cga`` and the quick commands load no numba,
scipy or matplotlib (issue 22: they start at once)."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

import cga
from cga.experiments.experiment import ExperimentConfig
from cga.experiments.folder import REPRODUCE, claim
from cga.config import to_toml

HEAVY = ("numba", "scipy", "matplotlib")
FIGURE1 = Path(__file__).parent / "data" / "figure1.scm"

#: Runs ``cga`` with the arguments given (none: only ``import cga``) and prints its exit
#: status and which of the heavy packages it loaded.
SCRIPT = f"""
import json, sys
import cga
rc = None
if sys.argv[1:]:
    from cga.cli import main
    try:
        rc = main(sys.argv[1:])
    except SystemExit as e:
        rc = e.code
print(json.dumps({{"rc": rc, "heavy": [m for m in {HEAVY!r} if m in sys.modules]}}), file=sys.stderr)
"""


def _loaded(*args: str) -> tuple[object, list[str]]:
    out = subprocess.run([sys.executable, "-c", SCRIPT, *args], capture_output=True, text=True, timeout=300)
    report = json.loads(out.stderr.strip().splitlines()[-1])
    return report["rc"], report["heavy"]


def _reproduce_folder(tmp_path: Path) -> Path:
    folder = tmp_path / "run"
    settings = to_toml(ExperimentConfig())
    claim(folder, REPRODUCE, settings).take()
    (folder / "settings.toml").write_text(settings)
    return folder


@pytest.mark.parametrize("args", [(), ("--help",), ("decode", str(FIGURE1)), ("show", "FOLDER")],
                         ids=["import", "help", "decode", "show"])
def test_quick_commands_load_no_numba_scipy_or_matplotlib(args: tuple[str, ...], tmp_path: Path) -> None:
    args = tuple(str(_reproduce_folder(tmp_path)) if a == "FOLDER" else a for a in args)
    rc, heavy = _loaded(*args)
    assert rc in (None, 0)
    assert heavy == []


def test_the_public_names_load_when_used() -> None:
    assert sorted(cga.__all__) == sorted(cga._NAMES)
    for name in cga.__all__:
        assert getattr(cga, name).__name__ == name
    with pytest.raises(AttributeError):
        cga.no_such_name  # noqa: B018
