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


ROOT = SRC.parents[1]


def _private_imports(path: Path) -> set[str]:
    """``module: name`` for each import of a private windcam module or name (a leading ``_``)."""
    found = set()
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        if isinstance(node, ast.ImportFrom) and node.module and node.module.startswith("windcam"):
            if any(part.startswith("_") for part in node.module.split(".")):
                found.add(node.module)
            found |= {f"{node.module}: {a.name}" for a in node.names
                      if a.name.startswith("_") and not a.name.endswith("__")}  # __version__ is public
        elif isinstance(node, ast.Import):
            found |= {a.name for a in node.names
                      if a.name.startswith("windcam") and any(p.startswith("_") for p in a.name.split("."))}
    return found


@pytest.mark.parametrize("where", ["src/windcam/bench", "benchmarks"])
def test_the_study_uses_only_public_names(where):
    """``windcam bench`` and the benchmark scripts are the study: they use the library as a
    user would, through public modules and names only."""
    bad = {f"{p.relative_to(ROOT)}: {m}" for p in sorted((ROOT / where).rglob("*.py")) for m in _private_imports(p)}
    assert not bad, sorted(bad)


def test_the_private_scan_can_fail(tmp_path):
    path = tmp_path / "m.py"
    path.write_text("from windcam.sim.scene import _draw_tree, project\nimport windcam._secret\n"
                    "from windcam.cli._common import console\n")
    assert _private_imports(path) == {"windcam.sim.scene: _draw_tree", "windcam._secret", "windcam.cli._common"}


def test_importing_the_estimate_loads_neither_torch_nor_training():
    import subprocess
    import sys

    code = ("import sys, windcam.estimate, windcam.estimate.video, windcam.estimate.pipeline\n"
            "bad = sorted(m for m in sys.modules if m.split('.')[0] == 'torch' or m.startswith('windcam.train'))\n"
            "print(bad)\n")
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True, timeout=120)
    assert proc.stdout.strip() == "[]", proc.stdout
