"""The code base passes ruff (the linter pinned in pyproject.toml)."""

from __future__ import annotations

import shutil
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


def test_ruff_clean():
    ruff = shutil.which("ruff") or str(Path(sys.executable).with_name("ruff"))
    if not Path(ruff).exists():
        pytest.fail("ruff is not installed (pip install -e '.[dev]')")
    proc = subprocess.run([ruff, "check", "src", "tests", "benchmarks", "docs"], cwd=ROOT, capture_output=True,
                          text=True, check=False)
    assert proc.returncode == 0, proc.stdout + proc.stderr


def test_mypy_clean():
    """mypy (pinned in pyproject.toml, configured under [tool.mypy]) finds nothing in src/."""
    mypy = shutil.which("mypy") or str(Path(sys.executable).with_name("mypy"))
    if not Path(mypy).exists():
        pytest.fail("mypy is not installed (pip install -e '.[dev]')")
    proc = subprocess.run([mypy], cwd=ROOT, capture_output=True, text=True, check=False)
    assert proc.returncode == 0, proc.stdout + proc.stderr


def test_type_ignores_stay_few():
    """Issue #32 halved the ``# type: ignore`` comments in src/ (79 → 32); new ones need a reason."""
    count = sum(path.read_text().count("# type: ignore") for path in (ROOT / "src").rglob("*.py"))
    assert count <= 39, f"{count} '# type: ignore' comments in src/ (at most 39)"
