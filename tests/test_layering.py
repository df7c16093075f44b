"""The library's layers (issue #32): inference never imports the training code or the
simulator; evaluation and inspection read the simulator's truth without its renderer."""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

SRC = Path(__file__).resolve().parents[1] / "src" / "windcam"
#: The packages a user's estimate runs through: none may import windcam.train or windcam.sim.
INFERENCE = ("estimate", "predict", "calibrate", "detect", "track", "models", "clips", "features", "video",
             "weather", "watch")


def _imports(path: Path) -> set[str]:
    """Every module a file imports, at any depth (function-level imports included)."""
    found = set()
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        if isinstance(node, ast.Import):
            found |= {a.name for a in node.names}
        elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            found.add(node.module)
    return found


def _files(package: str) -> list[Path]:
    return sorted((SRC / package).rglob("*.py"))


@pytest.mark.parametrize("package", INFERENCE)
def test_inference_never_imports_training_or_the_simulator(package):
    bad = {f"{p.relative_to(SRC)}: {m}" for p in _files(package) for m in _imports(p)
           if m.split(".")[:2] in (["windcam", "train"], ["windcam", "sim"])}
    assert not bad, sorted(bad)


@pytest.mark.parametrize("package", ["evaluate", "inspect"])
def test_evaluation_reads_the_truth_not_the_renderer(package):
    bad = {f"{p.relative_to(SRC)}: {m}" for p in _files(package) for m in _imports(p)
           if m.startswith("windcam.sim") and m != "windcam.sim.truth"}
    assert not bad, sorted(bad)


def test_the_scan_sees_a_reintroduced_import(tmp_path):
    path = tmp_path / "m.py"
    path.write_text("def f():\n    from windcam.train.data import Norm\n")
    assert "windcam.train.data" in _imports(path)
