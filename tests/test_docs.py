"""The README and docs/*.md: every local link and image points at a file the repository holds (issue 24)."""

from __future__ import annotations

import re
import shutil
import subprocess
from pathlib import Path

import pytest

ROOT = Path(__file__).parent.parent
PAGES = [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md"))]

#: ``[text](target)`` and ``![alt](target)``, the target up to a space (a title may follow) or ``)``.
LINK = re.compile(r"!?\[[^\]]*\]\(\s*<?([^)\s>]+)>?(?:\s+\"[^\"]*\")?\s*\)")


def local_links(text: str) -> list[str]:
    """The local targets of a Markdown page's links and images (no URLs, no in-page anchors),
    outside fenced code blocks, each without its ``#anchor``."""
    prose = re.sub(r"^```.*?^```", "", text, flags=re.S | re.M)
    targets = []
    for target in LINK.findall(prose):
        if re.match(r"^[a-z][a-z0-9+.-]*:", target, re.I) or target.startswith("#"):
            continue
        targets.append(target.split("#", 1)[0])
    return targets


def test_local_links_are_found_and_urls_and_code_left_out() -> None:
    text = ("See [the model](docs/model.md#item-3) and ![a plot](docs/images/a.png \"title\"), "
            "[site](https://example.org/x.md), [top](#top).\n```\n[not](in/code.md)\n```\n[last](<c.md>)")
    assert local_links(text) == ["docs/model.md", "docs/images/a.png", "c.md"]


@pytest.mark.parametrize("page", PAGES, ids=lambda p: p.relative_to(ROOT).as_posix())
def test_every_local_link_and_image_resolves_to_a_file_in_the_repository(page: Path) -> None:
    missing = [t for t in local_links(page.read_text(encoding="utf-8")) if not (page.parent / t).exists()]
    assert not missing, f"{page.name} links to what does not exist: {missing}"
    git = shutil.which("git")
    if git is None or not (ROOT / ".git").exists():
        return
    targets = [str((page.parent / t).resolve().relative_to(ROOT.resolve())) for t in local_links(page.read_text())]
    if not targets:
        return
    # a file that exists here but that git ignores is not in the repository
    ignored = subprocess.run([git, "check-ignore", *targets], cwd=ROOT, capture_output=True, text=True).stdout.split()
    assert not ignored, f"{page.name} links to files git ignores, so not committed: {ignored}"


def test_the_results_rule_ignores_the_top_folder_only() -> None:
    git = shutil.which("git")
    if git is None or not (ROOT / ".git").exists():
        pytest.skip("not a git checkout")
    check = subprocess.run([git, "check-ignore", "--no-index", "results/x/run.json", "docs/results/x/run.json"],
                           cwd=ROOT, capture_output=True, text=True)
    assert check.stdout.split() == ["results/x/run.json"]


def _readme_test_command() -> str:
    """The command in the README's fenced block after "Run the tests"."""
    text = (ROOT / "README.md").read_text(encoding="utf-8")
    after = text[text.index("Run the tests"):]
    return re.search(r"^```\n(.+?)\n```", after, flags=re.M | re.S).group(1).strip()  # type: ignore[union-attr]


def test_ci_runs_the_readme_test_command_with_the_type_check_and_the_linter() -> None:
    command = _readme_test_command()
    ci = [line.strip() for line in (ROOT / ".ci" / "run").read_text().splitlines() if line.startswith("apt-get")]
    assert ci == [command]
    assert "pytest" in command and "mypy -p cga" in command and "ruff check" in command
