"""The core install needs no torch: every core module imports, and the core commands run,
in a process where importing torch, torchvision, ultralytics (the [train] extra) or
pyarrow (not a dependency at all) fails."""

from __future__ import annotations

import subprocess
import sys
import textwrap

from tests.conftest import ECCC

BLOCKER = textwrap.dedent("""
    import importlib.abc, pkgutil, sys

    class Block(importlib.abc.MetaPathFinder):
        def find_spec(self, name, path=None, target=None):
            if name.split(".")[0] in ("torch", "torchvision", "ultralytics", "pyarrow"):
                raise ModuleNotFoundError(f"No module named {name!r} (blocked: core install)")
            return None

    sys.meta_path.insert(0, Block())
    """)


def run_blocked(code: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-c", BLOCKER + textwrap.dedent(code)], capture_output=True, text=True,
                          check=False, timeout=300)


def test_every_core_module_imports_without_torch():
    proc = run_blocked("""
        import windcam
        train_only = {"windcam.models.cnn"}  # the network definitions themselves (torch.nn)
        names = [m.name for m in pkgutil.walk_packages(windcam.__path__, "windcam.")
                 if not m.name.endswith("__main__") and m.name not in train_only]
        for name in names:
            __import__(name)
        assert not any(m.split(".")[0] in ("torch", "ultralytics") for m in sys.modules), "torch got imported"
        print(len(names), "modules")
        """)
    assert proc.returncode == 0, proc.stderr
    assert int(proc.stdout.split()[0]) >= 30


def test_core_commands_run_without_torch(tmp_path):
    pg = ECCC / "en_climate_hourly_BC_1096453_01-2022_P1H.csv"
    proc = run_blocked(f"""
        from windcam.cli import main
        codes = [main(["--help"]), main(["weather", "show", {str(pg)!r}]), main(["sim", "--help"]),
                 main(["dataset", "build", "--help"]), main(["predict", "--help"]),
                 main(["sim", "--days", "1", "--minutes", "0.02", "--size", "96x64", "--out", {str(tmp_path / "s")!r}])]
        print("codes", codes)
        """)
    assert proc.returncode == 0, proc.stderr
    assert "codes [0, 0, 0, 0, 0, 0]" in proc.stdout and "PRINCE GEORGE" in proc.stdout


def test_onnx_prediction_runs_without_torch(tmp_path, tiny_dataset):
    """An exported model predicts on real footage in a process that cannot import torch."""
    from tests.conftest import TREE_VIDEO
    from windcam.models.backend import export_onnx
    from windcam.train import TrainConfig, train

    train(TrainConfig(dataset=str(tiny_dataset), task="regression", max_epochs=1, batch_size=8, threads=1),
          tmp_path / "r")
    onnx_path = export_onnx(tmp_path / "r" / "best.safetensors")
    proc = run_blocked(f"""
        from windcam.cli import main
        print("code", main(["predict", {str(onnx_path)!r}, {str(TREE_VIDEO)!r}, "--out", {str(tmp_path / "p")!r},
                            "--backend", "onnx"]))
        print("torch imported", any(m.split(".")[0] == "torch" for m in sys.modules))
        """)
    assert proc.returncode == 0, proc.stderr
    assert "code 0" in proc.stdout and "torch imported False" in proc.stdout
    assert (tmp_path / "p" / "predictions.csv").read_text().startswith("t_mid_utc,t_mid_s,wind_kmh")


def test_shipped_detector_runs_without_torch(tmp_path):
    """The shipped detector runs through ONNX Runtime in a core install."""
    from tests.conftest import TREE_VIDEO

    proc = run_blocked(f"""
        from windcam.cli import main
        print("code", main(["detector", "run", "default", {str(TREE_VIDEO)!r}, "--out", {str(tmp_path / "d")!r}]))
        print("torch imported", any(m.split(".")[0] in ("torch", "ultralytics") for m in sys.modules))
        """)
    assert proc.returncode == 0, proc.stderr
    assert "code 0" in proc.stdout and "torch imported False" in proc.stdout
    rows = (tmp_path / "d" / "detections.txt").read_text().splitlines()
    assert len(rows) >= 61  # the tree in at least 90 % of the 68 frames


def test_main_job_runs_on_the_shipped_example_without_torch(tmp_path):
    """README command 1: ``windcam estimate`` with no video runs the whole pipeline on the
    shipped example (shipped detector and motion-cnn on ONNX Runtime, its station file)."""
    import pandas as pd

    out = tmp_path / "e"
    proc = run_blocked(f"""
        from windcam.cli import main
        print("code", main(["estimate", "--out", {str(out)!r}]))
        print("torch imported", any(m.split(".")[0] in ("torch", "ultralytics") for m in sys.modules))
        """)
    assert proc.returncode == 0, proc.stderr
    assert "code 0" in proc.stdout and "torch imported False" in proc.stdout
    for name in ("segments.csv", "trees.csv", "segments.json", "annotated.mp4", "report.html", "series.png",
                 "scatter.png"):
        assert (out / name).stat().st_size > 0, name
    seg = pd.read_csv(out / "segments.csv")
    assert len(seg) == 11 and (seg["n_trees"] >= 1).all()
    assert seg["station_wind_kmh"].between(1, 100).all() and seg["wind_kmh"].between(0, 150).all()
