"""windcam evaluate / predict / export on a trained tiny model, library and CLI."""

from __future__ import annotations

import json

import numpy as np
import pandas as pd
import pytest
import yaml

from windcam.cli import main
from windcam.errors import CheckpointError
from windcam.train import TrainConfig, train


@pytest.fixture(scope="module")
def runs(tiny_dataset, tmp_path_factory):
    root = tmp_path_factory.mktemp("runs")
    for task in ("classification", "regression"):
        train(TrainConfig(dataset=str(tiny_dataset), task=task, max_epochs=2, batch_size=8, threads=1, lr=3e-3),
              root / task)
    return root


def test_evaluate_regression_writes_metrics_report_and_scatter(runs, tiny_dataset, tmp_path):
    from windcam.evaluate import evaluate

    r = evaluate(runs / "regression" / "best.safetensors", tiny_dataset, tmp_path / "ev", n_boot=200)
    m = json.loads((tmp_path / "ev" / "metrics.json").read_text())
    assert m["split"] == "test" and m["metrics"]["n"] == 12 and m["resampling"] == "single clips (12 clips)"
    pred = pd.read_csv(tmp_path / "ev" / "predictions.csv")
    truth = pd.read_csv(tiny_dataset / "clips_metadata.csv").query("split == 'test'")
    assert np.mean(np.abs(pred["pred_wind_kmh"] - truth["wind_kmh"].to_numpy())) == \
        pytest.approx(r["metrics"]["mae_kmh"]["value"], abs=1e-3)
    html = (tmp_path / "ev" / "report.html").read_text()
    assert "data:image/png;base64," in html and "<script" not in html
    assert "mean absolute error, km/h" in html and ">mae_kmh<" not in html
    assert (tmp_path / "ev" / "scatter.png").stat().st_size > 1000


def test_evaluate_classification_with_onnx_equals_torch(runs, tiny_dataset, tmp_path):
    from windcam.evaluate import evaluate

    assert main(["export", str(runs / "classification" / "best.safetensors"), "--onnx"]) == 0
    a = evaluate(runs / "classification" / "best.safetensors", tiny_dataset, tmp_path / "t", n_boot=200)
    b = evaluate(runs / "classification" / "best.safetensors", tiny_dataset, tmp_path / "o", n_boot=200,
                 backend="onnx")
    assert a["metrics"]["accuracy"] == b["metrics"]["accuracy"]
    assert a["metrics"]["confusion_counts"] == b["metrics"]["confusion_counts"]
    assert (tmp_path / "t" / "confusion.png").is_file()
    assert 0 < a["metrics"]["random_baseline_accuracy"]["value"] < 0.5


def test_evaluate_refuses_data_that_does_not_fit(runs, tmp_path):
    from tests.tiny_dataset import make_dataset
    from windcam.evaluate import evaluate

    other = make_dataset(tmp_path / "big", days=4, per_day=3)
    cfg = yaml.safe_load((other / "cfg.yaml").read_text())
    cfg["clip"]["out_size"] = 48
    (other / "cfg.yaml").write_text(yaml.safe_dump(cfg))
    with pytest.raises(CheckpointError, match=r"clip.out_size 32 vs 48"):
        evaluate(runs / "regression" / "best.safetensors", other, tmp_path / "x", n_boot=100)


def test_cli_train_evaluate_and_errors(tiny_dataset, tmp_path, capsys):
    cfg = tmp_path / "train.yaml"
    cfg.write_text(yaml.safe_dump({"dataset": str(tiny_dataset), "task": "regression", "max_epochs": 1,
                                   "batch_size": 8, "threads": 1}))
    assert main(["train", str(cfg), "--out", str(tmp_path / "run")]) == 0
    assert "best epoch 1" in capsys.readouterr().out
    assert main(["evaluate", str(tmp_path / "run" / "best.safetensors"), str(tiny_dataset), "--out",
                 str(tmp_path / "ev"), "--n-boot", "100"]) == 0
    assert "baseline_mae_kmh" in capsys.readouterr().out
    bad = tmp_path / "bad.yaml"
    bad.write_text(yaml.safe_dump({"dataset": str(tiny_dataset), "learning_rate": 1e-3}))
    assert main(["train", str(bad), "--out", str(tmp_path / "r2")]) == 2
    assert "learning_rate" in capsys.readouterr().err
    evil = tmp_path / "model.pt"
    evil.write_bytes(b"\x80\x04K\x01.")
    assert main(["evaluate", str(evil), str(tiny_dataset), "--out", str(tmp_path / "e2")]) == 1
    assert "pickle" in capsys.readouterr().err


def test_grid_ranks_pairs_by_validation_mae(tiny_dataset, tmp_path):
    from windcam.train import GridConfig, run_grid

    cfg = GridConfig(train=TrainConfig(dataset=str(tiny_dataset), task="regression", max_epochs=1, threads=1),
                     pairs=[(1e-3, 8), (1e-4, 16)])
    table = run_grid(cfg, tmp_path / "grid")
    assert list(table["rank"]) == [1, 2] and table["val_mae_kmh"].is_monotonic_increasing
    assert (tmp_path / "grid" / "grid.md").read_text().startswith("| rank | lr | batch")
    assert {"lr0.001_b8", "lr0.0001_b16"} <= {p.name for p in (tmp_path / "grid").iterdir()}
    # Table A.3 of the seed: the five (lr, batch) pairs, (1e-4, 32) chosen
    assert GridConfig(train=cfg.train).pairs == [(1e-3, 16), (1e-3, 32), (1e-4, 16), (1e-4, 32), (1e-5, 32)]


def test_evaluate_on_a_dataset_without_a_training_split(runs, tiny_dataset, tmp_path):
    """A dataset built only to score a model on (every day in test) is evaluated, its
    baselines taken from the test split itself and said so, not a traceback."""
    import shutil

    from windcam.evaluate import evaluate

    root = tmp_path / "only_test"
    shutil.copytree(tiny_dataset, root)
    meta = pd.read_csv(root / "clips_metadata.csv")
    for row in meta.itertuples():
        if row.split != "test":
            (root / row.split / row.filename).rename(root / "test" / row.filename)
    meta["split"] = "test"
    meta.to_csv(root / "clips_metadata.csv", index=False)
    r = evaluate(runs / "regression" / "best.safetensors", root, tmp_path / "ev", n_boot=100)
    assert r["baselines_from"] == "test" and r["metrics"]["n"] == len(meta)
    assert r["metrics"]["train_mean_kmh"] == pytest.approx(meta["wind_kmh"].mean())
    assert "no training split" in (tmp_path / "ev" / "report.html").read_text()
    normal = evaluate(runs / "regression" / "best.safetensors", tiny_dataset, tmp_path / "n", n_boot=100)
    assert normal["baselines_from"] == "train"
    assert "no training split" not in (tmp_path / "n" / "report.html").read_text()
