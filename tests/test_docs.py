"""The docs as a manual (issue #32): a short README whose links all resolve, headline
figures from one file (docs/numbers.json), the API reference in step with the code."""

from __future__ import annotations

import re
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
PAGES = [ROOT / "README.md", *sorted((ROOT / "docs").rglob("*.md"))]
LINK = re.compile(r"(?<!!)\[[^\]]*\]\(([^)\s]+)\)|!\[[^\]]*\]\(([^)\s]+)\)")
FENCE = re.compile(r"^```.*?^```", re.S | re.M)


def _slug(heading: str) -> str:
    """GitHub's anchor of a heading: lower case, punctuation dropped, spaces to hyphens."""
    text = re.sub(r"<!--.*?-->", "", heading.strip().lower())
    return re.sub(r"[^\w\- ]", "", text).replace(" ", "-")


def _anchors(page: Path) -> set[str]:
    text = FENCE.sub("", page.read_text())
    return {_slug(m.group(1)) for m in re.finditer(r"^#{1,6} (.+)$", text, re.M)}


def _links(page: Path) -> list[str]:
    text = FENCE.sub("", page.read_text())
    text = re.sub(r"`[^`\n]*`", "", text)
    return [a or b for a, b in LINK.findall(text)]


def test_readme_is_a_front_page():
    lines = (ROOT / "README.md").read_text().splitlines()
    assert len(lines) <= 150, f"README.md has {len(lines)} lines (at most 150)"


def test_readme_test_command_is_what_ci_runs():
    readme = (ROOT / "README.md").read_text()
    ci = [line for line in (ROOT / ".ci" / "run").read_text().splitlines() if line.startswith("P=")]
    assert ci and ci[0] in readme, ".ci/run's command is not the README's test command"


@pytest.mark.parametrize("page", PAGES, ids=lambda p: str(p.relative_to(ROOT)))
def test_every_link_resolves(page: Path):
    broken = []
    for target in _links(page):
        if re.match(r"[a-z]+:", target):  # http(s), mailto: not followed
            continue
        path, _, anchor = target.partition("#")
        dest = (page.parent / path).resolve() if path else page
        if not dest.exists() or (anchor and dest.suffix == ".md" and anchor not in _anchors(dest)):
            broken.append(target)
    assert not broken, f"{page.relative_to(ROOT)}: links that do not resolve: {broken}"


def test_link_check_can_fail(tmp_path: Path):
    page = tmp_path / "p.md"
    page.write_text("# Top\n[ok](#top) [gone](missing.md) [bad anchor](#nowhere)\n")
    assert _links(page) == ["#top", "missing.md", "#nowhere"]
    assert _anchors(page) == {"top"}


def test_headline_figures_come_from_one_file():
    proc = subprocess.run([sys.executable, str(ROOT / "docs" / "numbers.py")], capture_output=True, text=True,
                          check=False)
    assert proc.returncode == 0, proc.stderr
    readme = (ROOT / "README.md").read_text()
    assert "<!-- n:" in readme, "the README's headline figures are not marked (docs/numbers.py)"


def test_history_keeps_its_own_figures():
    """The changelog and the notes record what was measured then: a marked copy there would be
    rewritten to today's value by ``docs/numbers.py --write``."""
    history = [ROOT / "docs" / "changelog.md", *sorted((ROOT / "docs" / "notes").glob("*.md"))]
    marked = [str(p.relative_to(ROOT)) for p in history if "<!-- n:" in p.read_text()]
    assert not marked, f"history pages with marked (current) figures: {marked}"


def test_figure_check_catches_a_stale_copy(tmp_path: Path, monkeypatch: pytest.MonkeyPatch):
    import importlib.util

    spec = importlib.util.spec_from_file_location("docs_numbers", ROOT / "docs" / "numbers.py")
    assert spec and spec.loader
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    page = tmp_path / "page.md"
    page.write_text("MAE <!-- n:a -->5.90<!-- /n --> and <!-- n:b -->1<!-- /n -->\n")
    monkeypatch.setattr(mod, "pages", lambda: [page])
    monkeypatch.setattr(mod, "ROOT", tmp_path)
    assert mod.problems({"a": "5.90"}) == ["page.md: unknown figure 'b'"]
    assert mod.problems({"a": "6.1", "b": "1"}) == ["page.md: a reads '5.90', docs/numbers.json says '6.1'"]
    mod.write({"a": "6.1", "b": "1"})
    assert "<!-- n:a -->6.1<!-- /n -->" in page.read_text()


def _api():
    import importlib.util

    spec = importlib.util.spec_from_file_location("docs_api", ROOT / "docs" / "api.py")
    assert spec and spec.loader
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def test_public_functions_have_numpydoc_sections():
    missing = _api().undocumented()
    assert not missing, f"{len(missing)} public functions lack Parameters/Returns:\n" + "\n".join(missing)


def test_api_reference_is_what_the_docstrings_say():
    proc = subprocess.run([sys.executable, str(ROOT / "docs" / "api.py"), "--check"], capture_output=True, text=True,
                          check=False)
    assert proc.returncode == 0, proc.stderr


def _machine_paths(text: str) -> list[str]:
    """Paths of a development machine a user's clone lacks: the shared folder beside the
    repository, or an absolute path into a work tree."""
    return re.findall(r"\.\./shared/\S*|/work/\S+", text)


def test_docs_name_no_path_of_the_development_machine():
    pages = [ROOT / "README.md", *sorted((ROOT / "docs").rglob("*.md"))]
    found = {str(p.relative_to(ROOT)): _machine_paths(p.read_text(encoding="utf-8")) for p in pages}
    assert {k: v for k, v in found.items() if v} == {}
    assert _machine_paths("see `../shared/real/clip.mp4` or /work/main/tests/data/x.csv") == [
        "../shared/real/clip.mp4`", "/work/main/tests/data/x.csv"]  # the check can fail
